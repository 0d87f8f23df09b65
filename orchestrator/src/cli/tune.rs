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
use linear_analysis::system::ZieglerNicholsRequest;

use super::{CliError, CliResult, print};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    /// Robust tuning from a spec (argmin's Nelder-Mead on the study's scenarios).
    NelderMead,
    /// The classic Ziegler-Nichols rules on the decentralized channels of a plant FMU's
    /// linearization at a trim.
    ZieglerNichols,
}

#[derive(clap::Args, Debug)]
pub struct TuneArgs {
    /// The tuning spec (TOML; see the README's "Tuning" section and tuning/); not with
    /// --method ziegler-nichols.
    pub spec: Option<PathBuf>,
    /// The method: nelder-mead (a spec's robust tuning, the default) or ziegler-nichols.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Ziegler-Nichols: the plant (an ME FMU, or a system of them).
    #[arg(long)]
    pub plant: Option<PathBuf>,
    /// Ziegler-Nichols: hold NAME at VALUE in the trim (repeatable; see `linearize --trim`).
    #[arg(long = "trim", value_name = "NAME=VALUE")]
    pub trim: Vec<String>,
    /// Ziegler-Nichols: start the trim's Newton iteration with NAME at VALUE (repeatable).
    #[arg(long = "guess", value_name = "NAME=VALUE")]
    pub guess: Vec<String>,
    /// Ziegler-Nichols: the input-output pairs of the decentralized design, `INPUT:OUTPUT,...`.
    #[arg(long, value_delimiter = ',', value_name = "INPUT:OUTPUT,...")]
    pub pairs: Vec<String>,
    /// Ziegler-Nichols: the states of the subsystem of an output, `OUTPUT=STATE,STATE,...`
    /// (repeatable; all or none). Default: the nearest-output rule (docs/model.md section 10).
    #[arg(long = "subsystem", value_name = "OUTPUT=STATES")]
    pub subsystems: Vec<String>,
    /// Worker threads (default: every core).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// The table of every evaluation (CSV; default tune.csv), or with ziegler-nichols the
    /// design as JSON.
    #[arg(long)]
    pub output_file: Option<PathBuf>,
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
    match args.method {
        Some(MethodArg::ZieglerNichols) => return ziegler_nichols(args, quiet),
        Some(MethodArg::NelderMead) | None => {}
    }
    let zn_only = [
        (args.plant.is_some(), "--plant"),
        (!args.trim.is_empty(), "--trim"),
        (!args.guess.is_empty(), "--guess"),
        (!args.pairs.is_empty(), "--pairs"),
        (!args.subsystems.is_empty(), "--subsystem"),
    ];
    if let Some((_, option)) = zn_only.iter().find(|(given, _)| *given) {
        return Err(CliError(format!(
            "{option} is an option of --method ziegler-nichols"
        )));
    }
    let Some(spec_file) = &args.spec else {
        return Err(CliError(
            "give a tuning spec (TOML), or --method ziegler-nichols --plant FMU".into(),
        ));
    };
    let jobs = worker_threads(args.jobs, "--jobs")?;
    let output_file = args
        .output_file
        .clone()
        .unwrap_or_else(|| PathBuf::from("tune.csv"));
    if output_file.extension().and_then(|e| e.to_str()) != Some("csv") {
        return Err(CliError(format!(
            "--output-file {}: expected a .csv file",
            output_file.display()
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
    let spec = TuneSpec::read(spec_file)?;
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
    write_file(&output_file, &result.table_csv(&tuner.spec))?;
    let best = result.best();
    let text = tuner.best_preset_text(
        &result,
        &name,
        &spec_file.display().to_string(),
        &options.sweep,
    )?;
    write_file(&args.preset_file, &text)?;
    if !quiet {
        let mut text = result.text(&tuner.spec);
        text.push_str(&format!("table: {}\n", output_file.display()));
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

/// `--method ziegler-nichols`: trim and linearize the plant, split it into the pairs'
/// subsystems, and apply the classic rules to each channel.
fn ziegler_nichols(args: &TuneArgs, quiet: bool) -> CliResult {
    if args.spec.is_some() {
        return Err(CliError(
            "--method ziegler-nichols takes no spec: give --plant, --trim and --pairs".into(),
        ));
    }
    let Some(plant) = &args.plant else {
        return Err(CliError(
            "--method ziegler-nichols needs --plant FMU".into(),
        ));
    };
    if args.pairs.is_empty() {
        return Err(CliError(
            "--method ziegler-nichols needs --pairs INPUT:OUTPUT,...".into(),
        ));
    }
    let pairs = args
        .pairs
        .iter()
        .map(|p| {
            p.split_once(':')
                .map(|(i, o)| (i.trim().to_string(), o.trim().to_string()))
                .filter(|(i, o)| !i.is_empty() && !o.is_empty())
                .ok_or_else(|| CliError(format!("--pairs {p}: expected INPUT:OUTPUT")))
        })
        .collect::<CliResult<Vec<_>>>()?;
    let subsystems = args
        .subsystems
        .iter()
        .map(|s| {
            let (output, states) = s.split_once('=').ok_or_else(|| {
                CliError(format!("--subsystem {s}: expected OUTPUT=STATE,STATE,..."))
            })?;
            Ok((
                output.trim().to_string(),
                states
                    .split(',')
                    .map(|x| x.trim().to_string())
                    .collect::<Vec<_>>(),
            ))
        })
        .collect::<CliResult<Vec<_>>>()?;
    let request = ZieglerNicholsRequest {
        pairs,
        trim: super::linearize::assignments(&args.trim, "--trim")?,
        guess: super::linearize::assignments(&args.guess, "--guess")?,
        subsystems,
    };
    let open = super::linearize::open_model(plant, &args.fmus, &[], false)?;
    let zn = linear_analysis::system::ziegler_nichols(&open, &request)?;
    let (lin, design) = (&zn.linearization, &zn.channels);
    if let Some(path) = &args.output_file {
        write_file(path, &serde_json::to_string_pretty(&zn.to_json())?)?;
    }
    if !quiet {
        let mut text = format!(
            "Ziegler-Nichols on the decentralized channels at the {} (Jacobians from {}):\n",
            lin.json.operating_point.kind, lin.json.jacobian
        );
        text.push_str(&format!(
            "{:<24} {:>12} {:>14} {:>14} {:>14} {:>14} {:>14}  subsystem\n",
            "channel", "w_u [rad/s]", "Ku", "Tu [s]", "Kp", "Ti [s]", "Td [s]"
        ));
        for c in design {
            text.push_str(&format!(
                "{:<24} {:>12.6} {:>14.9} {:>14.9} {:>14.9} {:>14.9} {:>14.9}  {}\n",
                format!("{} -> {}", c.input, c.output),
                c.ultimate.frequency,
                c.ultimate.gain,
                c.ultimate.period,
                c.gains.kp,
                c.gains.ti,
                c.gains.td,
                c.states.join(" ")
            ));
        }
        print(&text);
    }
    Ok(())
}
