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
    let xml = fmi_export::fmi2::describe::model_description::<Ce150Fmu>()
        .unwrap()
        .to_xml();
    Subject::from_cargo_build("ce150_fmu", &xml).unwrap()
}

fmu_conformance::c_abi_tests!(subject(), SPEC);
fmu_conformance::call_sequence_tests!(subject(), SPEC);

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

/// Issue 11, finding 9: a serialized state with I_psi = -1 (checksum recomputed) was restored and
/// stepped with fmi2OK, although initialization refuses it.
#[test]
fn forged_states_with_parameters_initialization_refuses_are_refused() {
    fmu_conformance::check_forged_parameters(&subject(), &SPEC, &[("I_psi", -1.0), ("T2", 0.0)])
        .unwrap();
}

/// A forged state whose last internal value is NaN is refused by the model's own check.
#[test]
fn a_forged_state_with_a_non_finite_internal_value_is_refused() {
    fmu_conformance::check_forged_internal_state(&subject(), &SPEC).unwrap();
}

/// The FMI 3.0 functions of the same library (fmu_conformance::fmi3): instantiation, misuse,
/// FMU state, dependencies and, where declared, Model Exchange.
#[test]
fn the_fmi3_c_abi_conforms() {
    let md = fmi_export::fmi3::describe::model_description::<Ce150Fmu>().unwrap();
    let subject = fmu_conformance::fmi3::Fmi3Subject::from_cargo_build("ce150_fmu", md).unwrap();
    let guid = fmi_export::fmi2::describe::guid::<Ce150Fmu>();
    fmu_conformance::fmi3::check_all(&subject, &SPEC, &guid).unwrap();
}
