//! The FISC shared library through the C ABI (loaded with libloading by the importer): the
//! state machine, every misuse, instances on threads, FMU state in and across processes.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::Model;
use fmu_conformance::{Spec, Subject};
use fmu_controller::FiscFmu;
use fmu_controller::presets::PresetValue;
use fmu_plant::Ce150Fmu;

/// x[1] held off its reference makes the integral state, sigma and u move every step.
const SPEC: Spec = Spec {
    input: "x[1]",
    input_value: 0.1,
    output: "u1",
    calculated_output: "sigma_h",
    fixed_parameter: "T1",
    invalid_value: 0.0,
};

fn subject() -> Subject {
    let xml = fmi_export::fmi2::describe::model_description::<FiscFmu>()
        .unwrap()
        .to_xml();
    Subject::from_cargo_build("fisc_fmu", &xml).unwrap()
}

fmu_conformance::c_abi_tests!(subject(), SPEC);
fmu_conformance::call_sequence_tests!(subject(), SPEC);

/// Two controllers with different gains, on two threads at once, each give what the model gives
/// in process with its parameters, bit for bit.
#[test]
fn instances_on_two_threads_are_independent_and_correct() {
    let (h, n) = (0.001, 2000);
    let sets = vec![
        vec![("W_h", 1.0), ("Phi_h", 0.09)],
        vec![("W_h", 2.0), ("Phi_h", 0.2)],
    ];
    let subject = subject();
    let runs = fmu_conformance::run_on_threads(&subject, &SPEC, &sets, h, n).unwrap();
    assert_ne!(
        runs[0], runs[1],
        "different parameters must give different trajectories"
    );
    for (set, run) in sets.iter().zip(&runs) {
        let mut model = FiscFmu::new();
        for (name, value) in set {
            model.set_by_name(name, PresetValue::Real(*value)).unwrap();
        }
        model.validate().unwrap();
        model.initialize(0.0).unwrap();
        let mut expected = Vec::new();
        for k in 0..n {
            model
                .set_by_name(SPEC.input, PresetValue::Real(SPEC.input_value))
                .unwrap();
            model.compute_outputs();
            model.do_step(k as f64 * h, h).unwrap();
            model.compute_outputs();
            expected.push(model.outputs().hs.limited);
        }
        let same = run
            .iter()
            .zip(&expected)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{set:?}: the FMU differs from the model");
    }
}

/// Issue 11, finding 8: with x[4], x[7], x[8] or psi_ref at 1e308 the law's outputs are NaN or
/// infinite; `fmi2GetReal` answered them with fmi2OK before any step. Each is now an fmi2Error
/// that names the output.
#[test]
fn huge_measurements_make_the_law_outputs_an_error_naming_them() {
    let refusals = fmu_conformance::check_huge_inputs(&subject(), &SPEC).unwrap();
    for (input, output) in [
        ("x[4]", "u1"),
        ("x[7]", "u2"),
        ("x[8]", "u2"),
        ("psi_ref", "u1"),
        ("x[4]", "sigma_h"),
    ] {
        let prefix = format!("{input} = 1e308: ");
        let named = format!("\"{output}\"");
        assert!(
            refusals
                .iter()
                .any(|r| r.starts_with(&prefix) && r.contains(&named)),
            "no refusal of {output} with {input} = 1e308 among {refusals:#?}"
        );
    }
}

/// Issue 11, finding 9: a serialized state with Phi_h = 0 or lambda_h = -1 (checksum recomputed)
/// was restored and stepped with fmi2OK, although the setters and initialization refuse them.
#[test]
fn forged_states_with_parameters_initialization_refuses_are_refused() {
    fmu_conformance::check_forged_parameters(
        &subject(),
        &SPEC,
        &[("Phi_h", 0.0), ("lambda_h", -1.0), ("gamma_h", -1.0)],
    )
    .unwrap();
}

