//! Random FMI call sequences through the C ABI, checked against the standard's state machine.
//!
//! A test draws a sequence of raw tuples (with `proptest`, through [`crate::call_sequence_tests!`]);
//! [`FmiCall::from_draw`] maps each onto a call with arguments that a hostile host might pass:
//! unknown value references, NaN, infinite and huge values, wrong communication points, sizes of
//! 2^40, FMU states restored out of order and serialized states with bytes overwritten (checksum
//! recomputed). [`check_call_sequence`] runs the sequence on a fresh instance and checks, after
//! every call:
//! - no call answers `fmi2Fatal` (our FMUs reach it only by a panic) and nothing crashes;
//! - a call the standard does not allow in the current state answers `fmi2Error`, and every
//!   `fmi2Error` leaves the instance in the standard's `error` state (a shadow state machine,
//!   written here from the standard's table, follows the instance);
//! - `fmi2GetReal` never answers `fmi2OK` with a non-finite value;
//! - `fmi2Reset` always succeeds, and after the sequence the instance runs a full life cycle.

use fmi_import::{FmiError, FmuState};
use fmi2_abi::*;
use model_description::{BaseType, Causality};

use crate::{Spec, Subject, payload_start, reseal, revive};

/// One call of a random sequence. Indices are taken modulo what exists (one past the last
/// variable is an unknown value reference).
#[derive(Clone, Debug)]
pub enum FmiCall {
    SetupExperiment {
        start: f64,
        stop: Option<f64>,
    },
    EnterInitializationMode,
    ExitInitializationMode,
    SetReal {
        variable: usize,
        value: f64,
    },
    GetReal {
        variable: usize,
    },
    SetInteger {
        variable: usize,
        value: i32,
    },
    GetInteger {
        variable: usize,
    },
    SetBoolean {
        variable: usize,
        value: bool,
    },
    GetBoolean {
        variable: usize,
    },
    GetString,
    /// At the FMU's time (`on_time`), else half a second off it.
    DoStep {
        on_time: bool,
        step: f64,
    },
    CancelStep,
    Terminate,
    Reset,
    /// `fmi2Reset`, then set-up at t = 0 and initialization with the start values: back to
    /// `stepComplete`, so that a sequence gets past refusals to further steps.
    Reinitialize,
    SetDebugLogging {
        on: bool,
    },
    GetFmuState,
    SetFmuState {
        slot: usize,
    },
    FreeFmuState {
        slot: usize,
    },
    /// Serializes a kept state, overwrites one byte if `edit` (and recomputes the checksum),
    /// deserializes it into a new kept state.
    SerializeRoundTrip {
        slot: usize,
        edit: Option<(usize, u8)>,
    },
    GetRealStatus,
    /// `fmi2GetReal` with nvr = 2^40 behind a one-element buffer.
    HugeBatch,
}

