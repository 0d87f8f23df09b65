//! Counting heap allocations of a closure, to check that the hot path (`fmi2DoStep`,
//! `fmi2GetReal`, `fmi2SetReal`) allocates nothing.
//!
//! A test binary installs the allocator with
//! `#[global_allocator] static A: CountingAllocator = CountingAllocator;` and then calls
//! [`allocations_during`] (or [`largest_allocation_during`]). Only allocations of the calling
//! thread are counted, so the test harness's other threads cannot disturb the count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
    /// Bytes allocated minus bytes freed while counting.
    static LIVE: Cell<isize> = const { Cell::new(0) };
}

/// The system allocator, counting allocations of threads that asked for it.
pub struct CountingAllocator;

fn note_allocation(size: usize) {
    // `try_with`: during thread teardown the thread-locals may be gone; then nothing is counted.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            let _ = LARGEST.try_with(|largest| largest.set(largest.get().max(size)));
        }
    });
}

/// `bytes` more (or, negative, fewer) live on this thread.
fn note_live(bytes: isize) {
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = LIVE.try_with(|live| live.set(live.get() + bytes));
        }
    });
}

// SAFETY: every method forwards to the system allocator with the caller's arguments unchanged;
// the bookkeeping touches only const-initialized thread-locals, which never allocate.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation(layout.size());
        note_live(layout.size() as isize);
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation(layout.size());
        note_live(layout.size() as isize);
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation(new_size);
        note_live(new_size as isize - layout.size() as isize);
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note_live(-(layout.size() as isize));
        // SAFETY: forwarded under the caller's GlobalAlloc contract.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// How many heap allocations `f` made on this thread (needs [`CountingAllocator`] installed).
pub fn allocations_during(f: impl FnOnce()) -> usize {
    count_during(f).0
}

/// The size in bytes of the largest heap allocation `f` made on this thread (0 for none; needs
/// [`CountingAllocator`] installed).
pub fn largest_allocation_during(f: impl FnOnce()) -> usize {
    count_during(f).1
}

/// The bytes `f` left allocated on this thread (allocated minus freed; needs
/// [`CountingAllocator`] installed).
pub fn bytes_left_by(f: impl FnOnce()) -> isize {
    count_during(f).2
}

/// The number of allocations, the largest one and the bytes left allocated. Nests: a count
/// inside another's closure adds to the outer one.
fn count_during(f: impl FnOnce()) -> (usize, usize, isize) {
    let outer = (
        COUNT.with(Cell::get),
        LARGEST.with(Cell::get),
        LIVE.with(Cell::get),
        COUNTING.with(Cell::get),
    );
    COUNT.with(|c| c.set(0));
    LARGEST.with(|largest| largest.set(0));
    LIVE.with(|live| live.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    let inner = (
        COUNT.with(Cell::get),
        LARGEST.with(Cell::get),
        LIVE.with(Cell::get),
    );
    COUNT.with(|c| c.set(outer.0 + inner.0));
    LARGEST.with(|largest| largest.set(outer.1.max(inner.1)));
    LIVE.with(|live| live.set(outer.2 + inner.2));
    COUNTING.with(|on| on.set(outer.3));
    inner
}

/// Issue 15: the FISC's first instantiation allocated its declaration (two blocks, 4,130 and
/// 18,531 bytes with their contents) and never freed them, so every `dlclose` leaked them.
/// Returns the heap bytes that `M::declaration()` allocates and those that the first
/// instantiation of `M` in this process, a few calls and `fmi2FreeInstance` leave allocated:
/// both must be 0 (run it before anything else in the process touches `M`).
pub fn first_instance_leaves<M: fmi_export::Model>(
    input: &str,
    output: &str,
) -> Result<[isize; 2], String> {
    use fmi_export::fmi2::ffi;
    use fmi2_abi::*;

    let declaration = bytes_left_by(|| {
        std::hint::black_box(M::declaration());
    });
    let (input, output) = (value_reference::<M>(input)?, value_reference::<M>(output)?);
    let mut outcome = Ok(());
    let instance = bytes_left_by(|| {
        outcome = initialized_instance::<M>().and_then(|c| {
            let mut value = [0.0];
            // SAFETY: one value reference and one value behind each pointer; c is live, and
            // freed once at the end.
            let statuses = unsafe {
                [
                    ffi::set_real::<M>(c, input.as_ptr(), 1, [0.3].as_ptr()),
                    ffi::get_real::<M>(c, output.as_ptr(), 1, value.as_mut_ptr()),
                    ffi::do_step::<M>(c, 0.0, 1e-3, 1),
                ]
            };
            // SAFETY: as above.
            unsafe { ffi::free_instance::<M>(c) };
            match statuses.iter().find(|s| **s != fmi2Status::OK) {
                Some(bad) => Err(format!("a call returned {}", bad.name())),
                None => Ok(()),
            }
        });
    });
    outcome?;
    Ok([declaration, instance])
}

/// An in-process instance of `M` through the export layer's `fmi2Instantiate`, initialized at
/// t = 0; checks that the counter sees the instantiation, so that a zero cannot come from a
/// counter that is not installed.
fn initialized_instance<M: fmi_export::Model>() -> Result<fmi2_abi::fmi2Component, String> {
    initialized_instance_of::<M>(fmi2_abi::fmi2Type::CoSimulation)
}

/// [`initialized_instance`] of either interface (Model Exchange ends in event mode).
fn initialized_instance_of<M: fmi_export::Model>(
    fmu_type: fmi2_abi::fmi2Type,
) -> Result<fmi2_abi::fmi2Component, String> {
    use fmi_export::fmi2::ffi;
    use fmi2_abi::*;
    use std::ffi::CString;
    use std::ptr;

    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let name = CString::new("hot").map_err(|e| e.to_string())?;
    let guid = CString::new(fmi_export::fmi2::describe::guid::<M>()).map_err(|e| e.to_string())?;
    let mut c = ptr::null_mut();
    let instantiate = || {
        // SAFETY: live NUL-terminated strings and a callback struct valid for the call.
        c = unsafe {
            ffi::instantiate::<M>(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                ptr::null(),
                &callbacks,
                0,
                0,
            )
        }
    };
    if allocations_during(instantiate) == 0 {
        return Err("the allocation counter is not installed (#[global_allocator])".to_string());
    }
    if c.is_null() {
        return Err("fmi2Instantiate failed".to_string());
    }
    // SAFETY: c is the live instance created above.
    let statuses = unsafe {
        [
            ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0),
            ffi::enter_initialization_mode::<M>(c),
            ffi::exit_initialization_mode::<M>(c),
        ]
    };
    if let Some(bad) = statuses.iter().find(|s| **s != fmi2Status::OK) {
        // SAFETY: c is live and freed once.
        unsafe { ffi::free_instance::<M>(c) };
        return Err(format!("initialization returned {}", bad.name()));
    }
    Ok(c)
}

