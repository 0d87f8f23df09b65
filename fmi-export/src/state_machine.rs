//! The FMI 2.0 state machines of Co-Simulation (FMI 2.0.4, section 4.2.4) and Model Exchange
//! (section 3.2.3) as one table: for every call, the set of states it is allowed in. The guard in
//! [`crate::ffi`] consults it before any call reaches the instance; nothing else decides.
//!
//! The two interfaces share `instantiated`, `initializationMode`, `terminated`, `error` and
//! `fatal`; a Co-Simulation instance leaves initialization for `stepComplete`, a Model Exchange
//! instance for `eventMode`, so a call of one interface is refused on an instance of the other
//! by the same table (`fmi2DoStep` is allowed in `stepComplete` only, `fmi2SetTime` in the two
//! Model Exchange modes only).

use std::fmt;

/// The states of an instance. `startAndEnd` has no instance, and `stepInProgress` never occurs:
/// our `fmi2DoStep` is synchronous. The last two are the Model Exchange modes (appended, so that
/// the codes of serialized FMU states stay what they were).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
}

impl MachineState {
    const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// The name the standard uses for this state.
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::StepFailed => "stepFailed",
            MachineState::StepCanceled => "stepCanceled",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
            MachineState::EventMode => "eventMode",
            MachineState::ContinuousTimeMode => "continuousTimeMode",
        }
    }

    /// Stable code used in serialized FMU states.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Inverse of [`MachineState::code`].
    pub fn from_code(code: u8) -> Option<Self> {
        ALL_STATES.iter().copied().find(|s| s.code() == code)
    }
}

impl fmt::Display for MachineState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

const ALL_STATES: [MachineState; 10] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::StepFailed,
    MachineState::StepCanceled,
    MachineState::Terminated,
    MachineState::Error,
    MachineState::Fatal,
    MachineState::EventMode,
    MachineState::ContinuousTimeMode,
];

/// A set of states, as a bit mask.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct StateMask(u16);

impl StateMask {
    const fn of(states: &[MachineState]) -> Self {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        Self(bits)
    }

    pub fn contains(self, state: MachineState) -> bool {
        self.0 & state.bit() != 0
    }

    /// The states in this set, for error messages.
    pub fn names(self) -> String {
        let names: Vec<&str> = ALL_STATES
            .iter()
            .filter(|s| self.contains(**s))
            .map(|s| s.name())
            .collect();
        names.join(", ")
    }
}

use MachineState::*;

