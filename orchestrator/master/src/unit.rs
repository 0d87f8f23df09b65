//! What the master drives: one co-simulation unit per component.
//!
//! [`CoSimulationUnit`] is the slice of the FMI 2.0 Co-Simulation API that a fixed-step master
//! uses, with value references and slices. It is implemented by an FMU instance (the importer) and
//! by any in-process Rust model (tests, the monolithic benchmark), so both run under exactly the
//! same master code.

use std::fmt;

/// An error reported by a unit (the master adds the component, the call and the time).
#[derive(Debug)]
pub struct UnitError {
    message: String,
    /// The unit asked to end the simulation (FMI 2.0: `fmi2DoStep` returned `fmi2Discard` and
    /// `fmi2Terminated` is true): the master stops, keeps the results, and terminates.
    termination: bool,
    source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
}

impl UnitError {
    /// An error described by `message`.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            termination: false,
            source: None,
        }
    }

    /// The unit asks to end the simulation here (not a failure of the run).
    pub fn termination(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self {
            termination: true,
            ..Self::from_error(error)
        }
    }

    /// Whether this is a request to end the simulation ([`UnitError::termination`]).
    pub fn is_termination(&self) -> bool {
        self.termination
    }

    /// An error wrapping another (e.g. the importer's `FmiError`); its message is shown.
    pub fn from_error(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self {
            message: error.to_string(),
            termination: false,
            source: Some(Box::new(error)),
        }
    }

    /// What a unit answers for a call it does not implement.
    pub fn unsupported(call: &str) -> Self {
        Self::new(format!("{call} is not supported by this unit"))
    }

    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for UnitError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// A co-simulation unit, as a fixed-step master sees it (FMI 2.0 Co-Simulation semantics).
///
/// Call sequence: `setup_experiment`, parameter `set_*`, `enter_initialization_mode`, `set_*` /
/// `get_*` (the initial exchange), `exit_initialization_mode`, then per communication point
/// `set_*` / `get_*` and `do_step`, finally `terminate`.
///
/// `get_*` must return outputs consistent with the inputs set so far at the current communication
/// point (direct feedthrough is evaluated on `get`, as FMI 2.0 requires). The slices of one call
/// are parallel (`vrs[i]` <-> `values[i]`). The master never calls a `set_*` / `get_*` with empty
/// slices. The Integer, Boolean and String calls default to an "unsupported" error, so a unit with
/// Real variables only implements the Real calls.
pub trait CoSimulationUnit {
    /// `fmi2SetupExperiment`.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), UnitError>;

    /// `fmi2EnterInitializationMode`.
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError>;

    /// `fmi2ExitInitializationMode`.
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError>;

    /// `fmi2SetReal`.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), UnitError>;

    /// `fmi2GetReal`.
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), UnitError>;

    /// `fmi2SetInteger` (also Enumerations).
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), UnitError> {
        let _ = (vrs, values);
        Err(UnitError::unsupported("fmi2SetInteger"))
    }

    /// `fmi2GetInteger` (also Enumerations).
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), UnitError> {
        let _ = (vrs, values);
        Err(UnitError::unsupported("fmi2GetInteger"))
    }

    /// `fmi2SetBoolean`.
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), UnitError> {
        let _ = (vrs, values);
        Err(UnitError::unsupported("fmi2SetBoolean"))
    }

    /// `fmi2GetBoolean`.
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), UnitError> {
        let _ = (vrs, values);
        Err(UnitError::unsupported("fmi2GetBoolean"))
    }

    /// `fmi2SetString` (used for parameter values only: the master does not connect Strings).
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), UnitError> {
        let _ = (vrs, values);
        Err(UnitError::unsupported("fmi2SetString"))
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`: this master never rolls back.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError>;

    /// `fmi2Terminate`.
    fn terminate(&mut self) -> Result<(), UnitError>;

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)` after a step the unit refused to end the run
    /// (`None`: the unit cannot say).
    fn last_successful_time(&mut self) -> Option<f64> {
        None
    }
}

impl<U: CoSimulationUnit + ?Sized> CoSimulationUnit for Box<U> {
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), UnitError> {
        (**self).setup_experiment(tolerance, start_time, stop_time)
    }
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        (**self).enter_initialization_mode()
    }
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        (**self).exit_initialization_mode()
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        (**self).set_real(vrs, values)
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), UnitError> {
        (**self).get_real(vrs, values)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), UnitError> {
        (**self).set_integer(vrs, values)
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), UnitError> {
        (**self).get_integer(vrs, values)
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), UnitError> {
        (**self).set_boolean(vrs, values)
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), UnitError> {
        (**self).get_boolean(vrs, values)
    }
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), UnitError> {
        (**self).set_string(vrs, values)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        (**self).do_step(t, h)
    }
    fn terminate(&mut self) -> Result<(), UnitError> {
        (**self).terminate()
    }

    fn last_successful_time(&mut self) -> Option<f64> {
        (**self).last_successful_time()
    }
}
