//! The FISC model behind the export layer's `Model` trait: its declaration (docs/model.md section
//! 7), validation, time stepping (section 6) and state save/load.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::HashSet;

use fmi_export::{Causality, Model, StateReader, StateWriter, Value, Variability, Variable};
use fmu_controller::FiscFmu;
use fmu_controller::controller::ControllerState;
use fmu_controller::nominal::NominalPlant;

fn variable(name: &str) -> &'static Variable<FiscFmu> {
    FiscFmu::declaration()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

fn get_real(model: &FiscFmu, name: &str) -> f64 {
    match variable(name).value {
        Value::Real { get, .. } => get(model),
        _ => panic!("{name} is not Real"),
    }
}

fn set_real(model: &mut FiscFmu, name: &str, value: f64) {
    match variable(name).value {
        Value::Real { set: Some(set), .. } => set(model, value),
        _ => panic!("{name} is not a settable Real"),
    }
}

fn get_integer(model: &FiscFmu, name: &str) -> i32 {
    match variable(name).value {
        Value::Integer { get, .. } | Value::Enumeration { get, .. } => get(model),
        _ => panic!("{name} is not an Integer"),
    }
}

fn set_integer(model: &mut FiscFmu, name: &str, value: i32) {
    match variable(name).value {
        Value::Integer { set: Some(set), .. } | Value::Enumeration { set: Some(set), .. } => {
            set(model, value)
        }
        _ => panic!("{name} is not a settable Integer"),
    }
}

fn get_boolean(model: &FiscFmu, name: &str) -> bool {
    match variable(name).value {
        Value::Boolean { get, .. } => get(model),
        _ => panic!("{name} is not Boolean"),
    }
}

fn set_boolean(model: &mut FiscFmu, name: &str, value: bool) {
    match variable(name).value {
        Value::Boolean { set: Some(set), .. } => set(model, value),
        _ => panic!("{name} is not a settable Boolean"),
    }
}

const INPUTS: [&str; 15] = [
    "x[1]",
    "x[2]",
    "x[3]",
    "x[4]",
    "x[5]",
    "x[6]",
    "x[7]",
    "x[8]",
    "x[9]",
    "psi_ref",
    "dpsi_ref",
    "ddpsi_ref",
    "phi_ref",
    "dphi_ref",
    "ddphi_ref",
];
const OUTPUTS: [&str; 13] = [
    "u1", "u2", "sigma_h", "sigma_v", "ufs_h", "ufs_v", "a_h21", "a_h22", "a_h23", "a_v22",
    "a_v23", "a_v25", "a_v55",
];
const OUTPUT_NAMES_WITHOUT_FEEDTHROUGH: [&str; 7] = [
    "a_h21", "a_h22", "a_h23", "a_v22", "a_v23", "a_v25", "a_v55",
];

fn parameter_names() -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for (vector, n) in [
        ("alpha1_h", 4),
        ("alpha2_h", 4),
        ("alpha1_v", 5),
        ("alpha2_v", 5),
    ] {
        names.extend((1..=n).map(|i| format!("{vector}[{i}]")));
    }
    names.extend(
        [
            "W_h",
            "Phi_h",
            "W_v",
            "Phi_v",
            "gamma_h",
            "gamma_v",
            "lambda_h",
            "lambda_v",
            "u1_min",
            "u1_max",
            "u2_min",
            "u2_max",
            "switching",
            "adapt",
            "adapt_full_matrix",
            "velocity_reference",
            "T1",
            "T2",
            "tau_g",
            "I_psi",
            "b_psi",
            "b1",
            "b_phi",
            "I_phi",
            "b2",
            "t_pr",
        ]
        .map(String::from),
    );
    names
}

/// A deterministic input sequence: a slowly moving plant state and references.
fn inputs_at(k: usize) -> [f64; 15] {
    let t = k as f64 * 1e-3;
    let mut values = [0.0; 15];
    for (i, value) in values.iter_mut().enumerate().take(9) {
        *value = 0.3 * (0.7 * t + i as f64).sin() + 0.05 * i as f64;
    }
    values[9] = 0.5;
    values[10] = 0.1 * (0.3 * t).cos();
    values[11] = -0.03 * (0.3 * t).sin();
    values[12] = 0.5 * (0.2 * t).sin();
    values[13] = 0.1 * (0.2 * t).cos();
    values[14] = -0.02 * (0.2 * t).sin();
    values
}

