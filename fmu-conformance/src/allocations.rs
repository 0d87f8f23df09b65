//! Counting heap allocations of a closure, to check that the hot path (`fmi2DoStep`,
//! `fmi2GetReal`, `fmi2SetReal`) allocates nothing.
//!
//! A test binary installs the allocator with
//! `#[global_allocator] static A: CountingAllocator = CountingAllocator;` and then calls
//! [`allocations_during`]. Only allocations of the calling thread are counted, so the test
//! harness's other threads cannot disturb the count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting allocations of threads that asked for it.
pub struct CountingAllocator;

fn note_allocation() {
    // `try_with`: during thread teardown the thread-locals may be gone; then nothing is counted.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every method forwards to the system allocator with the caller's arguments unchanged;
// the bookkeeping touches only const-initialized thread-locals, which never allocate.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// How many heap allocations `f` made on this thread (needs [`CountingAllocator`] installed).
pub fn allocations_during(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    COUNT.with(Cell::get)
}

/// Runs 1000 rounds of `fmi2SetReal(input)`, `fmi2GetReal(output)`, `fmi2DoStep` on an in-process
/// instance of `M` (through the export layer's C-ABI functions, the code the shared library
/// exports) and returns the number of heap allocations they made. Also checks that the counter
/// sees an instantiation, so a zero cannot come from a counter that is not installed.
pub fn hot_path_allocations<M: fmi_export::Model>(
    input: &str,
    output: &str,
) -> Result<usize, String> {
    use fmi_export::ffi;
    use fmi2_abi::*;
    use std::ffi::CString;
    use std::ptr;

    let vr = |name: &str| {
        M::declaration()
            .variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| [v.value_reference])
            .ok_or_else(|| format!("no variable {name}"))
    };
    let (input, output) = (vr(input)?, vr(output)?);
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let name = CString::new("hot").map_err(|e| e.to_string())?;
    let guid = CString::new(fmi_export::describe::guid::<M>()).map_err(|e| e.to_string())?;
    let instantiate = || {
        // SAFETY: live NUL-terminated strings and a callback struct valid for the call.
        unsafe {
            ffi::instantiate::<M>(
                name.as_ptr(),
                fmi2Type::CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &callbacks,
                0,
                0,
            )
        }
    };
    let mut c = ptr::null_mut();
    if allocations_during(|| c = instantiate()) == 0 {
        return Err("the allocation counter is not installed (#[global_allocator])".to_string());
    }
    if c.is_null() {
        return Err("fmi2Instantiate failed".to_string());
    }
    let mut statuses = Vec::with_capacity(3003);
    // SAFETY: c is the live instance created above.
    unsafe {
        statuses.push(ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0));
        statuses.push(ffi::enter_initialization_mode::<M>(c));
        statuses.push(ffi::exit_initialization_mode::<M>(c));
    }
    let h = 1e-3;
    let mut value = [0.0];
    let count = allocations_during(|| {
        for k in 0..1000 {
            let u = [0.3 + 1e-4 * k as f64];
            // SAFETY: one value reference and one value behind each pointer; c is live.
            statuses.push(unsafe { ffi::set_real::<M>(c, input.as_ptr(), 1, u.as_ptr()) });
            // SAFETY: as above, with a writable value.
            statuses.push(unsafe { ffi::get_real::<M>(c, output.as_ptr(), 1, value.as_mut_ptr()) });
            // SAFETY: c is live.
            statuses.push(unsafe { ffi::do_step::<M>(c, k as f64 * h, h, 1) });
        }
    });
    // SAFETY: c is the live instance created above, freed once.
    unsafe { ffi::free_instance::<M>(c) };
    if let Some(bad) = statuses.iter().find(|s| **s != fmi2Status::OK) {
        return Err(format!("a hot-path call returned {}", bad.name()));
    }
    Ok(count)
}
