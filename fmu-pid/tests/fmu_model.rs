//! The PID model behind the export layer's `Model` trait: its declaration (the FISC's variable
//! contract), start values (the computed Ziegler-Nichols gains), validation, time stepping and
//! state save/load.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::{Causality, Model, StateReader, StateWriter, Value, Variability, Variable};
use fmu_pid::PidFmu;
use fmu_pid::gains::{PHI_ULTIMATE, PSI_ULTIMATE};

fn variable(name: &str) -> &'static Variable<PidFmu> {
    PidFmu::declaration()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

fn get_real(model: &PidFmu, name: &str) -> f64 {
    match variable(name).value {
        Value::Real { get, .. } => get(model),
        _ => panic!("{name} is not Real"),
    }
}

fn set_real(model: &mut PidFmu, name: &str, value: f64) {
    match variable(name).value {
        Value::Real { set: Some(set), .. } => set(model, value),
        _ => panic!("{name} is not a settable Real"),
    }
}

/// The FISC's inputs, in its order.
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
const OUTPUTS: [&str; 8] = [
    "u1",
    "u2",
    "e_psi",
    "e_phi",
    "u1_raw",
    "u2_raw",
    "int_e_psi",
    "int_e_phi",
];
const PARAMETERS: [&str; 10] = [
    "Kp_psi", "Ti_psi", "Td_psi", "Kp_phi", "Ti_phi", "Td_phi", "u1_min", "u1_max", "u2_min",
    "u2_max",
];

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

fn set_inputs(model: &mut PidFmu, values: &[f64; 15]) {
    for (name, &value) in INPUTS.iter().zip(values) {
        set_real(model, name, value);
    }
}

fn output_bits(model: &mut PidFmu) -> Vec<u64> {
    model.compute_outputs();
    OUTPUTS
        .iter()
        .map(|name| get_real(model, name).to_bits())
        .collect()
}

fn saved_bytes(model: &PidFmu) -> Vec<u8> {
    let mut writer = StateWriter::new();
    fmi_export::variables::save_model(model, &mut writer);
    writer.into_bytes()
}

fn initialized() -> PidFmu {
    let mut model = PidFmu::new();
    model.validate().unwrap();
    model.initialize(0.0).unwrap();
    model
}

/// Runs `steps` communication steps from step index `first` (inputs, outputs, doStep); returns
/// the outputs' bits at each step.
fn run(model: &mut PidFmu, first: usize, steps: usize, h: f64) -> Vec<Vec<u64>> {
    (first..first + steps)
        .map(|k| {
            set_inputs(model, &inputs_at(k));
            let outputs = output_bits(model);
            model.do_step(k as f64 * h, h).unwrap();
            outputs
        })
        .collect()
}

#[test]
fn the_variables_are_the_fisc_contract_plus_the_pid_outputs_and_parameters() {
    let declaration = PidFmu::declaration();
    assert_eq!(declaration.model_identifier, "PID");
    let names_of = |causality: Causality| -> Vec<&str> {
        declaration
            .variables
            .iter()
            .filter(|v| v.causality == causality)
            .map(|v| v.name)
            .collect()
    };
    assert_eq!(names_of(Causality::Input), INPUTS);
    assert_eq!(names_of(Causality::Output), OUTPUTS);
    assert_eq!(names_of(Causality::Parameter), PARAMETERS);
    assert_eq!(declaration.variables.len(), 15 + 8 + 10);
    // Every variable is a Real with a unit.
    for v in declaration.variables {
        match v.value {
            Value::Real { unit, .. } => assert!(unit.is_some(), "{} has no unit", v.name),
            _ => panic!("{} is not Real", v.name),
        }
    }
    // The value references of the inputs and of u1, u2 are the FISC's.
    for (i, name) in INPUTS.iter().enumerate() {
        assert_eq!(variable(name).value_reference, i as u32 + 1, "{name}");
    }
    assert_eq!(variable("u1").value_reference, 101);
    assert_eq!(variable("u2").value_reference, 102);
}

