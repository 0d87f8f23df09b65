//! The FMI 2.0 C ABI, generic over the model. [`crate::export_fmi2!`] instantiates each function
//! for one model type and exports it under its standard name.
//!
//! Every function that takes an instance goes through [`guard`]: the shared FFI layer
//! ([`crate::handle`]) finds the instance behind the host's pointer (NULL, misaligned, or not an
//! FMI 2.0 instance of this model: `fmi2Error`), and the core's guard ([`crate::call::guarded`])
//! checks the call against [`Call::allowed_states`](crate::fmi2::calls::Call), catches panics and
//! turns the outcome into a status, a logged message and the standard's state transition. The
//! status becomes an `fmi2Status` here, at the very end.
//!
//! Pointer arguments are turned into slices by [`slice_in`]/[`slice_out`], which reject NULL
//! when elements are expected; every size argument is first checked against what the FMU has
//! (the batch cap, log categories, states, the largest serialized state), so that no size a host
//! passes makes the FMU read or allocate more than that.
//!
//! Every function here that takes an `fmi2Component` is an `unsafe fn`: its contract is the FMI
//! 2.0 one, that the component is NULL or was returned by an `fmi2Instantiate` and not freed
//! since. A component of another FMU (or of another model in this library, or an FMI 3.0
//! instance) is refused by reading its first word only; a freed component is the host's
//! undefined behaviour (the FMI standard forbids any call with it), which the export layer
//! narrows to one read of the first word of the freed block: its tag is cleared before the block
//! is freed.

use std::ffi::{CStr, CString, c_char};
use std::panic::catch_unwind;
use std::ptr;

use fmi2_abi::*;
use model_description::BaseType;

use crate::call::{CallError, CallResult, Status, guarded};
use crate::fmi2::calls::Call;
use crate::fmi2::describe;
use crate::handle::{
    Handle, c_str, free, free_state, handle_of, into_raw, out_ref, registered,
    set_debug_logging as set_debug_logging_of, slice_in, slice_out, store,
};
use crate::instance::Instance;
use crate::logging::{Category, LogSink, Logger};
use crate::model::Model;
use crate::snapshot::{MAX_SERIALIZED_LEN, Snapshot};
use crate::state_machine::Standard;

/// The standard's status for the core's.
#[inline]
fn fmi2_status(status: Status) -> fmi2Status {
    match status {
        Status::Ok => fmi2Status::OK,
        Status::Warning => fmi2Status::Warning,
        Status::Discard => fmi2Status::Discard,
        Status::Error => fmi2Status::Error,
        Status::Fatal => fmi2Status::Fatal,
    }
}

/// The one guard every instance function goes through (see the module docs). `handle` is what
/// [`handle_of`] found behind the host's component.
#[inline]
fn guard<M: Model>(
    handle: Option<&mut Handle<M>>,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    match handle {
        Some(handle) => fmi2_status(guarded(&mut handle.instance, call, body)),
        None => fmi2Status::Error,
    }
}

/// The host's `fmi2CallbackLogger`, copied at instantiation (the callback struct the host passed
/// is only valid during `fmi2Instantiate`).
struct Fmi2Sink(fmi2CallbackFunctions);