impl FmiCall {
    /// The call for one raw draw: `kind` picks the function, `index`, `value` and `flag` its
    /// arguments.
    pub fn from_draw(kind: u8, index: u64, value: f64, flag: bool) -> Self {
        let variable = index as usize;
        // Mostly a step the FMU takes, so that sequences get far; then the refused kinds.
        let steps = [0.01, 0.01, 0.001, 0.1, 0.0, -0.01, f64::NAN, 1e300];
        match kind % 32 {
            0 => FmiCall::SetupExperiment {
                start: [0.0, 1.5, value][variable % 3],
                stop: flag.then(|| [2.0, 0.05, value][(variable / 3) % 3]),
            },
            1 => FmiCall::EnterInitializationMode,
            2 => FmiCall::ExitInitializationMode,
            3..=5 => FmiCall::SetReal { variable, value },
            6 | 7 => FmiCall::GetReal { variable },
            8 => FmiCall::SetInteger {
                variable,
                value: (index >> 32) as i32 % 4,
            },
            9 => FmiCall::GetInteger { variable },
            10 => FmiCall::SetBoolean {
                variable,
                value: flag,
            },
            11 => FmiCall::GetBoolean { variable },
            12 => FmiCall::GetString,
            13..=19 => FmiCall::DoStep {
                on_time: flag || !variable.is_multiple_of(4),
                step: steps[variable % steps.len()],
            },
            20 => FmiCall::CancelStep,
            21 => FmiCall::Terminate,
            22 | 23 if flag => FmiCall::Reinitialize,
            22 | 23 => FmiCall::Reset,
            24 => FmiCall::SetDebugLogging { on: flag },
            25 | 26 => FmiCall::GetFmuState,
            27 | 28 => FmiCall::SetFmuState { slot: variable },
            29 => FmiCall::FreeFmuState { slot: variable },
            30 => FmiCall::SerializeRoundTrip {
                slot: variable,
                edit: flag.then_some(((index >> 16) as usize, (index >> 8) as u8)),
            },
            _ => match variable % 2 {
                0 => FmiCall::GetRealStatus,
                _ => FmiCall::HugeBatch,
            },
        }
    }
}

/// The states of the standard's Co-Simulation state machine that a synchronous FMU reaches
/// without a fatal error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

impl State {
    /// The state a serialized state of `fmi_export` records (its machine-state code).
    fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            0 => State::Instantiated,
            1 => State::InitializationMode,
            2 => State::StepComplete,
            5 => State::Terminated,
            6 => State::Error,
            _ => return None,
        })
    }
}

/// What the standard allows (FMI 2.0.4, section 4.2.4), per call, in each state.
fn allowed(call: &FmiCall, state: State) -> bool {
    use State::*;
    match call {
        FmiCall::SetupExperiment { .. } | FmiCall::EnterInitializationMode => state == Instantiated,
        FmiCall::ExitInitializationMode => state == InitializationMode,
        FmiCall::SetReal { .. } | FmiCall::SetInteger { .. } | FmiCall::SetBoolean { .. } => {
            matches!(state, Instantiated | InitializationMode | StepComplete)
        }
        FmiCall::GetReal { .. }
        | FmiCall::GetInteger { .. }
        | FmiCall::GetBoolean { .. }
        | FmiCall::GetString
        | FmiCall::HugeBatch => state != Instantiated,
        FmiCall::DoStep { .. } => state == StepComplete,
        FmiCall::CancelStep => false,
        FmiCall::Terminate => state == StepComplete,
        FmiCall::GetRealStatus => matches!(state, StepComplete | Terminated),
        FmiCall::Reset
        | FmiCall::Reinitialize
        | FmiCall::SetDebugLogging { .. }
        | FmiCall::GetFmuState
        | FmiCall::SetFmuState { .. }
        | FmiCall::FreeFmuState { .. }
        | FmiCall::SerializeRoundTrip { .. } => true,
    }
}

/// An FMU state the sequence kept, with the machine state and time it holds (`None`: not known
/// to the shadow, for an edited buffer whose header does not say).
struct Kept {
    state: FmuState,
    holds: Option<(State, f64)>,
}

/// The shadow of the instance: its state and time as the standard says they are (`None`: not
/// known, after restoring a state of unknown contents, until a refusal or a reset).
struct Shadow {
    state: Option<State>,
    time: Option<f64>,
}

/// What a call answered.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Ok,
    Refused,
    Discarded,
}

fn outcome<T>(call: &FmiCall, result: Result<T, FmiError>) -> Result<(Outcome, Option<T>), String> {
    match result {
        Ok(value) => Ok((Outcome::Ok, Some(value))),
        Err(e) => match e.status() {
            Some(fmi2Status::Error) => Ok((Outcome::Refused, None)),
            Some(fmi2Status::Discard) => Ok((Outcome::Discarded, None)),
            _ => Err(format!("{call:?}: {e}")),
        },
    }
}

