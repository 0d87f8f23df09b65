//! The CE150 shared library through the C ABI (loaded with libloading by the importer): the
//! state machine, every misuse, instances on threads, FMU state in and across processes.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::Model;
use fmu_conformance::{Spec, Subject};
use fmu_plant::Ce150Fmu;

const SPEC: Spec = Spec {
    input: "u1",
    input_value: 0.6,
    output: "x[1]",
    calculated_output: "psi",
    fixed_parameter: "T1",
    invalid_value: -0.1,
};

fn subject() -> Subject {
    let xml = fmi_export::describe::model_description::<Ce150Fmu>()
        .unwrap()
        .to_xml();
    Subject::from_cargo_build("ce150_fmu", &xml).unwrap()
}

#[test]
fn instantiate_refuses_wrong_guid_model_exchange_and_null_callbacks() {
    fmu_conformance::check_instantiate_refusals(&subject()).unwrap();
}

#[test]
fn the_state_machine_refuses_calls_in_the_wrong_state() {
    fmu_conformance::check_state_machine(&subject(), &SPEC).unwrap();
}

#[test]
fn every_misuse_is_an_error_and_the_instance_survives_reset() {
    fmu_conformance::check_misuse(&subject(), &SPEC).unwrap();
}

#[test]
fn a_bad_parameter_is_refused_at_initialization() {
    fmu_conformance::check_invalid_parameter(&subject(), &SPEC).unwrap();
}

#[test]
fn fmu_state_gives_bit_identical_continuations() {
    fmu_conformance::check_fmu_state(&subject(), &SPEC).unwrap();
}

#[test]
fn serialized_state_restores_in_another_process() {
    fmu_conformance::check_state_across_processes(&subject(), &SPEC, "child_process_continuation")
        .unwrap();
}

/// Run by `serialized_state_restores_in_another_process` in a child process.
#[test]
#[ignore = "started by serialized_state_restores_in_another_process"]
fn child_process_continuation() {
    fmu_conformance::state_across_processes_child(&subject(), &SPEC).unwrap();
}

/// Two instances with different parameters, on two threads at once, each give the trajectory the
/// model gives in process with its parameters (bit for bit: same code, same operations).
#[test]
fn instances_on_two_threads_are_independent_and_correct() {
    let (h, n) = (0.01, 300);
    let sets = vec![
        vec![("T1", 0.1), ("k_gyro", 0.015)],
        vec![("T1", 0.3), ("k_gyro", 0.05)],
    ];
    let subject = subject();
    let runs = fmu_conformance::run_on_threads(&subject, &SPEC, &sets, h, n).unwrap();
    assert_ne!(
        runs[0], runs[1],
        "different parameters must give different trajectories"
    );
    for (set, run) in sets.iter().zip(&runs) {
        let mut model = Ce150Fmu::new();
        model.params.t1 = set[0].1;
        model.params.k_gyro = set[1].1;
        model.validate().unwrap();
        model.initialize(0.0).unwrap();
        let mut expected = Vec::new();
        for k in 0..n {
            model.inputs.u1 = SPEC.input_value;
            model.do_step(k as f64 * h, h).unwrap();
            expected.push(model.x[0]);
        }
        let same = run
            .iter()
            .zip(&expected)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "T1 = {}: the FMU differs from the model", set[0].1);
    }
}
