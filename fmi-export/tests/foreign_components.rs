//! Components that are not a live instance of the model are refused by reading their first word
//! only: an instance of another model (of a very different size), a block that ends right
//! before an unmapped page, a misaligned pointer, NULL.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// SAFETY (for every `unsafe` block in this file): the calls pass pointers to live locals with the
// announced lengths, and as the component either a live instance or a deliberately foreign
// pointer to readable memory, which the export layer must refuse after reading its first word.
#![allow(clippy::undocumented_unsafe_blocks)]

mod common;

use std::ffi::CString;
use std::ptr;

use common::*;
use fmi_export::fmi2::ffi;
use fmi_export::*;
use fmi2_abi::*;

/// A second model whose instance block is far larger than `Lag`'s: a tag kept at the end of
/// `Wide`'s block would lie past the end of a `Lag` block.
#[derive(Clone)]
struct Wide {
    values: [f64; 256],
}

static WIDE_VARIABLES: [Variable<Wide>; 1] = [Variable {
    name: "w",
    value_reference: 0,
    description: "one of many values",
    causality: Causality::Output,
    variability: Variability::Continuous,
    initial: Some(Initial::Exact),
    value: Value::Real {
        unit: None,
        min: None,
        max: None,
        get: |m| m.values[0],
        set: Some(|m, v| m.values[0] = v),
    },
    depends_on: &[],
}];

static WIDE: FmuDeclaration<Wide> = FmuDeclaration {
    model_name: "Wide",
    model_identifier: "Wide",
    description: "a model with a large instance block",
    author: "tests",
    version: "1",
    license: "MIT",
    variables: &WIDE_VARIABLES,
    units: &[],
    enumerations: &[],
    default_experiment: DefaultExperimentDeclaration {
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.1,
        tolerance: None,
    },
    documentation_html: "<p>wide</p>",
    model_exchange: None,
    provides_directional_derivative: false,
};

impl Model for Wide {
    fn declaration() -> &'static FmuDeclaration<Self> {
        &WIDE
    }
    fn new() -> Self {
        Wide {
            values: [0.25; 256],
        }
    }
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }
    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _time: f64, step: f64) -> Result<(), String> {
        self.values[0] += step;
        Ok(())
    }
    fn save_internal_state(&self, out: &mut StateWriter) {
        out.f64s(&self.values);
    }
    fn load_internal_state(&mut self, input: &mut StateReader<'_>) -> Result<(), String> {
        input.f64s(&mut self.values)
    }
}

fn initialized<M: Model>() -> fmi2Component {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let name = CString::new("instance").unwrap();
    let guid = CString::new(fmi_export::fmi2::describe::guid::<M>()).unwrap();
    let c = unsafe {
        ffi::instantiate::<M>(
            name.as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::OK
        );
        assert_eq!(ffi::enter_initialization_mode::<M>(c), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<M>(c), fmi2Status::OK);
    }
    c
}

