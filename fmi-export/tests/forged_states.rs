//! FMU states a host forged: a serialized state whose contents were changed and whose checksum
//! was recomputed, and in-memory snapshots with values no setter takes. Each is refused with
//! `fmi2Error` and nothing is lost; valid states still round-trip exactly. Property tests feed
//! the deserializer random bytes and mutated valid buffers.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// SAFETY (for every `unsafe` block in this file): the calls pass a live instance and pointers to
// live locals and buffers with the announced lengths.
#![allow(clippy::undocumented_unsafe_blocks)]

mod common;

use std::ffi::CString;
use std::ptr;

use common::*;
use fmi_export::call::Status;
use fmi_export::fmi2::ffi;
use fmi_export::instance::Instance;
use fmi_export::snapshot::{Snapshot, fnv1a64};
use fmi_export::state_machine::{MachineState, Standard};
use fmi2_abi::*;
use proptest::prelude::*;

type M = Lag;

fn instantiated() -> fmi2Component {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let name = CString::new("forged").unwrap();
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
    c
}

/// An instance initialized with a stop time of 10 s that took three steps of 0.1 s with u = 1.
fn stepped() -> fmi2Component {
    let c = instantiated();
    unsafe {
        assert_eq!(
            ffi::setup_experiment::<M>(c, 0, 0.0, 0.0, 1, 10.0),
            fmi2Status::OK
        );
        assert_eq!(ffi::enter_initialization_mode::<M>(c), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<M>(c), fmi2Status::OK);
        assert_eq!(ffi::set_real::<M>(c, &VR_U, 1, &1.0), fmi2Status::OK);
        for k in 0..3 {
            assert_eq!(ffi::do_step::<M>(c, k as f64 * 0.1, 0.1, 1), fmi2Status::OK);
        }
    }
    c
}

fn get_y(c: fmi2Component) -> f64 {
    let mut y = f64::NAN;
    assert_eq!(
        unsafe { ffi::get_real::<M>(c, &VR_Y, 1, &mut y) },
        fmi2Status::OK
    );
    y
}

/// The instance's current state, serialized.
fn serialized(c: fmi2Component) -> Vec<u8> {
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0;
    unsafe {
        assert_eq!(ffi::get_fmu_state::<M>(c, &mut state), fmi2Status::OK);
        assert_eq!(
            ffi::serialized_fmu_state_size::<M>(c, state, &mut size),
            fmi2Status::OK
        );
    }
    let mut bytes = vec![0 as fmi2Byte; size];
    unsafe {
        assert_eq!(
            ffi::serialize_fmu_state::<M>(c, state, bytes.as_mut_ptr(), size),
            fmi2Status::OK
        );
        assert_eq!(ffi::free_fmu_state::<M>(c, &mut state), fmi2Status::OK);
    }
    bytes.into_iter().map(|b| b as u8).collect()
}

/// Deserializes `bytes` into a new state: the status and the state (NULL unless OK).
fn deserialize(c: fmi2Component, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut state: fmi2FMUstate = ptr::null_mut();
    let status = unsafe {
        ffi::deserialize_fmu_state::<M>(c, bytes.as_ptr().cast(), bytes.len(), &mut state)
    };
    (status, state)
}

/// Recomputes the checksum (the last 8 bytes): what a forger does.
fn reseal(bytes: &mut [u8]) {
    let body = bytes.len() - 8;
    let checksum = fnv1a64(&bytes[..body]);
    bytes[body..].copy_from_slice(&checksum.to_le_bytes());
}

/// Where the payload starts (see the layout in `fmi_export::snapshot`).
fn payload_start(bytes: &[u8]) -> usize {
    let length = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let identifier = 8 + 4;
    let guid = identifier + 4 + length(identifier);
    guid + 4 + length(guid) + 8
}

/// Offsets in the payload: the export layer's fields, the count of saved variables (at 30),
/// the variables with setters (k, tau, u, y, mode, frozen), then `Lag::save_internal_state`.
mod at {
    pub const MACHINE_STATE: usize = 1;
    pub const TIME: usize = 5;
    pub const START: usize = 13;
    pub const STOP: usize = 22;
    pub const K: usize = 34;
    pub const TAU: usize = 42;
    pub const U: usize = 50;
    pub const MODE: usize = 66;
}

/// `bytes` with the payload's bytes at `offset` replaced and the checksum recomputed.
fn forged(bytes: &[u8], offset: usize, value: &[u8]) -> Vec<u8> {
    let mut bytes = bytes.to_vec();
    let at = payload_start(&bytes) + offset;
    bytes[at..at + value.len()].copy_from_slice(value);
    reseal(&mut bytes);
    bytes
}

