//! The export layer through its generic C-ABI functions, in process, on the test model: the state
//! machine, every misuse (an `fmi2Error`, the data intact), FMU state and serialization, panics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// SAFETY (for every `unsafe` block in this file): the calls pass pointers to live locals with the
// announced lengths, or deliberately NULL/foreign pointers that the export layer must refuse
// without dereferencing (foreign pointers point at readable zeroed memory).
#![allow(clippy::undocumented_unsafe_blocks)]

mod common;

use std::ffi::CString;
use std::ptr;

use common::*;
use fmi_export::fmi2::ffi;
use fmi2_abi::*;

type M = Lag;

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    }
}

fn instantiate_with(
    guid: &str,
    kind: fmi2Type,
    functions: *const fmi2CallbackFunctions,
) -> fmi2Component {
    let name = CString::new("lag").unwrap();
    let guid = CString::new(guid).unwrap();
    unsafe {
        ffi::instantiate::<M>(
            name.as_ptr(),
            kind,
            guid.as_ptr(),
            ptr::null(),
            functions,
            0,
            0,
        )
    }
}

fn instantiate() -> fmi2Component {
    let cb = callbacks();
    let c = instantiate_with(
        &fmi_export::fmi2::describe::guid::<M>(),
        fmi2Type::CoSimulation,
        &cb,
    );
    assert!(!c.is_null());
    c
}

fn initialized(stop: Option<f64>) -> fmi2Component {
    let c = instantiate();
    let (defined, stop) = stop.map_or((0, 0.0), |s| (1, s));
    assert_eq!(
        unsafe { ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, defined, stop) },
        fmi2Status::OK
    );
    assert_eq!(
        unsafe { ffi::enter_initialization_mode::<M>(c) },
        fmi2Status::OK
    );
    assert_eq!(
        unsafe { ffi::exit_initialization_mode::<M>(c) },
        fmi2Status::OK
    );
    c
}

fn get(c: fmi2Component, vr: u32) -> f64 {
    let mut v = f64::NAN;
    assert_eq!(
        unsafe { ffi::get_real::<M>(c, &vr, 1, &mut v) },
        fmi2Status::OK
    );
    v
}

fn set(c: fmi2Component, vr: u32, v: f64) -> fmi2Status {
    unsafe { ffi::set_real::<M>(c, &vr, 1, &v) }
}

fn free(c: fmi2Component) {
    unsafe { ffi::free_instance::<M>(c) }
}

