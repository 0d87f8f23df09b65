//! `orchestrator report [--output-dir DIR]`: the whole study (every scenario, every controller
//! on the search path with each of its variants and presets) on worker threads, into one
//! self-contained `DIR/index.html` (figures inline; the PNGs also in `DIR/figures/`) and
//! `DIR/metrics.json`. Exit code 3 when a run diverged (the report is written first).

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ce150_study::metrics;
use ce150_study::report::{self, Provenance};

use super::progress::ProgressBar;
use super::report::ensure_parent;
use super::{CliError, CliResult, Outcome, ReportArgs};

pub fn report(args: &ReportArgs, quiet: bool) -> CliResult<Outcome> {
    let started = Instant::now();
    let search_dirs = args.system_dirs.clone();
    let plan = report::plan(&search_dirs)?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let figures_dir = args.output_dir.join("figures");
    std::fs::create_dir_all(&figures_dir)
        .map_err(|e| CliError(format!("creating {}: {e}", figures_dir.display())))?;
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
    let index = args.output_dir.join("index.html");
    ensure_parent(&index)?;
    std::fs::write(&index, report::html(&work, &provenance))
        .map_err(|e| CliError(format!("writing {}: {e}", index.display())))?;
    let json = args.output_dir.join("metrics.json");
    let rows: Vec<(String, &[metrics::AxisMetrics])> = work
        .runs
        .iter()
        .map(|r| (r.planned.key(), r.study.metrics.as_slice()))
        .collect();
    let rows: Vec<(&str, &[metrics::AxisMetrics])> =
        rows.iter().map(|(k, m)| (k.as_str(), *m)).collect();
    std::fs::write(&json, metrics::comparison_json("study", &[], &rows))
        .map_err(|e| CliError(format!("writing {}: {e}", json.display())))?;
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
            super::warn_diverged(&r.planned.key(), &why);
            outcome = Outcome::Diverged;
        }
    }
    Ok(outcome)
}
