//! The report written to a folder, as `orchestrator report` and the Python package's `report`
//! both write it: `DIR/index.html` (self-contained), `DIR/metrics.json` (every run's metrics)
//! and the PNGs in `DIR/figures/`. No file is written through a symbolic link: a link where a
//! file is to be written is refused before the work starts, and again, atomically, when the
//! file is opened (`crate::output`).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use super::{Provenance, ReportWork, execute, html, plan, step_count};
use crate::StudyError;
use crate::metrics::{self, AxisMetrics};
use crate::output::{refuse_link, write_new_file};

/// A written report.
pub struct WrittenReport {
    pub work: ReportWork,
    /// How many runs the study planned.
    pub planned: usize,
    pub jobs: usize,
    /// `DIR/index.html`.
    pub index: PathBuf,
    /// `DIR/metrics.json`.
    pub metrics: PathBuf,
    pub elapsed: Duration,
}

impl WrittenReport {
    /// The runs that could not be made, as one line (the report lists them all), if any.
    pub fn failure(&self) -> Option<String> {
        let (key, message) = self.work.failures.first()?;
        Some(format!(
            "{} of {} runs failed (the report lists them), first {key}: {message}",
            self.work.failures.len(),
            self.planned
        ))
    }

    /// The runs that diverged: `(key, why)`, in the report's order.
    pub fn diverged(&self) -> Vec<(String, String)> {
        self.work
            .runs
            .iter()
            .filter_map(|r| metrics::divergence(&r.study.metrics).map(|why| (r.planned.key(), why)))
            .collect()
    }
}

/// Runs the whole study of the controllers on the search path (`search_dirs` first) on `jobs`
/// threads and writes the report into `output_dir`; `tool` names the program in the
/// provenance. `progress(done, total)` is called after each run and each figure. Runs that
/// fail are listed in the report (and in [`WrittenReport::failure`]), not an error here.
pub fn write(
    output_dir: &Path,
    search_dirs: &[PathBuf],
    jobs: usize,
    tool: String,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<WrittenReport, StudyError> {
    let started = Instant::now();
    let plan = plan(search_dirs)?;
    let index = output_dir.join("index.html");
    let json = output_dir.join("metrics.json");
    let figures_dir = output_dir.join("figures");
    let link = |e: std::io::Error| StudyError(e.to_string());
    // Before the work, so that a link is refused at once.
    for path in [&index, &json, &figures_dir] {
        refuse_link(path).map_err(link)?;
    }
    std::fs::create_dir_all(&figures_dir)
        .map_err(|e| StudyError(format!("creating {}: {e}", figures_dir.display())))?;
    refuse_link(&figures_dir).map_err(link)?;
    let total = step_count(&plan);
    let done = AtomicUsize::new(0);
    let work = execute(&plan, search_dirs, &figures_dir, jobs, &|| {
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    });
    let provenance = Provenance::of(&work.runs, tool, started.elapsed().as_secs_f64(), jobs);
    write_new_file(&index, html(&work, &provenance).as_bytes()).map_err(link)?;
    let keys: Vec<String> = work.runs.iter().map(|r| r.planned.key()).collect();
    let rows: Vec<(&str, &[AxisMetrics])> = keys
        .iter()
        .zip(&work.runs)
        .map(|(key, r)| (key.as_str(), r.study.metrics.as_slice()))
        .collect();
    write_new_file(
        &json,
        metrics::comparison_json("study", &[], &rows).as_bytes(),
    )
    .map_err(link)?;
    Ok(WrittenReport {
        work,
        planned: plan.len(),
        jobs,
        index,
        metrics: json,
        elapsed: started.elapsed(),
    })
}
