//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4, section 4.2.4) as one table: for every
//! call, the set of states it is allowed in. The guard in [`crate::ffi`] consults it before any
//! call reaches the instance; nothing else decides.

use std::fmt;

/// The states of a Co-Simulation instance. `startAndEnd` has no instance, and `stepInProgress`
/// never occurs: our `fmi2DoStep` is synchronous.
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

const ALL_STATES: [MachineState; 8] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::StepFailed,
    MachineState::StepCanceled,
    MachineState::Terminated,
    MachineState::Error,
    MachineState::Fatal,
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
]);
const SETTERS: StateMask = StateMask::of(&[Instantiated, InitializationMode, StepComplete]);
const GETTERS: StateMask = StateMask::of(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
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
        }
    }

    /// The states this call is allowed in (FMI 2.0.4, table in section 4.2.4).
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
            Call::Terminate => StateMask::of(&[StepComplete, StepFailed]),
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
}