impl LogSink for Fmi2Sink {
    fn log(&self, instance_name: &CStr, status: Status, category: Category, message: &CStr) {
        let Some(logger) = self.0.logger else {
            return;
        };
        // SAFETY: `logger` is the host's fmi2CallbackLogger; every pointer passed is a valid
        // NUL-terminated string that outlives the call, and the message travels as the argument
        // of a "%s" format, so the host's printf reads exactly one `char*` argument (a `%` in the
        // message is never interpreted).
        unsafe {
            logger(
                self.0.componentEnvironment,
                instance_name.as_ptr(),
                fmi2_status(status),
                category.c_name().as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// An instance's logger over the host's FMI 2.0 callbacks (none if the host gave no logger).
pub fn logger(callbacks: fmi2CallbackFunctions, instance_name: CString, on: bool) -> Logger {
    let sink = callbacks
        .logger
        .is_some()
        .then(|| Box::new(Fmi2Sink(callbacks)) as Box<dyn LogSink>);
    Logger::new(sink, instance_name, on)
}

// ---- functions without an instance -----------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    FMI2_TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> *const c_char {
    FMI2_VERSION.as_ptr()
}

/// `fmi2Instantiate`: NULL (with a logged reason when a logger exists) on a NULL callback struct
/// or instance name, on Model Exchange for a model that declares no continuous states, or on a
/// GUID that is not this FMU's.
///
/// # Safety
/// Pointer arguments must be NULL or valid per the FMI 2.0 standard for the duration of the call.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let outcome = catch_unwind(|| {
        // SAFETY: NULL or the host's callback struct, valid during this call; we copy it.
        let callbacks = unsafe { functions.as_ref() }.copied()?;
        // SAFETY: NULL or a NUL-terminated string valid during this call.
        let name = unsafe { c_str(instance_name) };
        let logger = logger(
            callbacks,
            CString::new(name.unwrap_or("")).unwrap_or_default(),
            logging_on != fmi2False,
        );
        let refuse = |message: String| {
            logger.log(
                Status::Error,
                Category::StatusError,
                &format!("fmi2Instantiate: {message}"),
            );
        };
        if name.is_none_or(str::is_empty) {
            refuse("instanceName is NULL, empty or not UTF-8".to_string());
            return None;
        }
        let identifier = M::declaration().model_identifier;
        let model_exchange = match fmu_type {
            fmi2Type::CoSimulation => false,
            fmi2Type::ModelExchange if M::declaration().model_exchange.is_some() => true,
            fmi2Type::ModelExchange => {
                refuse(format!(
                    "{identifier} is a Co-Simulation FMU; fmuType 0 (Model Exchange) is not \
                     supported"
                ));
                return None;
            }
            other => {
                refuse(format!(
                    "fmuType {} is neither Model Exchange nor Co-Simulation",
                    other.0
                ));
                return None;
            }
        };
        let expected = describe::guid::<M>();
        // SAFETY: NULL or a NUL-terminated string valid during this call.
        match unsafe { c_str(guid) } {
            Some(g) if g == expected => {}
            other => {
                refuse(format!(
                    "GUID {} does not match this FMU's GUID {expected}: the modelDescription.xml \
                     and the binary are from different builds",
                    other.unwrap_or("(NULL)")
                ));
                return None;
            }
        }
        let instance = if model_exchange {
            match Instance::<M>::model_exchange_states() {
                Ok(states) => {
                    Instance::<M>::new_model_exchange(logger, Standard::Fmi2, expected, states)
                }
                Err(message) => {
                    refuse(message);
                    return None;
                }
            }
        } else {
            Instance::<M>::new(logger, Standard::Fmi2, expected)
        };
        Some(into_raw(instance, Standard::Fmi2))
    });
    outcome.ok().flatten().unwrap_or(ptr::null_mut())
}

/// `fmi2FreeInstance`: allowed in every state, `fatal` included (freeing memory is always safe
/// for this FMU); frees the FMU states the host did not free. A component that is not a live
/// instance of this model is left alone.
///
/// # Safety
/// `c` must be NULL or a component not yet freed (see [`handle_of`]).
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let _ = catch_unwind(|| {
        // SAFETY: NULL or a live component, per this function's contract.
        unsafe { free::<M>(c, Standard::Fmi2) }
    });
}

