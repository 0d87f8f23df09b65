//! `orchestrator report [--output-dir DIR]`: the whole study (every scenario, every controller
//! on the search path with each of its variants and presets) on worker threads, into one
//! self-contained `DIR/index.html` (figures inline; the PNGs also in `DIR/figures/`) and
//! `DIR/metrics.json`. A run that diverged is a finding of the report (on the page and in
//! `metrics.json`): the exit code is 0 once the report is written, 3 with
//! `--fail-on-divergence`. No file is written through a symbolic link.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ce150_study::jobs::worker_threads;
use ce150_study::metrics;
use ce150_study::output::{refuse_link, write_new_file};
use ce150_study::report::{self, Provenance};

use super::progress::ProgressBar;
use super::{CliError, CliResult, Outcome, ReportArgs};

/// Writes `bytes` to `path`, never through a symbolic link.
fn write(path: &Path, bytes: &[u8]) -> CliResult {
    write_new_file(path, bytes).map_err(|e| CliError(e.to_string()))
}

pub fn report(args: &ReportArgs, quiet: bool) -> CliResult<Outcome> {
    let started = Instant::now();
    let search_dirs = args.system_dirs.clone();
    let jobs = worker_threads(args.jobs, "--jobs")?;
    let plan = report::plan(&search_dirs)?;
    let index = args.output_dir.join("index.html");
    let json = args.output_dir.join("metrics.json");
    let figures_dir = args.output_dir.join("figures");
    // Before the work, so that a link is refused at once (the files are opened without
    // following one again when they are written).
    for path in [&index, &json, &figures_dir] {
        refuse_link(path).map_err(|e| CliError(e.to_string()))?;
    }
    std::fs::create_dir_all(&figures_dir)
        .map_err(|e| CliError(format!("creating {}: {e}", figures_dir.display())))?;
    refuse_link(&figures_dir).map_err(|e| CliError(e.to_string()))?;
    let total = report::step_count(&plan);
    let done = AtomicUsize::new(0);
    let bar = Mutex::new(ProgressBar::new(quiet));
    let work = report::execute(&plan, &search_dirs, &figures_dir, jobs, &|| {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Ok(mut bar) = bar.lock() {
            bar.update_steps(n, total);
        }
    });
    if let Ok(mut bar) = bar.lock() {
        bar.finish();
    }
    let provenance = Provenance::of(
        &work.runs,
        format!("orchestrator {}", env!("CARGO_PKG_VERSION")),
        started.elapsed().as_secs_f64(),
        jobs,
    );
    write(&index, report::html(&work, &provenance).as_bytes())?;
    let rows: Vec<(String, &[metrics::AxisMetrics])> = work
        .runs
        .iter()
        .map(|r| (r.planned.key(), r.study.metrics.as_slice()))
        .collect();
    let rows: Vec<(&str, &[metrics::AxisMetrics])> =
        rows.iter().map(|(k, m)| (k.as_str(), *m)).collect();
    write(
        &json,
        metrics::comparison_json("study", &[], &rows).as_bytes(),
    )?;
    if !quiet {
        super::print(&format!(
            "{} runs and {} figures in {:.1} s on {jobs} threads: {}\n",
            work.runs.len(),
            work.runs.len() + work.overlays.len(),
            started.elapsed().as_secs_f64(),
            index.display()
        ));
    }
    if let Some((key, message)) = work.failures.first() {
        return Err(CliError(format!(
            "{} of {} runs failed (the report lists them), first {key}: {message}",
            work.failures.len(),
            plan.len()
        )));
    }
    let mut outcome = Outcome::Success;
    for r in &work.runs {
        if let Some(why) = metrics::divergence(&r.study.metrics) {
            if args.fail_on_divergence {
                super::warn_diverged(&r.planned.key(), &why);
                outcome = Outcome::Diverged;
            } else if !quiet {
                eprintln!(
                    "orchestrator: {} diverged ({why}): a finding of the report \
                     (--fail-on-divergence makes it exit code {})",
                    r.planned.key(),
                    super::DIVERGED_EXIT_CODE
                );
            }
        }
    }
    Ok(outcome)
}