#[test]
fn instantiate_refuses_bad_arguments() {
    let cb = callbacks();
    let guid = fmi_export::fmi2::describe::guid::<M>();
    assert!(instantiate_with("{wrong}", fmi2Type::CoSimulation, &cb).is_null());
    assert!(instantiate_with(&guid, fmi2Type::ModelExchange, &cb).is_null());
    assert!(instantiate_with(&guid, fmi2Type(7), &cb).is_null());
    assert!(instantiate_with(&guid, fmi2Type::CoSimulation, ptr::null()).is_null());
    let guid_c = CString::new(guid).unwrap();
    let c = unsafe {
        ffi::instantiate::<M>(
            ptr::null(),
            fmi2Type::CoSimulation,
            guid_c.as_ptr(),
            ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn a_full_run_follows_the_state_machine() {
    let c = initialized(Some(1.0));
    assert_eq!(set(c, VR_U, 1.0), fmi2Status::OK);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(unsafe { ffi::do_step::<M>(c, t, 0.1, 1) }, fmi2Status::OK);
        t += 0.1;
    }
    let expected = 2.0 * (1.0 - (-1.0f64 / 0.5).exp());
    assert!((get(c, VR_Y) - expected).abs() < 1e-12);
    // Direct feedthrough: y_plus_u follows a new input without a step.
    assert_eq!(set(c, VR_U, 3.0), fmi2Status::OK);
    assert!((get(c, VR_Y2) - (get(c, VR_Y) + 3.0)).abs() < 1e-15);
    assert_eq!(unsafe { ffi::terminate::<M>(c) }, fmi2Status::OK);
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
    free(c);
}

#[test]
fn start_values_of_exact_outputs_set_the_initial_state() {
    let c = instantiate();
    assert_eq!(set(c, VR_Y, 0.75), fmi2Status::OK);
    assert_eq!(
        unsafe { ffi::enter_initialization_mode::<M>(c) },
        fmi2Status::OK
    );
    assert_eq!(
        unsafe { ffi::exit_initialization_mode::<M>(c) },
        fmi2Status::OK
    );
    assert_eq!(get(c, VR_Y), 0.75);
    // ...but not after initialization.
    assert_eq!(set(c, VR_Y, 0.5), fmi2Status::Error);
    free(c);
}

/// Each misuse returns fmi2Error, leaves the values as they were, and Reset revives the instance.
#[test]
fn misuse_is_an_error_and_the_instance_survives() {
    type Misuse = fn(fmi2Component) -> fmi2Status;
    let misuses: [(&str, Misuse); 16] = [
        ("doStep before initialization", |c| {
            assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
            unsafe { ffi::do_step::<M>(c, 0.0, 0.1, 1) }
        }),
        ("wrong communication point", |c| unsafe {
            ffi::do_step::<M>(c, 0.5, 0.1, 1)
        }),
        ("zero step", |c| unsafe {
            ffi::do_step::<M>(c, 0.0, 0.0, 1)
        }),
        ("negative step", |c| unsafe {
            ffi::do_step::<M>(c, 0.0, -0.1, 1)
        }),
        ("NaN step", |c| unsafe {
            ffi::do_step::<M>(c, 0.0, f64::NAN, 1)
        }),
        ("step past the stop time", |c| unsafe {
            ffi::do_step::<M>(c, 0.0, 2.0, 1)
        }),
        ("unknown value reference", |c| set(c, 99, 1.0)),
        ("NaN input", |c| set(c, VR_U, f64::NAN)),
        ("infinite input", |c| set(c, VR_U, f64::INFINITY)),
        ("set a calculated output", |c| set(c, VR_Y2, 1.0)),
        ("set a fixed parameter after initialization", |c| {
            set(c, VR_TAU, 1.0)
        }),
        ("out of range", |c| set(c, VR_K, 11.0)),
        ("null vr array", |c| unsafe {
            ffi::set_real::<M>(c, ptr::null(), 1, &1.0)
        }),
        ("null value array", |c| {
            let vr = VR_Y;
            unsafe { ffi::get_real::<M>(c, &vr, 1, ptr::null_mut()) }
        }),
        ("enumeration value not an item", |c| {
            assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
            unsafe { ffi::set_integer::<M>(c, &VR_MODE, 1, &5) }
        }),
        ("CancelStep without a step in progress", |c| unsafe {
            ffi::cancel_step::<M>(c)
        }),
    ];
    for (what, misuse) in misuses {
        let c = initialized(Some(1.0));
        assert_eq!(set(c, VR_U, 1.0), fmi2Status::OK);
        assert_eq!(unsafe { ffi::do_step::<M>(c, 0.0, 0.1, 1) }, fmi2Status::OK);
        let y_before = get(c, VR_Y);
        assert_eq!(misuse(c), fmi2Status::Error, "{what}");
        // Data intact (getters are allowed in the error state; a reset changes y legitimately).
        let mut y = f64::NAN;
        let vr = VR_Y;
        if unsafe { ffi::get_real::<M>(c, &vr, 1, &mut y) } == fmi2Status::OK && y != 0.0 {
            assert_eq!(y, y_before, "{what}: data changed");
        }
        // Reset brings the instance back, and it runs again.
        assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK, "{what}");
        assert_eq!(
            unsafe { ffi::enter_initialization_mode::<M>(c) },
            fmi2Status::OK,
            "{what}"
        );
        assert_eq!(
            unsafe { ffi::exit_initialization_mode::<M>(c) },
            fmi2Status::OK,
            "{what}"
        );
        assert_eq!(
            unsafe { ffi::do_step::<M>(c, 0.0, 0.1, 1) },
            fmi2Status::OK,
            "{what}"
        );
        free(c);
    }
}

#[test]
fn a_batch_with_one_bad_entry_writes_nothing() {
    let c = initialized(None);
    let vrs = [VR_U, 99];
    let values = [5.0, 1.0];
    assert_eq!(
        unsafe { ffi::set_real::<M>(c, vrs.as_ptr(), 2, values.as_ptr()) },
        fmi2Status::Error
    );
    assert_eq!(get(c, VR_U), 0.0);
    free(c);
}

#[test]
fn invalid_tunable_change_is_rolled_back() {
    let c = instantiate();
    assert_eq!(set(c, VR_TAU, -1.0), fmi2Status::OK); // allowed to set...
    assert_eq!(
        unsafe { ffi::enter_initialization_mode::<M>(c) },
        fmi2Status::OK
    );
    assert_eq!(
        unsafe { ffi::exit_initialization_mode::<M>(c) },
        fmi2Status::Error
    ); // ...rejected here
    free(c);
    let c = initialized(None);
    assert_eq!(set(c, VR_K, 4.0), fmi2Status::OK); // tunable during the run
    assert_eq!(get(c, VR_K), 4.0);
    // validate() refuses k = 0: the whole batch (with the input) is rolled back.
    let vrs = [VR_U, VR_K];
    let values = [7.0, 0.0];
    assert_eq!(
        unsafe { ffi::set_real::<M>(c, vrs.as_ptr(), 2, values.as_ptr()) },
        fmi2Status::Error
    );
    assert_eq!(get(c, VR_K), 4.0);
    assert_eq!(get(c, VR_U), 0.0);
    free(c);
}

#[test]
fn null_and_foreign_instances_are_refused() {
    assert_eq!(
        unsafe { ffi::do_step::<M>(ptr::null_mut(), 0.0, 0.1, 1) },
        fmi2Status::Error
    );
    let mut not_an_instance = [0u64; 16];
    let fake = not_an_instance.as_mut_ptr() as fmi2Component;
    assert_eq!(
        unsafe { ffi::do_step::<M>(fake, 0.0, 0.1, 1) },
        fmi2Status::Error
    );
    unsafe { ffi::free_instance::<M>(ptr::null_mut()) };
}

#[test]
fn a_panic_becomes_fatal_and_never_unwinds_into_the_host() {
    let c = initialized(None);
    assert_eq!(set(c, VR_U, 666.0), fmi2Status::OK);
    assert_eq!(
        unsafe { ffi::do_step::<M>(c, 0.0, 0.1, 1) },
        fmi2Status::Fatal
    );
    // Fatal is final: everything but FreeInstance answers fmi2Fatal.
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::Fatal);
    free(c);
}