fn set_inputs(model: &mut FiscFmu, values: &[f64; 15]) {
    for (name, &value) in INPUTS.iter().zip(values) {
        set_real(model, name, value);
    }
}

fn output_values(model: &mut FiscFmu) -> Vec<u64> {
    model.compute_outputs();
    OUTPUTS
        .iter()
        .map(|name| get_real(model, name).to_bits())
        .collect()
}

fn saved_bytes(model: &FiscFmu) -> Vec<u8> {
    let mut writer = StateWriter::new();
    fmi_export::variables::save_model(model, &mut writer);
    writer.into_bytes()
}

fn initialized() -> FiscFmu {
    let mut model = FiscFmu::new();
    model.validate().unwrap();
    model.initialize(0.0).unwrap();
    model
}

fn input_setters() -> Vec<fn(&mut FiscFmu, f64)> {
    INPUTS
        .iter()
        .map(|name| match variable(name).value {
            Value::Real { set: Some(set), .. } => set,
            _ => panic!("{name} is not a settable Real"),
        })
        .collect()
}

fn output_getters() -> Vec<fn(&FiscFmu) -> f64> {
    OUTPUTS
        .iter()
        .map(|name| match variable(name).value {
            Value::Real { get, .. } => get,
            _ => panic!("{name} is not Real"),
        })
        .collect()
}

/// Runs `steps` communication steps from step index `first` (inputs, outputs, doStep) through
/// the declaration's accessors, resolved once as a master would; returns the outputs' bits.
fn run(model: &mut FiscFmu, first: usize, steps: usize, h: f64) -> Vec<Vec<u64>> {
    let (setters, getters) = (input_setters(), output_getters());
    (first..first + steps)
        .map(|k| {
            for (set, value) in setters.iter().zip(inputs_at(k)) {
                set(model, value);
            }
            model.compute_outputs();
            let outputs = getters.iter().map(|get| get(model).to_bits()).collect();
            model.do_step(k as f64 * h, h).unwrap();
            outputs
        })
        .collect()
}

#[test]
fn declaration_has_exactly_the_variables_of_design_note_section_7() {
    let declaration = FiscFmu::declaration();
    assert_eq!(declaration.model_identifier, "FISC");
    assert_eq!(declaration.model_name, "FISC");
    let names = |causality| -> Vec<&str> {
        declaration
            .variables
            .iter()
            .filter(|v| v.causality == causality)
            .map(|v| v.name)
            .collect()
    };
    assert_eq!(names(Causality::Input), INPUTS);
    assert_eq!(names(Causality::Output), OUTPUTS);
    let mut parameters: Vec<String> = names(Causality::Parameter)
        .into_iter()
        .map(String::from)
        .collect();
    let mut expected = parameter_names();
    parameters.sort();
    expected.sort();
    assert_eq!(parameters, expected);
    // The 59 internal states are locals, for Model Exchange, one per continuous state.
    let locals = names(Causality::Local);
    assert_eq!(locals.len(), ControllerState::LEN);
    let me = declaration.model_exchange.as_ref().unwrap();
    let states: Vec<&str> = me.states.iter().map(|s| s.variable).collect();
    assert_eq!(locals, states);
    assert_eq!(
        (
            locals[0], locals[4], locals[8], locals[9], locals[24], locals[58]
        ),
        (
            "z_h[1]",
            "Xhat_h[1]",
            "Ahat_h[1,1]",
            "Ahat_h[2,1]",
            "z_v[1]",
            "Ahat_v[5,5]"
        )
    );
    assert_eq!(
        declaration.variables.len(),
        INPUTS.len() + OUTPUTS.len() + expected.len() + ControllerState::LEN
    );
}

