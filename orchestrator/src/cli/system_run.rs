//! Running a system from the command line: load, locate and open the FMUs, resolve, apply
//! command-line start values, instantiate, run with a progress bar, write the outputs. Shared by
//! `run` and `scenario`.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cosim_master::{Algorithm, CsvInput, Master, MasterSettings, Results, Signals};
use fmi_import::{CallTrace, CallTraceStyle, Fmu, Instance, InstantiateOptions};
use ssp_system::{
    BoundParameter, FmuLocator, LoadedSystem, Location, ParameterValue, ResolvedSystem,
    bind_text_value, bind_value, load_system, resolve,
};

use super::progress::ProgressBar;
use super::{AlgorithmArg, CliError, CliResult, SystemArgs, split_assignment};

/// The default communication step when neither the command line nor the system gives one.
pub const DEFAULT_STEP_SIZE: f64 = 1e-3;

/// A finished run.
pub struct SystemRun {
    pub results: Results,
    pub settings: MasterSettings,
    /// Wall time of the co-simulation itself (initialization to termination).
    pub elapsed: Duration,
}

/// A loaded system with its FMUs opened and resolved against their model descriptions.
pub struct OpenSystem {
    /// Kept alive: an .ssp archive is extracted into a directory it owns. `None` for a single
    /// FMU (`simulate`).
    pub _loaded: Option<LoadedSystem>,
    pub fmus: Vec<Fmu>,
    pub system: ResolvedSystem,
}

fn algorithm(arg: AlgorithmArg) -> Algorithm {
    match arg {
        AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
        AlgorithmArg::Jacobi => Algorithm::Jacobi { threads: false },
        AlgorithmArg::JacobiThreads => Algorithm::Jacobi { threads: true },
    }
}

/// Loads `path`, finds each component's FMU (command-line overrides first, then the `source`
/// next to the system file, then `search_path`), opens them and resolves the system.
pub fn open_system(
    path: &Path,
    args: &SystemArgs,
    search_path: &[PathBuf],
) -> CliResult<OpenSystem> {
    let loaded = load_system(path)?;
    let mut overrides = Vec::new();
    for text in &args.fmus {
        let (component, fmu) = split_assignment(text)?;
        overrides.push((component.to_string(), PathBuf::from(fmu)));
    }
    let mut dirs = args.fmu_dirs.clone();
    dirs.extend_from_slice(search_path);
    let locator = FmuLocator {
        overrides,
        search_path: dirs,
    };
    let paths = locator.locate_all(&loaded.description)?;
    let fmus = paths
        .iter()
        .map(|p| Fmu::open(p))
        .collect::<Result<Vec<_>, _>>()?;
    let models: Vec<_> = fmus.iter().map(Fmu::model_description).collect();
    let system = resolve(&loaded.description, &models)?;
    Ok(OpenSystem {
        _loaded: Some(loaded),
        fmus,
        system,
    })
}

impl OpenSystem {
    /// The index of component `name`.
    pub fn component(&self, name: &str) -> CliResult<usize> {
        self.system.component_index(name).ok_or_else(|| {
            let names: Vec<&str> = self
                .system
                .components
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            CliError(format!(
                "the system has no component \"{name}\" (it has {})",
                names.join(", ")
            ))
        })
    }

    /// Gives `component` a value before initialization, after the system's own parameter values
    /// (so it wins over them, and over an earlier value for the same variable).
    fn bind(&mut self, component: usize, bound: BoundParameter) {
        let parameters = &mut self.system.components[component].parameters;
        parameters.retain(|p| p.name != bound.name);
        parameters.push(bound);
    }

    /// Sets `name` of component `component` to `text` (parsed by the variable's type).
    pub fn set_start_value(
        &mut self,
        component: usize,
        name: &str,
        text: &str,
        origin: &str,
    ) -> CliResult {
        let md = self.fmus[component].model_description();
        let bound = bind_text_value(md, name, text, &Location::file(Path::new(origin)))?;
        self.bind(component, bound);
        Ok(())
    }

