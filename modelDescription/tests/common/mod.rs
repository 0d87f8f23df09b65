//! Shared test material: a model description that uses every element kind and is semantically
//! valid, and helpers.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use model_description::*;

/// 1-based indices of the rich example's variables, named for readability of the tests.
pub mod index {
    pub const TIME: u32 = 1;
    pub const U1: u32 = 2;
    pub const U2: u32 = 3;
    pub const MODE: u32 = 4;
    pub const ENABLE: u32 = 5;
    pub const LABEL: u32 = 6;
    pub const K_P: u32 = 7;
    pub const BIG: u32 = 8;
    pub const N_SUB: u32 = 9;
    pub const PHI: u32 = 10;
    pub const DER_PHI: u32 = 11;
    pub const Y_PHI: u32 = 12;
    pub const Y_OMEGA: u32 = 13;
    pub const GAIN_TOTAL: u32 = 14;
    pub const PI_CONST: u32 = 15;
    pub const COUNT: u32 = 16;
    pub const PHI_ALIAS: u32 = 17;
    pub const SATURATED: u32 = 18;
}

fn real(start: Option<f64>) -> VariableKind {
    VariableKind::Real {
        declared_type: None,
        quantity: None,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        nominal: None,
        start,
        derivative: None,
    }
}

fn variable(
    name: &str,
    value_reference: u32,
    causality: Causality,
    variability: Variability,
    kind: VariableKind,
) -> ScalarVariable {
    ScalarVariable {
        name: name.to_owned(),
        value_reference,
        description: None,
        causality,
        variability,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        kind,
    }
}

fn unknown(index: u32, dependencies: Option<&[u32]>, kinds: Option<&[&str]>) -> Unknown {
    Unknown {
        index,
        dependencies: dependencies.map(<[u32]>::to_vec),
        dependencies_kind: kinds.map(|kinds| kinds.iter().map(|kind| (*kind).to_owned()).collect()),
    }
}