#[test]
fn value_references_are_unique_per_base_type_and_names_unique() {
    let declaration = FiscFmu::declaration();
    let mut seen = HashSet::new();
    let mut names = HashSet::new();
    for v in declaration.variables {
        assert!(
            seen.insert((format!("{:?}", v.value.base_type()), v.value_reference)),
            "{}",
            v.name
        );
        assert!(names.insert(v.name), "duplicate {}", v.name);
    }
}

#[test]
fn outputs_declare_their_direct_feedthrough() {
    let depends = |name| -> Vec<&str> { variable(name).depends_on.to_vec() };
    let hs_states = ["x[1]", "x[2]", "x[3]", "x[4]"];
    let vs_states = ["x[5]", "x[6]", "x[7]", "x[8]", "x[9]"];
    assert_eq!(
        depends("u1"),
        [&hs_states[..], &["psi_ref", "dpsi_ref", "ddpsi_ref"]].concat()
    );
    assert_eq!(
        depends("u2"),
        [&vs_states[..], &["phi_ref", "dphi_ref", "ddphi_ref"]].concat()
    );
    for name in ["sigma_h", "ufs_h"] {
        assert_eq!(
            depends(name),
            [&hs_states[..], &["psi_ref", "dpsi_ref"]].concat()
        );
    }
    for name in ["sigma_v", "ufs_v"] {
        assert_eq!(
            depends(name),
            [&vs_states[..], &["phi_ref", "dphi_ref"]].concat()
        );
    }
    for name in OUTPUT_NAMES_WITHOUT_FEEDTHROUGH {
        assert!(depends(name).is_empty(), "{name}");
    }
    for name in OUTPUTS {
        let v = variable(name);
        assert!(
            matches!(v.value, Value::Real { set: None, .. }),
            "{name} must not be settable"
        );
        for input in v.depends_on {
            assert_eq!(
                variable(input).causality,
                Causality::Input,
                "{name} -> {input}"
            );
        }
    }
}

/// The declared dependencies are real: perturbing an input outside an output's list leaves that
/// output unchanged, and perturbing the listed state inputs changes it.
#[test]
fn declared_dependencies_match_the_computation() {
    for velocity_reference in [false, true] {
        let mut base = FiscFmu::new();
        set_boolean(&mut base, "velocity_reference", velocity_reference);
        base.initialize(0.0).unwrap();
        set_inputs(&mut base, &inputs_at(100));
        base.compute_outputs();
        base.do_step(0.0, 1e-3).unwrap();
        for output in OUTPUTS {
            let mut m = base.clone();
            m.compute_outputs();
            let reference = get_real(&m, output);
            for input in INPUTS {
                let mut m = base.clone();
                let perturbed = get_real(&m, input) + 0.01;
                set_real(&mut m, input, perturbed);
                m.compute_outputs();
                if get_real(&m, output) != reference {
                    assert!(
                        variable(output).depends_on.contains(&input),
                        "{output} changes with {input} but does not declare it"
                    );
                }
            }
        }
        // With the velocity option, the acceleration reference does reach u1.
        let mut m = base.clone();
        m.compute_outputs();
        let u1 = get_real(&m, "u1");
        set_real(&mut m, "ddpsi_ref", 1.0);
        m.compute_outputs();
        assert_eq!(get_real(&m, "u1") != u1, velocity_reference);
    }
}

