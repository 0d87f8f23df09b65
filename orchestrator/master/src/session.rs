//! A system ready to run: the SSP file loaded, each component's FMU located and opened, the
//! connections resolved against the model descriptions, start values bound; then instances and
//! one run of the [`Master`]. What every front end (the command line, the study) does before and
//! around a run, in one place.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use fmi_import::{
    CallTrace, CallTraceStyle, FmiError, Fmu, ImportError, Instance, InstantiateOptions,
};
use ssp_system::{
    BoundParameter, FmuLocator, LoadedSystem, Location, ParameterValue, ResolvedSystem,
    SystemError, bind_text_value, bind_value, load_system, resolve,
};

use super::csv_input::{CsvError, CsvInput};
use super::error::MasterError;
use super::me::{ModelExchangeMaster, ModelExchangeRun, ModelExchangeSettings};
use super::recorder::Progress;
use super::results::Results;
use super::run::Master;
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
    pub fmus: Vec<Fmu>,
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
    pub fn open(path: &Path, locator: &FmuLocator) -> Result<Self, SessionError> {
        let loaded = load_system(path)?;
        let paths = locator.locate_all(&loaded.description)?;
        let fmus = paths
            .iter()
            .map(|p| Fmu::open(p))
            .collect::<Result<Vec<_>, _>>()?;
        let models: Vec<_> = fmus.iter().map(Fmu::model_description).collect();
        let system = resolve(&loaded.description, &models)?;
        Ok(Self {
            loaded: Some(loaded),
            fmus,
            system,
        })
    }

    /// One FMU and nothing else (what `simulate FMU` runs): every input unconnected, the
    /// component named after the model identifier.
    pub fn single_fmu(fmu: Fmu) -> Result<Self, SessionError> {
        let name = fmu.model_identifier().to_string();
        let system = ResolvedSystem::single_component(&name, fmu.model_description())?;
        Ok(Self {
            loaded: None,
            fmus: vec![fmu],
            system,
        })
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
        Ok(MasterSettings::new(start, stop, step))
    }

    /// Instantiates every component, with a call trace on stderr if asked.
    pub fn instantiate(&self, log_fmi_calls: bool) -> Result<Vec<Instance>, SessionError> {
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
                Instance::instantiate_with(fmu, &component.name, options)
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
        let units = self.instantiate(log_fmi_calls)?;
        let mut master = Master::new(&self.system, units, signals, settings.clone())?;
        let system_warnings = self.system.warnings.iter().map(ToString::to_string);
        for warning in system_warnings.chain(master.warnings().iter().cloned()) {
            observer.warning(&warning);
        }
        let started = Instant::now();
        let results = master.run_with_progress(|p| observer.progress(p))?;
        Ok(SystemRun {
            results,
            settings,
            elapsed: started.elapsed(),
        })
    }
}

impl OpenSystem {
    /// Instantiates every component for Model Exchange, with a call trace on stderr if asked.
    pub fn instantiate_model_exchange(
        &self,
        log_fmi_calls: bool,
    ) -> Result<Vec<Instance>, SessionError> {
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
                Instance::instantiate_model_exchange(fmu, &component.name, options)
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
        let units = self.instantiate_model_exchange(log_fmi_calls)?;
        let models: Vec<_> = self.fmus.iter().map(Fmu::model_description).collect();
        let master = ModelExchangeMaster::new(&self.system, units, &models, signals, settings)?;
        let system_warnings = self.system.warnings.iter().map(ToString::to_string);
        for warning in system_warnings.chain(master.warnings().iter().cloned()) {
            observer.warning(&warning);
        }
        Ok(master.run()?)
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