/// Every function of model `M` that takes a component, called with `c` and small valid buffers:
/// the name and status of each call. Ends with `fmi2FreeInstance`, which returns nothing.
fn every_call<M: Model>(c: fmi2Component) -> Vec<(&'static str, fmi2Status)> {
    let vr = [0u32];
    let mut real = [0.0f64];
    let mut integer = [0i32];
    let mut boolean = [fmi2False];
    let mut string: [fmi2String; 1] = [ptr::null()];
    let category = CString::new("logAll").unwrap();
    let categories = [category.as_ptr()];
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    let mut bytes = [0 as fmi2Byte; 64];
    let mut status = fmi2Status::OK;
    let vrp = vr.as_ptr();
    let calls = unsafe {
        vec![
            (
                "fmi2SetDebugLogging",
                ffi::set_debug_logging::<M>(c, 1, 1, categories.as_ptr()),
            ),
            (
                "fmi2SetupExperiment",
                ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                ffi::enter_initialization_mode::<M>(c),
            ),
            (
                "fmi2ExitInitializationMode",
                ffi::exit_initialization_mode::<M>(c),
            ),
            ("fmi2DoStep", ffi::do_step::<M>(c, 0.0, 0.1, 1)),
            ("fmi2CancelStep", ffi::cancel_step::<M>(c)),
            (
                "fmi2GetReal",
                ffi::get_real::<M>(c, vrp, 1, real.as_mut_ptr()),
            ),
            ("fmi2SetReal", ffi::set_real::<M>(c, vrp, 1, real.as_ptr())),
            (
                "fmi2GetInteger",
                ffi::get_integer::<M>(c, vrp, 1, integer.as_mut_ptr()),
            ),
            (
                "fmi2SetInteger",
                ffi::set_integer::<M>(c, vrp, 1, integer.as_ptr()),
            ),
            (
                "fmi2GetBoolean",
                ffi::get_boolean::<M>(c, vrp, 1, boolean.as_mut_ptr()),
            ),
            (
                "fmi2SetBoolean",
                ffi::set_boolean::<M>(c, vrp, 1, boolean.as_ptr()),
            ),
            (
                "fmi2GetString",
                ffi::get_string::<M>(c, vrp, 1, string.as_mut_ptr()),
            ),
            (
                "fmi2SetString",
                ffi::set_string::<M>(c, vrp, 1, string.as_ptr()),
            ),
            ("fmi2GetFMUstate", ffi::get_fmu_state::<M>(c, &mut state)),
            ("fmi2SetFMUstate", ffi::set_fmu_state::<M>(c, state)),
            (
                "fmi2SerializedFMUstateSize",
                ffi::serialized_fmu_state_size::<M>(c, state, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                ffi::serialize_fmu_state::<M>(c, state, bytes.as_mut_ptr(), bytes.len()),
            ),
            (
                "fmi2DeSerializeFMUstate",
                ffi::deserialize_fmu_state::<M>(c, bytes.as_ptr(), bytes.len(), &mut state),
            ),
            ("fmi2FreeFMUstate", ffi::free_fmu_state::<M>(c, &mut state)),
            (
                "fmi2GetDirectionalDerivative",
                ffi::get_directional_derivative::<M>(
                    c,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                ),
            ),
            (
                "fmi2SetRealInputDerivatives",
                ffi::set_real_input_derivatives::<M>(c),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                ffi::get_real_output_derivatives::<M>(c),
            ),
            (
                "fmi2GetStatus",
                ffi::get_status::<M>(c, fmi2StatusKind::DoStepStatus, &mut status),
            ),
            (
                "fmi2GetRealStatus",
                ffi::get_real_status::<M>(c, fmi2StatusKind::LastSuccessfulTime, &mut real[0]),
            ),
            (
                "fmi2GetIntegerStatus",
                ffi::get_integer_status::<M>(c, fmi2StatusKind::DoStepStatus, &mut integer[0]),
            ),
            (
                "fmi2GetBooleanStatus",
                ffi::get_boolean_status::<M>(c, fmi2StatusKind::Terminated, &mut boolean[0]),
            ),
            (
                "fmi2GetStringStatus",
                ffi::get_string_status::<M>(c, fmi2StatusKind::PendingStatus, &mut string[0]),
            ),
            ("fmi2Terminate", ffi::terminate::<M>(c)),
            ("fmi2Reset", ffi::reset::<M>(c)),
        ]
    };
    unsafe { ffi::free_instance::<M>(c) };
    assert!(state.is_null(), "a foreign component received an FMU state");
    calls
}

fn assert_all_refused(calls: &[(&str, fmi2Status)], what: &str) {
    for (name, status) in calls {
        assert_eq!(*status, fmi2Status::Error, "{name} with {what}");
    }
}

/// y of a Lag instance after `n` more steps of 0.1 from t0 with u = 1.
fn lag_steps(c: fmi2Component, t0: f64, n: usize) -> Vec<u64> {
    (0..n)
        .map(|k| {
            let t = t0 + k as f64 * 0.1;
            assert_eq!(
                unsafe { ffi::set_real::<Lag>(c, &VR_U, 1, &1.0) },
                fmi2Status::OK
            );
            assert_eq!(unsafe { ffi::do_step::<Lag>(c, t, 0.1, 1) }, fmi2Status::OK);
            let mut y = f64::NAN;
            assert_eq!(
                unsafe { ffi::get_real::<Lag>(c, &VR_Y, 1, &mut y) },
                fmi2Status::OK
            );
            y.to_bits()
        })
        .collect()
}

#[test]
fn an_instance_of_another_model_is_refused_and_left_intact() {
    let lag = initialized::<Lag>();
    let untouched = initialized::<Lag>();
    assert_eq!(lag_steps(lag, 0.0, 3), lag_steps(untouched, 0.0, 3));
    // Every function of the other model refuses the Lag instance, and FreeInstance leaves it.
    assert_all_refused(&every_call::<Wide>(lag), "a Lag instance given to Wide");
    // The Lag instance was neither changed nor freed: it continues exactly like the other one.
    assert_eq!(lag_steps(lag, 0.3, 5), lag_steps(untouched, 0.3, 5));
    unsafe {
        ffi::free_instance::<Lag>(lag);
        ffi::free_instance::<Lag>(untouched);
    }

    let wide = initialized::<Wide>();
    assert_all_refused(&every_call::<Lag>(wide), "a Wide instance given to Lag");
    let mut w = f64::NAN;
    unsafe {
        assert_eq!(ffi::do_step::<Wide>(wide, 0.0, 0.5, 1), fmi2Status::OK);
        assert_eq!(ffi::get_real::<Wide>(wide, &0, 1, &mut w), fmi2Status::OK);
        ffi::free_instance::<Wide>(wide);
    }
    assert_eq!(w, 0.75);
}

#[test]
fn null_is_refused_by_every_function() {
    assert_all_refused(&every_call::<Lag>(ptr::null_mut()), "NULL");
}

/// The last bytes before an unmapped page, so that reading one byte past them faults.
#[cfg(target_os = "linux")]
mod guard_page {
    use std::ffi::{c_int, c_long, c_void};

    unsafe extern "C" {
        fn mmap(
            addr: *mut c_void,
            len: usize,
            prot: c_int,
            flags: c_int,
            fd: c_int,
            offset: i64,
        ) -> *mut c_void;
        fn mprotect(addr: *mut c_void, len: usize, prot: c_int) -> c_int;
        fn munmap(addr: *mut c_void, len: usize) -> c_int;
        fn sysconf(name: c_int) -> c_long;
    }
    const PROT_NONE: c_int = 0;
    const PROT_READ_WRITE: c_int = 1 | 2;
    const MAP_PRIVATE_ANONYMOUS: c_int = 0x02 | 0x20;
    const SC_PAGESIZE: c_int = 30;

    /// A readable, zeroed page followed by an unmapped one.
    pub struct GuardedPage {
        base: *mut c_void,
        page: usize,
    }

    impl GuardedPage {
        pub fn new() -> Self {
            let page = usize::try_from(unsafe { sysconf(SC_PAGESIZE) }).unwrap();
            let base = unsafe {
                mmap(
                    std::ptr::null_mut(),
                    2 * page,
                    PROT_READ_WRITE,
                    MAP_PRIVATE_ANONYMOUS,
                    -1,
                    0,
                )
            };
            assert_ne!(base as isize, -1, "mmap failed");
            let second = unsafe { base.cast::<u8>().add(page) }.cast::<c_void>();
            assert_eq!(unsafe { mprotect(second, page, PROT_NONE) }, 0);
            Self { base, page }
        }

        /// The address `n` bytes before the end of the readable page.
        pub fn last_bytes(&self, n: usize) -> *mut c_void {
            unsafe { self.base.cast::<u8>().add(self.page - n) }.cast()
        }
    }

    impl Drop for GuardedPage {
        fn drop(&mut self) {
            unsafe { munmap(self.base, 2 * self.page) };
        }
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_component_is_checked_by_reading_its_first_word_only() {
    let page = guard_page::GuardedPage::new();
    // One zero word right before the unmapped page: reading any further would fault.
    let last_word = page.last_bytes(8);
    assert_all_refused(&every_call::<Lag>(last_word), "the last word of a page");
    assert_all_refused(&every_call::<Wide>(last_word), "the last word of a page");
    // A misaligned pointer is refused without a read (an 8-byte read there would fault).
    let misaligned = page.last_bytes(4);
    assert_all_refused(&every_call::<Lag>(misaligned), "a misaligned pointer");
}