/// Every state an instance can be in except `fatal`.
const ANY_BUT_FATAL: StateMask = StateMask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// Which variable may be set in which of these states is `Instance::check_settable`'s business
/// (inputs in both Model Exchange modes, tunable parameters in event mode only).
const SETTERS: StateMask = StateMask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
]);
const GETTERS: StateMask = StateMask::of(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// Model Exchange: the modes after initialization, and the two states a run ends in.
const ME_RESULTS: StateMask = StateMask::of(&[EventMode, ContinuousTimeMode, Terminated, Error]);
const STATUS: StateMask = StateMask::of(&[StepComplete, StepFailed, StepCanceled, Terminated]);

/// The FMI functions that take an instance.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl Call {
    /// The C function's name.
    pub fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFmuState => "fmi2GetFMUstate",
            Call::SetFmuState => "fmi2SetFMUstate",
            Call::FreeFmuState => "fmi2FreeFMUstate",
            Call::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFmuState => "fmi2SerializeFMUstate",
            Call::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
            Call::EnterEventMode => "fmi2EnterEventMode",
            Call::NewDiscreteStates => "fmi2NewDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Call::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Call::SetTime => "fmi2SetTime",
            Call::SetContinuousStates => "fmi2SetContinuousStates",
            Call::GetDerivatives => "fmi2GetDerivatives",
            Call::GetEventIndicators => "fmi2GetEventIndicators",
            Call::GetContinuousStates => "fmi2GetContinuousStates",
            Call::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The states this call is allowed in (FMI 2.0.4, the tables of sections 4.2.4 and 3.2.3).
    pub fn allowed_states(self) -> StateMask {
        match self {
            Call::SetDebugLogging
            | Call::FreeInstance
            | Call::Reset
            | Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeSerializeFmuState => ANY_BUT_FATAL,
            Call::SetupExperiment | Call::EnterInitializationMode => StateMask::of(&[Instantiated]),
            Call::ExitInitializationMode => StateMask::of(&[InitializationMode]),
            Call::Terminate => {
                StateMask::of(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode])
            }
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => GETTERS,
            Call::GetDirectionalDerivative => GETTERS,
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => SETTERS,
            Call::SetRealInputDerivatives => SETTERS,
            Call::GetRealOutputDerivatives => {
                StateMask::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
            }
            Call::DoStep => StateMask::of(&[StepComplete]),
            // Only in stepInProgress, which a synchronous FMU never enters.
            Call::CancelStep => StateMask::of(&[]),
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => STATUS,
            Call::EnterEventMode => StateMask::of(&[EventMode, ContinuousTimeMode]),
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => StateMask::of(&[EventMode]),
            Call::CompletedIntegratorStep | Call::SetContinuousStates => {
                StateMask::of(&[ContinuousTimeMode])
            }
            Call::SetTime => StateMask::of(&[EventMode, ContinuousTimeMode]),
            // Our models derive derivatives and indicators from initialized parameters: not in
            // initialization mode (where the standard makes them optional).
            Call::GetDerivatives | Call::GetEventIndicators => ME_RESULTS,
            Call::GetContinuousStates => StateMask::of(&[
                InitializationMode,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
            Call::GetNominalsOfContinuousStates => StateMask::of(&[
                Instantiated,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for s in ALL_STATES {
            assert_eq!(MachineState::from_code(s.code()), Some(s));
        }
        assert_eq!(MachineState::from_code(200), None);
    }

    #[test]
    fn table_follows_the_standard() {
        assert!(Call::DoStep.allowed_states().contains(StepComplete));
        assert!(!Call::DoStep.allowed_states().contains(Instantiated));
        assert!(!Call::GetReal.allowed_states().contains(Instantiated));
        assert!(Call::SetReal.allowed_states().contains(Instantiated));
        assert!(!Call::SetReal.allowed_states().contains(Terminated));
        assert!(Call::Reset.allowed_states().contains(Error));
        assert!(Call::FreeInstance.allowed_states().contains(Error));
        assert!(!Call::Reset.allowed_states().contains(Fatal));
        assert!(!Call::CancelStep.allowed_states().contains(StepComplete));
        assert_eq!(
            Call::SetupExperiment.allowed_states().names(),
            "instantiated"
        );
    }

    #[test]
    fn each_interface_refuses_the_other_interfaces_calls() {
        // A Model Exchange instance is never in stepComplete, a Co-Simulation one never in the
        // two modes: the table alone keeps the interfaces apart.
        for state in [EventMode, ContinuousTimeMode] {
            assert!(!Call::DoStep.allowed_states().contains(state));
            assert!(!Call::GetStatus.allowed_states().contains(state));
        }
        for call in [
            Call::EnterEventMode,
            Call::NewDiscreteStates,
            Call::EnterContinuousTimeMode,
            Call::CompletedIntegratorStep,
            Call::SetTime,
            Call::SetContinuousStates,
            Call::GetDerivatives,
            Call::GetEventIndicators,
        ] {
            assert!(!call.allowed_states().contains(StepComplete), "{call:?}");
            assert!(!call.allowed_states().contains(Instantiated), "{call:?}");
        }
        assert!(
            !Call::GetDerivatives
                .allowed_states()
                .contains(InitializationMode)
        );
        assert!(
            Call::SetContinuousStates
                .allowed_states()
                .contains(ContinuousTimeMode)
        );
        assert!(
            !Call::SetContinuousStates
                .allowed_states()
                .contains(EventMode)
        );
        assert!(Call::Terminate.allowed_states().contains(EventMode));
    }
}
