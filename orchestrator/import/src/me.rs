//! The Model Exchange functions of an FMU library (FMI 2.0 section 3.2), resolved when the model
//! description declares `<ModelExchange>` under the same model identifier as `<CoSimulation>`.
//!
//! The common functions (instantiate, get/set, FMU state, ...) are shared with Co-Simulation and
//! live in [`Fmi2Functions`](super::Fmi2Functions); only the ten functions of Model Exchange are
//! here. The safe API over them is on [`Instance`](super::Instance)
//! (`instance/model_exchange.rs`).

use std::path::Path;

use fmi2_abi::*;

use super::error::ImportError;
use super::library::resolve_symbol;

/// The ten Model Exchange functions of one loaded library, as typed function pointers (field
/// names are the C names). Valid while the library is loaded, as [`Fmi2Functions`](super::Fmi2Functions).
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug)]
pub struct ModelExchangeFunctions {
    pub fmi2EnterEventMode: fmi2EnterEventModeTYPE,
    pub fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE,
    pub fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE,
    pub fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
    pub fmi2SetTime: fmi2SetTimeTYPE,
    pub fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE,
    pub fmi2GetDerivatives: fmi2GetDerivativesTYPE,
    pub fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE,
    pub fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE,
    pub fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE,
}

impl ModelExchangeFunctions {
    /// The C names of the fields, in declaration order (those of
    /// [`fmi2_abi::MODEL_EXCHANGE_FUNCTION_NAMES`]).
    pub const NAMES: [&str; 10] = MODEL_EXCHANGE_FUNCTION_NAMES;

    /// Looks the ten functions up in `library` (at `path`, for messages); a missing one is an
    /// error naming it.
    ///
    /// # Safety
    /// Each symbol found must be the FMI 2.0 function of that name with the C signature of
    /// `fmi2FunctionTypes.h`, and the pointers must not outlive `library`.
    pub(crate) unsafe fn resolve(
        library: &libloading::Library,
        path: &Path,
    ) -> Result<Self, ImportError> {
        macro_rules! symbol {
            ($name:ident) => {
                // SAFETY: the caller guarantees the symbol's type and keeps `library` loaded
                // while the pointer is used.
                unsafe { resolve_symbol(library, path, stringify!($name)) }?
            };
        }
        Ok(Self {
            fmi2EnterEventMode: symbol!(fmi2EnterEventMode),
            fmi2NewDiscreteStates: symbol!(fmi2NewDiscreteStates),
            fmi2EnterContinuousTimeMode: symbol!(fmi2EnterContinuousTimeMode),
            fmi2CompletedIntegratorStep: symbol!(fmi2CompletedIntegratorStep),
            fmi2SetTime: symbol!(fmi2SetTime),
            fmi2SetContinuousStates: symbol!(fmi2SetContinuousStates),
            fmi2GetDerivatives: symbol!(fmi2GetDerivatives),
            fmi2GetEventIndicators: symbol!(fmi2GetEventIndicators),
            fmi2GetContinuousStates: symbol!(fmi2GetContinuousStates),
            fmi2GetNominalsOfContinuousStates: symbol!(fmi2GetNominalsOfContinuousStates),
        })
    }
}

/// What `fmi2NewDiscreteStates` reported, as Rust values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    /// `nextEventTime` when `nextEventTimeDefined`.
    pub next_event_time: Option<f64>,
}

impl From<fmi2EventInfo> for EventInfo {
    fn from(info: fmi2EventInfo) -> Self {
        EventInfo {
            new_discrete_states_needed: info.newDiscreteStatesNeeded != fmi2False,
            terminate_simulation: info.terminateSimulation != fmi2False,
            nominals_of_continuous_states_changed: info.nominalsOfContinuousStatesChanged
                != fmi2False,
            values_of_continuous_states_changed: info.valuesOfContinuousStatesChanged != fmi2False,
            next_event_time: (info.nextEventTimeDefined != fmi2False).then_some(info.nextEventTime),
        }
    }
}

/// What `fmi2CompletedIntegratorStep` reported.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepCompletion {
    /// The FMU asks for an event iteration now (a step event).
    pub enter_event_mode: bool,
    /// The FMU asks to end the simulation.
    pub terminate_simulation: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn event_info_maps_every_flag_and_the_event_time_only_when_defined() {
        let mut raw = fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2True,
            terminateSimulation: fmi2False,
            nominalsOfContinuousStatesChanged: fmi2True,
            valuesOfContinuousStatesChanged: fmi2False,
            nextEventTimeDefined: fmi2False,
            nextEventTime: 3.0,
        };
        let info = EventInfo::from(raw);
        assert!(info.new_discrete_states_needed && info.nominals_of_continuous_states_changed);
        assert!(!info.terminate_simulation && !info.values_of_continuous_states_changed);
        assert_eq!(info.next_event_time, None);
        raw.nextEventTimeDefined = fmi2True;
        assert_eq!(EventInfo::from(raw).next_event_time, Some(3.0));
    }
}
