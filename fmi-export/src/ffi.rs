//! The FMI 2.0 C ABI, generic over the model. [`crate::export_fmi2!`] instantiates each function
//! for one model type and exports it under its standard name.
//!
//! Every function that takes an instance goes through [`guard`], the one place that
//! 1. checks the instance pointer (NULL, misaligned, or not an instance of this model:
//!    `fmi2Error`; see [`Handle`]),
//! 2. checks the call against the state machine's table ([`Call::allowed_states`]),
//! 3. catches panics (a panic never crosses the C ABI: it becomes `fmi2Fatal`),
//! 4. turns an error into its status, a message through the host's logger and the standard's
//!    state transition (`fmi2Error` -> state `error`, `fmi2Fatal` -> `fatal`).
//!
//! Pointer arguments are turned into slices by [`slice_in`]/[`slice_out`], which reject NULL
//! when elements are expected; every size argument is first checked against what the FMU has
//! (variables of the type, log categories, the largest serialized state), so that no size a host
//! passes makes the FMU read or allocate more than that. This is the only module (with the
//! logger call in [`crate::logging`]) that contains `unsafe`.
//!
//! Every function here that takes an `fmi2Component` is an `unsafe fn`: its contract is the FMI
//! 2.0 one, that the component is NULL or was returned by an `fmi2Instantiate` and not freed
//! since. A component of another FMU (or of another model in this library) is refused by
//! reading its first word only; a freed component is the host's undefined behaviour (the FMI
//! standard forbids any call with it), which the export layer narrows to one read of the first
//! word of the freed block: its tag is cleared before the block is freed.

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use fmi2_abi::*;
use model_description::BaseType;

use crate::describe;
use crate::instance::{CallError, CallResult, Instance};
use crate::logging::{Category, Logger};
use crate::model::Model;
use crate::snapshot::{MAX_SERIALIZED_LEN, Snapshot};
use crate::state_machine::{Call, MachineState};

/// What an `fmi2Component` points to. `repr(C)` keeps the tag the block's first word: checking a
/// component reads 8 bytes, which any instance of any FMU has, wherever this model's own fields
/// lie.
#[repr(C)]
struct Handle<M: Model> {
    /// [`handle_tag::<M>()`](handle_tag) while the instance lives; 0 from just before it is
    /// freed.
    tag: u64,
    guid: String,
    instance: Instance<M>,
}

const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

const fn fnv1a64_from(mut hash: u64, bytes: &[u8]) -> u64 {
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u64;
        hash = hash.wrapping_mul(FNV_PRIME);
        i += 1;
    }
    hash
}

/// FNV-1a of a string naming this use, so that no other FNV hash of the same bytes is a tag.
const TAG_SEED: u64 = fnv1a64_from(0xcbf2_9ce4_8422_2325, b"fmi-export instance handle");

/// The tag of a live instance of model `M`: a hash of the model identifier and version and of
/// the instance block's size and the number of variables, so that each model (and each build of a
/// model whose layout differs in size) has its own. Never 0, the value of a freed block's tag.
/// A handful of multiplications per call, and no allocation.
fn handle_tag<M: Model>() -> u64 {
    let declaration = M::declaration();
    let mut hash = fnv1a64_from(TAG_SEED, declaration.model_identifier.as_bytes());
    hash = fnv1a64_from(hash, declaration.version.as_bytes());
    let shape = [
        size_of::<Handle<M>>() as u64,
        declaration.variables.len() as u64,
    ];
    for word in shape {
        hash = (hash ^ word).wrapping_mul(FNV_PRIME);
    }
    hash | 1
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_string())
}

/// The handle behind `c`, if `c` is a live instance of model `M`: NULL, a misaligned pointer and
/// a block whose first word is not `M`'s tag are refused, having read only that word.
///
/// # Safety
/// `c` must be NULL or an `fmi2Component` returned by some FMU's `fmi2Instantiate` (of this
/// library or another) and not freed: if aligned for a `Handle`, its first 8 bytes are readable.
unsafe fn handle_of<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Handle<M>> {
    let handle = c.cast::<Handle<M>>();
    if handle.is_null() || !handle.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; per this function's contract the first word is readable.
    // Only that word is read (`tag` is the first field of the `repr(C)` Handle).
    let tag = unsafe { c.cast::<u64>().read() };
    if tag != handle_tag::<M>() {
        return None;
    }
    // SAFETY: the tag is that of a live Handle<M> (set by `instantiate` on a block from
    // Box::into_raw, cleared by `free_instance` before the block is freed), so `c` is one.
    Some(unsafe { &mut *handle })
}