/// A forged state with a NaN in an internal state (z, Xhat, Ahat: locals the FMU state saves
/// through their setters) is refused.
#[test]
fn a_forged_state_with_a_non_finite_internal_value_is_refused() {
    fmu_conformance::check_forged_variables(&subject(), &SPEC, &["z_h[1]", "Ahat_v[5,5]"]).unwrap();
}

/// The CE150's inputs and outputs for the conformance checks (as in its own c_abi tests).
const CE150_SPEC: Spec = Spec {
    input: "u1",
    input_value: 0.6,
    output: "x[1]",
    calculated_output: "psi",
    fixed_parameter: "T1",
    invalid_value: -0.1,
};

/// The CE150 library, loaded next to FISC's (cargo builds it for this crate's tests: it is a
/// dev-dependency that the tests never link).
fn ce150() -> Subject {
    let xml = fmi_export::fmi2::describe::model_description::<Ce150Fmu>()
        .unwrap()
        .to_xml();
    Subject::from_cargo_build("ce150_fmu", &xml).unwrap()
}

/// Issue 11, finding 11: both models used one tag at an offset inside their struct, so checking
/// a CE150 handle given to FISC read 1,096 bytes past the end of CE150's block. Each library now
/// refuses the other's instance by its first word, and leaves it intact.
#[test]
fn an_instance_of_the_other_fmu_is_refused_by_every_function() {
    let (fisc, ce150) = (subject(), ce150());
    fmu_conformance::check_foreign_instance(&fisc, &ce150, &CE150_SPEC).unwrap();
    fmu_conformance::check_foreign_instance(&ce150, &fisc, &SPEC).unwrap();
}

/// Under Model Exchange the sign law is refused: at initialization with a message that says to
/// use Co-Simulation, and as a tunable change in event mode (rolled back, the law unchanged).
#[test]
fn model_exchange_refuses_the_sign_law() {
    use fmi_import::{Instance, InstantiateOptions};
    let subject = subject();
    let switching = subject.vr("switching").unwrap();
    let me = |name: &str| {
        Instance::instantiate_model_exchange(&subject.fmu, name, InstantiateOptions::default())
            .unwrap()
    };
    let mut instance = me("sign");
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.set_integer(&[switching], &[3]).unwrap();
    instance.enter_initialization_mode().unwrap();
    let error = instance.exit_initialization_mode().unwrap_err().to_string();
    assert!(error.contains("use Co-Simulation"), "{error}");

    let mut instance = me("tuned");
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    let error = instance
        .set_integer(&[switching], &[3])
        .unwrap_err()
        .to_string();
    assert!(error.contains("use Co-Simulation"), "{error}");
    instance.reset().unwrap();
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    // The Mamdani law is continuous: accepted in event mode.
    instance.set_integer(&[switching], &[2]).unwrap();
    let mut value = [0];
    instance.get_integer(&[switching], &mut value).unwrap();
    assert_eq!(value, [2]);
    // A Co-Simulation instance still takes the sign law.
    let mut cs = subject.instantiate("cs").unwrap();
    cs.setup_experiment(None, 0.0, None).unwrap();
    cs.set_integer(&[switching], &[3]).unwrap();
    cs.enter_initialization_mode().unwrap();
    cs.exit_initialization_mode().unwrap();
}

/// The FMI 3.0 functions of the same library (fmu_conformance::fmi3): instantiation, misuse,
/// FMU state, dependencies and, where declared, Model Exchange.
#[test]
fn the_fmi3_c_abi_conforms() {
    let md = fmi_export::fmi3::describe::model_description::<FiscFmu>().unwrap();
    let subject = fmu_conformance::fmi3::Fmi3Subject::from_cargo_build("fisc_fmu", md).unwrap();
    let guid = fmi_export::fmi2::describe::guid::<FiscFmu>();
    fmu_conformance::fmi3::check_all(&subject, &SPEC, &guid).unwrap();
}
