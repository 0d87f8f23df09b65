//! Property checks of a model's serialized FMU state (the export layer's reader and the model's
//! `load`), in process: random bytes, and valid states with bytes overwritten and the checksum
//! recomputed, are refused with a message or read as a state that passes every check and whose
//! serialization reads back to itself. [`crate::state_deserializer_tests!`] drives them with
//! proptest.

use fmi_export::Model;
use fmi_export::snapshot::Snapshot;
use fmi_export::state_machine::MachineState;

use crate::reseal;

/// A serialized state of `M` after initialization at t = 0 and `steps` steps of its default
/// experiment's step size with the start values.
pub fn valid_serialized_state<M: Model>(steps: usize) -> Result<Vec<u8>, String> {
    let mut model = M::new();
    model.validate()?;
    model.initialize(0.0)?;
    let h = M::declaration().default_experiment.step_size;
    let mut time = 0.0;
    for _ in 0..steps {
        model.compute_outputs();
        model.do_step(time, h)?;
        time += h;
    }
    let snapshot = Snapshot {
        model,
        time,
        start_time: 0.0,
        stop_time: None,
        machine_state: MachineState::StepComplete,
    };
    Ok(snapshot.serialize(&fmi_export::fmi2::describe::guid::<M>()))
}

/// `bytes` with the given bytes overwritten (positions modulo the body) and, if `reseal`, the
/// checksum recomputed.
pub fn mutated(bytes: &[u8], edits: &[(usize, u8)], reseal_checksum: bool) -> Vec<u8> {
    let mut bytes = bytes.to_vec();
    let body = bytes.len().saturating_sub(8).max(1);
    for &(at, byte) in edits {
        if let Some(slot) = bytes.get_mut(at % body) {
            *slot = byte;
        }
    }
    if reseal_checksum && bytes.len() >= 16 {
        reseal(&mut bytes);
    }
    bytes
}

/// Reads `bytes` as a state of `M`: `Err` with a message is fine; a state read must pass
/// `Snapshot::validate` and serialize to bytes that read back to the same serialization.
pub fn check_deserialized<M: Model>(bytes: &[u8]) -> Result<(), String> {
    let guid = fmi_export::fmi2::describe::guid::<M>();
    match Snapshot::<M>::deserialize(bytes, &guid) {
        Err(message) if message.is_empty() => Err("refused without a message".to_string()),
        Err(_) => Ok(()),
        Ok(snapshot) => {
            snapshot
                .validate()
                .map_err(|m| format!("a state was read that does not validate: {m}"))?;
            let again = snapshot.serialize(&guid);
            let reread = Snapshot::<M>::deserialize(&again, &guid)
                .map_err(|m| format!("the serialization of a state read is refused: {m}"))?;
            if reread.serialize(&guid) != again {
                return Err("a state read does not serialize to a fixed point".to_string());
            }
            Ok(())
        }
    }
}

/// Emits proptest `#[test]`s of `check_deserialized::<$model>` on random bytes and on mutated
/// valid states (the test crate needs `proptest` as a dev-dependency).
#[macro_export]
macro_rules! state_deserializer_tests {
    ($model:ty) => {
        mod state_deserializer {
            use ::proptest::prelude::*;

            fn config() -> ::proptest::test_runner::Config {
                ::proptest::test_runner::Config {
                    cases: 256,
                    failure_persistence: None,
                    ..::proptest::test_runner::Config::default()
                }
            }

            proptest! {
                #![proptest_config(config())]

                #[test]
                fn random_bytes_after_a_valid_header_are_refused_or_valid(
                    cut in any::<prop::sample::Index>(),
                    tail in ::proptest::collection::vec(any::<u8>(), 0..2048),
                    reseal in any::<bool>(),
                ) {
                    let valid = $crate::deserializer::valid_serialized_state::<$model>(2).unwrap();
                    let mut bytes = valid[..cut.index(valid.len())].to_vec();
                    bytes.extend_from_slice(&tail);
                    let bytes = $crate::deserializer::mutated(&bytes, &[], reseal);
                    $crate::deserializer::check_deserialized::<$model>(&bytes)
                        .map_err(TestCaseError::fail)?;
                }

                #[test]
                fn mutated_valid_states_are_refused_or_valid(
                    steps in 0usize..4,
                    edits in ::proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8),
                    reseal in any::<bool>(),
                ) {
                    let valid =
                        $crate::deserializer::valid_serialized_state::<$model>(steps).unwrap();
                    let bytes = $crate::deserializer::mutated(&valid, &edits, reseal);
                    $crate::deserializer::check_deserialized::<$model>(&bytes)
                        .map_err(TestCaseError::fail)?;
                }
            }
        }
    };
}