#[test]
fn declared_feedthrough_is_exactly_what_moves_each_output() {
    let mut base = initialized();
    run(&mut base, 0, 200, 1e-3);
    set_inputs(&mut base, &inputs_at(200));
    base.compute_outputs();
    for output in OUTPUTS {
        let declared = variable(output).depends_on;
        for input in INPUTS {
            let mut model = base.clone();
            let before = get_real(&model, output);
            let value = get_real(&model, input);
            set_real(&mut model, input, value + 0.37);
            model.compute_outputs();
            let moved = get_real(&model, output) != before;
            assert_eq!(
                moved,
                declared.contains(&input),
                "{output} vs {input}: moved {moved}, declared {declared:?}"
            );
        }
    }
    assert_eq!(variable("u1").depends_on, ["x[1]", "x[2]", "psi_ref"]);
    assert_eq!(variable("u2").depends_on, ["x[5]", "x[6]", "phi_ref"]);
}

#[test]
fn start_gains_are_the_computed_ziegler_nichols_gains() {
    let model = PidFmu::new();
    let (psi, phi) = (
        PSI_ULTIMATE.classic_pid(-1.0, 1.0),
        PHI_ULTIMATE.classic_pid(-1.0, 1.0),
    );
    for (name, value) in [
        ("Kp_psi", psi.kp),
        ("Ti_psi", psi.ti),
        ("Td_psi", psi.td),
        ("Kp_phi", phi.kp),
        ("Ti_phi", phi.ti),
        ("Td_phi", phi.td),
        ("u1_min", -1.0),
        ("u1_max", 1.0),
        ("u2_min", -1.0),
        ("u2_max", 1.0),
    ] {
        assert_eq!(get_real(&model, name).to_bits(), value.to_bits(), "{name}");
    }
    // Independently of the tuning code's structure: 0.6 Ku, Tu/2, Tu/8 of the ultimate points.
    assert_eq!(get_real(&model, "Kp_psi"), 0.6 * PSI_ULTIMATE.gain);
    assert_eq!(get_real(&model, "Ti_phi"), PHI_ULTIMATE.period / 2.0);
    assert!((get_real(&model, "Kp_psi") - 0.6 * 0.2538).abs() < 1e-4);
    assert!((get_real(&model, "Td_phi") - 3.4455 / 8.0).abs() < 1e-4);
    for name in INPUTS {
        assert_eq!(get_real(&model, name), 0.0, "{name}");
    }
    model.validate().unwrap();
    let experiment = &PidFmu::declaration().default_experiment;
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
fn tunability_follows_the_documented_choice() {
    for name in PARAMETERS {
        let expected = if name.starts_with('u') {
            Variability::Tunable
        } else {
            Variability::Fixed
        };
        assert_eq!(variable(name).variability, expected, "{name}");
    }
}

#[test]
fn validate_names_the_offending_parameter() {
    let cases: &[(&str, f64, &str)] = &[
        ("Ti_psi", 0.0, "Ti_psi must be positive"),
        ("Ti_phi", -1.0, "Ti_phi must be positive"),
        ("Kp_psi", -0.1, "Kp_psi must be non-negative"),
        ("Td_phi", -0.2, "Td_phi must be non-negative"),
        ("Kp_phi", f64::NAN, "Kp_phi must be non-negative and finite"),
        (
            "Td_psi",
            f64::INFINITY,
            "Td_psi must be non-negative and finite",
        ),
        ("u1_min", 1.5, "u1_min = 1.5 must not exceed u1_max = 1"),
        ("u2_max", -2.0, "u2_min = -1 must not exceed u2_max = -2"),
        ("u2_min", f64::NEG_INFINITY, "u2_min must be finite"),
    ];
    for &(name, value, expected) in cases {
        let mut model = PidFmu::new();
        set_real(&mut model, name, value);
        let message = model.validate().expect_err(name);
        assert!(message.contains(expected), "{name} = {value}: {message:?}");
        assert!(message.starts_with("invalid PID parameters"), "{message}");
    }
    let mut model = PidFmu::new();
    set_real(&mut model, "Ti_psi", 0.0);
    set_real(&mut model, "u2_min", 3.0);
    let message = model.validate().unwrap_err();
    assert!(
        message.contains("Ti_psi") && message.contains("u2_min"),
        "{message}"
    );
}

#[test]
fn do_step_is_one_forward_euler_step_of_the_integrals() {
    let mut model = initialized();
    set_inputs(&mut model, &inputs_at(1234));
    model.compute_outputs();
    let (e_psi, e_phi) = (get_real(&model, "e_psi"), get_real(&model, "e_phi"));
    let inputs = inputs_at(1234);
    assert_eq!(e_psi, inputs[9] - inputs[0]);
    assert_eq!(e_phi, inputs[12] - inputs[4]);
    // Not saturated here (small errors), so both integrals move by h e.
    assert!(get_real(&model, "u1_raw").abs() < 1.0 && get_real(&model, "u2_raw").abs() < 1.0);
    let h = 0.01;
    model.do_step(0.0, h).unwrap();
    model.compute_outputs();
    assert_eq!(get_real(&model, "int_e_psi"), h * e_psi);
    assert_eq!(get_real(&model, "int_e_phi"), h * e_phi);
    // u moves by Kp h e / Ti with the inputs held.
    let moved = get_real(&model, "u1_raw");
    let kp = get_real(&model, "Kp_psi");
    let ti = get_real(&model, "Ti_psi");
    let td = get_real(&model, "Td_psi");
    let expected = kp * (e_psi + h * e_psi / ti) - kp * td * inputs[1];
    assert_eq!(moved, expected);
}

#[test]
fn a_saturating_error_freezes_the_integral_and_a_tunable_limit_acts_at_once() {
    let mut model = initialized();
    set_real(&mut model, "psi_ref", 20.0); // e = 20 rad: u1_raw = Kp 20 > 1
    model.compute_outputs();
    assert_eq!(get_real(&model, "u1"), 1.0);
    assert!(get_real(&model, "u1_raw") > 1.0);
    for k in 0..100 {
        model.compute_outputs();
        model.do_step(k as f64 * 1e-3, 1e-3).unwrap();
    }
    model.compute_outputs();
    assert_eq!(
        get_real(&model, "int_e_psi"),
        0.0,
        "wound up while saturated"
    );
    // Raising the limit above u_raw (tunable, validated) lets the integral run.
    let raw = get_real(&model, "u1_raw");
    set_real(&mut model, "u1_max", 2.0 * raw);
    model.validate().unwrap();
    model.compute_outputs();
    assert_eq!(get_real(&model, "u1"), raw);
    model.do_step(0.1, 1e-3).unwrap();
    model.compute_outputs();
    assert_eq!(get_real(&model, "int_e_psi"), 1e-3 * 20.0);
}

#[test]
fn compute_outputs_is_idempotent_and_leaves_the_state_alone() {
    let mut model = initialized();
    run(&mut model, 0, 300, 1e-3);
    set_inputs(&mut model, &inputs_at(300));
    let state_before = saved_bytes(&model);
    let first = output_bits(&mut model);
    let second = output_bits(&mut model);
    assert_eq!(first, second);
    assert_eq!(saved_bytes(&model), state_before);
}

#[test]
fn do_step_is_deterministic_and_accepts_variable_steps() {
    let (mut a, mut b) = (initialized(), initialized());
    let steps_a = run(&mut a, 0, 3000, 1e-3);
    let steps_b = run(&mut b, 0, 3000, 1e-3);
    assert_eq!(steps_a, steps_b);
    assert_ne!(steps_a[0], steps_a[2999]);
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
    assert!(model.state().is_finite() && model.state().psi != 0.0);
}

#[test]
fn state_saved_at_20_s_and_restored_reproduces_the_run_bit_for_bit() {
    let h = 1e-3;
    let mut original = initialized();
    set_real(&mut original, "u2_min", -0.4455); // a non-default parameter must travel too
    run(&mut original, 0, 20_000, h);
    let snapshot = saved_bytes(&original);
    let continued = run(&mut original, 20_000, 2000, h);

    let mut restored = PidFmu::new();
    fmi_export::variables::load_model(&mut restored, &mut StateReader::new(&snapshot)).unwrap();
    assert_eq!(saved_bytes(&restored), snapshot, "save(load(s)) == s");
    assert_eq!(get_real(&restored, "u2_min"), -0.4455);
    assert!(restored.is_running());
    let replayed = run(&mut restored, 20_000, 2000, h);
    assert_eq!(continued, replayed);
    // Layout: the count and every input and parameter (the layer's), then the model's own part:
    // version, the running flag, the two integrals.
    assert_eq!(snapshot.len(), 4 + 8 * (15 + 10) + 4 + 1 + 8 * 2);
}

#[test]
fn load_rejects_damaged_states() {
    let mut model = initialized();
    run(&mut model, 0, 10, 1e-3);
    let bytes = saved_bytes(&model);
    let truncated = &bytes[..bytes.len() - 3];
    let mut fresh = PidFmu::new();
    assert!(
        fmi_export::variables::load_model(&mut fresh, &mut StateReader::new(truncated))
            .unwrap_err()
            .contains("truncated")
    );
    // The model's layout version: before the running flag and the two integrals at the end.
    let mut wrong_version = bytes.clone();
    let version_at = bytes.len() - 4 - 1 - 16;
    wrong_version[version_at] = 99;
    assert!(
        fmi_export::variables::loaded_model::<PidFmu>(&mut StateReader::new(&wrong_version))
            .map(|_| ())
            .unwrap_err()
            .contains("version")
    );
}

#[test]
fn a_refused_step_leaves_the_model_unchanged() {
    let mut model = initialized();
    run(&mut model, 0, 100, 1e-3);
    // Also an input the law does not read: a NaN is bad input wherever it is.
    set_real(&mut model, "x[7]", f64::NAN);
    let before = saved_bytes(&model);
    let message = model.do_step(0.1, 1e-3).unwrap_err();
    assert!(message.contains("x[7]"), "{message}");
    assert_eq!(saved_bytes(&model), before);
    set_real(&mut model, "x[7]", 0.0);
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(model.do_step(0.1, h).is_err(), "step {h}");
    }
    // An integral that would overflow is refused too.
    set_real(&mut model, "psi_ref", 1e308);
    set_real(&mut model, "u1_max", f64::MAX);
    model.compute_outputs();
    let before = saved_bytes(&model);
    assert!(model.do_step(0.1, 1e10).unwrap_err().contains("non-finite"));
    assert_eq!(saved_bytes(&model), before);
    assert!(
        PidFmu::new().do_step(0.0, 1e-3).is_err(),
        "stepping before initialize"
    );
}