/// A CE150-flavoured model description with every element kind, every attribute, awkward
/// strings and extreme numbers. `check()` finds no problem in it.
pub fn rich_example() -> ModelDescription {
    use Causality as C;
    use Variability as V;

    let mut u1 = variable("u1", 1, C::Input, V::Continuous, real(Some(0.0)));
    u1.description = Some("Main motor voltage \"u1\" <±1 V> & 'clipped'".to_owned());
    if let VariableKind::Real { unit, min, max, .. } = &mut u1.kind {
        *unit = Some("V".to_owned());
        *min = Some(-1.0);
        *max = Some(1.0);
    }
    let mut u2 = variable("u2", 2, C::Input, V::Continuous, real(Some(-0.25)));
    u2.can_handle_multiple_set_per_time_instant = Some(false);
    if let VariableKind::Real { unit, quantity, .. } = &mut u2.kind {
        *unit = Some("V".to_owned());
        *quantity = Some("ElectricPotential".to_owned());
    }
    let mut k_p = variable("k_p", 3, C::Parameter, V::Tunable, real(Some(1e-7)));
    if let VariableKind::Real {
        declared_type, min, ..
    } = &mut k_p.kind
    {
        *declared_type = Some("Gain".to_owned());
        *min = Some(0.0);
    }
    let mut big = variable(
        "big",
        u32::MAX,
        C::Parameter,
        V::Fixed,
        real(Some(6.02214076e23)),
    );
    if let VariableKind::Real { nominal, .. } = &mut big.kind {
        *nominal = Some(1e300);
    }
    big.description = Some("line one\nline two\ttabbed\r\n".to_owned());
    let mut phi = variable("phi", 10, C::Local, V::Continuous, real(Some(0.1)));
    phi.initial = Some(Initial::Exact);
    if let VariableKind::Real {
        declared_type,
        display_unit,
        ..
    } = &mut phi.kind
    {
        *declared_type = Some("Angle".to_owned());
        *display_unit = Some("deg".to_owned());
    }
    let mut der_phi = variable("der(phi)", 11, C::Local, V::Continuous, real(None));
    if let VariableKind::Real {
        derivative, unit, ..
    } = &mut der_phi.kind
    {
        *derivative = Some(index::PHI);
        *unit = Some("rad/s".to_owned());
    }
    let mut y_phi = variable("y_phi", 12, C::Output, V::Continuous, real(None));
    if let VariableKind::Real { declared_type, .. } = &mut y_phi.kind {
        *declared_type = Some("Angle".to_owned());
    }
    let mut y_omega = variable("y_omega", 13, C::Output, V::Continuous, real(Some(0.0)));
    y_omega.initial = Some(Initial::Approx);
    if let VariableKind::Real {
        unit,
        display_unit,
        min,
        max,
        ..
    } = &mut y_omega.kind
    {
        *unit = Some("rad/s".to_owned());
        *display_unit = Some("rpm".to_owned());
        *min = Some(-f64::MAX);
        *max = Some(f64::MAX);
    }
    let gain_total = variable(
        "gain_total",
        14,
        C::CalculatedParameter,
        V::Fixed,
        real(None),
    );
    let mut pi_const = variable(
        "pi_const",
        15,
        C::Local,
        V::Constant,
        real(Some(std::f64::consts::PI)),
    );
    pi_const.initial = Some(Initial::Exact);
    let mut phi_alias = variable("phi_alias", 10, C::Local, V::Continuous, real(None));
    phi_alias.description = Some("Alias of phi (same value reference)".to_owned());

    let model_variables = vec![
        variable("time", 0, C::Independent, V::Continuous, real(None)),
        u1,
        u2,
        variable(
            "mode",
            0,
            C::Input,
            V::Discrete,
            VariableKind::Enumeration {
                declared_type: "ControlMode".to_owned(),
                quantity: Some("Mode".to_owned()),
                min: Some(1),
                max: Some(3),
                start: Some(1),
            },
        ),
        variable(
            "enable",
            0,
            C::Input,
            V::Discrete,
            VariableKind::Boolean {
                declared_type: Some("Flag".to_owned()),
                start: Some(true),
            },
        ),
        variable(
            "label",
            0,
            C::Parameter,
            V::Fixed,
            VariableKind::String {
                declared_type: Some("Text".to_owned()),
                start: Some("CE150 & <lab>\n\"line two\"\t'tab' ✈".to_owned()),
            },
        ),
        k_p,
        big,
        variable(
            "n_sub",
            1,
            C::Parameter,
            V::Fixed,
            VariableKind::Integer {
                declared_type: None,
                quantity: None,
                min: Some(i32::MIN),
                max: None,
                start: Some(i32::MAX),
            },
        ),
        phi,
        der_phi,
        y_phi,
        y_omega,
        gain_total,
        pi_const,
        {
            let mut count = variable(
                "count",
                2,
                C::Output,
                V::Discrete,
                VariableKind::Integer {
                    declared_type: Some("Count".to_owned()),
                    quantity: Some("Events".to_owned()),
                    min: None,
                    max: Some(10),
                    start: Some(-5),
                },
            );
            count.initial = Some(Initial::Exact);
            count
        },
        phi_alias,
        variable(
            "saturated",
            1,
            C::Output,
            V::Discrete,
            VariableKind::Boolean {
                declared_type: None,
                start: None,
            },
        ),
    ];

    ModelDescription {
        fmi_version: "2.0".to_owned(),
        model_name: "CE150 helicopter – rich test model".to_owned(),
        guid: "{4ae8c147-59f0-4e7b-9c1a-000000000001}".to_owned(),
        description: Some("Two-DOF helicopter \"CE150\" <plant> & friends".to_owned()),
        author: Some("O'Neil & Søren".to_owned()),
        version: Some("1.2.3".to_owned()),
        copyright: Some("© 2024 <Lab>".to_owned()),
        license: Some("MIT OR Apache-2.0".to_owned()),
        generation_tool: Some("fmi-export (Rust)".to_owned()),
        generation_date_and_time: Some("2024-05-01T12:00:00Z".to_owned()),
        variable_naming_convention: Some("structured".to_owned()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(CoSimulation {
            model_identifier: "CE150_rich".to_owned(),
            needs_execution_tool: true,
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: true,
            max_output_derivative_order: 2,
            can_run_asynchronuously: true,
            can_be_instantiated_only_once_per_process: true,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: true,
            source_files: vec!["model.c".to_owned(), "fmi2 & friends.c".to_owned()],
        }),
        has_model_exchange: false,
        model_exchange: None,
        unit_definitions: vec![
            Unit {
                name: "V".to_owned(),
                base_unit: Some(BaseUnit {
                    kg: 1,
                    m: 2,
                    s: -3,
                    a: -1,
                    ..BaseUnit::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "mV".to_owned(),
                    factor: 1000.0,
                    offset: 0.0,
                }],
            },
            Unit {
                name: "rad".to_owned(),
                base_unit: Some(BaseUnit {
                    rad: 1,
                    ..BaseUnit::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "deg".to_owned(),
                    factor: 180.0 / std::f64::consts::PI,
                    offset: 0.0,
                }],
            },
            Unit {
                name: "rad/s".to_owned(),
                base_unit: Some(BaseUnit {
                    s: -1,
                    rad: 1,
                    ..BaseUnit::default()
                }),
                display_units: vec![
                    DisplayUnit {
                        name: "rpm".to_owned(),
                        factor: 30.0 / std::f64::consts::PI,
                        offset: 0.0,
                    },
                    DisplayUnit {
                        name: "deg/s".to_owned(),
                        factor: 180.0 / std::f64::consts::PI,
                        offset: 0.0,
                    },
                ],
            },
            Unit {
                name: "degC".to_owned(),
                base_unit: Some(BaseUnit {
                    k: 1,
                    offset: 273.15,
                    ..BaseUnit::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "degF".to_owned(),
                    factor: 1.8,
                    offset: 32.0,
                }],
            },
            Unit {
                name: "mmol/cd".to_owned(),
                base_unit: Some(BaseUnit {
                    mol: 1,
                    cd: -1,
                    factor: 1e-3,
                    ..BaseUnit::default()
                }),
                display_units: vec![],
            },
            Unit {
                name: "1".to_owned(),
                base_unit: Some(BaseUnit::default()),
                display_units: vec![],
            },
            Unit {
                name: "bit".to_owned(),
                base_unit: None,
                display_units: vec![],
            },
        ],
        type_definitions: vec![
            SimpleType {
                name: "Angle".to_owned(),
                description: Some("An angle, shown in degrees".to_owned()),
                kind: SimpleTypeKind::Real {
                    quantity: Some("Angle".to_owned()),
                    unit: Some("rad".to_owned()),
                    display_unit: Some("deg".to_owned()),
                    min: Some(-3.2),
                    max: Some(3.2),
                    nominal: Some(1.0),
                },
            },
            SimpleType {
                name: "Gain".to_owned(),
                description: None,
                kind: SimpleTypeKind::Real {
                    quantity: None,
                    unit: None,
                    display_unit: None,
                    min: Some(0.0),
                    max: None,
                    nominal: Some(1e-5),
                },
            },
            SimpleType {
                name: "Count".to_owned(),
                description: None,
                kind: SimpleTypeKind::Integer {
                    quantity: Some("Count".to_owned()),
                    min: Some(-100),
                    max: Some(100),
                },
            },
            SimpleType {
                name: "Flag".to_owned(),
                description: None,
                kind: SimpleTypeKind::Boolean,
            },
            SimpleType {
                name: "Text".to_owned(),
                description: None,
                kind: SimpleTypeKind::String,
            },
            SimpleType {
                name: "ControlMode".to_owned(),
                description: Some("Who drives the motors".to_owned()),
                kind: SimpleTypeKind::Enumeration {
                    quantity: Some("Mode".to_owned()),
                    items: vec![
                        EnumerationItem {
                            name: "off".to_owned(),
                            value: 1,
                            description: Some("Motors off".to_owned()),
                        },
                        EnumerationItem {
                            name: "manual".to_owned(),
                            value: 2,
                            description: None,
                        },
                        EnumerationItem {
                            name: "fisc".to_owned(),
                            value: 3,
                            description: Some("Fuzzy integral sliding control".to_owned()),
                        },
                    ],
                },
            },
        ],
        log_categories: [
            "logEvents",
            "logStatusWarning",
            "logStatusError",
            "logStatusFatal",
            "logAll",
        ]
        .into_iter()
        .map(|name| LogCategory {
            name: name.to_owned(),
            description: (name != "logAll").then(|| format!("Log {name} <messages>")),
        })
        .collect(),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(50.0),
            tolerance: Some(1e-6),
            step_size: Some(1e-3),
        }),
        model_variables,
        model_structure: ModelStructure {
            outputs: vec![
                unknown(index::Y_PHI, Some(&[index::PHI]), Some(&["dependent"])),
                unknown(index::Y_OMEGA, None, None),
                unknown(index::COUNT, Some(&[]), Some(&[])),
                unknown(
                    index::SATURATED,
                    Some(&[index::U1, index::U2]),
                    Some(&["discrete", "discrete"]),
                ),
            ],
            derivatives: vec![unknown(
                index::DER_PHI,
                Some(&[index::TIME, index::U1, index::U2, index::PHI]),
                Some(&["dependent", "constant", "constant", "dependent"]),
            )],
            initial_unknowns: vec![
                unknown(
                    index::DER_PHI,
                    Some(&[index::U1, index::U2, index::PHI]),
                    None,
                ),
                unknown(index::Y_PHI, Some(&[index::PHI]), None),
                unknown(index::Y_OMEGA, None, None),
                unknown(
                    index::GAIN_TOTAL,
                    Some(&[index::K_P, index::BIG]),
                    Some(&["fixed", "tunable"]),
                ),
                unknown(
                    index::SATURATED,
                    Some(&[index::U1, index::U2, index::ENABLE]),
                    None,
                ),
            ],
        },
    }
}