/// The one guard every instance function goes through (see the module docs). `handle` is what
/// [`handle_of`] found behind the host's component.
fn guard<M: Model>(
    handle: Option<&mut Handle<M>>,
    call: Call,
    body: impl FnOnce(&mut Handle<M>) -> CallResult,
) -> fmi2Status {
    let Some(handle) = handle else {
        return fmi2Status::Error;
    };
    let state = handle.instance.state;
    if state == MachineState::Fatal {
        return fmi2Status::Fatal;
    }
    if !call.allowed_states().contains(state) {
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
        handle
            .instance
            .logger
            .log(fmi2Status::Error, Category::StatusError, &message);
        handle.instance.state = MachineState::Error;
        return fmi2Status::Error;
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| body(&mut *handle)));
    let instance = &mut handle.instance;
    match outcome {
        Ok(Ok(())) => {
            if instance.logger.is_enabled(Category::All) {
                instance.logger.log(
                    fmi2Status::OK,
                    Category::All,
                    &format!("{} -> fmi2OK", call.name()),
                );
            }
            fmi2Status::OK
        }
        Ok(Err(CallError { status, message })) => {
            let message = format!("{}: {message}", call.name());
            instance
                .logger
                .log(status, Category::for_status(status), &message);
            match status {
                fmi2Status::Error => instance.state = MachineState::Error,
                fmi2Status::Fatal => instance.state = MachineState::Fatal,
                _ => {}
            }
            status
        }
        Err(payload) => {
            instance.state = MachineState::Fatal;
            let message = format!(
                "{}: internal error (panic): {}",
                call.name(),
                panic_message(&*payload)
            );
            instance
                .logger
                .log(fmi2Status::Fatal, Category::StatusFatal, &message);
            fmi2Status::Fatal
        }
    }
}

/// `n` elements at `ptr` as a slice; NULL is an error unless `n` is 0.
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` initialized elements valid for the call.
unsafe fn slice_in<'a, T>(ptr: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(CallError::error(format!(
            "{what} is NULL but {n} elements were announced"
        )));
    }
    // SAFETY: non-NULL, and the caller promises n readable elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// `n` writable elements at `ptr`; NULL is an error unless `n` is 0.
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` writable elements valid for the call.
unsafe fn slice_out<'a, T>(ptr: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(CallError::error(format!(
            "{what} is NULL but {n} elements were announced"
        )));
    }
    // SAFETY: non-NULL, and the caller promises n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A non-NULL out-pointer as a reference.
///
/// # Safety
/// If non-NULL, `ptr` must be valid for writes for the call.
unsafe fn out_ref<'a, T>(ptr: *mut T, what: &str) -> CallResult<&'a mut T> {
    // SAFETY: the caller promises validity when non-NULL.
    unsafe { ptr.as_mut() }.ok_or_else(|| CallError::error(format!("{what} is NULL")))
}

