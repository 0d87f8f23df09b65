//! A system ready to run: the SSP file loaded, each component's FMU located and opened, the
//! connections resolved against the model descriptions, start values bound; then instances and
//! one run of the [`Master`]. What every front end (the command line, the study) does before and
//! around a run, in one place.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use fmi_import::{
    AnyFmu, AnyInstance, CallTrace, CallTraceStyle, FmiError, FmuOptions, ImportError,
    InstantiateOptions,
};
use ssp_system::{
    BoundParameter, FmuLocator, LoadedSystem, Location, ParameterValue, ResolvedSystem,
    SystemError, bind_text_value, bind_value, load_system, resolve,
};

use super::csv_input::{CsvError, CsvInput};
use super::error::MasterError;
use super::me::{ModelExchangeMaster, ModelExchangeRun, ModelExchangeSettings};
use super::recorder::{Progress, RowObserver};
use super::results::Results;
use super::run::{EarlyEnd, Master};
use super::settings::MasterSettings;
use super::signals::Signals;

/// The default communication step when neither the caller nor the system gives one.
pub const DEFAULT_STEP_SIZE: f64 = 1e-3;

/// Why a system could not be opened or run: one message for the user.
#[derive(Debug)]
pub struct SessionError(pub String);

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SessionError {}

macro_rules! session_error_from {
    ($($source:ty),*) => {$(
        impl From<$source> for SessionError {
            fn from(e: $source) -> Self {
                SessionError(e.to_string())
            }
        }
    )*};
}
session_error_from!(FmiError, ImportError, SystemError, MasterError, CsvError);

/// A finished run.
#[derive(Debug)]
pub struct SystemRun {
    pub results: Results,
    pub settings: MasterSettings,
    /// Wall time of the co-simulation itself (initialization to termination).
    pub elapsed: Duration,
    /// Rows recorded (streamed or kept): `results` may keep fewer columns, or no rows.
    pub rows: usize,
    /// Set when a component ended the run before the stop time.
    pub ended_early: Option<EarlyEnd>,
    /// Messages the FMUs logged with status fmi2Warning or worse during the run: how many, and
    /// the first (with its instance name).
    pub fmu_problems: u64,
    pub first_fmu_problem: Option<String>,
    /// Each component's name and the relative tolerance it was set up with (`None`: not
    /// defined).
    pub tolerances: Vec<(String, Option<f64>)>,
}

/// How [`OpenSystem::run_with`] runs, besides the settings.
#[derive(Default)]
pub struct RunOptions<'w> {
    /// Print every FMI call on stderr.
    pub log_fmi_calls: bool,
    /// Drop the `component.` prefix of the column names (a one-FMU run, like fmusim).
    pub bare_column_names: bool,
    /// Every recorded row, streamed as CSV as it is recorded.
    pub stream: Option<&'w mut dyn Write>,
    /// Sees every recorded row ([`Master::run_observed`]; its columns beyond the recording in
    /// [`MasterSettings::observe`]).
    pub row_observer: Option<&'w mut dyn RowObserver>,
}

/// What a caller sees of a run while it happens.
pub trait RunObserver {
    /// A warning about the system or the signals, before the run starts.
    fn warning(&mut self, message: &str) {
        let _ = message;
    }
    /// Called about a hundred times per run.
    fn progress(&mut self, progress: Progress) {
        let _ = progress;
    }
}

/// An observer that ignores everything.
#[derive(Debug, Default)]
pub struct Silent;

impl RunObserver for Silent {}

/// A loaded system with its FMUs opened and resolved against their model descriptions.
pub struct OpenSystem {
    /// Kept alive: an .ssp archive is extracted into a directory it owns. `None` for a single
    /// FMU.
    pub loaded: Option<LoadedSystem>,
    /// The FMU of each component, FMI 2.0 or 3.0 (an FMI 3.0 FMU is resolved and run through
    /// its scalar view).
    pub fmus: Vec<AnyFmu>,
    pub system: ResolvedSystem,
}

/// Splits `NAME=VALUE`.
pub fn split_assignment(text: &str) -> Result<(&str, &str), SessionError> {
    text.split_once('=')
        .filter(|(name, _)| !name.is_empty())
        .ok_or_else(|| SessionError(format!("expected NAME=VALUE, got \"{text}\"")))
}

