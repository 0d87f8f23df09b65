//! The serialized FMU state of the CE150 model (the export layer's reader and the model's
//! `load`) under random and mutated bytes: refused with a message, or read as a valid state.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

fmu_conformance::state_deserializer_tests!(fmu_plant::Ce150Fmu);