#[test]
fn fmu_state_gives_bit_identical_continuations() {
    let c = initialized(None);
    assert_eq!(set(c, VR_U, 1.0), fmi2Status::OK);
    for k in 0..3 {
        assert_eq!(
            unsafe { ffi::do_step::<M>(c, k as f64 * 0.1, 0.1, 0) },
            fmi2Status::OK
        );
    }
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { ffi::get_fmu_state::<M>(c, &mut state) },
        fmi2Status::OK
    );
    let run = |c| {
        let mut ys = Vec::new();
        for k in 3..8 {
            assert_eq!(
                unsafe { ffi::do_step::<M>(c, k as f64 * 0.1, 0.1, 0) },
                fmi2Status::OK
            );
            ys.push(get(c, VR_Y).to_bits());
        }
        ys
    };
    let first = run(c);
    assert_eq!(unsafe { ffi::set_fmu_state::<M>(c, state) }, fmi2Status::OK);
    assert_eq!(run(c), first);

    // Serialize, deserialize into a new state, restore, continue: same bits.
    let mut size = 0usize;
    assert_eq!(
        unsafe { ffi::serialized_fmu_state_size::<M>(c, state, &mut size) },
        fmi2Status::OK
    );
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(
        unsafe { ffi::serialize_fmu_state::<M>(c, state, bytes.as_mut_ptr(), size) },
        fmi2Status::OK
    );
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { ffi::deserialize_fmu_state::<M>(c, bytes.as_ptr(), size, &mut restored) },
        fmi2Status::OK
    );
    assert_eq!(
        unsafe { ffi::set_fmu_state::<M>(c, restored) },
        fmi2Status::OK
    );
    assert_eq!(run(c), first);

    // A wrong size, a flipped byte, a truncated buffer: errors, nothing restored.
    assert_eq!(
        unsafe { ffi::serialize_fmu_state::<M>(c, state, bytes.as_mut_ptr(), size - 1) },
        fmi2Status::Error
    );
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
    let mut corrupt = bytes.clone();
    corrupt[size / 2] ^= 0x40;
    let mut other: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { ffi::deserialize_fmu_state::<M>(c, corrupt.as_ptr(), size, &mut other) },
        fmi2Status::Error
    );
    assert!(other.is_null());
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
    assert_eq!(
        unsafe { ffi::deserialize_fmu_state::<M>(c, bytes.as_ptr(), size - 9, &mut other) },
        fmi2Status::Error
    );
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
    // A pointer that is not one of ours.
    let mut bogus = [0u8; 64];
    assert_eq!(
        unsafe { ffi::set_fmu_state::<M>(c, bogus.as_mut_ptr() as fmi2FMUstate) },
        fmi2Status::Error
    );
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);

    assert_eq!(
        unsafe { ffi::free_fmu_state::<M>(c, &mut state) },
        fmi2Status::OK
    );
    assert!(state.is_null());
    assert_eq!(
        unsafe { ffi::free_fmu_state::<M>(c, &mut restored) },
        fmi2Status::OK
    );
    free(c);
}