impl OpenSystem {
    /// Loads `path` (.ssd or .ssp), finds each component's FMU with `locator` (its overrides
    /// first, then the `source` next to the system file, then its search path), opens them and
    /// resolves the system.
    ///
    /// Each FMU's model description must pass FMI 2.0's checks; see
    /// [`open_with`](Self::open_with).
    pub fn open(path: &Path, locator: &FmuLocator) -> Result<Self, SessionError> {
        Self::open_with(path, locator, FmuOptions::default())
    }

    /// [`open`](Self::open), each FMU opened with `options`.
    pub fn open_with(
        path: &Path,
        locator: &FmuLocator,
        options: FmuOptions,
    ) -> Result<Self, SessionError> {
        let loaded = load_system(path)?;
        let paths = locator.locate_all(&loaded.description)?;
        let fmus = paths
            .iter()
            .map(|p| AnyFmu::open_with(p, options))
            .collect::<Result<Vec<_>, _>>()?;
        let models: Vec<_> = fmus.iter().map(AnyFmu::model_description).collect();
        let system = resolve(&loaded.description, &models)?;
        Ok(Self {
            loaded: Some(loaded),
            fmus,
            system,
        })
    }

    /// One FMU and nothing else (what `simulate FMU` runs): every input unconnected, the
    /// component named after the model identifier.
    pub fn single_fmu(fmu: impl Into<AnyFmu>) -> Result<Self, SessionError> {
        let fmu = fmu.into();
        let name = fmu.model_identifier().to_string();
        let system = ResolvedSystem::single_component(&name, fmu.model_description())?;
        Ok(Self {
            loaded: None,
            fmus: vec![fmu],
            system,
        })
    }

    /// One line per component whose FMU's model description has warnings (problems that do
    /// not refuse it, [`Fmu::model_description_warnings`]): `COMPONENT: N model-description
    /// warnings (first: ...); orchestrator info lists them`. Every run says them first.
    pub fn model_description_warnings(&self) -> Vec<String> {
        self.fmus
            .iter()
            .zip(&self.system.components)
            .filter_map(|(fmu, component)| {
                fmu.model_description_warning_line()
                    .map(|line| format!("{}: {line}", component.name))
            })
            .collect()
    }

