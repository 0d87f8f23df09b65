//! The FMI 3.0 front on the test model (`common::Lag`: a Real input and outputs, a tunable and a
//! fixed parameter, an Integer, an Enumeration and a Boolean), in process through the C
//! functions `export_fmi3!` exports: the model description passes the FMI 3.0 check with unique
//! value references, the Int32 / Int64 (Enumeration) / Boolean calls reach the FMI 2.0 variables
//! through the translated value references and refuse the other types' ones, and a panic becomes
//! `fmi3Fatal` without unwinding into the host.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// Every unsafe block calls the front's C functions with live instances and valid pointers.
#![allow(clippy::undocumented_unsafe_blocks)]

mod common;

use std::collections::HashSet;
use std::ffi::CString;
use std::ptr;

use common::*;
use fmi_export::fmi3::calls::Call;
use fmi_export::fmi3::{describe, ffi};
use fmi3_abi::*;

type M = Lag;

fn instantiate() -> fmi3Instance {
    let token = CString::new(describe::instantiation_token::<M>()).unwrap();
    // SAFETY: valid strings for the call; no logger, no intermediate variables.
    unsafe {
        ffi::instantiate_co_simulation::<M>(
            c"lag".as_ptr(),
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
}

fn initialize(c: fmi3Instance) {
    unsafe {
        assert_eq!(
            ffi::enter_initialization_mode::<M>(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Status::OK
        );
        assert_eq!(
            ffi::simple::<M>(c, Call::ExitInitializationMode),
            fmi3Status::OK
        );
    }
}

fn vr(name: &str) -> u32 {
    describe::model_description::<M>()
        .unwrap()
        .variable_by_name(name)
        .unwrap()
        .value_reference
}

fn step(c: fmi3Instance, t: f64, h: f64) -> fmi3Status {
    let (mut a, mut b, mut d, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe { ffi::do_step::<M>(c, t, h, fmi3True, &mut a, &mut b, &mut d, &mut last) }
}

#[test]
fn the_model_description_is_valid_and_value_references_are_unique() {
    let md = describe::model_description::<M>().unwrap();
    let problems = md.check();
    assert!(problems.is_empty(), "{problems:?}");
    let vrs: HashSet<u32> = md
        .model_variables
        .iter()
        .map(|v| v.value_reference)
        .collect();
    assert_eq!(vrs.len(), md.model_variables.len());
    // FMI 2.0 numbers each type apart: k (Real), mode (Enumeration) and frozen (Boolean) all
    // have 0 there; FMI 3.0 keeps the Real's and moves the others past `time`.
    assert_eq!(vr("k"), VR_K);
    let time = vr("time");
    assert!(vr("mode") > time && vr("steps") > time && vr("frozen") > time);
}

#[test]
fn integer_enumeration_and_boolean_calls_reach_their_variables() {
    let c = instantiate();
    assert!(!c.is_null());
    let (mode, steps, frozen) = (vr("mode"), vr("steps"), vr("frozen"));
    unsafe {
        assert_eq!(ffi::set_int64::<M>(c, &mode, 1, &2, 1), fmi3Status::OK);
        assert_eq!(
            ffi::set_boolean::<M>(c, &frozen, 1, &fmi3True, 1),
            fmi3Status::OK
        );
    }
    initialize(c);
    for k in 0..3 {
        assert_eq!(step(c, f64::from(k) * 0.1, 0.1), fmi3Status::OK);
    }
    let (mut m, mut s, mut f) = (0i64, 0i32, 0u8);
    let mut t = 0.0;
    unsafe {
        assert_eq!(ffi::get_int64::<M>(c, &mode, 1, &mut m, 1), fmi3Status::OK);
        assert_eq!(ffi::get_int32::<M>(c, &steps, 1, &mut s, 1), fmi3Status::OK);
        assert_eq!(
            ffi::get_boolean::<M>(c, &frozen, 1, &mut f, 1),
            fmi3Status::OK
        );
        assert_eq!(
            ffi::get_float64::<M>(c, &vr("time"), 1, &mut t, 1),
            fmi3Status::OK
        );
    }
    assert_eq!((m, s, f), (2, 3, fmi3True));
    assert!((t - 0.3).abs() < 1e-12, "time {t}");
    // Another type's value reference, the FMI 2.0 number, an item outside the enumeration.
    unsafe {
        assert_eq!(
            ffi::get_int32::<M>(c, &mode, 1, &mut s, 1),
            fmi3Status::Error
        );
        assert_eq!(ffi::simple::<M>(c, Call::Reset), fmi3Status::OK);
        assert_eq!(
            ffi::get_boolean::<M>(c, &VR_FROZEN, 1, &mut f, 1),
            fmi3Status::Error
        );
        assert_eq!(ffi::simple::<M>(c, Call::Reset), fmi3Status::OK);
        assert_eq!(
            ffi::set_int64::<M>(c, &mode, 1, &(1 << 40), 1),
            fmi3Status::Error
        );
        assert_eq!(ffi::simple::<M>(c, Call::Reset), fmi3Status::OK);
        assert_eq!(ffi::set_int64::<M>(c, &mode, 1, &3, 1), fmi3Status::Error);
        ffi::free_instance::<M>(c);
    }
}

#[test]
fn a_panic_becomes_fatal_and_never_unwinds_into_the_host() {
    let c = instantiate();
    initialize(c);
    unsafe {
        assert_eq!(
            ffi::set_float64::<M>(c, &VR_U, 1, &666.0, 1),
            fmi3Status::OK
        );
    }
    assert_eq!(step(c, 0.0, 0.1), fmi3Status::Fatal);
    // Fatal is final: everything but FreeInstance answers fmi3Fatal.
    unsafe {
        assert_eq!(ffi::simple::<M>(c, Call::Reset), fmi3Status::Fatal);
        ffi::free_instance::<M>(c);
    }
}

#[test]
fn an_fmi2_instance_is_not_an_fmi3_one() {
    let guid = CString::new(fmi_export::fmi2::describe::guid::<M>()).unwrap();
    let callbacks = fmi2_abi::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let c2 = unsafe {
        fmi_export::fmi2::ffi::instantiate::<M>(
            c"lag2".as_ptr(),
            fmi2_abi::fmi2Type::CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(!c2.is_null());
    unsafe {
        assert_eq!(ffi::simple::<M>(c2, Call::Reset), fmi3Status::Error);
        // FreeInstance of the other standard leaves it alone; its own frees it.
        ffi::free_instance::<M>(c2);
        assert_eq!(
            fmi_export::fmi2::ffi::reset::<M>(c2),
            fmi2_abi::fmi2Status::OK
        );
        fmi_export::fmi2::ffi::free_instance::<M>(c2);
    }
}