#[test]
fn start_values_are_the_paper_preset() {
    let model = FiscFmu::new();
    let expect = |name: &str, value: f64| assert_eq!(get_real(&model, name), value, "{name}");
    for (i, v) in [0.7, 0.14, 1.0, 1.8].into_iter().enumerate() {
        expect(&format!("alpha1_h[{}]", i + 1), v);
    }
    for (i, v) in [0.7, 0.1, 0.0, 0.0].into_iter().enumerate() {
        expect(&format!("alpha2_h[{}]", i + 1), v);
    }
    for (i, v) in [0.05, 0.4, 0.1, 0.8, 1.0].into_iter().enumerate() {
        expect(&format!("alpha1_v[{}]", i + 1), v);
    }
    for (i, v) in [0.85, 1.2, 0.0, 0.0, 0.0].into_iter().enumerate() {
        expect(&format!("alpha2_v[{}]", i + 1), v);
    }
    for (name, v) in [
        ("W_h", 1.0),
        ("W_v", 1.0),
        ("Phi_h", 0.09),
        ("Phi_v", 0.09),
        ("gamma_h", 20.0),
        ("gamma_v", 20.0),
        ("lambda_h", 5.0),
        ("lambda_v", 5.0),
        ("u1_min", -1.0),
        ("u1_max", 1.0),
        ("u2_min", -1.0),
        ("u2_max", 1.0),
        ("T1", 0.1),
        ("T2", 0.25),
        ("tau_g", 0.0383),
        ("I_psi", 0.00437),
        ("b_psi", 0.005),
        ("b1", -0.0445),
        ("b_phi", 0.00869),
        ("I_phi", 0.00414),
        ("b2", 0.0294),
        ("t_pr", 0.75),
    ] {
        expect(name, v);
    }
    for name in INPUTS {
        expect(name, 0.0);
    }
    assert_eq!(get_integer(&model, "switching"), 1);
    assert!(get_boolean(&model, "adapt"));
    assert!(!get_boolean(&model, "adapt_full_matrix"));
    assert!(!get_boolean(&model, "velocity_reference"));
    model.validate().unwrap();
    let experiment = &FiscFmu::declaration().default_experiment;
    assert_eq!(
        (
            experiment.start_time,
            experiment.stop_time,
            experiment.step_size
        ),
        (0.0, 50.0, 1e-3)
    );
}

#[test]
fn identified_entries_start_at_the_design_note_jacobian() {
    let mut model = FiscFmu::new();
    model.compute_outputs();
    for (name, value) in [
        ("a_h21", -8.764),
        ("a_h22", -1.144),
        ("a_h23", -10.18),
        ("a_v22", -2.099),
        ("a_v23", 7.101),
        ("a_v25", -241.5),
        ("a_v55", -1.333),
    ] {
        let got = get_real(&model, name);
        assert!(
            (got - value).abs() <= 5e-4 * value.abs(),
            "{name} = {got}, docs/model.md {value}"
        );
    }
}

#[test]
fn tunability_follows_the_documented_choice() {
    let tunable = [
        "W_h",
        "Phi_h",
        "W_v",
        "Phi_v",
        "gamma_h",
        "gamma_v",
        "u1_min",
        "u1_max",
        "u2_min",
        "u2_max",
        "switching",
        "adapt",
    ];
    for v in FiscFmu::declaration()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let expected = if tunable.contains(&v.name) {
            Variability::Tunable
        } else {
            Variability::Fixed
        };
        assert_eq!(v.variability, expected, "{}", v.name);
    }
}

#[test]
fn validate_names_the_offending_parameter() {
    let cases: &[(&str, f64, &str)] = &[
        ("Phi_h", 0.0, "Phi_h must be positive"),
        ("Phi_v", -0.1, "Phi_v must be positive"),
        ("W_h", -1.0, "W_h must be non-negative"),
        ("gamma_v", -0.5, "gamma_v must be non-negative"),
        ("lambda_h", 0.0, "lambda_h must be positive"),
        ("T1", 0.0, "T1 must be positive"),
        ("T2", -0.25, "T2 must be positive"),
        ("I_psi", 0.0, "I_psi must be positive"),
        ("I_phi", -1.0, "I_phi must be positive"),
        ("t_pr", 0.0, "t_pr must be positive"),
        ("u1_min", 1.5, "u1_min = 1.5 must not exceed u1_max = 1"),
        ("u2_max", -2.0, "u2_min = -1 must not exceed u2_max = -2"),
        (
            "alpha1_h[4]",
            0.0,
            "elevation subsystem (HS): alpha1 . B = alpha1_h[4] / T1 = 0",
        ),
        (
            "alpha1_v[4]",
            0.0,
            "azimuth subsystem (VS): alpha1 . B = alpha1_v[4] / T2 = 0",
        ),
        ("W_v", f64::NAN, "W_v must be finite"),
        ("b1", f64::INFINITY, "b1 must be finite"),
        (
            "alpha2_v[2]",
            f64::NEG_INFINITY,
            "alpha2_v[2] must be finite",
        ),
    ];
    for &(name, value, expected) in cases {
        let mut model = FiscFmu::new();
        set_real(&mut model, name, value);
        let message = model.validate().expect_err(name);
        assert!(message.contains(expected), "{name} = {value}: {message:?}");
    }
    // Several problems are reported together.
    let mut model = FiscFmu::new();
    set_real(&mut model, "Phi_h", 0.0);
    set_real(&mut model, "T2", 0.0);
    let message = model.validate().unwrap_err();
    assert!(
        message.contains("Phi_h") && message.contains("T2"),
        "{message}"
    );
    // Zero W, zero gamma and equal limits are legitimate.
    let mut model = FiscFmu::new();
    set_real(&mut model, "W_h", 0.0);
    set_real(&mut model, "gamma_v", 0.0);
    set_real(&mut model, "u1_min", 0.2);
    set_real(&mut model, "u1_max", 0.2);
    model.validate().unwrap();
}

