//! `orchestrator linearize FMU|SYSTEM`: the linear model of an ME FMU or system of them at a
//! trim (`--trim NAME=VALUE`, Newton from the start values and `--guess`) or at its start, from
//! `--inputs` to `--outputs`, as JSON (`--output-file`), with a Bode figure (`--bode`) and the
//! loops broken at `--loop` inputs (`linear_analysis::system`). Thin: parsing and printing.

use std::path::{Path, PathBuf};

use ce150_study::bode;
use cosim_master::OpenSystem;
use cosim_master::session;
use fmi_import::FmuOptions;
use linear_analysis::system::{self, LinearizeRequest, LinearizeResult, linearize};

use super::{CliError, CliResult, print};

#[derive(clap::Args, Debug)]
pub struct LinearizeArgs {
    /// An ME FMU (.fmu) or a system of ME FMUs (.ssd, .ssp).
    pub model: PathBuf,
    /// Hold NAME (a state or output; an input is fixed) at VALUE in the steady state
    /// der(x) = 0 (repeatable). Without any, the model is linearized at its start point.
    #[arg(long = "trim", value_name = "NAME=VALUE")]
    pub trim: Vec<String>,
    /// Start the trim's Newton iteration with NAME (a state or input) at VALUE (repeatable).
    #[arg(long = "guess", value_name = "NAME=VALUE")]
    pub guess: Vec<String>,
    /// The linear model's inputs, comma-separated (default: every Real open input); at a trim
    /// they are its free inputs.
    #[arg(long, value_delimiter = ',', value_name = "NAME,...")]
    pub inputs: Vec<String>,
    /// The linear model's outputs, comma-separated (default: every Real output).
    #[arg(long, value_delimiter = ',', value_name = "NAME,...")]
    pub outputs: Vec<String>,
    /// Break the loop at this control input (`component.input`, fed by a connection) and report
    /// its margins (repeatable).
    #[arg(long = "loop", value_name = "COMPONENT.INPUT")]
    pub loops: Vec<String>,
    /// The JSON: states, inputs, outputs, operating_point, A, B, C, D, eigenvalues (and loops).
    #[arg(long)]
    pub output_file: Option<PathBuf>,
    /// The Bode figure (PNG, or SVG for a .svg name).
    #[arg(long)]
    pub bode: Option<PathBuf>,
    /// Where a component's FMU is, `COMPONENT=PATH` (repeatable).
    #[arg(long = "fmu", value_name = "COMPONENT=PATH")]
    pub fmus: Vec<String>,
    /// A folder to look for FMUs in (repeatable).
    #[arg(long = "fmu-dir", value_name = "DIR")]
    pub fmu_dirs: Vec<PathBuf>,
    /// Open FMUs whose model description breaks FMI 2.0's rules.
    #[arg(long)]
    pub no_check: bool,
}

/// `NAME=VALUE` pairs (a non-finite value is refused by `linear_analysis::system::linearize`).
pub fn assignments(list: &[String], option: &str) -> CliResult<Vec<(String, f64)>> {
    list.iter()
        .map(|text| {
            let (name, value) = session::split_assignment(text)
                .map_err(|e| CliError(format!("{option} {text}: {e}")))?;
            let value: f64 = value
                .trim()
                .parse()
                .map_err(|_| CliError(format!("{option} {text}: {value:?} is not a number")))?;
            Ok((name.trim().to_string(), value))
        })
        .collect()
}

/// Opens an FMU or a system file.
pub fn open_model(
    path: &Path,
    fmus: &[String],
    fmu_dirs: &[PathBuf],
    no_check: bool,
) -> CliResult<OpenSystem> {
    let options = FmuOptions {
        check_model_description: !no_check,
    };
    Ok(system::open_model(path, fmus, fmu_dirs, options)?)
}

fn table(result: &LinearizeResult) -> String {
    let j = &result.json;
    let mut out = format!(
        "{} ({}, Jacobians from {}): {} states, {} inputs, {} outputs; max |dx| {:.3e}\n",
        j.operating_point.kind,
        j.states.len(),
        j.jacobian,
        j.states.len(),
        j.inputs.len(),
        j.outputs.len(),
        j.operating_point.max_abs_derivative
    );
    out.push_str("operating point:\n");
    for (name, value) in j.states.iter().zip(&result.point.x) {
        out.push_str(&format!("  {name:<24} {value:>16.9}\n"));
    }
    for (name, value) in &j.operating_point.all_inputs {
        out.push_str(&format!("  {name:<24} {value:>16.9}\n"));
    }
    out.push_str("eigenvalues:\n");
    for [re, im] in &j.eigenvalues {
        out.push_str(&format!("  {re:>14.6} {im:+14.6}j\n"));
    }
    for l in &result.loops {
        let m = &l.margins;
        let show =
            |v: Option<f64>, unit: &str| v.map_or("inf".to_string(), |v| format!("{v:.4} {unit}"));
        out.push_str(&format!(
            "loop at {} (from {}): gain margin {} at {}, phase margin {} at {}\n",
            l.input,
            l.output,
            show(m.gain_margin_db, "dB"),
            show(m.phase_crossover, "rad/s"),
            show(m.phase_margin_deg, "deg"),
            show(m.gain_crossover, "rad/s"),
        ));
    }
    out
}

pub fn linearize_command(args: &LinearizeArgs, quiet: bool) -> CliResult {
    for (path, what) in [(&args.output_file, "--output-file"), (&args.bode, "--bode")] {
        if let Some(path) = path
            && path.is_dir()
        {
            return Err(CliError(format!("{what} {}: a folder", path.display())));
        }
    }
    let request = LinearizeRequest {
        inputs: args.inputs.clone(),
        outputs: args.outputs.clone(),
        trim: assignments(&args.trim, "--trim")?,
        guess: assignments(&args.guess, "--guess")?,
        loops: args.loops.clone(),
        ..LinearizeRequest::default()
    };
    let open = open_model(&args.model, &args.fmus, &args.fmu_dirs, args.no_check)?;
    let result = linearize(&open, &request)?;
    if let Some(path) = &args.output_file {
        let text = serde_json::to_string_pretty(&result.to_json()?)?;
        std::fs::write(path, text).map_err(|e| CliError(format!("{}: {e}", path.display())))?;
    }
    if let Some(path) = &args.bode {
        let name = args
            .model
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        bode::linearization_figure(&name, &result)?
            .write(path)
            .map_err(CliError)?;
    }
    if !quiet {
        print(&table(&result));
    }
    Ok(())
}
