//! A progress bar on stderr for runs longer than a second, shown only when stdout is a terminal
//! (so piped and CI runs stay clean) and not `--quiet`.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// Runs shorter than this never show a bar.
const SHOW_AFTER: Duration = Duration::from_secs(1);
const WIDTH: usize = 40;

pub struct ProgressBar {
    enabled: bool,
    started: Instant,
    drawn: bool,
}

impl ProgressBar {
    pub fn new(quiet: bool) -> Self {
        Self {
            enabled: !quiet && std::io::stdout().is_terminal(),
            started: Instant::now(),
            drawn: false,
        }
    }

    /// Called about a hundred times per run; draws once the run has lasted a second.
    pub fn update(&mut self, fraction: f64, time: f64) {
        if !self.enabled || self.started.elapsed() < SHOW_AFTER {
            return;
        }
        let filled = ((fraction.clamp(0.0, 1.0)) * WIDTH as f64).round() as usize;
        let bar = format!("{}{}", "#".repeat(filled), "-".repeat(WIDTH - filled));
        let mut err = std::io::stderr();
        let _ = write!(err, "\r[{bar}] {:5.1} %  t = {time:.3} s", 100.0 * fraction);
        let _ = err.flush();
        self.drawn = true;
    }

    /// For work counted in steps (`orchestrator report`): `done` of `total`.
    pub fn update_steps(&mut self, done: usize, total: usize) {
        if !self.enabled || self.started.elapsed() < SHOW_AFTER {
            return;
        }
        let fraction = done as f64 / total.max(1) as f64;
        let filled = (fraction.clamp(0.0, 1.0) * WIDTH as f64).round() as usize;
        let bar = format!("{}{}", "#".repeat(filled), "-".repeat(WIDTH - filled));
        let mut err = std::io::stderr();
        let _ = write!(err, "\r[{bar}] {done}/{total}");
        let _ = err.flush();
        self.drawn = true;
    }

    pub fn finish(&mut self) {
        if self.drawn {
            let _ = writeln!(std::io::stderr());
        }
    }
}