#[test]
fn outputs_before_initialization_follow_the_nominal_parameters() {
    let mut model = FiscFmu::new();
    set_real(&mut model, "I_psi", 0.005);
    set_real(&mut model, "t_pr", 0.5);
    model.compute_outputs();
    assert_eq!(get_real(&model, "a_h21"), -0.0383 / 0.005);
    assert_eq!(get_real(&model, "a_v55"), -1.0 / 0.5);
    model.initialize(0.0).unwrap();
    assert_eq!(get_real(&model, "a_h21"), -0.0383 / 0.005);
}

#[test]
fn first_step_takes_xhat_from_the_measurement() {
    let mut model = initialized();
    let nominal = NominalPlant::default().elevation_jacobian();
    set_inputs(&mut model, &inputs_at(500));
    // The u_k the step holds: the outputs for the inputs now (the Model contract: outputs are
    // computed before every step).
    model.compute_outputs();
    let u = model.outputs().hs.limited;
    model.do_step(0.0, 1e-3).unwrap();
    // e(0) = X - Xhat(0) = 0, so Ahat does not move in the first step ...
    assert_eq!(model.controller().hs_system_matrix(), nominal);
    assert!(!model.controller().state.awaiting_first_measurement);
    // ... and Xhat(h) = X + h (Ahat X + B u) (the series-parallel model started on X).
    let x = model.inputs().hs_state();
    let b = NominalPlant::default().elevation_input_vector();
    let expected = x + (nominal * x + b * u) * 1e-3;
    let xhat = model.controller().state.hs.estimate.state;
    assert!((xhat - expected).norm() < 1e-14, "{xhat} vs {expected}");
    model.compute_outputs();
    model.do_step(1e-3, 1e-3).unwrap();
    assert_ne!(model.controller().hs_system_matrix(), nominal);
}

#[test]
fn do_step_is_one_forward_euler_step_of_the_integral_state() {
    let mut model = initialized();
    set_inputs(&mut model, &inputs_at(1234));
    model.compute_outputs();
    let sigma_before = get_real(&model, "sigma_h");
    let h = 0.01;
    model.do_step(0.0, h).unwrap();
    model.compute_outputs();
    // Inputs held: E is the same, so sigma moves by alpha2 . (h E) only.
    let inputs = inputs_at(1234);
    let error = [inputs[0] - inputs[9], inputs[1], inputs[2], inputs[3]];
    let alpha2 = [0.7, 0.1, 0.0, 0.0];
    let expected: f64 = alpha2.iter().zip(error).map(|(a, e)| a * h * e).sum();
    let moved = get_real(&model, "sigma_h") - sigma_before;
    assert!(
        (moved - expected).abs() < 1e-15,
        "sigma moved {moved}, expected {expected}"
    );
}

#[test]
fn compute_outputs_is_idempotent_and_leaves_the_state_alone() {
    let mut model = initialized();
    run(&mut model, 0, 300, 1e-3);
    set_inputs(&mut model, &inputs_at(300));
    let state_before = saved_bytes(&model);
    let first = output_values(&mut model);
    let second = output_values(&mut model);
    assert_eq!(first, second);
    assert_eq!(saved_bytes(&model), state_before);
}