/// A C string argument.
///
/// # Safety
/// If non-NULL, `ptr` must be a NUL-terminated string valid for the call.
unsafe fn c_str<'a>(ptr: *const c_char) -> Option<&'a str> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated per the caller's promise.
    unsafe { CStr::from_ptr(ptr) }.to_str().ok()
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
        let logger = Logger::new(
            callbacks,
            CString::new(name.unwrap_or("")).unwrap_or_default(),
            logging_on != fmi2False,
        );
        let refuse = |message: String| {
            logger.log(
                fmi2Status::Error,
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
                Ok(states) => Instance::<M>::new_model_exchange(logger, states),
                Err(message) => {
                    refuse(message);
                    return None;
                }
            }
        } else {
            Instance::<M>::new(logger)
        };
        let handle = Box::new(Handle {
            tag: handle_tag::<M>(),
            guid: expected,
            instance,
        });
        Some(Box::into_raw(handle) as fmi2Component)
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
        if let Some(handle) = unsafe { handle_of::<M>(c) } {
            for &address in &handle.instance.fmu_states {
                // SAFETY: every registered address came from Box::into_raw(Box<Snapshot<M>>) and
                // is removed from the list when freed, so each is freed exactly once.
                drop(unsafe { Box::from_raw(address as *mut Snapshot<M>) });
            }
            // A call with the freed component is the host's undefined behaviour; clearing the tag
            // makes one that reads the freed block's first word (while the allocator has not
            // reused it) refuse the call instead of using the freed instance.
            handle.tag = 0;
            // SAFETY: c came from Box::into_raw in instantiate (its tag said so) and is freed
            // once: its tag no longer matches.
            drop(unsafe { Box::from_raw(c.cast::<Handle<M>>()) });
        }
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetDebugLogging, |h| {
        let known = crate::logging::CATEGORIES;
        if n_categories > known.len() {
            return Err(CallError::error(format!(
                "nCategories = {n_categories}, but this FMU has {} log categories (a call names \
                 each at most once)",
                known.len()
            )));
        }
        // SAFETY: the host promises n_categories strings (not more than our categories, checked
        // above).
        let names = unsafe { slice_in(categories, n_categories, "categories") }?;
        let mut chosen = [Category::Events; crate::logging::CATEGORIES.len()];
        for (&name, slot) in names.iter().zip(chosen.iter_mut()) {
            // SAFETY: each element is a NUL-terminated string or NULL.
            let name =
                unsafe { c_str(name) }.ok_or_else(|| CallError::error("a category is NULL"))?;
            *slot = Category::from_name(name).ok_or_else(|| {
                let known: Vec<&str> = known.iter().map(|c| c.name()).collect();
                CallError::error(format!(
                    "unknown log category \"{name}\"; this FMU has {}",
                    known.join(", ")
                ))
            })?;
        }
        h.instance
            .logger
            .set_categories(logging_on != fmi2False, &chosen[..names.len()]);
        Ok(())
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetupExperiment, |h| {
        let stop = (stop_time_defined != fmi2False).then_some(stop_time);
        h.instance.setup_experiment(start_time, stop)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::EnterInitializationMode, |h| {
        h.instance.enter_initialization_mode()
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::ExitInitializationMode, |h| {
        h.instance.exit_initialization_mode()
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::Terminate, |h| h.instance.terminate())
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::Reset, |h| h.instance.reset())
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetReal, |h| {
        h.instance.check_batch_size(BaseType::Real, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        h.instance.get_real(vrs, out)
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetInteger, |h| {
        h.instance.check_batch_size(BaseType::Integer, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        h.instance.get_integer(vrs, out)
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetBoolean, |h| {
        h.instance.check_batch_size(BaseType::Boolean, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let mut b = [false];
            h.instance.get_boolean(std::slice::from_ref(vr), &mut b)?;
            *slot = if b[0] { fmi2True } else { fmi2False };
        }
        Ok(())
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetString, |h| {
        h.instance.check_batch_size(BaseType::String, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, _out) = unsafe { (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?) };
        match vrs.first() {
            Some(&vr) => Err(h.instance.string_variable(vr)),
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetReal, |h| {
        h.instance.check_batch_size(BaseType::Real, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        h.instance.set_real(vrs, values)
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetInteger, |h| {
        h.instance.check_batch_size(BaseType::Integer, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        h.instance.set_integer(vrs, values)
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetBoolean, |h| {
        h.instance.check_batch_size(BaseType::Boolean, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        // At most as many as the FMU has Boolean variables (checked above).
        let values: Vec<bool> = values.iter().map(|&b| b != fmi2False).collect();
        h.instance.set_boolean(vrs, &values)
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetString, |h| {
        h.instance.check_batch_size(BaseType::String, nvr)?;
        // SAFETY: the host promises nvr elements behind each pointer (nvr is not more than the
        // FMU's variables of the type, checked above).
        let (vrs, _values) = unsafe { (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?) };
        match vrs.first() {
            Some(&vr) => Err(h.instance.string_variable(vr)),
            None => Ok(()),
        }
    })
}

// ---- FMU state ------------------------------------------------------------------------------

/// The snapshot behind an FMU-state pointer, if this instance handed it out.
fn registered<'a, M: Model>(h: &Handle<M>, state: fmi2FMUstate) -> CallResult<&'a mut Snapshot<M>> {
    let address = state as usize;
    if state.is_null() || !h.instance.fmu_states.contains(&address) {
        return Err(CallError::error(format!(
            "FMU state {state:p} was not created by this instance, or was freed"
        )));
    }
    // SAFETY: registered addresses come from Box::into_raw(Box<Snapshot<M>>) and are removed
    // from the list when freed, so the pointer is live and of this type.
    Ok(unsafe { &mut *(state as *mut Snapshot<M>) })
}

/// Stores `snapshot` into `*slot`: a new state when `*slot` is NULL, else overwriting the
/// registered state there (the standard lets the host reuse a state).
fn store<M: Model>(
    h: &mut Handle<M>,
    slot: &mut fmi2FMUstate,
    snapshot: Snapshot<M>,
) -> CallResult {
    if slot.is_null() {
        let address = Box::into_raw(Box::new(snapshot));
        h.instance.fmu_states.push(address as usize);
        *slot = address as fmi2FMUstate;
    } else {
        *registered(h, *slot)? = snapshot;
    }
    Ok(())
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetFmuState, |h| {
        // SAFETY: NULL or a writable fmi2FMUstate slot.
        let slot = unsafe { out_ref(state, "FMUstate") }?;
        let snapshot = h.instance.snapshot();
        store(h, slot, snapshot)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetFmuState, |h| {
        let snapshot = registered(h, state)?;
        h.instance.restore(snapshot)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); every other pointer is NULL or valid for
/// what the call announces (the FMI 2.0 contract).
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::FreeFmuState, |h| {
        // SAFETY: NULL or a writable fmi2FMUstate slot.
        let slot = unsafe { out_ref(state, "FMUstate") }?;
        if slot.is_null() {
            return Ok(());
        }
        registered(h, *slot)?;
        let address = *slot as usize;
        h.instance.fmu_states.retain(|&a| a != address);
        // SAFETY: registered (checked above) and just unregistered: freed exactly once.
        drop(unsafe { Box::from_raw(address as *mut Snapshot<M>) });
        *slot = ptr::null_mut();
        Ok(())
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SerializedFmuStateSize, |h| {
        // SAFETY: NULL or a writable size_t.
        let size = unsafe { out_ref(size, "size") }?;
        *size = registered(h, state)?.serialize(&h.guid).len();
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SerializeFmuState, |h| {
        let bytes = registered(h, state)?.serialize(&h.guid);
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
    let handle = unsafe { handle_of::<M>(c) };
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
        let snapshot = Snapshot::<M>::deserialize(bytes, &h.guid).map_err(CallError::error)?;
        store(h, slot, snapshot)
    })
}

// ---- optional functions this export layer does not provide ------------------------------------

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetDirectionalDerivative, |_| {
        Err(CallError::error(
            "not provided (providesDirectionalDerivative=\"false\" in the modelDescription)",
        ))
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::DoStep, |h| {
        h.instance
            .do_step(current_communication_point, communication_step_size)
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // The table allows it in no state: a synchronous FMU never has a step in progress.
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::GetRealStatus, |h| {
        // SAFETY: NULL or a writable fmi2Real.
        let value = unsafe { out_ref(value, "value") }?;
        if kind != fmi2StatusKind::LastSuccessfulTime {
            return Err(CallError::discard(format!(
                "status kind {} has no Real value (only fmi2LastSuccessfulTime)",
                kind.0
            )));
        }
        *value = h.instance.time();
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
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::EnterEventMode, |h| {
        h.instance.enter_event_mode()
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]); `event_info` is NULL or valid for a write.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::NewDiscreteStates, |h| {
        // SAFETY: NULL or valid for a write, per this function's contract.
        let out = unsafe { out_ref(event_info, "eventInfo") }?;
        *out = h.instance.new_discrete_states()?;
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::EnterContinuousTimeMode, |h| {
        h.instance.enter_continuous_time_mode()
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::CompletedIntegratorStep, |h| {
        // SAFETY: NULL or valid for a write, per this function's contract.
        let (event, terminate) = unsafe {
            (
                out_ref(enter_event_mode, "enterEventMode")?,
                out_ref(terminate_simulation, "terminateSimulation")?,
            )
        };
        let (enter, stop) = h.instance.completed_integrator_step()?;
        *event = if enter { fmi2True } else { fmi2False };
        *terminate = if stop { fmi2True } else { fmi2False };
        Ok(())
    })
}

/// # Safety
/// `c` is NULL or a live component (see [`handle_of`]).
pub unsafe fn set_time<M: Model>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component, per this function's contract.
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetTime, |h| h.instance.set_time(time))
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, Call::SetContinuousStates, |h| {
        check_nx::<M>(nx)?;
        // SAFETY: the host promises nx values (nx is the FMU's number of states, checked above).
        let x = unsafe { slice_in(x, nx, "x") }?;
        h.instance.set_continuous_states(x)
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
    let handle = unsafe { handle_of::<M>(c) };
    guard(handle, call, |h| {
        if n != expected {
            return Err(CallError::error(format!(
                "{what} = {n}, but this FMU has {expected}"
            )));
        }
        // SAFETY: the host promises n writable values (n is what the FMU has, checked above).
        let out = unsafe { slice_out(out, n, "the output array") }?;
        body(&mut h.instance, out)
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
