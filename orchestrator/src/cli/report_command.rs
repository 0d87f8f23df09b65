//! `orchestrator report [--output-dir DIR]`: the whole study (every scenario, every controller
//! on the search path with each of its variants and presets) on worker threads, into one
//! self-contained `DIR/index.html` (figures inline; the PNGs also in `DIR/figures/`) and
//! `DIR/metrics.json` (`ce150_study::report::write`). A run that diverged is a finding of the
//! report (on the page and in `metrics.json`): the exit code is 0 once the report is written, 3
//! with `--fail-on-divergence`. No file is written through a symbolic link.

use std::sync::Mutex;

use ce150_study::jobs::worker_threads;
use ce150_study::report;

use super::progress::ProgressBar;
use super::{CliError, CliResult, Outcome, ReportArgs};

pub fn report(args: &ReportArgs, quiet: bool) -> CliResult<Outcome> {
    let jobs = worker_threads(args.jobs, "--jobs")?;
    let bar = Mutex::new(ProgressBar::new(quiet));
    let written = report::write(
        &args.output_dir,
        &args.system_dirs,
        jobs,
        format!("orchestrator {}", env!("CARGO_PKG_VERSION")),
        &|done, total| {
            if let Ok(mut bar) = bar.lock() {
                bar.update_steps(done, total);
            }
        },
    );
    if let Ok(mut bar) = bar.lock() {
        bar.finish();
    }
    let written = written?;
    if !quiet {
        super::print(&format!(
            "{} runs and {} figures in {:.1} s on {jobs} threads: {}\n",
            written.work.runs.len(),
            written.work.runs.len() + written.work.overlays.len(),
            written.elapsed.as_secs_f64(),
            written.index.display()
        ));
    }
    if let Some(failure) = written.failure() {
        return Err(CliError(failure));
    }
    let mut outcome = Outcome::Success;
    for (key, why) in written.diverged() {
        if args.fail_on_divergence {
            super::warn_diverged(&key, &why);
            outcome = Outcome::Diverged;
        } else if !quiet {
            eprintln!(
                "orchestrator: {key} diverged ({why}): a finding of the report \
                 (--fail-on-divergence makes it exit code {})",
                super::DIVERGED_EXIT_CODE
            );
        }
    }
    Ok(outcome)
}
