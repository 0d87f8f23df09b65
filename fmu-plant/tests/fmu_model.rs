#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! `Ce150Fmu` through the `fmi_export::Model` trait and its declaration, from plain Rust (the C ABI
//! is tested where the export layer is).
#![allow(clippy::unreachable)] // tests: a panic is a failed test, slices index known ASCII

use std::collections::HashSet;

use fmi_export::{Causality, Initial, Model, StateReader, StateWriter, Value, Variability};
use fmu_plant::fmu::vr;
use fmu_plant::model::{Ce150Parameters, integrate};
use fmu_plant::{CE150_DECLARATION, Ce150Fmu};

fn variable(name: &str) -> &'static fmi_export::Variable<Ce150Fmu> {
    CE150_DECLARATION
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

type Getter = fn(&Ce150Fmu) -> f64;
type Setter = fn(&mut Ce150Fmu, f64);

fn real_accessors(name: &str) -> (Getter, Option<Setter>) {
    match variable(name).value {
        Value::Real { get, set, .. } => (get, set),
        _ => panic!("{name} is not a Real"),
    }
}

fn get(model: &Ce150Fmu, name: &str) -> f64 {
    real_accessors(name).0(model)
}

fn set(model: &mut Ce150Fmu, name: &str, value: f64) {
    real_accessors(name)
        .1
        .unwrap_or_else(|| panic!("{name} has no setter"))(model, value);
}

/// Every settable variable's (name, getter, setter), in declaration order.
fn settable() -> Vec<(&'static str, Getter, Setter)> {
    CE150_DECLARATION
        .variables
        .iter()
        .filter_map(|v| match v.value {
            Value::Real {
                get,
                set: Some(set),
                ..
            } => Some((v.name, get, set)),
            _ => None,
        })
        .collect()
}

const STATE_NAMES: [&str; 9] = [
    "x[1]", "x[2]", "x[3]", "x[4]", "x[5]", "x[6]", "x[7]", "x[8]", "x[9]",
];
const INPUT_NAMES: [&str; 4] = ["u1", "u2", "d_psi", "d_phi"];
/// Table 2 of the paper, written out here independently of the model's `Default`.
const TABLE_2: [(&str, f64); 15] = [
    ("tau_g", 0.0383),
    ("a1", 0.186),
    ("b1", -0.0445),
    ("a2", 0.033),
    ("b2", 0.0294),
    ("b_psi", 0.005),
    ("I_psi", 0.00437),
    ("b_phi", 0.00869),
    ("I_phi", 0.00414),
    ("T1", 0.1),
    ("T2", 0.25),
    ("k_r", -0.00891),
    ("t_or", 2.7),
    ("t_pr", 0.75),
    ("k_gyro", 0.015),
];

// ---------------------------------------------------------------------------------------------
// (g) the declaration

#[test]
fn declaration_has_exactly_the_design_note_variables() {
    let names: Vec<&str> = CE150_DECLARATION.variables.iter().map(|v| v.name).collect();
    let unique: HashSet<&str> = names.iter().copied().collect();
    assert_eq!(unique.len(), names.len(), "duplicate names in {names:?}");
    let mut expected: HashSet<&str> = HashSet::new();
    expected.extend(STATE_NAMES);
    expected.extend(["psi", "phi"]);
    expected.extend(INPUT_NAMES);
    expected.extend(TABLE_2.iter().map(|(n, _)| *n));
    expected.extend(["u_min", "u_max", "max_step"]);
    assert_eq!(unique, expected);
}

#[test]
fn value_references_are_unique_and_follow_the_documented_layout() {
    let vrs: Vec<u32> = CE150_DECLARATION
        .variables
        .iter()
        .map(|v| v.value_reference)
        .collect();
    let unique: HashSet<u32> = vrs.iter().copied().collect();
    assert_eq!(
        unique.len(),
        vrs.len(),
        "duplicate value references {vrs:?}"
    );
    // All Reals, numbered 0.. without gaps, in declaration order.
    assert_eq!(vrs, (0..33).collect::<Vec<u32>>());
    for (i, name) in STATE_NAMES.iter().enumerate() {
        assert_eq!(variable(name).value_reference, i as u32, "{name}");
        assert_eq!(variable(name).value_reference, vr::X[i]);
    }
    assert_eq!(variable("psi").value_reference, vr::PSI);
    assert_eq!(variable("phi").value_reference, vr::PHI);
    assert_eq!(variable("u1").value_reference, vr::U1);
    assert_eq!(variable("d_phi").value_reference, vr::D_PHI);
    assert_eq!(variable("tau_g").value_reference, vr::TAU_G);
    assert_eq!(variable("k_gyro").value_reference, vr::K_GYRO);
    assert_eq!(variable("max_step").value_reference, vr::MAX_STEP);
    for v in CE150_DECLARATION.variables {
        assert!(
            matches!(v.value, Value::Real { .. }),
            "{} is not a Real",
            v.name
        );
    }
}

