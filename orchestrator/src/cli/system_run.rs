//! What the commands that run something share: the algorithm option, the observer that prints
//! warnings and draws the progress bar, the FMU locator from the options.

use std::path::PathBuf;

use cosim_master::session::{self, RunObserver};
use cosim_master::{Algorithm, Progress};
use ssp_system::FmuLocator;

use super::progress::ProgressBar;
use super::{AlgorithmArg, CliResult, SystemArgs};

pub fn algorithm(arg: AlgorithmArg) -> Algorithm {
    match arg {
        AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
        AlgorithmArg::Jacobi => Algorithm::Jacobi { threads: false },
        AlgorithmArg::JacobiThreads => Algorithm::Jacobi { threads: true },
    }
}

/// Warnings on stderr and a progress bar, unless quiet.
pub struct Console {
    quiet: bool,
    bar: ProgressBar,
}

impl Console {
    pub fn new(quiet: bool) -> Self {
        Self {
            quiet,
            bar: ProgressBar::new(quiet),
        }
    }

    /// Clears the progress bar (call after the run).
    pub fn finish(&mut self) {
        self.bar.finish();
    }
}

impl RunObserver for Console {
    fn warning(&mut self, message: &str) {
        if !self.quiet {
            eprintln!("orchestrator: warning: {message}");
        }
    }

    fn progress(&mut self, progress: Progress) {
        self.bar.update(progress.fraction(), progress.time);
    }
}

/// `--fmu COMPONENT=PATH` overrides, then `--fmu-dir` folders, then `search_path`.
pub fn locator(args: &SystemArgs, search_path: &[PathBuf]) -> CliResult<FmuLocator> {
    let mut dirs = args.fmu_dirs.clone();
    dirs.extend_from_slice(search_path);
    Ok(session::locator(&args.fmus, dirs)?)
}