// ---- instance functions ----------------------------------------------------------------------

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetDebugLogging, |h| {
        // SAFETY: NULL or n_categories strings, per this function's contract.
        unsafe { set_debug_logging_of(h, logging_on != fmi2False, n_categories, categories) }
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetupExperiment, |h| {
        let stop = (stop_time_defined != fmi2False).then_some(stop_time);
        h.setup_experiment(start_time, stop)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::EnterInitializationMode, |h| {
        h.enter_initialization_mode()
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::ExitInitializationMode, |h| {
        h.exit_initialization_mode()
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::Terminate, |h| h.terminate())
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::Reset, |h| h.reset())
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetReal, |h| {
        h.check_batch_size(BaseType::Real, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        h.get_real(vrs, out)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetInteger, |h| {
        h.check_batch_size(BaseType::Integer, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        h.get_integer(vrs, out)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetBoolean, |h| {
        h.check_batch_size(BaseType::Boolean, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        h.get_boolean(vrs, out, |b| if b { fmi2True } else { fmi2False })
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetString, |h| {
        h.check_batch_size(BaseType::String, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, _out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        match vrs.first() {
            Some(&vr) => Err(h.string_variable(vr)),
            None => Ok(()),
        }
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetReal, |h| {
        h.check_batch_size(BaseType::Real, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        h.set_real(vrs, values)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetInteger, |h| {
        h.check_batch_size(BaseType::Integer, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        h.set_integer(vrs, values)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetBoolean, |h| {
        h.check_batch_size(BaseType::Boolean, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        h.set_boolean(vrs, values, |b| b != fmi2False)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetString, |h| {
        h.check_batch_size(BaseType::String, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, _values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        match vrs.first() {
            Some(&vr) => Err(h.string_variable(vr)),
            None => Ok(()),
        }
    })
}

// ---- FMU state ------------------------------------------------------------------------------

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetFmuState, |h| {
        // SAFETY: NULL or a writable fmi2FMUstate slot.
        let slot = unsafe { out_ref(state, "FMUstate") }?;
        let snapshot = h.snapshot();
        store(h, slot, snapshot)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetFmuState, |h| {
        let snapshot = registered(h, state)?;
        h.restore(snapshot)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::FreeFmuState, |h| {
        // SAFETY: NULL or a writable fmi2FMUstate slot.
        let slot = unsafe { out_ref(state, "FMUstate") }?;
        free_state(h, slot)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SerializedFmuStateSize, |h| {
        // SAFETY: NULL or a writable size_t.
        let size = unsafe { out_ref(size, "size") }?;
        *size = registered(h, state)?.serialize(h.token()).len();
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    serialized: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SerializeFmuState, |h| {
        let bytes = registered(h, state)?.serialize(h.token());
        if bytes.len() != size {
            return Err(CallError::error(format!(
                "the buffer has {size} bytes; the state needs exactly {} (fmi2SerializedFMUstateSize)",
                bytes.len()
            )));
        }
        // SAFETY: the host promises `size` writable bytes.
        let out = unsafe { slice_out(serialized, size, "serializedState") }?;
        for (o, b) in out.iter_mut().zip(&bytes) {
            *o = *b as fmi2Byte;
        }
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    serialized: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::DeSerializeFmuState, |h| {
        if size > MAX_SERIALIZED_LEN {
            return Err(CallError::error(format!(
                "size = {size} is larger than any state this FMU serializes (at most \
                 {MAX_SERIALIZED_LEN} bytes)"
            )));
        }
        // SAFETY: the host promises `size` readable bytes (a bounded number, checked above), and
        // a writable state slot.
        let (bytes, slot) = unsafe {
            (
                slice_in(serialized as *const u8, size, "serializedState")?,
                out_ref(state, "FMUstate")?,
            )
        };
        let snapshot = Snapshot::<M>::deserialize(bytes, h.token()).map_err(CallError::error)?;
        store(h, slot, snapshot)
    })
}

// ---- optional functions this export layer does not provide ------------------------------------

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknowns: *const fmi2ValueReference,
    n_unknowns: usize,
    knowns: *const fmi2ValueReference,
    n_knowns: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetDirectionalDerivative, |h| {
        h.check_batch_size(BaseType::Real, n_unknowns)?;
        h.check_batch_size(BaseType::Real, n_knowns)?;
        // SAFETY: the host promises n_unknowns elements behind `unknowns` and `dvUnknown`, and
        // n_knowns behind `knowns` and `dvKnown` (both bounded above; NULL is refused).
        let (unknowns, knowns, dv_known, dv_unknown) = unsafe {
            (
                slice_in(unknowns, n_unknowns, "vUnknown_ref")?,
                slice_in(knowns, n_knowns, "vKnown_ref")?,
                slice_in(dv_known, n_knowns, "dvKnown")?,
                slice_out(dv_unknown, n_unknowns, "dvUnknown")?,
            )
        };
        h.get_directional_derivative(unknowns, knowns, dv_known, dv_unknown)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetRealInputDerivatives, |_| {
        Err(CallError::error(
            "not supported (canInterpolateInputs=\"false\"): inputs are held over each step",
        ))
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetRealOutputDerivatives, |_| {
        Err(CallError::error(
            "not supported (maxOutputDerivativeOrder=\"0\")",
        ))
    })
}

// ---- stepping and status ----------------------------------------------------------------------

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::DoStep, |h| {
        h.do_step(current_communication_point, communication_step_size)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // The table allows it in no state: a synchronous FMU never has a step in progress.
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::CancelStep, |_| Ok(()))
}

const NO_PENDING: &str = "fmi2DoStep is synchronous and never returns fmi2Pending";

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetStatus, |_| {
        // SAFETY: NULL or a writable fmi2Status.
        unsafe { out_ref(value, "value") }?;
        Err(CallError::discard(NO_PENDING))
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetRealStatus, |h| {
        // SAFETY: NULL or a writable fmi2Real.
        let value = unsafe { out_ref(value, "value") }?;
        if kind != fmi2StatusKind::LastSuccessfulTime {
            return Err(CallError::discard(format!(
                "status kind {} has no Real value (only fmi2LastSuccessfulTime)",
                kind.0
            )));
        }
        *value = h.time();
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetIntegerStatus, |_| {
        // SAFETY: NULL or a writable fmi2Integer.
        unsafe { out_ref(value, "value") }?;
        Err(CallError::discard("FMI 2.0 defines no Integer status"))
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetBooleanStatus, |_| {
        // SAFETY: NULL or a writable fmi2Boolean.
        let value = unsafe { out_ref(value, "value") }?;
        if kind != fmi2StatusKind::Terminated {
            return Err(CallError::discard(format!(
                "status kind {} has no Boolean value (only fmi2Terminated)",
                kind.0
            )));
        }
        // The model never asks to end the simulation early.
        *value = fmi2False;
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::GetStringStatus, |_| {
        // SAFETY: NULL or a writable fmi2String.
        unsafe { out_ref(value, "value") }?;
        Err(CallError::discard(NO_PENDING))
    })
}

// ---- Model Exchange ----------------------------------------------------------------------------

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::EnterEventMode, |h| h.enter_event_mode())
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `event_info` is NULL or valid for a write.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::NewDiscreteStates, |h| {
        // SAFETY: NULL or valid for a write, per this function's contract.
        let out = unsafe { out_ref(event_info, "eventInfo") }?;
        h.new_discrete_states()?;
        *out = fmi2EventInfo::default();
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::EnterContinuousTimeMode, |h| {
        h.enter_continuous_time_mode()
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); the two out-pointers are NULL or valid
/// for a write.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::CompletedIntegratorStep, |h| {
        // SAFETY: NULL or valid for a write, per this function's contract.
        let (event, terminate) = unsafe {
            (
                out_ref(enter_event_mode, "enterEventMode")?,
                out_ref(terminate_simulation, "terminateSimulation")?,
            )
        };
        let (enter, stop) = h.completed_integrator_step()?;
        *event = if enter { fmi2True } else { fmi2False };
        *terminate = if stop { fmi2True } else { fmi2False };
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn set_time<M: Model>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetTime, |h| h.set_time(time))
}

/// The state-vector calls take `nx`: checked against the FMU's number of states before the
/// host's array is touched.
fn check_nx<M: Model>(nx: usize) -> CallResult {
    let states = M::declaration().state_count();
    if nx == states {
        Ok(())
    } else {
        Err(CallError::error(format!(
            "nx = {nx}, but this FMU has {states} continuous states"
        )))
    }
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `x` is NULL or points to `nx` values.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, Call::SetContinuousStates, |h| {
        check_nx::<M>(nx)?;
        // SAFETY: the host promises nx values (nx is the FMU's number of states, checked above).
        let x = unsafe { slice_in(x, nx, "x") }?;
        h.set_continuous_states(x)
    })
}

/// One of the calls that fill a vector of `n` reals (states, derivatives, indicators, nominals).
///
/// # Safety
/// `c` is NULL or a live component; `out` is NULL or points to `n` writable values.
unsafe fn fill<M: Model>(
    c: fmi2Component,
    call: Call,
    out: *mut fmi2Real,
    n: usize,
    expected: usize,
    what: &'static str,
    body: fn(&mut Instance<M>, &mut [f64]) -> CallResult,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c, Standard::Fmi2) };
    guard(handle, call, |h| {
        if n != expected {
            return Err(CallError::error(format!(
                "{what} = {n}, but this FMU has {expected}"
            )));
        }
        // SAFETY: the host promises n writable values (n is what the FMU has, checked above).
        let out = unsafe { slice_out(out, n, "the output array") }?;
        body(h, out)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `dx` is NULL or points to `nx` values.
pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    let states = M::declaration().state_count();
    // SAFETY: forwarded under this function's contract.
    unsafe {
        fill::<M>(c, Call::GetDerivatives, dx, nx, states, "nx", |i, out| {
            i.get_derivatives(out)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `z` is NULL or points to `ni` values.
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    let indicators = M::declaration().event_indicator_count();
    // SAFETY: forwarded under this function's contract.
    unsafe {
        fill::<M>(
            c,
            Call::GetEventIndicators,
            z,
            ni,
            indicators,
            "ni",
            |i, out| i.get_event_indicators(out),
        )
    }
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `x` is NULL or points to `nx` values.
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    let states = M::declaration().state_count();
    // SAFETY: forwarded under this function's contract.
    unsafe {
        fill::<M>(
            c,
            Call::GetContinuousStates,
            x,
            nx,
            states,
            "nx",
            |i, out| i.get_continuous_states(out),
        )
    }
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `x_nominal` is NULL or points to `nx`
/// values.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    let states = M::declaration().state_count();
    // SAFETY: forwarded under this function's contract.
    unsafe {
        fill::<M>(
            c,
            Call::GetNominalsOfContinuousStates,
            x_nominal,
            nx,
            states,
            "nx",
            |i, out| i.get_nominals_of_continuous_states(out),
        )
    }
}