    /// Sets `name` of component `component` to a parameter-set value; `location` says where the
    /// value comes from (an .ssv file, an option).
    pub fn set_value(
        &mut self,
        component: usize,
        name: &str,
        value: &ParameterValue,
        location: &Location,
    ) -> CliResult {
        let md = self.fmus[component].model_description();
        let index = md
            .model_variables
            .iter()
            .position(|v| v.name == name)
            .ok_or_else(|| {
                CliError(format!(
                    "{}: the component {} has no variable {name}",
                    location.file.display(),
                    self.system.components[component].name
                ))
            })?;
        let bound = bind_value(md, index, value, location)?;
        self.bind(component, bound);
        Ok(())
    }

    /// Applies `--start-value COMPONENT.NAME=VALUE` options.
    pub fn apply_start_values(&mut self, assignments: &[String]) -> CliResult {
        for text in assignments {
            let (target, value) = split_assignment(text)?;
            let (component, name) = target.split_once('.').ok_or_else(|| {
                CliError(format!(
                    "--start-value {text}: expected COMPONENT.NAME=VALUE"
                ))
            })?;
            let index = self.component(component)?;
            self.set_start_value(index, name, value, "--start-value")?;
        }
        Ok(())
    }
}

/// Instantiates every component, with a call trace on stderr if asked.
pub fn instantiate(fmus: &[Fmu], names: &[&str], log_fmi_calls: bool) -> CliResult<Vec<Instance>> {
    fmus.iter()
        .zip(names)
        .map(|(fmu, name)| {
            let call_trace = log_fmi_calls.then(|| {
                CallTrace::new(CallTraceStyle::Fmusim, |instance, line| {
                    eprintln!("[{instance}] {line}");
                })
            });
            let options = InstantiateOptions {
                visible: false,
                logging_on: false,
                call_trace,
            };
            Instance::instantiate_with(fmu, name, options).map_err(CliError::from)
        })
        .collect()
}

/// Runs the master over instances of `open`'s FMUs.
pub fn run_master(
    open: &OpenSystem,
    signals: Signals,
    settings: MasterSettings,
    log_fmi_calls: bool,
    quiet: bool,
) -> CliResult<SystemRun> {
    let names: Vec<&str> = open
        .system
        .components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let units = instantiate(&open.fmus, &names, log_fmi_calls)?;
    let mut master = Master::new(&open.system, units, signals, settings.clone())?;
    if !quiet {
        let system_warnings = open.system.warnings.iter().map(ToString::to_string);
        for warning in system_warnings.chain(master.warnings().iter().cloned()) {
            eprintln!("orchestrator: warning: {warning}");
        }
    }
    let mut bar = ProgressBar::new(quiet);
    let started = Instant::now();
    let results = master.run_with_progress(|p| bar.update(p.fraction(), p.time))?;
    let elapsed = started.elapsed();
    bar.finish();
    Ok(SystemRun {
        results,
        settings,
        elapsed,
    })
}

/// The settings of a system run from the command line and the system's DefaultExperiment.
pub fn settings(
    system: &ResolvedSystem,
    args: &SystemArgs,
    default_stop: Option<f64>,
) -> CliResult<MasterSettings> {
    let experiment = &system.experiment;
    let start = experiment.start_time.unwrap_or(0.0);
    let stop = args
        .stop_time
        .or(default_stop)
        .or(experiment.stop_time)
        .ok_or_else(|| {
            CliError(
                "no stop time: give --stop-time (the system has no DefaultExperiment stopTime)"
                    .into(),
            )
        })?;
    let step = args
        .step_size
        .or(experiment.step_size)
        .unwrap_or(DEFAULT_STEP_SIZE);
    Ok(MasterSettings {
        algorithm: algorithm(args.algorithm),
        ..MasterSettings::new(start, stop, step)
    })
}

/// Adds the signals of `--input-file`.
pub fn add_input_file(signals: &mut Signals, input_file: Option<&Path>) -> CliResult {
    if let Some(path) = input_file {
        CsvInput::read(path)?.add_to(signals);
    }
    Ok(())
}