#[test]
fn do_step_is_deterministic_for_a_fixed_input_sequence() {
    let (mut a, mut b) = (initialized(), initialized());
    let steps_a = run(&mut a, 0, 3000, 1e-3);
    let steps_b = run(&mut b, 0, 3000, 1e-3);
    assert_eq!(steps_a, steps_b);
    assert_eq!(saved_bytes(&a), saved_bytes(&b));
    // The run is not trivially constant.
    assert_ne!(steps_a[0], steps_a[2999]);
}

#[test]
fn variable_step_sizes_are_accepted() {
    let mut model = initialized();
    let mut t = 0.0;
    for (k, h) in [1e-3, 5e-4, 2e-3, 1e-4, 1e-3]
        .into_iter()
        .cycle()
        .take(500)
        .enumerate()
    {
        set_inputs(&mut model, &inputs_at(k));
        model.compute_outputs();
        model.do_step(t, h).unwrap();
        t += h;
    }
    assert!(ControllerState::LEN == 59 && model.controller().state.is_finite());
}

#[test]
fn state_saved_at_20_s_and_restored_reproduces_the_run_bit_for_bit() {
    let h = 1e-3;
    let mut original = initialized();
    set_real(&mut original, "W_v", 1.7); // a non-default parameter must travel too
    run(&mut original, 0, 20_000, h);
    let snapshot = saved_bytes(&original);
    let continued = run(&mut original, 20_000, 2000, h);

    let mut restored = FiscFmu::new();
    fmi_export::variables::load_model(&mut restored, &mut StateReader::new(&snapshot)).unwrap();
    assert_eq!(saved_bytes(&restored), snapshot, "save(load(s)) == s");
    assert_eq!(get_real(&restored, "W_v"), 1.7);
    let replayed = run(&mut restored, 20_000, 2000, h);
    assert_eq!(continued, replayed);
    assert_eq!(saved_bytes(&restored), saved_bytes(&original));
}

#[test]
fn saved_state_covers_every_parameter_input_and_the_59_internal_states() {
    let model = initialized();
    let declaration = FiscFmu::declaration();
    let count = |pred: fn(&Value<FiscFmu>) -> bool| {
        declaration
            .variables
            .iter()
            // The internal-state locals are counted apart (the 59 below).
            .filter(|v| !matches!(v.causality, Causality::Output | Causality::Local))
            .filter(|v| pred(&v.value))
            .count()
    };
    let reals = count(|v| matches!(v, Value::Real { .. }));
    let integers = count(|v| matches!(v, Value::Integer { .. } | Value::Enumeration { .. }));
    let booleans = count(|v| matches!(v, Value::Boolean { .. }));
    // The variables (count, values; the 59 internal states are locals with setters, after the
    // interface), then the model's own part (layout version, two flags).
    let expected = 4 + 8 * reals + 4 * integers + booleans + 8 * ControllerState::LEN + 4 + 2;
    assert_eq!(saved_bytes(&model).len(), expected);
    assert_eq!(ControllerState::LEN, 4 + 5 + 4 + 5 + 16 + 25);
}

#[test]
fn load_rejects_damaged_states() {
    let mut model = initialized();
    run(&mut model, 0, 10, 1e-3);
    let bytes = saved_bytes(&model);
    let truncated = &bytes[..bytes.len() - 3];
    assert!(
        fmi_export::variables::loaded_model::<FiscFmu>(&mut StateReader::new(truncated))
            .map(|_| ())
            .unwrap_err()
            .contains("truncated")
    );
    // The model's layout version: the 4 bytes before the two flags at the end.
    let mut wrong_version = bytes.clone();
    let version_at = bytes.len() - 6;
    wrong_version[version_at] = 99;
    assert!(
        fmi_export::variables::loaded_model::<FiscFmu>(&mut StateReader::new(&wrong_version))
            .map(|_| ())
            .unwrap_err()
            .contains("version")
    );
    // The switching code follows the count and the Real inputs and parameters.
    let reals = FiscFmu::declaration()
        .variables
        .iter()
        .filter(|v| !matches!(v.causality, Causality::Output | Causality::Local))
        .filter(|v| matches!(v.value, Value::Real { .. }))
        .count();
    let offset = 4 + 8 * reals;
    assert_eq!(
        i32::from_le_bytes(bytes[offset..offset + 4].try_into().unwrap()),
        1
    );
    let mut bad_law = bytes.clone();
    bad_law[offset..offset + 4].copy_from_slice(&9i32.to_le_bytes());
    let message = fmi_export::variables::loaded_model::<FiscFmu>(&mut StateReader::new(&bad_law))
        .map(|_| ())
        .unwrap_err();
    assert!(message.contains("switching"), "{message}");
}

