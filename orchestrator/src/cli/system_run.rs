//! What the commands that run something share: the algorithm option, the observer that prints
//! warnings and draws the progress bar, the FMU locator from the options.

use std::path::PathBuf;

use cosim_master::session::{self, RunObserver, SystemRun};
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

/// What the relative tolerance of a run was, in words (for the timing line).
pub fn tolerance_text(run: &SystemRun) -> String {
    if let Some(t) = run.settings.tolerance {
        return format!("relative tolerance {t} (--relative-tolerance)");
    }
    if run.tolerances.iter().all(|(_, t)| t.is_none()) {
        return "relative tolerance not defined (no --relative-tolerance, no DefaultExperiment \
                tolerance)"
            .to_string();
    }
    let each: Vec<String> = run
        .tolerances
        .iter()
        .map(|(name, t)| match t {
            Some(t) => format!("{name} {t}"),
            None => format!("{name} not defined"),
        })
        .collect();
    format!(
        "relative tolerance from the DefaultExperiments: {}",
        each.join(", ")
    )
}

/// The lines at the end of a run on stderr (unless quiet): a component that ended the run early,
/// and the FMUs' logged warnings and errors (count and first message); with `tolerance`, the
/// tolerance used (for `simulate`, which has no timing line).
pub fn report_end(run: &SystemRun, quiet: bool, tolerance: bool) {
    if quiet {
        return;
    }
    if let Some(end) = &run.ended_early {
        if end.message.starts_with("fmi3DoStep") {
            // An FMI 3.0 unit says what it did itself.
            eprintln!(
                "orchestrator: {} asked to end the simulation at t = {} ({}); the results end \
                 there",
                end.component, end.time, end.message
            );
        } else {
            eprintln!(
                "orchestrator: {} asked to end the simulation at t = {} (fmi2DoStep returned \
                 fmi2Discard and fmi2Terminated is true); the results end there: {}",
                end.component, end.time, end.message
            );
        }
    }
    if run.fmu_problems > 0 {
        eprintln!(
            "orchestrator: warning: the FMUs logged {} warning or error message{}; the first: {}",
            run.fmu_problems,
            if run.fmu_problems == 1 { "" } else { "s" },
            run.first_fmu_problem.as_deref().unwrap_or("(no text)")
        );
    }
    if tolerance {
        eprintln!("orchestrator: {}", tolerance_text(run));
    }
}