/// The value reference of variable `name` of `M`.
fn value_reference<M: fmi_export::Model>(name: &str) -> Result<[u32; 1], String> {
    M::declaration()
        .variables
        .iter()
        .find(|v| v.name == name)
        .map(|v| [v.value_reference])
        .ok_or_else(|| format!("no variable {name}"))
}

/// Runs 1000 rounds of `fmi2SetReal(input)`, `fmi2GetReal(output)`, `fmi2DoStep` on an in-process
/// instance of `M` (through the export layer's C-ABI functions, the code the shared library
/// exports) and returns the number of heap allocations they made.
pub fn hot_path_allocations<M: fmi_export::Model>(
    input: &str,
    output: &str,
) -> Result<usize, String> {
    use fmi_export::fmi2::ffi;
    use fmi2_abi::*;

    let (input, output) = (value_reference::<M>(input)?, value_reference::<M>(output)?);
    let c = initialized_instance::<M>()?;
    let mut statuses = Vec::with_capacity(3000);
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

/// The FMI 3.0 twin of [`hot_path_allocations`]: 1000 rounds of `fmi3SetFloat64(input)`,
/// `fmi3GetFloat64(output)`, `fmi3DoStep` through the FMI 3.0 front's C-ABI functions; returns
/// the number of heap allocations they made.
pub fn fmi3_hot_path_allocations<M: fmi_export::Model>(
    input: &str,
    output: &str,
) -> Result<usize, String> {
    use fmi_export::fmi3::{describe, ffi, value_references};
    use fmi3_abi::*;
    use std::ptr;

    let vr = |name: &str| {
        M::declaration()
            .variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| [value_references::of_index::<M>(i)])
            .ok_or_else(|| format!("no variable {name}"))
    };
    let (input, output) = (vr(input)?, vr(output)?);
    let name = std::ffi::CString::new("fmi3 hot path").map_err(|e| e.to_string())?;
    let token =
        std::ffi::CString::new(describe::instantiation_token::<M>()).map_err(|e| e.to_string())?;
    let mut c = ptr::null_mut();
    let instantiate = || {
        // SAFETY: live NUL-terminated strings; no intermediate variables, no logger.
        c = unsafe {
            ffi::instantiate_co_simulation::<M>(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                fmi3False,
                fmi3False,
                fmi3False,
                fmi3False,
                ptr::null(),
                0,
                ptr::null_mut(),
                None,
                None,
            )
        }
    };
    if allocations_during(instantiate) == 0 {
        return Err("the allocation counter is not installed (#[global_allocator])".to_string());
    }
    if c.is_null() {
        return Err("fmi3InstantiateCoSimulation failed".to_string());
    }
    // SAFETY: c is the live instance created above.
    let statuses = unsafe {
        [
            ffi::enter_initialization_mode::<M>(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            ffi::simple::<M>(c, fmi_export::fmi3::calls::Call::ExitInitializationMode),
        ]
    };
    if let Some(bad) = statuses.iter().find(|s| **s != fmi3Status::OK) {
        // SAFETY: c is live and freed once.
        unsafe { ffi::free_instance::<M>(c) };
        return Err(format!("initialization returned {}", bad.name()));
    }
    let mut statuses = Vec::with_capacity(3000);
    let h = 1e-3;
    let mut value = [0.0];
    let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    let count = allocations_during(|| {
        for k in 0..1000 {
            let u = [0.3 + 1e-4 * k as f64];
            // SAFETY: one value reference and one value behind each pointer; c is live.
            statuses.push(unsafe { ffi::set_float64::<M>(c, input.as_ptr(), 1, u.as_ptr(), 1) });
            // SAFETY: as above, with a writable value.
            statuses.push(unsafe {
                ffi::get_float64::<M>(c, output.as_ptr(), 1, value.as_mut_ptr(), 1)
            });
            // SAFETY: c is live; four writable out-values.
            statuses.push(unsafe {
                ffi::do_step::<M>(
                    c,
                    k as f64 * h,
                    h,
                    fmi3True,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            });
        }
    });
    // SAFETY: c is the live instance created above, freed once.
    unsafe { ffi::free_instance::<M>(c) };
    if let Some(bad) = statuses.iter().find(|s| **s != fmi3Status::OK) {
        return Err(format!("an FMI 3.0 hot-path call returned {}", bad.name()));
    }
    Ok(count)
}

/// Runs 1000 right-hand-side evaluations of a Model Exchange solver on an in-process instance of
/// `M` in continuous-time mode (`fmi2SetTime`, `fmi2SetContinuousStates`, `fmi2SetReal(input)`,
/// `fmi2GetReal(output)`, `fmi2GetDerivatives`, `fmi2CompletedIntegratorStep`) and returns the
/// number of heap allocations they made.
pub fn model_exchange_hot_path_allocations<M: fmi_export::Model>(
    input: &str,
    output: &str,
) -> Result<usize, String> {
    use fmi_export::fmi2::ffi;
    use fmi2_abi::*;

    let (input, output) = (value_reference::<M>(input)?, value_reference::<M>(output)?);
    let c = initialized_instance_of::<M>(fmi2Type::ModelExchange)?;
    let nx = M::declaration().state_count();
    let mut info = fmi2EventInfo::default();
    // SAFETY: c is live; `info` is writable.
    let entered = unsafe {
        [
            ffi::new_discrete_states::<M>(c, &mut info),
            ffi::enter_continuous_time_mode::<M>(c),
        ]
    };
    let mut x = vec![0.0; nx];
    let mut dx = vec![0.0; nx];
    // SAFETY: x has nx writable values; c is live.
    let got = unsafe { ffi::get_continuous_states::<M>(c, x.as_mut_ptr(), nx) };
    // Room for every status, so that recording them allocates nothing during the count.
    let mut statuses = Vec::with_capacity(entered.len() + 1 + 6 * 1000);
    statuses.extend(entered);
    statuses.push(got);
    let mut value = [0.0];
    let (mut event, mut terminate) = (fmi2False, fmi2False);
    let count = allocations_during(|| {
        for k in 0..1000 {
            let t = 1e-4 * k as f64;
            let u = [0.3 + 1e-4 * k as f64];
            // SAFETY: scalar argument; c is live.
            statuses.push(unsafe { ffi::set_time::<M>(c, t) });
            // SAFETY: x holds nx values; c is live.
            statuses.push(unsafe { ffi::set_continuous_states::<M>(c, x.as_ptr(), nx) });
            // SAFETY: one value reference and one value behind each pointer; c is live.
            statuses.push(unsafe { ffi::set_real::<M>(c, input.as_ptr(), 1, u.as_ptr()) });
            // SAFETY: as above, with a writable value.
            statuses.push(unsafe { ffi::get_real::<M>(c, output.as_ptr(), 1, value.as_mut_ptr()) });
            // SAFETY: dx has nx writable values; c is live.
            statuses.push(unsafe { ffi::get_derivatives::<M>(c, dx.as_mut_ptr(), nx) });
            // SAFETY: both out-pointers are writable locals; c is live.
            statuses.push(unsafe {
                ffi::completed_integrator_step::<M>(c, fmi2True, &mut event, &mut terminate)
            });
            for (state, rate) in x.iter_mut().zip(&dx) {
                *state += 1e-4 * rate;
            }
        }
    });
    // SAFETY: c is the live instance created above, freed once.
    unsafe { ffi::free_instance::<M>(c) };
    if let Some(bad) = statuses.iter().find(|s| **s != fmi2Status::OK) {
        return Err(format!(
            "a Model Exchange hot-path call returned {}",
            bad.name()
        ));
    }
    Ok(count)
}

/// Calls every function with a size argument on an in-process instance of `M` with that size
/// at 2^40 (one-element buffers behind the pointers) and `fmi2Reset` after each; returns the
/// largest heap allocation they made, in bytes. Each call must answer `fmi2Error`.
pub fn oversized_argument_allocation<M: fmi_export::Model>(
    real_variable: &str,
) -> Result<usize, String> {
    use fmi_export::fmi2::ffi;
    use fmi2_abi::*;
    use std::ffi::CString;
    use std::ptr;

    const HUGE: usize = 1 << 40;
    let vr = value_reference::<M>(real_variable)?;
    let category = CString::new("logAll").map_err(|e| e.to_string())?;
    let categories = [category.as_ptr()];
    let c = initialized_instance::<M>()?;
    let mut statuses = Vec::with_capacity(32);
    let mut refusals = Vec::with_capacity(16);
    let (mut real, mut integer, mut boolean) = ([0.0], [0], [fmi2False]);
    let mut string: [fmi2String; 1] = [ptr::null()];
    let bytes = [0 as fmi2Byte; 16];
    let mut state: fmi2FMUstate = ptr::null_mut();
    // Each refused call is made in initialization mode, where getters and setters are allowed:
    // the size, nothing else, is what is refused.
    let ready = |statuses: &mut Vec<fmi2Status>| {
        // SAFETY: c is live.
        unsafe {
            statuses.push(ffi::reset::<M>(c));
            statuses.push(ffi::enter_initialization_mode::<M>(c));
        }
    };
    let largest = largest_allocation_during(|| {
        // SAFETY: c is live; every pointer is to a live local of one element (16 bytes for the
        // serialized state), and the export layer must refuse each size before reading.
        unsafe {
            ready(&mut statuses);
            refusals.push(ffi::set_debug_logging::<M>(c, 1, HUGE, categories.as_ptr()));
            ready(&mut statuses);
            refusals.push(ffi::get_real::<M>(c, vr.as_ptr(), HUGE, real.as_mut_ptr()));
            ready(&mut statuses);
            refusals.push(ffi::set_real::<M>(c, vr.as_ptr(), HUGE, real.as_ptr()));
            ready(&mut statuses);
            refusals.push(ffi::get_integer::<M>(
                c,
                vr.as_ptr(),
                HUGE,
                integer.as_mut_ptr(),
            ));
            ready(&mut statuses);
            refusals.push(ffi::set_integer::<M>(
                c,
                vr.as_ptr(),
                HUGE,
                integer.as_ptr(),
            ));
            ready(&mut statuses);
            refusals.push(ffi::get_boolean::<M>(
                c,
                vr.as_ptr(),
                HUGE,
                boolean.as_mut_ptr(),
            ));
            ready(&mut statuses);
            refusals.push(ffi::set_boolean::<M>(
                c,
                vr.as_ptr(),
                HUGE,
                boolean.as_ptr(),
            ));
            ready(&mut statuses);
            refusals.push(ffi::get_string::<M>(
                c,
                vr.as_ptr(),
                HUGE,
                string.as_mut_ptr(),
            ));
            ready(&mut statuses);
            refusals.push(ffi::set_string::<M>(c, vr.as_ptr(), HUGE, string.as_ptr()));
            ready(&mut statuses);
            refusals.push(ffi::deserialize_fmu_state::<M>(
                c,
                bytes.as_ptr(),
                HUGE,
                &mut state,
            ));
            ready(&mut statuses);
        }
    });
    // SAFETY: c is the live instance created above, freed once.
    unsafe { ffi::free_instance::<M>(c) };
    if let Some(bad) = statuses.iter().find(|s| **s != fmi2Status::OK) {
        return Err(format!(
            "fmi2Reset or fmi2EnterInitializationMode after a refusal returned {}",
            bad.name()
        ));
    }
    if let Some(bad) = refusals.iter().find(|s| **s != fmi2Status::Error) {
        return Err(format!(
            "a size of 2^40 was answered {}, not fmi2Error",
            bad.name()
        ));
    }
    if !state.is_null() {
        return Err("fmi2DeSerializeFMUstate with a size of 2^40 made a state".to_string());
    }
    Ok(largest)
}