/// The value references of `subject`'s variables of one base type (and causality, if given).
fn value_references(
    subject: &Subject,
    base_type: BaseType,
    causality: Option<Causality>,
) -> Vec<u32> {
    subject
        .model_description()
        .model_variables
        .iter()
        .filter(|v| v.kind.base_type() == base_type)
        .filter(|v| causality.is_none_or(|c| v.causality == c))
        .map(|v| v.value_reference)
        .collect()
}

/// The machine state and time a serialized state of `fmi_export` records in its payload.
fn recorded(bytes: &[u8]) -> Option<(State, f64)> {
    let p = payload_start(bytes)?;
    let code = u32::from_le_bytes(bytes.get(p + 1..p + 5)?.try_into().ok()?);
    let time = f64::from_le_bytes(bytes.get(p + 5..p + 13)?.try_into().ok()?);
    Some((State::from_code(code)?, time))
}

/// Runs `calls` on a fresh instance of `subject` (taken through initialization first if
/// `initialized`, so that sequences also start where steps are allowed) and checks them (see the
/// module docs).
pub fn check_call_sequence(
    subject: &Subject,
    spec: &Spec,
    initialized: bool,
    calls: &[FmiCall],
) -> Result<(), String> {
    let reals = value_references(subject, BaseType::Real, None);
    let integers = value_references(subject, BaseType::Integer, None);
    let booleans = value_references(subject, BaseType::Boolean, None);
    let outputs = value_references(subject, BaseType::Real, Some(Causality::Output));
    // One past the last variable is a value reference the FMU does not have.
    let pick =
        |table: &[u32], i: usize| table.get(i % (table.len() + 1)).copied().unwrap_or(999_999);

    let (mut instance, state) = if initialized {
        let instance = subject.initialized("sequence", None, &[])?;
        (instance, State::StepComplete)
    } else {
        (subject.instantiate("sequence")?, State::Instantiated)
    };
    let mut shadow = Shadow {
        state: Some(state),
        time: Some(0.0),
    };
    let mut kept: Vec<Kept> = Vec::new();
    for (n, call) in calls.iter().enumerate() {
        let context = |message: String| format!("call {n} of {calls:#?}: {message}");
        // For fmi2SetFMUstate: what the restored state holds.
        let mut restored = None;
        let result = match call {
            FmiCall::SetupExperiment { start, stop } => {
                let (result, _) = outcome(call, instance.setup_experiment(None, *start, *stop))
                    .map_err(context)?;
                if result == Outcome::Ok {
                    shadow.time = Some(*start);
                }
                result
            }
            FmiCall::EnterInitializationMode => {
                outcome(call, instance.enter_initialization_mode())
                    .map_err(context)?
                    .0
            }
            FmiCall::ExitInitializationMode => {
                outcome(call, instance.exit_initialization_mode())
                    .map_err(context)?
                    .0
            }
            FmiCall::SetReal { variable, value } => {
                let vr = pick(&reals, *variable);
                outcome(call, instance.set_real(&[vr], &[*value]))
                    .map_err(context)?
                    .0
            }
            FmiCall::GetReal { variable } => {
                // Every output at once, or one variable (possibly unknown).
                let vrs = if variable.is_multiple_of(3) {
                    outputs.clone()
                } else {
                    vec![pick(&reals, *variable)]
                };
                let mut values = vec![0.0; vrs.len()];
                let (result, _) =
                    outcome(call, instance.get_real(&vrs, &mut values)).map_err(context)?;
                if result == Outcome::Ok && values.iter().any(|v| !v.is_finite()) {
                    return Err(context(format!(
                        "fmi2GetReal returned {values:?} with fmi2OK"
                    )));
                }
                result
            }
            FmiCall::SetInteger { variable, value } => {
                let vr = pick(&integers, *variable);
                outcome(call, instance.set_integer(&[vr], &[*value]))
                    .map_err(context)?
                    .0
            }
            FmiCall::GetInteger { variable } => {
                let vr = pick(&integers, *variable);
                outcome(call, instance.get_integer(&[vr], &mut [0]))
                    .map_err(context)?
                    .0
            }
            FmiCall::SetBoolean { variable, value } => {
                let vr = pick(&booleans, *variable);
                outcome(call, instance.set_boolean(&[vr], &[*value]))
                    .map_err(context)?
                    .0
            }
            FmiCall::GetBoolean { variable } => {
                let vr = pick(&booleans, *variable);
                outcome(call, instance.get_boolean(&[vr], &mut [false]))
                    .map_err(context)?
                    .0
            }
            FmiCall::GetString => {
                let mut value = [String::new()];
                let (result, _) =
                    outcome(call, instance.get_string(&[0], &mut value)).map_err(context)?;
                if result == Outcome::Ok {
                    return Err(context(
                        "a String was read from an FMU without any".to_string(),
                    ));
                }
                result
            }
            FmiCall::DoStep { on_time, step } => {
                let time = shadow.time.unwrap_or(0.0);
                let current = if *on_time { time } else { time + 0.5 };
                let (result, _) =
                    outcome(call, instance.do_step(current, *step, false)).map_err(context)?;
                if result == Outcome::Ok {
                    shadow.time = Some(current + step);
                }
                result
            }
            FmiCall::CancelStep => outcome(call, instance.cancel_step()).map_err(context)?.0,
            FmiCall::Terminate => outcome(call, instance.terminate()).map_err(context)?.0,
            FmiCall::Reset => {
                let (result, _) = outcome(call, instance.reset()).map_err(context)?;
                if result != Outcome::Ok {
                    return Err(context("fmi2Reset failed".to_string()));
                }
                shadow.time = Some(0.0);
                result
            }
            FmiCall::Reinitialize => {
                let steps = [
                    instance.reset(),
                    instance.setup_experiment(None, 0.0, None),
                    instance.enter_initialization_mode(),
                    instance.exit_initialization_mode(),
                ];
                if let Some(Err(e)) = steps.into_iter().find(Result::is_err) {
                    return Err(context(format!(
                        "reset and initialization with the start values failed: {e}"
                    )));
                }
                shadow.time = Some(0.0);
                Outcome::Ok
            }
            FmiCall::SetDebugLogging { on } => {
                let categories: &[&str] = if *on { &["logAll"] } else { &[] };
                outcome(call, instance.set_debug_logging(*on, categories))
                    .map_err(context)?
                    .0
            }
            FmiCall::GetFmuState => {
                let (result, state) = outcome(call, instance.get_fmu_state()).map_err(context)?;
                if let Some(state) = state {
                    let holds = shadow.state.zip(shadow.time);
                    kept.push(Kept { state, holds });
                }
                result
            }
            FmiCall::SetFmuState { slot } => {
                let Some(chosen) = kept.get(slot % kept.len().max(1)) else {
                    continue;
                };
                restored = Some(chosen.holds);
                outcome(call, instance.set_fmu_state(&chosen.state))
                    .map_err(context)?
                    .0
            }
            FmiCall::FreeFmuState { slot } => {
                if kept.is_empty() {
                    continue;
                }
                let chosen = kept.swap_remove(slot % kept.len());
                outcome(call, instance.free_fmu_state(chosen.state))
                    .map_err(context)?
                    .0
            }
            FmiCall::SerializeRoundTrip { slot, edit } => {
                let Some(chosen) = kept.get(slot % kept.len().max(1)) else {
                    continue;
                };
                let mut holds = chosen.holds;
                let (result, bytes) =
                    outcome(call, instance.serialize_fmu_state(&chosen.state)).map_err(context)?;
                match bytes {
                    None => result,
                    Some(mut bytes) => {
                        if let Some((at, byte)) = edit {
                            let body = bytes.len().saturating_sub(8).max(1);
                            bytes[at % body] = *byte;
                            reseal(&mut bytes);
                            holds = recorded(&bytes);
                        }
                        let (result, state) = outcome(call, instance.deserialize_fmu_state(&bytes))
                            .map_err(context)?;
                        if let Some(state) = state {
                            kept.push(Kept { state, holds });
                        }
                        result
                    }
                }
            }
            FmiCall::GetRealStatus => {
                outcome(
                    call,
                    instance.get_real_status(fmi2StatusKind::LastSuccessfulTime),
                )
                .map_err(context)?
                .0
            }
            FmiCall::HugeBatch => {
                let (c, f) = instance.raw();
                let mut value = 0.0;
                // SAFETY: nvr is 2^40 on purpose behind one-element buffers: the FMU must refuse
                // it before touching the elements.
                let status = unsafe { (f.fmi2GetReal)(c, &0, 1 << 40, &mut value) };
                if status != fmi2Status::Error {
                    return Err(context(format!("nvr = 2^40 answered {}", status.name())));
                }
                Outcome::Refused
            }
        };
        if let Some(state) = shadow.state
            && !allowed(call, state)
            && result != Outcome::Refused
        {
            return Err(context(format!(
                "not refused in state {state:?}, where the standard forbids it"
            )));
        }
        match result {
            Outcome::Refused => shadow.state = Some(State::Error),
            Outcome::Discarded => {}
            Outcome::Ok => {
                shadow.state = match call {
                    FmiCall::EnterInitializationMode => Some(State::InitializationMode),
                    FmiCall::ExitInitializationMode => Some(State::StepComplete),
                    FmiCall::Terminate => Some(State::Terminated),
                    FmiCall::Reset => Some(State::Instantiated),
                    FmiCall::Reinitialize => Some(State::StepComplete),
                    FmiCall::SetFmuState { .. } => {
                        let holds = restored.flatten();
                        shadow.time = holds.map(|(_, time)| time);
                        holds.map(|(state, _)| state)
                    }
                    _ => shadow.state,
                };
            }
        }
    }
    revive(subject, spec, &mut instance, "after a random call sequence")
}