#[test]
fn causality_variability_initial_and_settability_are_consistent() {
    for v in CE150_DECLARATION.variables {
        let has_setter = matches!(v.value, Value::Real { set: Some(_), .. });
        match v.causality {
            Causality::Input => {
                assert!(has_setter, "input {} has no setter", v.name);
                assert_eq!(v.variability, Variability::Continuous, "{}", v.name);
                assert_eq!(v.initial, None, "{}: inputs take no initial", v.name);
            }
            Causality::Parameter => {
                assert!(has_setter, "parameter {} has no setter", v.name);
                assert_eq!(v.variability, Variability::Fixed, "{}", v.name);
                assert_eq!(v.initial, Some(Initial::Exact), "{}", v.name);
            }
            Causality::Output => {
                assert_eq!(v.variability, Variability::Continuous, "{}", v.name);
                assert!(
                    v.depends_on.is_empty(),
                    "{}: the plant has no feedthrough",
                    v.name
                );
                let exact = v.initial == Some(Initial::Exact);
                assert_eq!(
                    has_setter, exact,
                    "{}: an output is settable exactly when its initial is exact",
                    v.name
                );
            }
            other => panic!("{}: unexpected causality {other:?}", v.name),
        }
        if v.causality != Causality::Output {
            assert!(v.depends_on.is_empty(), "{}", v.name);
        }
        assert!(!v.description.is_empty(), "{} has no description", v.name);
    }
    for name in STATE_NAMES {
        assert_eq!(variable(name).causality, Causality::Output);
        assert_eq!(variable(name).initial, Some(Initial::Exact), "{name}");
    }
    for name in ["psi", "phi"] {
        assert_eq!(variable(name).causality, Causality::Output);
        assert!(
            real_accessors(name).1.is_none(),
            "{name} must not be settable"
        );
    }
    for name in INPUT_NAMES {
        assert_eq!(variable(name).causality, Causality::Input, "{name}");
    }
}

#[test]
fn units_are_declared_and_match_the_design_note() {
    let declared: HashSet<&str> = CE150_DECLARATION.units.iter().map(|u| u.name).collect();
    assert_eq!(
        declared.len(),
        CE150_DECLARATION.units.len(),
        "duplicate unit"
    );
    for v in CE150_DECLARATION.variables {
        let Value::Real { unit, .. } = v.value else {
            unreachable!()
        };
        let unit = unit.unwrap_or_else(|| panic!("{} has no unit", v.name));
        assert!(
            declared.contains(unit),
            "{}: unit {unit} is not declared",
            v.name
        );
    }
    let unit_of = |name: &str| match variable(name).value {
        Value::Real { unit, .. } => unit.unwrap(),
        _ => unreachable!(),
    };
    let expected = [
        ("x[1]", "rad"),
        ("x[2]", "rad/s"),
        ("x[3]", "MU"),
        ("x[4]", "MU"),
        ("x[5]", "rad"),
        ("x[6]", "rad/s"),
        ("x[7]", "MU"),
        ("x[8]", "MU"),
        ("x[9]", "N.m"),
        ("psi", "rad"),
        ("phi", "rad"),
        ("u1", "MU"),
        ("u2", "MU"),
        ("d_psi", "rad/s2"),
        ("d_phi", "rad/s2"),
        ("tau_g", "N.m"),
        ("a1", "N.m/MU2"),
        ("b1", "N.m/MU"),
        ("a2", "N.m/MU2"),
        ("b2", "N.m/MU"),
        ("b_psi", "kg.m2/s"),
        ("I_psi", "kg.m2"),
        ("b_phi", "kg.m2/s"),
        ("I_phi", "kg.m2"),
        ("T1", "s"),
        ("T2", "s"),
        ("k_r", "N.m/MU"),
        ("t_or", "s"),
        ("t_pr", "s"),
        ("u_min", "MU"),
        ("u_max", "MU"),
        ("max_step", "s"),
    ];
    for (name, unit) in expected {
        assert_eq!(unit_of(name), unit, "{name}");
    }
    // SI exponents [kg, m, s, A, K, mol, cd, rad].
    let base = |name: &str| {
        CE150_DECLARATION
            .units
            .iter()
            .find(|u| u.name == name)
            .unwrap()
            .base
    };
    assert_eq!(base("MU"), [0; 8]);
    assert_eq!(base("rad"), [0, 0, 0, 0, 0, 0, 0, 1]);
    assert_eq!(base("rad/s2"), [0, 0, -2, 0, 0, 0, 0, 1]);
    assert_eq!(base("N.m"), [1, 2, -2, 0, 0, 0, 0, 0]);
    assert_eq!(base("N.m/MU2"), base("N.m"));
    assert_eq!(base("kg.m2/s"), [1, 2, -1, 0, 0, 0, 0, 0]);
    assert_eq!(base("kg.m2"), [1, 2, 0, 0, 0, 0, 0, 0]);
    assert_eq!(base("s"), [0, 0, 1, 0, 0, 0, 0, 0]);
    for u in CE150_DECLARATION.units {
        assert_eq!(u.factor, 1.0, "{}", u.name);
    }
}