    /// The index of component `name`.
    pub fn component(&self, name: &str) -> Result<usize, SessionError> {
        self.system.component_index(name).ok_or_else(|| {
            let names: Vec<&str> = self
                .system
                .components
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            SessionError(format!(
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

    /// Sets `name` of component `component` to `text` (parsed by the variable's type); `origin`
    /// says where the text comes from (an option).
    pub fn set_start_value(
        &mut self,
        component: usize,
        name: &str,
        text: &str,
        origin: &str,
    ) -> Result<(), SessionError> {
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
    ) -> Result<(), SessionError> {
        let md = self.fmus[component].model_description();
        let index = md
            .model_variables
            .iter()
            .position(|v| v.name == name)
            .ok_or_else(|| {
                SessionError(format!(
                    "{}: the component {} has no variable {name}",
                    location.file.display(),
                    self.system.components[component].name
                ))
            })?;
        let bound = bind_value(md, index, value, location)?;
        self.bind(component, bound);
        Ok(())
    }

    /// Applies `COMPONENT.NAME=VALUE` assignments (`option` names them in messages).
    pub fn apply_start_values(
        &mut self,
        assignments: &[String],
        option: &str,
    ) -> Result<(), SessionError> {
        for text in assignments {
            let (target, value) = split_assignment(text)?;
            let (component, name) = target.split_once('.').ok_or_else(|| {
                SessionError(format!("{option} {text}: expected COMPONENT.NAME=VALUE"))
            })?;
            let index = self.component(component)?;
            self.set_start_value(index, name, value, option)?;
        }
        Ok(())
    }

    /// The settings of a run: the stop time from `stop_time`, else `default_stop`, else the
    /// system's DefaultExperiment; the step from `step_size`, else the system's, else
    /// [`DEFAULT_STEP_SIZE`].
    pub fn settings(
        &self,
        stop_time: Option<f64>,
        step_size: Option<f64>,
        default_stop: Option<f64>,
    ) -> Result<MasterSettings, SessionError> {
        let experiment = &self.system.experiment;
        let start = experiment.start_time.unwrap_or(0.0);
        let stop = stop_time
            .or(default_stop)
            .or(experiment.stop_time)
            .ok_or_else(|| {
                SessionError(
                    "no stop time: give --stop-time (the system has no DefaultExperiment stopTime)"
                        .into(),
                )
            })?;
        let step = step_size
            .or(experiment.step_size)
            .unwrap_or(DEFAULT_STEP_SIZE);
        let mut settings = MasterSettings::new(start, stop, step);
        settings.component_tolerances = self.default_tolerances();
        Ok(settings)
    }

    /// Each component's default relative tolerance: its FMU's DefaultExperiment tolerance, if
    /// it has one (an SSP 1.0 DefaultExperiment has no tolerance, so the FMU's is the only one;
    /// FMPy's `simulate_fmu` takes the same and leaves it undefined otherwise).
    pub fn default_tolerances(&self) -> Vec<Option<f64>> {
        self.fmus
            .iter()
            .map(|fmu| {
                fmu.model_description()
                    .default_experiment
                    .as_ref()
                    .and_then(|e| e.tolerance)
            })
            .collect()
    }

    /// Instantiates every component, with a call trace on stderr if asked.
    pub fn instantiate(&self, log_fmi_calls: bool) -> Result<Vec<AnyInstance>, SessionError> {
        self.fmus
            .iter()
            .zip(&self.system.components)
            .map(|(fmu, component)| {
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
                AnyInstance::instantiate_co_simulation(fmu, &component.name, options)
                    .map_err(SessionError::from)
            })
            .collect()
    }

    /// Runs the master once over fresh instances of the FMUs.
    pub fn run(
        &self,
        signals: Signals,
        settings: MasterSettings,
        log_fmi_calls: bool,
        observer: &mut dyn RunObserver,
    ) -> Result<SystemRun, SessionError> {
        let options = RunOptions {
            log_fmi_calls,
            ..RunOptions::default()
        };
        self.run_with(signals, settings, options, observer)
    }

    /// [`OpenSystem::run`] with a results stream and the other [`RunOptions`].
    pub fn run_with(
        &self,
        signals: Signals,
        settings: MasterSettings,
        options: RunOptions<'_>,
        observer: &mut dyn RunObserver,
    ) -> Result<SystemRun, SessionError> {
        let units = self.instantiate(options.log_fmi_calls)?;
        // An unconnected input that a signal feeds is not worth a warning.
        let fed: Vec<String> = signals.names().map(str::to_string).collect();
        let mut master = Master::new(&self.system, units, signals, settings.clone())?;
        if master.grid().last_step_shortened() {
            let grid = master.grid();
            let steps = grid.steps();
            let fixed_only = self
                .fmus
                .iter()
                .zip(&self.system.components)
                .find(|(fmu, _)| {
                    fmu.co_simulation()
                        .is_some_and(|cs| !cs.can_handle_variable_communication_step_size)
                });
            if let Some((_, component)) = fixed_only {
                return Err(SessionError(format!(
                    "{}: its FMU declares canHandleVariableCommunicationStepSize=\"false\", but \
                     the run from {} to {} s is not a whole number of steps of {} s (the last \
                     step would be {} s): choose a stop time or a step size that divide",
                    component.name,
                    settings.start_time,
                    settings.stop_time,
                    settings.step_size,
                    grid.step_size(steps - 1)
                )));
            }
        }
        if options.bare_column_names {
            let prefixes = self.column_prefixes();
            master.rename_columns(|name| strip_prefixes(&prefixes, name));
        }
        let system_warnings = self
            .system
            .warnings
            .iter()
            .filter(|w| {
                w.unconnected_input
                    .as_ref()
                    .is_none_or(|i| !fed.contains(i))
            })
            .map(ToString::to_string);
        let warnings = self
            .model_description_warnings()
            .into_iter()
            .chain(system_warnings)
            .chain(master.warnings().iter().cloned());
        for warning in warnings {
            observer.warning(&warning);
        }
        let started = Instant::now();
        let outcome = master.run_observed(options.stream, options.row_observer, |p| {
            observer.progress(p)
        });
        let elapsed = started.elapsed();
        let (mut fmu_problems, mut first_fmu_problem) = (0, None);
        for unit in master.units_mut().iter() {
            let (count, first) = unit.logged_problems();
            fmu_problems += count;
            if first_fmu_problem.is_none() {
                first_fmu_problem = first.map(|m| format!("{}: {m}", unit.name()));
            }
        }
        let results = outcome?;
        let tolerances = self
            .system
            .components
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.clone(), settings.tolerance_of(i)))
            .collect();
        Ok(SystemRun {
            tolerances,
            results,
            settings,
            elapsed,
            rows: master.rows_recorded(),
            ended_early: master.ended_early().cloned(),
            fmu_problems,
            first_fmu_problem,
        })
    }
}

impl OpenSystem {
    /// Instantiates every component for Model Exchange, with a call trace on stderr if asked.
    pub fn instantiate_model_exchange(
        &self,
        log_fmi_calls: bool,
    ) -> Result<Vec<AnyInstance>, SessionError> {
        self.fmus
            .iter()
            .zip(&self.system.components)
            .map(|(fmu, component)| {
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
                AnyInstance::instantiate_model_exchange(fmu, &component.name, options)
                    .map_err(SessionError::from)
            })
            .collect()
    }

    /// Runs every component as Model Exchange under one integrator
    /// ([`ModelExchangeMaster`]), over fresh instances.
    pub fn run_model_exchange(
        &self,
        signals: Signals,
        settings: ModelExchangeSettings,
        log_fmi_calls: bool,
        observer: &mut dyn RunObserver,
    ) -> Result<ModelExchangeRun, SessionError> {
        let options = RunOptions {
            log_fmi_calls,
            ..RunOptions::default()
        };
        self.run_model_exchange_with(signals, settings, options, observer)
    }

    /// [`OpenSystem::run_model_exchange`] with a results stream and the other [`RunOptions`],
    /// as [`OpenSystem::run_with`] for Co-Simulation.
    pub fn run_model_exchange_with(
        &self,
        signals: Signals,
        settings: ModelExchangeSettings,
        options: RunOptions<'_>,
        observer: &mut dyn RunObserver,
    ) -> Result<ModelExchangeRun, SessionError> {
        let units = self.instantiate_model_exchange(options.log_fmi_calls)?;
        let models: Vec<_> = self.fmus.iter().map(AnyFmu::model_description).collect();
        let mut master = ModelExchangeMaster::new(&self.system, units, &models, signals, settings)?;
        if options.bare_column_names {
            let prefixes = self.column_prefixes();
            master.rename_columns(|name| strip_prefixes(&prefixes, name));
        }
        let system_warnings = self.system.warnings.iter().map(ToString::to_string);
        let warnings = self
            .model_description_warnings()
            .into_iter()
            .chain(system_warnings)
            .chain(master.warnings().iter().cloned());
        for warning in warnings {
            observer.warning(&warning);
        }
        Ok(master.run_streaming(options.stream, |p| observer.progress(p))?)
    }

    /// `component.` of every component, for [`RunOptions::bare_column_names`].
    fn column_prefixes(&self) -> Vec<String> {
        self.system
            .components
            .iter()
            .map(|c| format!("{}.", c.name))
            .collect()
    }
}

/// `name` without the first of `prefixes` it starts with.
fn strip_prefixes(prefixes: &[String], name: &str) -> String {
    prefixes
        .iter()
        .find_map(|p| name.strip_prefix(p.as_str()))
        .unwrap_or(name)
        .to_string()
}

impl OpenSystem {
    /// The system instantiated for Model Exchange and held in continuous-time mode at
    /// `settings.start_time`, for evaluating its right-hand side and Jacobian (linearization):
    /// columns the states then `open_inputs`, rows the state derivatives then `outputs`. See
    /// [`ContinuousSystem`](crate::me::ContinuousSystem).
    pub fn continuous_system(
        &self,
        settings: ModelExchangeSettings,
        open_inputs: &[crate::me::OpenInput],
        outputs: &[(usize, usize)],
        fallback: fmi_import::JacobianMethod,
    ) -> Result<crate::me::ContinuousSystem, SessionError> {
        let units = self.instantiate_model_exchange(false)?;
        let models: Vec<_> = self.fmus.iter().map(AnyFmu::model_description).collect();
        Ok(crate::me::ContinuousSystem::new(
            &self.system,
            units,
            &models,
            settings,
            open_inputs,
            outputs,
            true,
            fallback,
        )?)
    }
}

/// Adds the signals of an input file, if one is given.
pub fn add_input_file(
    signals: &mut Signals,
    input_file: Option<&Path>,
) -> Result<(), SessionError> {
    if let Some(path) = input_file {
        CsvInput::read(path)?.add_to(signals);
    }
    Ok(())
}

/// The FMU locator of a front end: `COMPONENT=PATH` overrides, then the given folders.
pub fn locator(
    overrides: &[String],
    search_path: Vec<PathBuf>,
) -> Result<FmuLocator, SessionError> {
    let mut pairs = Vec::new();
    for text in overrides {
        let (component, fmu) = split_assignment(text)?;
        pairs.push((component.to_string(), PathBuf::from(fmu)));
    }
    Ok(FmuLocator {
        overrides: pairs,
        search_path,
    })
}
