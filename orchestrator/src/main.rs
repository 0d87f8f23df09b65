//! The `orchestrator` command (see `orchestrator --help` and `orchestrator::cli`).
#![forbid(unsafe_code)]

use std::process::ExitCode;

use clap::Parser;
use orchestrator::cli::{self, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli::logger::install(cli.verbose, cli.quiet);
    // Killed by SIGINT, SIGTERM or SIGHUP, the extraction directories of the FMUs and systems are
    // removed before exiting (128 + the signal). Without the handler the run would still work.
    if let Err(error) = fmi_import::archive::remove_extractions_on_signals() {
        eprintln!("orchestrator: warning: no cleanup on signals: {error}");
    }
    match cli::execute(cli) {
        Ok(cli::Outcome::Success) => ExitCode::SUCCESS,
        Ok(cli::Outcome::Diverged) => ExitCode::from(cli::DIVERGED_EXIT_CODE),
        Err(cli::CliError(message)) => {
            eprintln!("orchestrator: error: {message}");
            ExitCode::FAILURE
        }
    }
}