#[test]
fn optional_functions_answer_error_and_status_getters_discard() {
    let c = initialized(None);
    assert_eq!(
        unsafe {
            ffi::get_directional_derivative::<M>(
                c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        },
        fmi2Status::Error
    );
    assert_eq!(unsafe { ffi::reset::<M>(c) }, fmi2Status::OK);
    assert_eq!(
        unsafe { ffi::set_real_input_derivatives::<M>(c) },
        fmi2Status::Error
    );
    free(c);
    let c = initialized(None);
    assert_eq!(
        unsafe { ffi::get_real_output_derivatives::<M>(c) },
        fmi2Status::Error
    );
    free(c);
    let c = initialized(None);
    assert_eq!(
        unsafe { ffi::do_step::<M>(c, 0.0, 0.25, 1) },
        fmi2Status::OK
    );
    let mut t = 0.0;
    assert_eq!(
        unsafe { ffi::get_real_status::<M>(c, fmi2StatusKind::LastSuccessfulTime, &mut t) },
        fmi2Status::OK
    );
    assert_eq!(t, 0.25);
    let mut s = fmi2Status::OK;
    assert_eq!(
        unsafe { ffi::get_status::<M>(c, fmi2StatusKind::DoStepStatus, &mut s) },
        fmi2Status::Discard
    );
    let mut b = fmi2True;
    assert_eq!(
        unsafe { ffi::get_boolean_status::<M>(c, fmi2StatusKind::Terminated, &mut b) },
        fmi2Status::OK
    );
    assert_eq!(b, fmi2False);
    // Discard does not break the instance.
    assert_eq!(
        unsafe { ffi::do_step::<M>(c, 0.25, 0.25, 1) },
        fmi2Status::OK
    );
    free(c);
}

#[test]
fn variable_step_sizes_and_debug_logging() {
    let c = initialized(None);
    let mut t = 0.0;
    for h in [0.01, 0.2, 0.003, 0.5] {
        assert_eq!(unsafe { ffi::do_step::<M>(c, t, h, 1) }, fmi2Status::OK);
        t += h;
    }
    let all = CString::new("logAll").unwrap();
    let cats = [all.as_ptr()];
    assert_eq!(
        unsafe { ffi::set_debug_logging::<M>(c, 1, 1, cats.as_ptr()) },
        fmi2Status::OK
    );
    let bad = CString::new("logNonsense").unwrap();
    let cats = [bad.as_ptr()];
    assert_eq!(
        unsafe { ffi::set_debug_logging::<M>(c, 1, 1, cats.as_ptr()) },
        fmi2Status::Error
    );
    free(c);
}

#[test]
fn instances_are_independent_across_threads() {
    let handles: Vec<_> = [1.0, 3.0]
        .into_iter()
        .map(|k| {
            std::thread::spawn(move || {
                let c = initialized(None) as usize;
                let c = c as fmi2Component;
                assert_eq!(set(c, VR_K, k), fmi2Status::OK);
                assert_eq!(set(c, VR_U, 1.0), fmi2Status::OK);
                let mut t = 0.0;
                for _ in 0..100 {
                    assert_eq!(unsafe { ffi::do_step::<M>(c, t, 0.01, 1) }, fmi2Status::OK);
                    t += 0.01;
                }
                let y = get(c, VR_Y);
                free(c);
                y
            })
        })
        .collect();
    let ys: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    for (k, y) in [1.0, 3.0].iter().zip(ys) {
        assert!(
            (y - k * (1.0 - (-1.0f64 / 0.5).exp())).abs() < 1e-9,
            "k={k}: y={y}"
        );
    }
}

#[test]
fn the_declaration_describes_a_valid_model() {
    let md = fmi_export::fmi2::describe::model_description::<M>().unwrap();
    assert_eq!(md.model_variables.len(), 8);
    assert!(md.guid.starts_with('{'));
    // y_plus_u depends on u (index 3), the others on nothing.
    let outputs = &md.model_structure.outputs;
    assert_eq!(outputs.len(), 3);
    assert_eq!(outputs[1].dependencies.as_deref(), Some(&[3u32][..]));
    // y_plus_u (calculated) and steps are initial unknowns; y (exact) is not.
    let unknowns: Vec<u32> = md
        .model_structure
        .initial_unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    assert_eq!(unknowns, vec![5, 7]);
    let html = fmi_export::fmi2::describe::documentation_html::<M>();
    assert!(html.contains("<code>tau</code>") && html.contains("<p>lag</p>"));
}
