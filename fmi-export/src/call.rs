//! What a call returns, and the guard's logic: the one place where a call is checked against its
//! standard's state table, where panics are caught and where the outcome becomes a status, a
//! logged message and the standard's state transition. Each front finds the instance behind the
//! host's pointer (its FFI layer) and then runs every call through [`guarded`]; the status
//! returned here is converted to the front's C enumeration at the very end.

use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::instance::Instance;
use crate::logging::Category;
use crate::model::Model;
use crate::state_machine::{CallSpec, MachineState};

/// The outcome of a call, common to both standards (FMI 2.0's `fmi2Pending` is never returned:
/// our calls are synchronous).
#[derive(Clone, Copy, PartialEq, Eq, Debug, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Why a call failed: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct CallError {
    pub status: Status,
    pub message: String,
}

impl CallError {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

pub type CallResult<T = ()> = Result<T, CallError>;

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_string())
}

/// Runs `body` on `instance` as the call `call`:
/// 1. an instance in `fatal` answers `Fatal` and runs nothing;
/// 2. a call its standard's table does not allow in the current state is an `Error` (logged,
///    the instance moves to `error`);
/// 3. a panic in `body` is caught (it never crosses the C ABI) and becomes `Fatal`;
/// 4. an `Err` is logged under its status's category, `Error` moves the instance to `error` and
///    `Fatal` to `fatal` (the standards' transitions); `Ok` is logged only under `logAll`.
///
/// The happy path costs one mask test, one flag test and the unwinding landing pad.
#[inline]
pub fn guarded<M: Model, C: CallSpec>(
    instance: &mut Instance<M>,
    call: C,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> Status {
    let state = instance.state;
    if !call.allowed_states().contains(state) {
        return refuse_state(instance, call);
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| body(&mut *instance)));
    match outcome {
        Ok(Ok(())) => {
            if instance.logger.is_enabled(Category::All) {
                instance.logger.log(
                    Status::Ok,
                    Category::All,
                    &format!("{} -> {}", call.name(), call.ok_name()),
                );
            }
            Status::Ok
        }
        Ok(Err(error)) => failed(instance, call, error),
        Err(payload) => panicked(instance, call, &*payload),
    }
}

#[cold]
#[inline(never)]
fn refuse_state<M: Model, C: CallSpec>(instance: &mut Instance<M>, call: C) -> Status {
    let state = instance.state;
    if state == MachineState::Fatal {
        return Status::Fatal;
    }
    let allowed = call.allowed_states().names();
    let allowed = if allowed.is_empty() {
        "no state of a synchronous FMU".into()
    } else {
        allowed
    };
    let message = format!(
        "{}: not allowed in state {state} (allowed in: {allowed})",
        call.name()
    );
    instance
        .logger
        .log(Status::Error, Category::StatusError, &message);
    instance.state = MachineState::Error;
    Status::Error
}

#[cold]
#[inline(never)]
fn failed<M: Model, C: CallSpec>(instance: &mut Instance<M>, call: C, error: CallError) -> Status {
    let CallError { status, message } = error;
    let message = format!("{}: {message}", call.name());
    instance
        .logger
        .log(status, Category::for_status(status), &message);
    match status {
        Status::Error => instance.state = MachineState::Error,
        Status::Fatal => instance.state = MachineState::Fatal,
        _ => {}
    }
    status
}

#[cold]
#[inline(never)]
fn panicked<M: Model, C: CallSpec>(
    instance: &mut Instance<M>,
    call: C,
    payload: &(dyn std::any::Any + Send),
) -> Status {
    instance.state = MachineState::Fatal;
    let message = format!(
        "{}: internal error (panic): {}",
        call.name(),
        panic_message(payload)
    );
    instance
        .logger
        .log(Status::Fatal, Category::StatusFatal, &message);
    Status::Fatal
}
