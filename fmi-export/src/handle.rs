//! The FFI layer both fronts share: what a host's instance pointer points to ([`Handle`]) and how
//! it is checked, the host's arrays as slices, C strings, and the FMU states handed out as raw
//! pointers. With each front's `ffi` module and its logging sink, this is the only code with
//! `unsafe`.
//!
//! Both standards pass instances and FMU states as `void*` (`fmi2Component`/`fmi3Instance`,
//! `fmi2FMUstate`/`fmi3FMUState`), so one set of helpers serves both.
//!
//! Every size a host passes is checked against what the FMU has before a slice is formed (by the
//! callers: the batch cap, the number of states, categories, serialized bytes), so that no size
//! makes the FMU read or allocate more than that.

use std::ffi::{CStr, c_char, c_void};
use std::ptr;

use crate::call::{CallError, CallResult};
use crate::instance::Instance;
use crate::model::Model;
use crate::snapshot::Snapshot;
use crate::state_machine::Standard;

/// What an instance pointer points to. `repr(C)` keeps the tag the block's first word: checking
/// a pointer reads 8 bytes, which any instance of any FMU has, wherever this model's own fields
/// lie.
#[repr(C)]
pub struct Handle<M: Model> {
    /// [`handle_tag::<M>(standard)`](handle_tag) while the instance lives; 0 from just before it
    /// is freed.
    tag: u64,
    pub instance: Instance<M>,
}

/// The tag of a live instance of model `M` under `standard`: the address of the model's static
/// declaration (unique to the model in this loaded library, and to this library among those
/// loaded), plus 1 for FMI 2.0 and 2 for FMI 3.0 (the declaration is 8-aligned, so the two never
/// meet). An instance of another model, of another library (even another copy of this one) or
/// of the other standard has another tag. Never 0, the tag of a freed block. Costs a load.
#[inline]
fn handle_tag<M: Model>(standard: Standard) -> u64 {
    let address = ptr::from_ref(M::declaration()) as u64;
    address
        + match standard {
            Standard::Fmi2 => 1,
            Standard::Fmi3 => 2,
        }
}

/// A new instance as the pointer handed to the host.
pub fn into_raw<M: Model>(instance: Instance<M>, standard: Standard) -> *mut c_void {
    let handle = Box::new(Handle {
        tag: handle_tag::<M>(standard),
        instance,
    });
    Box::into_raw(handle).cast()
}

/// The handle behind `c`, if `c` is a live instance of model `M` under `standard`: NULL, a
/// misaligned pointer and a block whose first word is not that tag are refused, having read only
/// that word.
///
/// # Safety
/// `c` must be NULL or an instance pointer returned by some FMU's instantiate function (of this
/// library or another, of either standard) and not freed: if aligned for a `Handle`, its first 8
/// bytes are readable.
#[inline]
pub unsafe fn handle_of<'a, M: Model>(
    c: *mut c_void,
    standard: Standard,
) -> Option<&'a mut Handle<M>> {
    let handle = c.cast::<Handle<M>>();
    if handle.is_null() || !handle.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; per this function's contract the first word is readable.
    // Only that word is read (`tag` is the first field of the `repr(C)` Handle).
    let tag = unsafe { c.cast::<u64>().read() };
    if tag != handle_tag::<M>(standard) {
        return None;
    }
    // SAFETY: the tag is that of a live Handle<M> (set by `into_raw` on a block from
    // Box::into_raw, cleared by `free` before the block is freed), so `c` is one.
    Some(unsafe { &mut *handle })
}

/// Frees the instance behind `c` and the FMU states the host did not free. A pointer that is not
/// a live instance of `M` under `standard` is left alone.
///
/// # Safety
/// As [`handle_of`].
pub unsafe fn free<M: Model>(c: *mut c_void, standard: Standard) {
    // SAFETY: forwarded under this function's contract.
    if let Some(handle) = unsafe { handle_of::<M>(c, standard) } {
        for &address in &handle.instance.fmu_states {
            // SAFETY: every registered address came from Box::into_raw(Box<Snapshot<M>>) and is
            // removed from the list when freed, so each is freed exactly once.
            drop(unsafe { Box::from_raw(address as *mut Snapshot<M>) });
        }
        // A call with the freed pointer is the host's undefined behaviour; clearing the tag makes
        // one that reads the freed block's first word (while the allocator has not reused it)
        // refuse the call instead of using the freed instance.
        handle.tag = 0;
        // SAFETY: c came from Box::into_raw in `into_raw` (its tag said so) and is freed once:
        // its tag no longer matches.
        drop(unsafe { Box::from_raw(c.cast::<Handle<M>>()) });
    }
}