#[test]
fn forged_serialized_states_are_refused_and_nothing_is_lost() {
    let c = stepped();
    let y = get_y(c);
    let valid = serialized(c);
    // The instance's own state, kept to show that a refusal loses nothing.
    let mut kept: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { ffi::get_fmu_state::<M>(c, &mut kept) },
        fmi2Status::OK
    );
    let stopped = 2u32.to_le_bytes(); // stepComplete
    let cases: Vec<(&str, Vec<u8>)> = vec![
        (
            "time = NaN",
            forged(&valid, at::TIME, &f64::NAN.to_le_bytes()),
        ),
        (
            "time = inf",
            forged(&valid, at::TIME, &f64::INFINITY.to_le_bytes()),
        ),
        (
            "time before the start time",
            forged(&valid, at::TIME, &(-1.0f64).to_le_bytes()),
        ),
        (
            "start time = NaN",
            forged(&valid, at::START, &f64::NAN.to_le_bytes()),
        ),
        (
            "time past the stop time",
            forged(&valid, at::STOP, &0.05f64.to_le_bytes()),
        ),
        (
            "machine state fatal",
            forged(&valid, at::MACHINE_STATE, &7u32.to_le_bytes()),
        ),
        (
            "tau = -1 after initialization",
            forged(&valid, at::TAU, &(-1.0f64).to_le_bytes()),
        ),
        (
            "k = 0 after initialization",
            forged(&valid, at::K, &0.0f64.to_le_bytes()),
        ),
        (
            "k = 11, outside [-10, 10]",
            forged(&valid, at::K, &11.0f64.to_le_bytes()),
        ),
        ("u = NaN", forged(&valid, at::U, &f64::NAN.to_le_bytes())),
        (
            "mode = 5, not an item",
            forged(&valid, at::MODE, &5i32.to_le_bytes()),
        ),
    ];
    assert_eq!(
        &valid[payload_start(&valid) + at::MACHINE_STATE..][..4],
        &stopped
    );
    for (what, bytes) in &cases {
        assert_ne!(bytes, &valid, "{what}: nothing was forged");
        let (status, state) = deserialize(c, bytes);
        assert_eq!(status, fmi2Status::Error, "{what}");
        assert!(state.is_null(), "{what}: a state was made");
        // Nothing lost: the data reads as before (getters work in the error state), the kept
        // state restores after a reset, and the instance steps on from it.
        assert_eq!(get_y(c).to_bits(), y.to_bits(), "{what}");
        unsafe {
            assert_eq!(ffi::reset::<M>(c), fmi2Status::OK, "{what}");
            assert_eq!(ffi::set_fmu_state::<M>(c, kept), fmi2Status::OK, "{what}");
        }
        assert_eq!(get_y(c).to_bits(), y.to_bits(), "{what}");
        assert_eq!(
            unsafe { ffi::do_step::<M>(c, 0.3, 0.1, 1) },
            fmi2Status::OK,
            "{what}"
        );
        assert_eq!(
            unsafe { ffi::set_fmu_state::<M>(c, kept) },
            fmi2Status::OK,
            "{what}"
        );
    }
    // The unforged buffer is still taken.
    let (status, mut state) = deserialize(c, &valid);
    assert_eq!(status, fmi2Status::OK);
    unsafe {
        assert_eq!(ffi::free_fmu_state::<M>(c, &mut state), fmi2Status::OK);
        assert_eq!(ffi::free_fmu_state::<M>(c, &mut kept), fmi2Status::OK);
        ffi::free_instance::<M>(c);
    }
}

/// Before initialization the setters take tau = -1 (initialization refuses it): a state saved
/// there with tau = -1 is taken too, and initialization refuses it as it would have.
#[test]
fn a_state_before_initialization_follows_the_setters_rules() {
    let c = instantiated();
    let valid = serialized(c);
    let bytes = forged(&valid, at::TAU, &(-1.0f64).to_le_bytes());
    let (status, mut state) = deserialize(c, &bytes);
    assert_eq!(status, fmi2Status::OK);
    unsafe {
        assert_eq!(ffi::set_fmu_state::<M>(c, state), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<M>(c), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<M>(c), fmi2Status::Error);
        assert_eq!(ffi::free_fmu_state::<M>(c, &mut state), fmi2Status::OK);
    }
    // k = 11 is out of range in every state.
    let (status, state) = deserialize(c, &forged(&valid, at::K, &11.0f64.to_le_bytes()));
    assert_eq!(status, fmi2Status::Error);
    assert!(state.is_null());
    unsafe { ffi::free_instance::<M>(c) };
}

fn instance() -> Instance<M> {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let logger = fmi_export::fmi2::logger(callbacks, CString::new("forged").unwrap(), false);
    let guid = fmi_export::fmi2::describe::guid::<M>();
    let mut instance = Instance::<M>::new(logger, Standard::Fmi2, guid);
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance.do_step(0.0, 0.1).unwrap();
    instance
}

