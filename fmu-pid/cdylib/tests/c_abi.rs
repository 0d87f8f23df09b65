//! The PID shared library through the C ABI (loaded with libloading by the importer): the
//! state machine, every misuse, instances on threads, FMU state in and across processes.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::Model;
use fmu_conformance::{Spec, Subject};
use fmu_pid::PidFmu;

/// x[1] held off its reference makes the integral, and so u1, move every step.
const SPEC: Spec = Spec {
    input: "x[1]",
    input_value: 0.1,
    output: "u1",
    calculated_output: "u1_raw",
    fixed_parameter: "Ti_psi",
    invalid_value: 0.0,
};

fn subject() -> Subject {
    let xml = fmi_export::fmi2::describe::model_description::<PidFmu>()
        .unwrap()
        .to_xml();
    Subject::from_cargo_build("pid_fmu", &xml).unwrap()
}

fmu_conformance::c_abi_tests!(subject(), SPEC);
fmu_conformance::call_sequence_tests!(subject(), SPEC);

/// Two controllers with different gains, on two threads at once, each give what the model gives
/// in process with its parameters, bit for bit.
#[test]
fn instances_on_two_threads_are_independent_and_correct() {
    let (h, n) = (0.001, 2000);
    let sets = vec![
        vec![("Kp_psi", 0.15), ("Ti_psi", 0.9)],
        vec![("Kp_psi", 0.4), ("Ti_psi", 0.3)],
    ];
    let subject = subject();
    let runs = fmu_conformance::run_on_threads(&subject, &SPEC, &sets, h, n).unwrap();
    assert_ne!(
        runs[0], runs[1],
        "different parameters must give different trajectories"
    );
    for (set, run) in sets.iter().zip(&runs) {
        let mut model = PidFmu::new();
        for (name, value) in set {
            model.set_by_name(name, *value).unwrap();
        }
        model.validate().unwrap();
        model.initialize(0.0).unwrap();
        let mut expected = Vec::new();
        for k in 0..n {
            model.set_by_name(SPEC.input, SPEC.input_value).unwrap();
            model.compute_outputs();
            model.do_step(k as f64 * h, h).unwrap();
            model.compute_outputs();
            expected.push(model.outputs().psi.limited);
        }
        let same = run
            .iter()
            .zip(&expected)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{set:?}: the FMU differs from the model");
    }
}

/// Every Real input at +-1e308: the PID's outputs either stay finite or the call is an fmi2Error
/// naming the output (never a non-finite value with fmi2OK).
#[test]
fn huge_inputs_never_give_non_finite_outputs_with_ok() {
    fmu_conformance::check_huge_inputs(&subject(), &SPEC).unwrap();
}

/// A serialized state with a gain the setters refuse (checksum recomputed) is refused.
#[test]
fn forged_states_with_refused_parameters_are_refused() {
    fmu_conformance::check_forged_parameters(
        &subject(),
        &SPEC,
        &[("Ti_psi", 0.0), ("Kp_phi", -1.0)],
    )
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
    let md = fmi_export::fmi3::describe::model_description::<PidFmu>().unwrap();
    let subject = fmu_conformance::fmi3::Fmi3Subject::from_cargo_build("pid_fmu", md).unwrap();
    let guid = fmi_export::fmi2::describe::guid::<PidFmu>();
    fmu_conformance::fmi3::check_all(&subject, &SPEC, &guid).unwrap();
}