#[test]
fn metadata_and_default_experiment() {
    let d = <Ce150Fmu as Model>::declaration();
    assert!(std::ptr::eq(d, &CE150_DECLARATION));
    assert_eq!(d.model_identifier, "CE150");
    assert_eq!(d.model_name, "CE150");
    assert_eq!(d.author, "CE150-FISC developers");
    assert_eq!(d.version, "0.1.0");
    assert_eq!(d.license, "MIT OR Apache-2.0");
    assert!(!d.description.is_empty());
    assert!(d.enumerations.is_empty());
    assert_eq!(d.default_experiment.start_time, 0.0);
    assert_eq!(d.default_experiment.stop_time, 50.0);
    assert_eq!(d.default_experiment.step_size, 1e-3);
    for needle in [
        "<pre>",
        "tau_g sin(x1)",
        "k_gyro cos(x1) x6 u1",
        "ceil(h",
        "-0.4455",
    ] {
        assert!(
            d.documentation_html.contains(needle),
            "documentation lacks {needle}"
        );
    }
}

#[test]
fn start_values_are_table_2_and_rest() {
    let m = Ce150Fmu::new();
    for (name, value) in TABLE_2 {
        assert_eq!(get(&m, name), value, "{name}");
    }
    assert_eq!(get(&m, "u_min"), -1.0);
    assert_eq!(get(&m, "u_max"), 1.0);
    assert_eq!(get(&m, "max_step"), 1e-3);
    for name in STATE_NAMES
        .iter()
        .chain(&INPUT_NAMES)
        .chain(&["psi", "phi"])
    {
        assert_eq!(get(&m, name), 0.0, "{name}");
    }
}

/// Each setter writes its own variable and nothing else (a copy-paste slip in the accessor
/// macros would show here), and psi/phi mirror x[1]/x[5].
#[test]
fn every_setter_writes_only_its_own_variable() {
    let all = settable();
    assert_eq!(all.len(), 31); // 9 states + 4 inputs + 18 parameters
    for (k, (name, getter, setter)) in all.iter().enumerate() {
        let mut m = Ce150Fmu::new();
        let before: Vec<f64> = all.iter().map(|(_, g, _)| g(&m)).collect();
        let value = 1000.0 + k as f64 + 0.125;
        setter(&mut m, value);
        assert_eq!(getter(&m), value, "{name} does not read back");
        for (j, (other, g, _)) in all.iter().enumerate() {
            if j != k {
                assert_eq!(
                    g(&m).to_bits(),
                    before[j].to_bits(),
                    "setting {name} changed {other}"
                );
            }
        }
        assert_eq!(get(&m, "psi"), get(&m, "x[1]"));
        assert_eq!(get(&m, "phi"), get(&m, "x[5]"));
    }
}

// ---------------------------------------------------------------------------------------------
// (f) the Model trait