#[test]
fn initialize_restarts_the_integrals_from_zero() {
    let mut model = initialized();
    run(&mut model, 0, 500, 1e-3);
    assert_ne!(model.state().psi, 0.0);
    model.initialize(0.0).unwrap();
    assert_eq!((model.state().psi, model.state().phi), (0.0, 0.0));
}

#[test]
fn documentation_covers_law_tuning_presets_and_expectation() {
    let html = PidFmu::declaration().documentation_html;
    for needle in [
        "u_raw = Kp (e + I/Ti) - Kp Td w",
        "Ziegler-Nichols",
        "Kp = 0.6 Ku",
        "Tu/2",
        "Tu/8",
        "arg G(j w_u) = -pi",
        "paper",
        "robust",
        "-0.4455",
        "100 %",
    ] {
        assert!(html.contains(needle), "documentation lacks {needle:?}");
    }
    // The figures it quotes are the computed ones, at the quoted rounding.
    for (quoted, value, decimals) in [
        ("psi Ku = 0.2538", PSI_ULTIMATE.gain, 4),
        ("Tu = 1.764 s", PSI_ULTIMATE.period, 3),
        ("phi Ku = 1.3995", PHI_ULTIMATE.gain, 4),
        ("Tu = 3.445 s", PHI_ULTIMATE.period, 3),
    ] {
        assert!(html.contains(quoted), "documentation lacks {quoted:?}");
        let number: f64 = quoted
            .split(" = ")
            .nth(1)
            .unwrap()
            .trim_end_matches(" s")
            .parse()
            .unwrap();
        let scale = 10f64.powi(decimals);
        assert_eq!((value * scale).round() / scale, number, "{quoted}");
    }
}