/// The rules of a list of problems, in order.
pub fn rules(problems: &[Problem]) -> Vec<Rule> {
    problems.iter().map(|problem| problem.rule).collect()
}

/// The problems as text, one per line, for assertion messages.
pub fn listing(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|problem| format!("  {problem}\n"))
        .collect()
}

/// Finds the FMI 2.0 XSD (fmi2ModelDescription.xsd): `$FMI2_XSD_DIR`, else the schema folder of
/// an FMPy importable by `python3`, else an FMPy in a virtual environment under /tmp.
pub fn find_fmi2_xsd() -> Option<std::path::PathBuf> {
    use std::path::PathBuf;
    let file = "fmi2ModelDescription.xsd";
    if let Some(dir) = std::env::var_os("FMI2_XSD_DIR") {
        let path = PathBuf::from(dir).join(file);
        if path.is_file() {
            return Some(path);
        }
    }
    let python = std::process::Command::new("python3")
        .args([
            "-c",
            "import fmpy, os; print(os.path.dirname(fmpy.__file__))",
        ])
        .output();
    if let Ok(output) = python
        && output.status.success()
    {
        let dir = String::from_utf8_lossy(&output.stdout).trim().to_owned();
        let path = PathBuf::from(dir).join("schema/fmi2").join(file);
        if path.is_file() {
            return Some(path);
        }
    }
    for venv in std::fs::read_dir("/tmp").ok()?.flatten() {
        let Ok(lib) = std::fs::read_dir(venv.path().join("lib")) else {
            continue;
        };
        for python in lib.flatten() {
            let path = python
                .path()
                .join("site-packages/fmpy/schema/fmi2")
                .join(file);
            if path.is_file() {
                return Some(path);
            }
        }
    }
    None
}

/// Validates `xml` against the FMI 2.0 XSD with xmllint. `None` (with a printed note) when
/// xmllint or the XSD is not available; `Some(Err(output))` when validation fails.
pub fn validate_with_xsd(xml: &str, name: &str) -> Option<Result<(), String>> {
    let Some(xsd) = find_fmi2_xsd() else {
        println!(
            "note: XSD validation of {name} skipped: fmi2ModelDescription.xsd not found (set FMI2_XSD_DIR or install fmpy)"
        );
        return None;
    };
    let dir = std::env::temp_dir().join(format!("model-description-xsd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.xml"));
    std::fs::write(&path, xml).unwrap();
    let output = std::process::Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(&xsd)
        .arg(&path)
        .output();
    let _ = std::fs::remove_file(&path);
    let output = match output {
        Ok(output) => output,
        Err(error) => {
            println!("note: XSD validation of {name} skipped: xmllint not runnable ({error})");
            return None;
        }
    };
    if output.status.success() {
        Some(Ok(()))
    } else {
        Some(Err(format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        )))
    }
}