/// `n` elements at `ptr` as a slice; NULL is an error unless `n` is 0.
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` initialized elements valid for the call.
#[inline]
pub unsafe fn slice_in<'a, T>(ptr: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(null_array(what, n));
    }
    // SAFETY: non-NULL, and the caller promises n readable elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// `n` writable elements at `ptr`; NULL is an error unless `n` is 0.
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` writable elements valid for the call.
#[inline]
pub unsafe fn slice_out<'a, T>(ptr: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(null_array(what, n));
    }
    // SAFETY: non-NULL, and the caller promises n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

#[cold]
fn null_array(what: &str, n: usize) -> CallError {
    CallError::error(format!("{what} is NULL but {n} elements were announced"))
}

/// A non-NULL out-pointer as a reference.
///
/// # Safety
/// If non-NULL, `ptr` must be valid for writes for the call.
pub unsafe fn out_ref<'a, T>(ptr: *mut T, what: &str) -> CallResult<&'a mut T> {
    // SAFETY: the caller promises validity when non-NULL.
    unsafe { ptr.as_mut() }.ok_or_else(|| CallError::error(format!("{what} is NULL")))
}

/// A C string argument, if non-NULL and UTF-8.
///
/// # Safety
/// If non-NULL, `ptr` must be a NUL-terminated string valid for the call.
pub unsafe fn c_str<'a>(ptr: *const c_char) -> Option<&'a str> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated per the caller's promise.
    unsafe { CStr::from_ptr(ptr) }.to_str().ok()
}

/// `fmi2SetDebugLogging` / `fmi3SetDebugLogging` (the same arguments in both standards):
/// `n_categories` names, at most the FMU's categories, each one of them; none means all.
///
/// # Safety
/// `categories` must be NULL or point to `n_categories` pointers, each NULL or a NUL-terminated
/// string valid for the call (checked against the number of categories before it is read).
pub unsafe fn set_debug_logging<M: Model>(
    h: &mut Instance<M>,
    logging_on: bool,
    n_categories: usize,
    categories: *const *const c_char,
) -> CallResult {
    use crate::logging::{CATEGORIES, Category};
    if n_categories > CATEGORIES.len() {
        return Err(CallError::error(format!(
            "nCategories = {n_categories}, but this FMU has {} log categories (a call names \
             each at most once)",
            CATEGORIES.len()
        )));
    }
    // SAFETY: the host promises n_categories strings (not more than our categories, checked
    // above).
    let names = unsafe { slice_in(categories, n_categories, "categories") }?;
    let mut chosen = [Category::Events; CATEGORIES.len()];
    for (&name, slot) in names.iter().zip(chosen.iter_mut()) {
        // SAFETY: each element is a NUL-terminated string or NULL.
        let name = unsafe { c_str(name) }.ok_or_else(|| CallError::error("a category is NULL"))?;
        *slot = Category::from_name(name).ok_or_else(|| {
            let known: Vec<&str> = CATEGORIES.iter().map(|c| c.name()).collect();
            CallError::error(format!(
                "unknown log category \"{name}\"; this FMU has {}",
                known.join(", ")
            ))
        })?;
    }
    h.logger_mut()
        .set_categories(logging_on, &chosen[..names.len()]);
    Ok(())
}

// ---- FMU states handed out as pointers ------------------------------------------------------

/// The snapshot behind an FMU-state pointer, if this instance handed it out.
pub fn registered<'a, M: Model>(
    instance: &Instance<M>,
    state: *mut c_void,
) -> CallResult<&'a mut Snapshot<M>> {
    let address = state as usize;
    if state.is_null() || !instance.fmu_states.contains(&address) {
        return Err(CallError::error(format!(
            "FMU state {state:p} was not created by this instance, or was freed"
        )));
    }
    // SAFETY: registered addresses come from Box::into_raw(Box<Snapshot<M>>) and are removed
    // from the list when freed, so the pointer is live and of this type.
    Ok(unsafe { &mut *(state.cast::<Snapshot<M>>()) })
}

/// Stores `snapshot` into `*slot`: a new state when `*slot` is NULL, else overwriting the
/// registered state there (the standards let the host reuse a state).
pub fn store<M: Model>(
    instance: &mut Instance<M>,
    slot: &mut *mut c_void,
    snapshot: Snapshot<M>,
) -> CallResult {
    if slot.is_null() {
        let address = Box::into_raw(Box::new(snapshot));
        instance.fmu_states.push(address as usize);
        *slot = address.cast();
    } else {
        *registered(instance, *slot)? = snapshot;
    }
    Ok(())
}

/// Frees the registered state in `*slot` and sets it to NULL; a NULL slot is a no-op.
pub fn free_state<M: Model>(instance: &mut Instance<M>, slot: &mut *mut c_void) -> CallResult {
    if slot.is_null() {
        return Ok(());
    }
    registered(instance, *slot)?;
    let address = *slot as usize;
    instance.fmu_states.retain(|&a| a != address);
    // SAFETY: registered (checked above) and just unregistered: freed exactly once.
    drop(unsafe { Box::from_raw(address as *mut Snapshot<M>) });
    *slot = ptr::null_mut();
    Ok(())
}
