//! The command-line tool, in the habits of fmusim and FMPy:
//!
//! - `simulate FMU`: one FMU, like `fmusim`;
//! - `run SYSTEM.ssd|SYSTEM.ssp`: a system of FMUs;
//! - `scenario NAME`: a built-in CE150 experiment flown by one controller (the FISC by default);
//! - `compare NAME`: the same experiment flown by several controllers, overlaid;
//! - `report`: the whole study as one self-contained HTML page;
//! - `info FMU`: what `fmpy info` shows;
//! - `sweep SPEC.toml`: a parameter grid / Monte Carlo study of one scenario on every core;
//! - `tune SPEC.toml`: robust tuning of a controller's parameters (the best as a preset);
//!   `tune --method ziegler-nichols`: the classic gains from a plant FMU's linearization;
//! - `linearize FMU|SYSTEM`: trim, linear model, eigenvalues, Bode figure, loop margins.
//!
//! `main.rs` parses and calls [`execute`]; every failure comes back as one [`CliError`] line.

mod compare;
mod info;
mod info3;
mod linearize;
pub mod logger;
mod model_exchange;
mod progress;
mod report;
mod report_command;
mod run;
mod scenario;
mod simulate;
mod sweep;
mod system_run;
mod tune;

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// A failed command: one line for the user.
#[derive(Debug)]
pub struct CliError(pub String);

impl<E: std::fmt::Display> From<E> for CliError {
    fn from(e: E) -> Self {
        // One line: multi-line messages (e.g. a list of problems) are joined.
        CliError(ce150_study::one_line(&e.to_string()))
    }
}

pub type CliResult<T = ()> = Result<T, CliError>;

/// How a command that ran ended (an error is a [`CliError`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Success,
    /// A study run of `scenario` or `compare` (or of `report --fail-on-divergence`) diverged
    /// (non-finite values, or |e| beyond the bound of `ce150_study::metrics::DIVERGENCE_BOUND`);
    /// its results were written. Exit code [`DIVERGED_EXIT_CODE`].
    Diverged,
}

/// The exit code of a command whose study run diverged (1 is an error, 2 a usage error).
pub const DIVERGED_EXIT_CODE: u8 = 3;

#[derive(Parser, Debug)]
#[command(
    name = "orchestrator",
    version,
    about = "A fast FMI 2.0 Co-Simulation master: simulate FMUs and SSP systems, fly the CE150 with the FISC."
)]
pub struct Cli {
    /// Print nothing but errors (no progress bar, no metrics table).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Show the FMUs' informational log messages too (warnings and errors are always shown).
    #[arg(long, short, global = true)]
    pub verbose: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate one FMU (like fmusim): inputs from a CSV file, outputs to a CSV file.
    Simulate(SimulateArgs),
    /// Run an SSP system (.ssd, or .ssp archive with SystemStructure.ssd and resources/*.fmu).
    Run(RunArgs),
    /// Run a built-in CE150 experiment, flown by the FISC or another controller.
    Scenario(ScenarioArgs),
    /// Fly one CE150 experiment with several controllers and compare them.
    Compare(CompareArgs),
    /// Run the whole study (every scenario, controller, variant and preset) into one HTML report.
    Report(ReportArgs),
    /// Show what an FMU declares (like `fmpy info`).
    Info {
        /// The .fmu file.
        fmu: PathBuf,
    },
    /// Run a parameter grid and/or Monte Carlo study of one scenario on every core.
    Sweep(sweep::SweepArgs),
    /// Linearize an ME FMU or system at a trim or its start: A, B, C, D, eigenvalues, Bode
    /// figure, loop margins.
    Linearize(linearize::LinearizeArgs),
    /// Tune a controller's parameters over scenarios and a Monte Carlo sample; write the best
    /// as a preset.
    Tune(tune::TuneArgs),
}