#[test]
fn validate_accepts_the_defaults() {
    assert_eq!(Ce150Fmu::new().validate(), Ok(()));
}

#[test]
fn validate_rejects_bad_parameters_with_clear_messages() {
    let cases: [(&str, f64, &str); 11] = [
        ("T1", 0.0, "T1"),
        ("T2", -0.25, "T2"),
        ("t_pr", 0.0, "t_pr"),
        ("I_psi", 0.0, "I_psi"),
        ("I_phi", -0.004, "I_phi"),
        ("max_step", 0.0, "max_step"),
        ("max_step", -1e-3, "max_step"),
        ("tau_g", f64::NAN, "tau_g must be finite"),
        ("k_gyro", f64::INFINITY, "k_gyro must be finite"),
        ("u_max", -2.0, "u_min must not exceed u_max"),
        ("T1", f64::NEG_INFINITY, "T1 must be finite"),
    ];
    for (name, value, needle) in cases {
        let mut m = Ce150Fmu::new();
        set(&mut m, name, value);
        let message = m.validate().expect_err(name);
        assert!(
            message.contains(needle),
            "{name} = {value}: message {message:?}"
        );
    }
    let mut m = Ce150Fmu::new();
    set(&mut m, "T1", 0.0);
    set(&mut m, "u_min", 0.5);
    set(&mut m, "u_max", 0.2);
    let message = m.validate().unwrap_err();
    assert!(
        message.contains("T1") && message.contains("u_max"),
        "{message}"
    );
    // Equal bounds are a legal (if odd) actuator: the command is constant.
    let mut m = Ce150Fmu::new();
    set(&mut m, "u_min", 0.3);
    set(&mut m, "u_max", 0.3);
    assert_eq!(m.validate(), Ok(()));
}

#[test]
fn validate_rejects_a_non_finite_state_or_input() {
    let mut m = Ce150Fmu::new();
    set(&mut m, "x[3]", f64::NAN);
    assert!(m.validate().unwrap_err().contains("x[3]"));
    let mut m = Ce150Fmu::new();
    set(&mut m, "d_phi", f64::INFINITY);
    assert!(m.validate().unwrap_err().contains("d_phi"));
}

#[test]
fn initialize_and_do_step_advance_time_and_state() {
    let mut m = Ce150Fmu::new();
    set(&mut m, "x[1]", 0.2);
    m.initialize(1.5).unwrap();
    assert_eq!(m.time, 1.5);
    set(&mut m, "u1", 0.4);
    set(&mut m, "u2", 0.1);
    m.do_step(1.5, 0.01).unwrap();
    assert_eq!(m.time, 1.51);

    // The same as integrating the model directly.
    let mut x = [0.0; 9];
    x[0] = 0.2;
    integrate(&m.params, &mut x, &m.inputs, 0.01).unwrap();
    assert_eq!(m.x, x);
    assert_ne!(get(&m, "x[4]"), 0.0);
    assert_eq!(get(&m, "psi"), m.x[0]);
}

#[test]
fn do_step_failure_leaves_the_model_unchanged() {
    // A state that overflows: a1 x3^2 is infinite.
    let mut m = Ce150Fmu::new();
    m.initialize(0.0).unwrap();
    set(&mut m, "u1", 0.5);
    m.do_step(0.0, 0.001).unwrap();
    set(&mut m, "x[3]", 1e200);
    let before = m.clone();
    let message = m.do_step(0.001, 0.001).unwrap_err();
    assert!(
        message.contains("x[") && message.contains("not taken"),
        "{message}"
    );
    assert_eq!(m, before);

    // Refused step sizes.
    let mut m = Ce150Fmu::new();
    set(&mut m, "u1", 0.5);
    m.do_step(0.0, 0.01).unwrap();
    let before = m.clone();
    for step in [-0.001, f64::NAN, f64::INFINITY, 1e7] {
        let message = m.do_step(0.01, step).unwrap_err();
        assert!(message.contains("cannot step"), "{message}");
        assert_eq!(m, before, "step {step}");
    }
    // A NaN input is not clipped away: the step fails. (NaN != NaN: compare the saved bits.)
    set(&mut m, "u2", f64::NAN);
    let before = save(&m);
    assert!(m.do_step(0.01, 0.001).is_err());
    assert_eq!(save(&m), before);
    assert_eq!(m.x, before_x(&before));
}