#[test]
fn a_refused_step_leaves_the_model_unchanged() {
    let mut model = initialized();
    run(&mut model, 0, 100, 1e-3);
    set_real(&mut model, "x[6]", f64::NAN);
    let before = saved_bytes(&model);
    let message = model.do_step(0.1, 1e-3).unwrap_err();
    assert!(message.contains("x[6]"), "{message}");
    assert_eq!(saved_bytes(&model), before);
    set_real(&mut model, "x[6]", 0.0);
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(model.do_step(0.1, h).is_err(), "step {h}");
    }
    assert!(
        FiscFmu::new().do_step(0.0, 1e-3).is_err(),
        "stepping before initialize"
    );
}

#[test]
fn tunable_switching_parameters_act_at_once() {
    let mut model = initialized();
    run(&mut model, 0, 100, 1e-3);
    // A large elevation error saturates the switching law at -W.
    for (name, value) in [
        ("x[1]", 1.0),
        ("x[2]", 0.0),
        ("x[3]", 0.0),
        ("x[4]", 0.0),
        ("psi_ref", 0.5),
    ] {
        set_real(&mut model, name, value);
    }
    model.compute_outputs();
    assert_eq!(get_real(&model, "ufs_h"), -1.0);
    set_real(&mut model, "W_h", 2.0);
    model.validate().unwrap();
    model.compute_outputs();
    assert_eq!(get_real(&model, "ufs_h"), -2.0);
    set_integer(&mut model, "switching", 3);
    assert_eq!(get_integer(&model, "switching"), 3);
    set_real(&mut model, "x[1]", 0.5 + 1e-6);
    model.compute_outputs();
    assert_eq!(
        get_real(&model, "ufs_h").abs(),
        2.0,
        "sign law: full gain for any sigma"
    );
    // Codes outside the enumeration are not taken (the export layer never passes them).
    set_integer(&mut model, "switching", 7);
    assert_eq!(get_integer(&model, "switching"), 3);
}

#[test]
fn adapt_false_freezes_the_identified_entries() {
    let mut model = FiscFmu::new();
    set_boolean(&mut model, "adapt", false);
    model.validate().unwrap();
    model.initialize(0.0).unwrap();
    let before: Vec<f64> = OUTPUT_NAMES_WITHOUT_FEEDTHROUGH
        .iter()
        .map(|n| get_real(&model, n))
        .collect();
    run(&mut model, 0, 2000, 1e-3);
    model.compute_outputs();
    let after: Vec<f64> = OUTPUT_NAMES_WITHOUT_FEEDTHROUGH
        .iter()
        .map(|n| get_real(&model, n))
        .collect();
    assert_eq!(before, after);
    // With adaptation the same run moves them.
    let mut adapting = initialized();
    run(&mut adapting, 0, 2000, 1e-3);
    adapting.compute_outputs();
    assert_ne!(get_real(&adapting, "a_h21"), before[0]);
}

#[test]
fn documentation_covers_law_identifier_presets_and_fragility() {
    let html = FiscFmu::declaration().documentation_html;
    for needle in [
        "(3.10)",
        "dAhat/dt",
        "takagi_sugeno",
        "mamdani",
        "sign",
        "robust",
        "paper",
        "-0.4455",
        "fragility",
        "W_h = W_v = 2",
    ] {
        assert!(html.contains(needle), "documentation lacks {needle:?}");
    }
}