/// Emits a `#[test]` running random call sequences (proptest, 256 cases of up to 40 calls;
/// `PROPTEST_CASES` does not apply: set `cases` here) on the subject. The test crate needs
/// `proptest` as a dev-dependency.
///
/// ```ignore
/// fmu_conformance::call_sequence_tests!(subject(), SPEC);
/// ```
#[macro_export]
macro_rules! call_sequence_tests {
    ($subject:expr, $spec:expr) => {
        #[test]
        fn random_call_sequences_follow_the_state_machine_and_reset_recovers() {
            use ::proptest::prelude::*;
            let subject = $subject;
            let value = prop_oneof![
                Just(0.0),
                Just(1e308),
                Just(-1e308),
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(-1.0),
                Just(0.01),
                -2.0f64..2.0,
            ];
            let draws = (
                any::<bool>(),
                ::proptest::collection::vec(
                    (any::<u8>(), any::<u64>(), value, any::<bool>()),
                    1..40,
                ),
            );
            let config = ::proptest::test_runner::Config {
                cases: 256,
                failure_persistence: None,
                ..::proptest::test_runner::Config::default()
            };
            let mut runner = ::proptest::test_runner::TestRunner::new(config);
            let result = runner.run(&draws, |(initialized, draws)| {
                let calls: Vec<$crate::sequences::FmiCall> = draws
                    .iter()
                    .map(|&(kind, index, value, flag)| {
                        $crate::sequences::FmiCall::from_draw(kind, index, value, flag)
                    })
                    .collect();
                $crate::sequences::check_call_sequence(&subject, &$spec, initialized, &calls)
                    .map_err(::proptest::test_runner::TestCaseError::fail)
            });
            if let Err(error) = result {
                panic!("{error}");
            }
        }
    };
}