/// A model with every saved value distinct from its default.
fn scrambled_model() -> Ce150Fmu {
    let mut m = Ce150Fmu::new();
    for (k, (_, getter, setter)) in settable().iter().enumerate() {
        let value = getter(&m) * 1.0625 + 0.001 * (k as f64 + 1.0);
        setter(&mut m, value);
    }
    m.time = 12.345;
    m
}

/// The state vector inside a saved buffer (count, 9 states first in declaration order).
fn before_x(bytes: &[u8]) -> [f64; 9] {
    let mut reader = StateReader::new(bytes);
    assert_eq!(reader.u32().unwrap(), 31);
    let mut x = [0.0; 9];
    reader.f64s(&mut x).unwrap();
    x
}

fn save(m: &Ce150Fmu) -> Vec<u8> {
    let mut writer = StateWriter::new();
    fmi_export::variables::save_model(m, &mut writer);
    writer.into_bytes()
}

#[test]
fn save_and_load_round_trip_bit_exactly() {
    let original = scrambled_model();
    let bytes = save(&original);
    // count + 31 settable variables + the time (the model's own part)
    assert_eq!(bytes.len(), 4 + 8 * 32);
    let mut restored = Ce150Fmu::new();
    let mut reader = StateReader::new(&bytes);
    fmi_export::variables::load_model(&mut restored, &mut reader).unwrap();
    assert_eq!(reader.remaining(), 0);
    assert_eq!(restored, original);
    for (name, getter, _) in settable() {
        assert_eq!(
            getter(&restored).to_bits(),
            getter(&original).to_bits(),
            "{name}"
        );
    }
    assert_eq!(restored.time.to_bits(), original.time.to_bits());
    assert_eq!(save(&restored), bytes);

    // Negative zero and subnormals survive too (bits, not values).
    let mut odd = Ce150Fmu::new();
    set(&mut odd, "d_psi", -0.0);
    set(&mut odd, "x[9]", f64::MIN_POSITIVE / 4.0);
    let mut back = Ce150Fmu::new();
    fmi_export::variables::load_model(&mut back, &mut StateReader::new(&save(&odd))).unwrap();
    assert_eq!(back.inputs.d_psi.to_bits(), (-0.0f64).to_bits());
    assert_eq!(back.x[8].to_bits(), (f64::MIN_POSITIVE / 4.0).to_bits());
}

#[test]
fn a_restored_model_continues_bit_identically() {
    let mut a = Ce150Fmu::new();
    a.initialize(0.0).unwrap();
    set(&mut a, "u1", 0.45);
    set(&mut a, "u2", -0.2);
    let mut t = 0.0;
    for _ in 0..500 {
        a.do_step(t, 1e-3).unwrap();
        t = a.time;
    }
    let bytes = save(&a);
    let mut b = Ce150Fmu::new();
    fmi_export::variables::load_model(&mut b, &mut StateReader::new(&bytes)).unwrap();
    for _ in 0..500 {
        a.do_step(a.time, 1e-3).unwrap();
        b.do_step(b.time, 1e-3).unwrap();
    }
    assert_eq!(a, b);
    assert!(a.x[0] != 0.0 && a.x[4] != 0.0);
}

#[test]
fn load_rejects_bad_buffers_and_leaves_the_model_unchanged() {
    let bytes = save(&scrambled_model());
    for cut in [0, 3, 4, 100, bytes.len() - 1] {
        let mut m = Ce150Fmu::new();
        let err = fmi_export::variables::load_model(&mut m, &mut StateReader::new(&bytes[..cut]))
            .unwrap_err();
        assert!(err.contains("truncated"), "cut {cut}: {err}");
        assert_eq!(m, Ce150Fmu::new(), "cut {cut}");
    }
    let mut wrong_count = bytes.clone();
    wrong_count[0] = 7;
    let mut m = Ce150Fmu::new();
    let err =
        fmi_export::variables::load_model(&mut m, &mut StateReader::new(&wrong_count)).unwrap_err();
    assert!(err.contains("holds 7 variables"), "{err}");
    assert_eq!(m, Ce150Fmu::new());
}

/// The parameter struct behind the FMU is the model's: the defaults agree.
#[test]
fn fmu_defaults_are_the_model_defaults() {
    assert_eq!(Ce150Fmu::new().params, Ce150Parameters::default());
}
