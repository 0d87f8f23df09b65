//! The states an instance can be in, for both standards, and sets of them. Each front holds its
//! standard's calls in one table (call -> the states it is allowed in: [`CallSpec`]), which the
//! guard consults before any call reaches the instance; nothing else decides.
//!
//! The two standards share `instantiated`, `initializationMode`, `eventMode`,
//! `continuousTimeMode` and `terminated`. FMI 2.0 Co-Simulation leaves initialization for
//! `stepComplete` (and may pass through `stepFailed`, `stepCanceled`); FMI 3.0 Co-Simulation
//! for `stepMode` (through `stepDiscarded`), and has a `configurationMode` for structural
//! parameters. `error` and `fatal` are the states a failed call leaves behind in either standard
//! (FMI 2.0 names them; FMI 3.0 prescribes the same: after `fmi3Error` only restoring an FMU
//! state, resetting or freeing the instance makes sense). Model Exchange leaves initialization
//! for `eventMode` in both standards, so a call of one interface is refused on an instance of
//! the other by the table alone.
//!
//! Not here: FMI 3.0's `reconfigurationMode`, `clockActivationMode` and
//! `intermediateUpdateMode` (Scheduled Execution, clocks and intermediate updates are not
//! offered: an FMU of this layer never enters them), and `stepInProgress` of FMI 2.0 (our
//! `fmi2DoStep` is synchronous).

use std::fmt;

/// The states of an instance. The codes (`as u8`) are stable: serialized FMU states store them,
/// so new states are appended.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    /// FMI 2.0 Co-Simulation, after initialization.
    StepComplete,
    /// FMI 2.0 Co-Simulation, after `fmi2DoStep` returned `fmi2Discard`.
    StepFailed,
    /// FMI 2.0 Co-Simulation, after `fmi2CancelStep`.
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    /// Model Exchange (both standards); FMI 3.0 Co-Simulation with `eventModeUsed`.
    EventMode,
    /// Model Exchange (both standards).
    ContinuousTimeMode,
    /// FMI 3.0: structural parameters may change (entered from `instantiated`).
    ConfigurationMode,
    /// FMI 3.0 Co-Simulation, after initialization.
    StepMode,
    /// FMI 3.0 Co-Simulation, after `fmi3DoStep` returned `fmi3Discard`.
    StepDiscarded,
}

/// Every state, in code order.
pub const ALL_STATES: [MachineState; 13] = [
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
    MachineState::ConfigurationMode,
    MachineState::StepMode,
    MachineState::StepDiscarded,
];

impl MachineState {
    const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// The name the standards use for this state.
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
            MachineState::ConfigurationMode => "configurationMode",
            MachineState::StepMode => "stepMode",
            MachineState::StepDiscarded => "stepDiscarded",
        }
    }

    /// Stable code used in serialized FMU states.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Inverse of [`MachineState::code`].
    pub fn from_code(code: u8) -> Option<Self> {
        ALL_STATES.get(usize::from(code)).copied()
    }

    /// A Co-Simulation instance that may step: `stepComplete` (FMI 2.0), `stepMode` (FMI 3.0).
    pub fn is_step_state(self) -> bool {
        matches!(self, MachineState::StepComplete | MachineState::StepMode)
    }

    /// A state only a Co-Simulation instance reaches.
    pub fn is_co_simulation_only(self) -> bool {
        matches!(
            self,
            MachineState::StepComplete
                | MachineState::StepFailed
                | MachineState::StepCanceled
                | MachineState::StepMode
                | MachineState::StepDiscarded
        )
    }

    /// A state only a Model Exchange instance reaches (our Co-Simulation never uses event mode).
    pub fn is_model_exchange_only(self) -> bool {
        matches!(
            self,
            MachineState::EventMode | MachineState::ContinuousTimeMode
        )
    }

    /// The standard a state belongs to alone (`None`: both have it).
    pub fn standard(self) -> Option<Standard> {
        match self {
            MachineState::StepComplete | MachineState::StepFailed | MachineState::StepCanceled => {
                Some(Standard::Fmi2)
            }
            MachineState::ConfigurationMode
            | MachineState::StepMode
            | MachineState::StepDiscarded => Some(Standard::Fmi3),
            _ => None,
        }
    }

    /// Initialization has ended (and did not fail): the parameters passed `Model::validate`.
    pub fn is_initialized(self) -> bool {
        self.is_co_simulation_only()
            || matches!(
                self,
                MachineState::Terminated
                    | MachineState::EventMode
                    | MachineState::ContinuousTimeMode
            )
    }
}

impl fmt::Display for MachineState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The FMI standard a front implements.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// A set of states, as a bit mask.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct StateMask(u16);

impl StateMask {
    /// The set of `states`.
    pub const fn of(states: &[MachineState]) -> Self {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        Self(bits)
    }

    /// The states of both sets.
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    #[inline]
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

/// One function of a front's C API that takes an instance: its name and the states it is
/// allowed in (the standard's table). The guard refuses the call in any other state.
pub trait CallSpec: Copy {
    /// The C function's name.
    fn name(self) -> &'static str;
    /// The states the call is allowed in. No mask contains `fatal`: nothing runs there.
    fn allowed_states(self) -> StateMask;
    /// The name of the standard's OK status (`fmi2OK`, `fmi3OK`), for the `logAll` trace.
    fn ok_name(self) -> &'static str;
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
        assert_eq!(MachineState::from_code(13), None);
    }

    /// The codes of serialized FMU states are what they were before FMI 3.0's states came.
    #[test]
    fn fmi2_codes_are_stable() {
        assert_eq!(MachineState::StepComplete.code(), 2);
        assert_eq!(MachineState::Fatal.code(), 7);
        assert_eq!(MachineState::ContinuousTimeMode.code(), 9);
    }

    #[test]
    fn each_state_belongs_to_its_standard() {
        for s in ALL_STATES {
            if s.is_co_simulation_only() {
                assert!(s.standard().is_some(), "{s}");
            }
            assert!(!(s.is_co_simulation_only() && s.is_model_exchange_only()));
        }
        assert_eq!(MachineState::StepMode.standard(), Some(Standard::Fmi3));
        assert_eq!(MachineState::StepComplete.standard(), Some(Standard::Fmi2));
        assert_eq!(MachineState::EventMode.standard(), None);
        assert!(!MachineState::Error.is_initialized());
        assert!(!MachineState::ConfigurationMode.is_initialized());
    }
}
