//! A minimal `log` backend for the command line: FMU messages (routed by the importer to the
//! `log` crate with the instance name) and the orchestrator's own go to stderr.

use log::{Level, Log, Metadata, Record};

struct StderrLogger;

static LOGGER: StderrLogger = StderrLogger;

impl Log for StderrLogger {
    fn enabled(&self, metadata: &Metadata<'_>) -> bool {
        metadata.level() <= log::max_level()
    }

    fn log(&self, record: &Record<'_>) {
        if self.enabled(record.metadata()) {
            eprintln!(
                "{}: {}",
                record.level().as_str().to_lowercase(),
                record.args()
            );
        }
    }

    fn flush(&self) {}
}

/// Installs the logger: warnings and errors, or everything with `verbose`, nothing but errors
/// with `quiet`.
pub fn install(verbose: bool, quiet: bool) {
    let level = if quiet {
        Level::Error
    } else if verbose {
        Level::Info
    } else {
        Level::Warn
    };
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(level.to_level_filter());
    }
}
