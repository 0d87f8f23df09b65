//! `orchestrator sweep SPEC.toml`: a parameter grid and/or Monte Carlo study of one scenario on
//! every core (`ce150_study::sweep`). The spec is checked against the system before anything is
//! written; the table streams to `--output-file` (CSV) in run order; figures go beside it; the
//! summary goes to stdout. A sweep whose every run failed is an error (the table, which says
//! why, is kept).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use ce150_study::jobs::worker_threads;
use ce150_study::output::OutputFile;
use ce150_study::sweep::{self, Sweep, SweepOptions, SweepSpec};

use super::{CliError, CliResult, print};

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The sweep spec (TOML; see the README's "Sweeps" section and sweeps/).
    pub spec: PathBuf,
    /// Worker threads (default: every core; at most 1024).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// The table, one row per run (CSV). Default: runs.csv. Figures and trajectories are
    /// written beside it (`<stem>.heatmap.png`, `<stem>.trajectories.csv`, ...).
    #[arg(long, default_value = "runs.csv")]
    pub output_file: PathBuf,
    /// Instantiate the FMUs for every run instead of resetting them (fmi2Reset) between runs.
    #[arg(long)]
    pub no_reuse: bool,
    /// A folder to look for the controllers' systems and FMUs in (repeatable).
    #[arg(long = "system-dir", value_name = "DIR")]
    pub system_dirs: Vec<PathBuf>,
    /// Where a component's FMU is, `COMPONENT=PATH` (repeatable).
    #[arg(long = "fmu", value_name = "COMPONENT=PATH")]
    pub fmus: Vec<String>,
    /// Do not draw the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// A progress bar with the ETA on stderr, when stderr is a terminal and not `--quiet`.
struct RunsProgress {
    enabled: bool,
    started: Instant,
    drawn: bool,
}

impl RunsProgress {
    fn update(&mut self, done: usize, total: usize) {
        if !self.enabled || total == 0 {
            return;
        }
        const WIDTH: usize = 40;
        let fraction = done as f64 / total as f64;
        let filled = (fraction * WIDTH as f64).round() as usize;
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if done > 0 {
            format!("{:.0} s", elapsed * (total - done) as f64 / done as f64)
        } else {
            "-".to_string()
        };
        let mut err = std::io::stderr();
        let _ = write!(
            err,
            "\r[{}{}] {done}/{total} runs  {elapsed:.0} s  ETA {eta}   ",
            "#".repeat(filled),
            "-".repeat(WIDTH - filled)
        );
        let _ = err.flush();
        self.drawn = true;
    }

    fn finish(&self) {
        if self.drawn {
            let _ = writeln!(std::io::stderr());
        }
    }
}

/// `runs.csv` -> `runs.trajectories.csv`.
fn beside(table: &Path, suffix: &str) -> PathBuf {
    PathBuf::from(format!("{}.{suffix}", table.with_extension("").display()))
}

pub fn sweep(args: &SweepArgs, quiet: bool) -> CliResult {
    match args.output_file.extension().and_then(|e| e.to_str()) {
        Some("csv") => {}
        Some("parquet") => {
            return Err(CliError(format!(
                "--output-file {}: Parquet is not written by the orchestrator (see ARCHITECTURE.md, \
                 Dependencies); write CSV, or use the Python package's sweep(), which returns a \
                 DataFrame (DataFrame.to_parquet)",
                args.output_file.display()
            )));
        }
        _ => {
            return Err(CliError(format!(
                "--output-file {}: expected a .csv file",
                args.output_file.display()
            )));
        }
    }
    let jobs = worker_threads(args.jobs, "--jobs")?;
    let mut spec = SweepSpec::read(&args.spec)?;
    if args.no_figures {
        spec.output.figures = false;
    }
    let options = SweepOptions {
        jobs: Some(jobs),
        reuse_instances: !args.no_reuse,
        search_dirs: args.system_dirs.clone(),
        fmu_overrides: args.fmus.clone(),
        range: None,
    };
    // Every name is checked here, before a file is created (the files are created by the
    // first row written, and removed if the sweep fails).
    let prepared = Sweep::prepare(spec, &options)?;
    let mut table = OutputFile::new(&args.output_file);
    let trajectories_file = beside(&args.output_file, "trajectories.csv");
    let mut trajectories = if prepared.trajectory_columns.is_empty() {
        None
    } else {
        Some(OutputFile::new(&trajectories_file))
    };
    let mut bar = RunsProgress {
        enabled: !quiet && std::io::stderr().is_terminal(),
        started: Instant::now(),
        drawn: false,
    };
    let summary = prepared.run(
        &options,
        &mut table,
        trajectories.as_mut().map(|t| t as &mut dyn Write),
        &mut |done, total| bar.update(done, total),
    )?;
    bar.finish();
    table.finish()?;
    if let Some(t) = trajectories {
        t.finish()?;
    }
    if summary.runs > 0 && summary.failed == summary.runs {
        let first = summary
            .first_failure
            .as_ref()
            .map_or(String::new(), |(index, message)| {
                format!(", run {index}: {message}")
            });
        return Err(CliError(format!(
            "every run failed ({} of {}; {} says why for each){first}",
            summary.failed,
            summary.runs,
            args.output_file.display()
        )));
    }
    let figures = sweep::figures::write_all(&prepared, &summary, &args.output_file)?;
    if !quiet {
        let mut text = summary.text(&prepared);
        text.push_str(&format!("table: {}\n", args.output_file.display()));
        if !prepared.trajectory_columns.is_empty() {
            text.push_str(&format!("trajectories: {}\n", trajectories_file.display()));
        }
        for figure in figures {
            text.push_str(&format!("figure: {}\n", figure.display()));
        }
        print(&text);
    }
    Ok(())
}