/// `fmi2SetFMUstate` checks an in-memory state by the same rules as a deserialized one.
#[test]
fn restoring_a_snapshot_with_values_no_setter_takes_is_refused_and_changes_nothing() {
    let mut instance = instance();
    let before = instance.snapshot();
    type Forge = fn(&mut Snapshot<M>);
    let variants: [(&str, Forge); 4] = [
        ("time = NaN", |s| s.time = f64::NAN),
        ("tau = 0 after initialization", |s| s.model.tau = 0.0),
        ("y = inf", |s| s.model.y = f64::INFINITY),
        ("fatal", |s| s.machine_state = MachineState::Fatal),
    ];
    for (what, forge) in variants {
        let mut snapshot = instance.snapshot();
        forge(&mut snapshot);
        let error = instance.restore(&snapshot).unwrap_err();
        assert_eq!(error.status, Status::Error, "{what}");
        assert!(!error.message.is_empty(), "{what}");
        assert_eq!(instance.model(), &before.model, "{what}");
        assert_eq!(instance.time().to_bits(), before.time.to_bits(), "{what}");
        assert_eq!(instance.state(), before.machine_state, "{what}");
    }
    instance.restore(&before).unwrap();
}

/// A valid serialized state of the lag model, after `steps` steps with `u`.
fn valid_state(k: f64, u: f64, steps: usize) -> Vec<u8> {
    let mut instance = instance();
    instance.set_real(&[VR_K, VR_U], &[k, u]).unwrap();
    for n in 0..steps {
        instance.do_step(0.1 + n as f64 * 0.1, 0.1).unwrap();
    }
    instance
        .snapshot()
        .serialize(&fmi_export::fmi2::describe::guid::<M>())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random bytes (with and without the magic) are refused with a message, never a panic.
    #[test]
    fn random_bytes_are_refused_with_a_message(
        mut bytes in proptest::collection::vec(any::<u8>(), 0..512),
        with_magic in any::<bool>(),
    ) {
        if with_magic && bytes.len() >= 8 {
            bytes[..8].copy_from_slice(b"RSFMU2ST");
        }
        let guid = fmi_export::fmi2::describe::guid::<M>();
        match Snapshot::<M>::deserialize(&bytes, &guid) {
            Ok(_) => prop_assert!(false, "random bytes were taken as a state"),
            Err(message) => prop_assert!(!message.is_empty()),
        }
    }

    /// A valid buffer with bytes overwritten (checksum recomputed, so the contents are
    /// checked) is refused with a message or taken as a state that passes every check, and a
    /// taken one restores into an instance and reads finite values.
    #[test]
    fn mutated_valid_buffers_are_refused_or_valid(
        k in -10.0f64..10.0,
        u in -1e3f64..1e3,
        steps in 0usize..4,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        truncate in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        prop_assume!(k != 0.0);
        let mut bytes = valid_state(k, u, steps);
        for (at, byte) in &edits {
            let len = bytes.len();
            bytes[at.index(len - 8)] = *byte;
        }
        if let Some(at) = truncate {
            let len = at.index(bytes.len());
            bytes.truncate(len.max(8));
        }
        if bytes.len() >= 16 {
            reseal(&mut bytes);
        }
        let guid = fmi_export::fmi2::describe::guid::<M>();
        match Snapshot::<M>::deserialize(&bytes, &guid) {
            Err(message) => prop_assert!(!message.is_empty()),
            Ok(snapshot) => {
                // The lag model's rules, written out independently of the export layer.
                let m = &snapshot.model;
                prop_assert!(snapshot.time.is_finite() && snapshot.start_time.is_finite());
                prop_assert!(snapshot.time >= snapshot.start_time);
                prop_assert!(m.k.is_finite() && (-10.0..=10.0).contains(&m.k));
                prop_assert!(m.tau.is_finite() && m.u.is_finite() && m.y.is_finite());
                prop_assert!(m.mode == 1 || m.mode == 2);
                prop_assert!(snapshot.machine_state != MachineState::Fatal);
                if snapshot.machine_state == MachineState::StepComplete {
                    prop_assert!(m.tau > 0.0 && m.k != 0.0);
                }
                let mut instance = instance();
                let other_interface = matches!(
                    snapshot.machine_state,
                    MachineState::EventMode | MachineState::ContinuousTimeMode
                );
                if other_interface {
                    // A mutated byte can name a Model Exchange mode: the buffer is a valid state
                    // of the other interface, which this Co-Simulation instance must refuse.
                    let refusal = instance.restore(&snapshot).err();
                    prop_assert!(refusal.is_some(), "a CS instance took an ME-mode state");
                } else {
                    instance.restore(&snapshot).unwrap();
                }
            }
        }
    }

    /// Unmutated, a state round-trips exactly.
    #[test]
    fn valid_states_round_trip_exactly(k in -10.0f64..10.0, u in -1e3f64..1e3, steps in 0usize..4) {
        prop_assume!(k != 0.0);
        let bytes = valid_state(k, u, steps);
        let guid = fmi_export::fmi2::describe::guid::<M>();
        let snapshot = Snapshot::<M>::deserialize(&bytes, &guid).unwrap();
        prop_assert_eq!(snapshot.serialize(&guid), bytes);
    }
}