/// Options shared by every command that runs something.
#[derive(clap::Args, Debug, Clone)]
pub struct RunOutputs {
    /// Results CSV: `time`, then one column per recorded variable.
    #[arg(long)]
    pub output_file: Option<PathBuf>,
    /// Print every FMI call (in fmusim's format) to stderr.
    #[arg(long)]
    pub log_fmi_calls: bool,
    /// The recorded columns (FMPy's `output=`): names or glob patterns, e.g. `'x[*]' u1`. `*`
    /// is any run of characters, `?` one character, `\` makes the next one literal; `[` and `]`
    /// are literal (`x[1]` is the variable x[1]). `'*'`: everything (the default of simulate
    /// and run; scenario and compare default to the columns their figure and metrics read).
    #[arg(long, num_args = 1.., value_name = "NAME|PATTERN")]
    pub output_variables: Vec<String>,
    /// The relative tolerance given to every FMU's fmi2SetupExperiment (toleranceDefined =
    /// true). Default: each FMU's DefaultExperiment tolerance, else none (as FMPy).
    #[arg(long)]
    pub relative_tolerance: Option<f64>,
    /// Run FMUs whose model description breaks FMI 2.0's rules (as `orchestrator info` lists
    /// them); by default they are refused (FMPy's `validate=False`).
    #[arg(long)]
    pub no_check: bool,
}

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The .fmu file (or an extracted FMU's folder).
    pub fmu: PathBuf,
    #[arg(long)]
    pub start_time: Option<f64>,
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// Interval of the results, and the communication step size (as in fmusim and FMPy).
    /// Default: the DefaultExperiment's stepSize, else (stop - start) / 500.
    #[arg(long)]
    pub output_interval: Option<f64>,
    /// Inputs: CSV with a `time` column and one column per FMU input (FMPy's convention).
    #[arg(long)]
    pub input_file: Option<PathBuf>,
    /// A start value, `NAME=VALUE` (repeatable).
    #[arg(long = "start-value", value_name = "NAME=VALUE")]
    pub start_values: Vec<String>,
    #[command(flatten)]
    pub interface: InterfaceArgs,
    #[command(flatten)]
    pub outputs: RunOutputs,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum InterfaceTypeArg {
    /// Co-Simulation: each FMU steps itself (its own solver), the master exchanges at steps.
    Cs,
    /// Model Exchange: the orchestrator's solver integrates every FMU's states (with events).
    Me,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverArg {
    /// Forward Euler, fixed step.
    Euler,
    /// Classical Runge-Kutta 4, fixed step.
    Rk4,
    /// Dormand-Prince 5(4), adaptive (error control by --relative-tolerance).
    Dopri5,
    /// Variable-order, variable-step BDF for stiff models (diffsol), adaptive; its Newton
    /// matrix from the FMUs' directional derivatives, or finite differences.
    Bdf,
}

/// Which FMI interface runs, and the Model Exchange solver.
#[derive(clap::Args, Debug, Clone)]
pub struct InterfaceArgs {
    /// The FMI interface (as fmusim's --interface-type; default cs, or for `simulate` me when
    /// the FMU has Model Exchange only, as fmusim and FMPy choose).
    #[arg(long, value_enum)]
    pub interface_type: Option<InterfaceTypeArg>,
    /// Model Exchange: the integrator.
    #[arg(long, value_enum, default_value = "bdf")]
    pub solver: SolverArg,
    /// Model Exchange, euler and rk4: the integration step (default: the output interval).
    #[arg(long)]
    pub solver_step: Option<f64>,
}

impl InterfaceArgs {
    /// Whether the run is Model Exchange: `--interface-type me`, or no `--interface-type` and
    /// no Co-Simulation to run (`has_co_simulation` false).
    pub fn is_model_exchange(&self, has_co_simulation: bool) -> bool {
        match self.interface_type {
            Some(InterfaceTypeArg::Me) => true,
            Some(InterfaceTypeArg::Cs) => false,
            None => !has_co_simulation,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlgorithmArg {
    /// Components evaluated in feedthrough order at each communication point (default).
    GaussSeidel,
    /// All components step on their last inputs.
    Jacobi,
    /// Jacobi with one worker thread per component.
    JacobiThreads,
}

#[derive(clap::Args, Debug, Clone)]
pub struct SystemArgs {
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// The communication step h (default: the system's, else 1 ms).
    #[arg(long)]
    pub step_size: Option<f64>,
    #[arg(long, value_enum, default_value = "gauss-seidel")]
    pub algorithm: AlgorithmArg,
    /// Inputs of the system: CSV with `time` and columns named after system inputs or
    /// `component.variable`.
    #[arg(long)]
    pub input_file: Option<PathBuf>,
    /// Where a component's FMU is, `COMPONENT=PATH` (repeatable); otherwise its `source`,
    /// relative to the system file, then the file name in each `--fmu-dir`.
    #[arg(long = "fmu", value_name = "COMPONENT=PATH")]
    pub fmus: Vec<String>,
    /// A folder to look for FMUs in (repeatable).
    #[arg(long = "fmu-dir", value_name = "DIR")]
    pub fmu_dirs: Vec<PathBuf>,
    /// A start value, `COMPONENT.NAME=VALUE` (repeatable).
    #[arg(long = "start-value", value_name = "COMPONENT.NAME=VALUE")]
    pub start_values: Vec<String>,
    /// The figure (PNG) of a CE150 run.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The metrics (docs/model.md section 9) as JSON.
    #[arg(long)]
    pub metrics: Option<PathBuf>,
    #[command(flatten)]
    pub outputs: RunOutputs,
}

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The system: .ssd or .ssp.
    pub system: PathBuf,
    #[command(flatten)]
    pub system_args: SystemArgs,
    /// Under `--interface-type me`, `--step-size` is the output interval.
    #[command(flatten)]
    pub interface: InterfaceArgs,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwitchingArg {
    TakagiSugeno,
    Mamdani,
    Sign,
}

impl SwitchingArg {
    /// The FISC's variant of this law (its study annotation names them like the option).
    pub fn variant(self) -> &'static str {
        match self {
            SwitchingArg::TakagiSugeno => "takagi-sugeno",
            SwitchingArg::Mamdani => "mamdani",
            SwitchingArg::Sign => "sign",
        }
    }
}

/// Options of the study commands (`scenario`, `compare`).
#[derive(clap::Args, Debug, Clone)]
pub struct StudyArgs {
    /// A controller preset shipped in the controller FMU's resources (paper, robust, tuned).
    #[arg(long, default_value = "paper")]
    pub preset: String,
    /// A folder to look for the controllers' systems (`ce150-NAME.ssp`) and FMUs in, before the
    /// executable's folder, `fmu/` beside it and the current folder (repeatable).
    #[arg(long = "system-dir", value_name = "DIR")]
    pub system_dirs: Vec<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct ScenarioArgs {
    /// step, track-sine, track-square, disturbance-step or disturbance-sine.
    pub name: String,
    /// The controller, `NAME[:VARIANT]` (e.g. fisc, fisc:sign, pid): the system ce150-NAME.ssp.
    #[arg(long, value_name = "NAME[:VARIANT]")]
    pub controller: Option<String>,
    /// The FISC's switching law (the same as --controller fisc:LAW).
    #[arg(long, value_enum)]
    pub switching: Option<SwitchingArg>,
    /// A system file instead of the controller's (it needs the study annotation).
    #[arg(long)]
    pub system: Option<PathBuf>,
    #[command(flatten)]
    pub study: StudyArgs,
    #[command(flatten)]
    pub system_args: SystemArgs,
}

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// step, track-sine, track-square, disturbance-step or disturbance-sine.
    pub name: String,
    /// A controller, `NAME[:VARIANT]` (repeatable; default: fisc and pid).
    #[arg(long = "controller", value_name = "NAME[:VARIANT]")]
    pub controllers: Vec<String>,
    #[command(flatten)]
    pub study: StudyArgs,
    #[command(flatten)]
    pub system_args: SystemArgs,
}

#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// Where `index.html` (and the figures as PNG files) are written.
    #[arg(long, default_value = "report")]
    pub output_dir: PathBuf,
    /// Worker threads (default: the available parallelism; at most 1024).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// A folder to look for the controllers' systems (`ce150-NAME.ssp`) and FMUs in, before the
    /// executable's folder, `fmu/` beside it and the current folder (repeatable). Every system
    /// found is in the study, with each of its variants and presets.
    #[arg(long = "system-dir", value_name = "DIR")]
    pub system_dirs: Vec<PathBuf>,
    /// Exit with code 3 when a run diverged (by default a diverged run is a finding of the
    /// report, and the exit code is 0 once it is written).
    #[arg(long)]
    pub fail_on_divergence: bool,
}

/// Runs a parsed command line.
pub fn execute(cli: Cli) -> CliResult<Outcome> {
    let quiet = cli.quiet;
    let done = |result: CliResult| result.map(|()| Outcome::Success);
    match cli.command {
        Command::Simulate(args) => done(simulate::simulate(&args, quiet)),
        Command::Run(args) => done(run::run_command(&args, quiet)),
        Command::Scenario(args) => scenario::scenario(&args, quiet),
        Command::Compare(args) => compare::compare(&args, quiet),
        Command::Report(args) => report_command::report(&args, quiet),
        Command::Info { fmu } => done(info::info(&fmu)),
        Command::Sweep(args) => done(sweep::sweep(&args, quiet)),
        Command::Tune(args) => done(tune::tune(&args, quiet)),
        Command::Linearize(args) => done(linearize::linearize_command(&args, quiet)),
    }
}

/// The one-line warning of a diverged run (on stderr, also with `--quiet`: it explains the
/// exit code).
fn warn_diverged(what: &str, why: &str) {
    eprintln!(
        "orchestrator: warning: {what} diverged ({why}); results written, exit code \
         {DIVERGED_EXIT_CODE}"
    );
}

/// Writes `text` to stdout; a closed pipe (`orchestrator info X | head`) is not an error.
fn print(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
