//! `orchestrator tune SPEC.toml`: robust tuning of a controller's parameters over scenarios and
//! a Monte Carlo sample (`ce150_study::tune`). The spec is checked against the system before
//! anything runs; the evaluation table goes to `--output-file` (CSV), the best parameters to
//! `--preset-file` (an `.ssv` preset), the summary to stdout, a progress bar to stderr.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use ce150_study::jobs::worker_threads;
use ce150_study::sweep::SweepOptions;
use ce150_study::tune::{Evaluation, TuneOptions, TuneSpec, Tuner};

use super::{CliError, CliResult, print};

#[derive(clap::Args, Debug)]
pub struct TuneArgs {
    /// The tuning spec (TOML; see the README's "Tuning" section and tuning/).
    pub spec: PathBuf,
    /// Worker threads (default: every core).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// The table of every evaluation (CSV).
    #[arg(long, default_value = "tune.csv")]
    pub output_file: PathBuf,
    /// The best parameters as a preset (an SSP 1.0 .ssv file: the start preset's values with
    /// the tuned ones replaced).
    #[arg(long, default_value = "tuned.ssv")]
    pub preset_file: PathBuf,
    /// The preset's name (default: the preset file's stem).
    #[arg(long)]
    pub preset_name: Option<String>,
    /// Overrides the spec's optimizer.max_evaluations.
    #[arg(long)]
    pub max_evaluations: Option<usize>,
    /// A folder to look for the controllers' systems and FMUs in (repeatable).
    #[arg(long = "system-dir", value_name = "DIR")]
    pub system_dirs: Vec<PathBuf>,
    /// Where a component's FMU is, `COMPONENT=PATH` (repeatable).
    #[arg(long = "fmu", value_name = "COMPONENT=PATH")]
    pub fmus: Vec<String>,
}

/// Evaluations done of the budget, the elapsed time, the ETA and the best total so far, on
/// stderr when it is a terminal and not `--quiet`.
struct EvaluationsProgress {
    enabled: bool,
    started: Instant,
    best: f64,
    done: usize,
    drawn: bool,
}

impl EvaluationsProgress {
    fn update(&mut self, evaluation: &Evaluation, budget: usize) {
        self.done += 1;
        if evaluation.score.feasible() || !self.best.is_finite() {
            self.best = self.best.min(evaluation.score.total);
        }
        if !self.enabled || budget == 0 {
            return;
        }
        const WIDTH: usize = 40;
        let fraction = (self.done as f64 / budget as f64).min(1.0);
        let filled = (fraction * WIDTH as f64).round() as usize;
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = elapsed * (budget.saturating_sub(self.done)) as f64 / self.done as f64;
        let mut err = std::io::stderr();
        let _ = write!(
            err,
            "\r[{}{}] {}/{budget} evaluations  {elapsed:.0} s  ETA {eta:.0} s  best {:.5}   ",
            "#".repeat(filled),
            "-".repeat(WIDTH - filled),
            self.done,
            self.best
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

fn write_file(path: &Path, text: &str) -> CliResult {
    std::fs::write(path, text).map_err(|e| CliError(format!("{}: {e}", path.display())))
}

pub fn tune(args: &TuneArgs, quiet: bool) -> CliResult {
    let jobs = worker_threads(args.jobs, "--jobs")?;
    if args.output_file.extension().and_then(|e| e.to_str()) != Some("csv") {
        return Err(CliError(format!(
            "--output-file {}: expected a .csv file",
            args.output_file.display()
        )));
    }
    if args.preset_file.extension().and_then(|e| e.to_str()) != Some("ssv") {
        return Err(CliError(format!(
            "--preset-file {}: expected an .ssv file",
            args.preset_file.display()
        )));
    }
    let name = match &args.preset_name {
        Some(name) => name.clone(),
        None => args
            .preset_file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("tuned")
            .to_string(),
    };
    let spec = TuneSpec::read(&args.spec)?;
    let options = TuneOptions {
        sweep: SweepOptions {
            jobs: Some(jobs),
            search_dirs: args.system_dirs.clone(),
            fmu_overrides: args.fmus.clone(),
            ..SweepOptions::default()
        },
        max_evaluations: args.max_evaluations,
    };
    // Every name is checked here, before anything runs or is written.
    let tuner = Tuner::prepare(spec, &options.sweep)?;
    let mut bar = EvaluationsProgress {
        enabled: !quiet && std::io::stderr().is_terminal(),
        started: Instant::now(),
        best: f64::INFINITY,
        done: 0,
        drawn: false,
    };
    let result = tuner.run(&options, &mut |e, budget| bar.update(e, budget))?;
    bar.finish();
    write_file(&args.output_file, &result.table_csv(&tuner.spec))?;
    let best = result.best();
    let comment = vec![
        format!(
            "Written by `orchestrator tune {}`: evaluation {} of {} ({}).",
            args.spec.display(),
            best.index,
            result.evaluations.len(),
            result.stopped
        ),
        format!(
            "Objective {:.6} ({}); start preset {}, reference {}.",
            best.score.objective,
            best.score.verdict(),
            tuner.spec.preset,
            tuner.spec.reference
        ),
    ];
    let description = format!(
        "{name}: {} tuned by orchestrator tune from the {} preset",
        tuner
            .spec
            .parameters
            .iter()
            .map(|p| p.name.split_once('.').map_or(p.name.as_str(), |(_, v)| v))
            .collect::<Vec<_>>()
            .join(", "),
        tuner.spec.preset
    );
    let text = tuner.preset_text(&name, &best.values, &description, &comment, &options.sweep)?;
    write_file(&args.preset_file, &text)?;
    if !quiet {
        let mut text = result.text(&tuner.spec);
        text.push_str(&format!("table: {}\n", args.output_file.display()));
        text.push_str(&format!("preset: {}\n", args.preset_file.display()));
        print(&text);
    }
    if !best.score.feasible() {
        eprintln!(
            "orchestrator: warning: no candidate met every constraint; the preset is the least \
             infeasible ({})",
            best.score.violated.join("; ")
        );
    }
    Ok(())
}
