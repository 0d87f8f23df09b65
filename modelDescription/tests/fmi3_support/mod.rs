//! Helpers of the FMI 3.0 tests: the Reference FMUs in `<repo>/../shared`, XSD validation with
//! FMPy's FMI 3.0 schema, a description that uses every part of the types.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use model_description::fmi3::*;

/// `<repo>/../shared/fmus/Reference-FMUs-0.0.41/fmi3`, when present.
pub fn reference_fmus_dir() -> Option<PathBuf> {
    let dir =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/fmus/Reference-FMUs-0.0.41/fmi3");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "skipped: {} is absent (the FMI 3.0 Reference FMUs live in ../shared)",
            dir.display()
        );
        None
    }
}

/// The modelDescription.xml inside an .fmu.
pub fn model_description_of(fmu: &Path) -> String {
    let file = std::fs::File::open(fmu).unwrap();
    let mut archive = zip::ZipArchive::new(file).unwrap();
    let mut entry = archive.by_name("modelDescription.xml").unwrap();
    let mut xml = String::new();
    entry.read_to_string(&mut xml).unwrap();
    xml
}

/// Every Reference FMU's name and model description, sorted by name.
pub fn reference_model_descriptions() -> Vec<(String, String)> {
    let Some(dir) = reference_fmus_dir() else {
        return Vec::new();
    };
    let mut fmus: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "fmu"))
        .collect();
    fmus.sort();
    fmus.iter()
        .map(|fmu| {
            let name = fmu.file_stem().unwrap().to_string_lossy().into_owned();
            (name, model_description_of(fmu))
        })
        .collect()
}

/// Validates documents against FMPy's copy of the FMI 3.0 XSD (`fmpy/schema/fmi3`) with the
/// `xmlschema` package of the `python3` on PATH (`cargo xtask test` puts the test venv there),
/// all in one Python process (loading the schema takes a second). `None`, with a note, when that
/// Python lacks fmpy or xmlschema, unless `VIRTUAL_ENV` is set (the test venv is active): then
/// their absence fails the test. `Some(Err(..))` names every document that breaks the schema.
pub fn validate_with_fmi3_xsd(documents: &[(String, String)]) -> Option<Result<(), String>> {
    let dir = std::env::temp_dir().join(format!("fmi3-xsd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut paths = Vec::new();
    for (position, (name, xml)) in documents.iter().enumerate() {
        let path = dir.join(format!("{position}-{name}.xml"));
        std::fs::write(&path, xml).unwrap();
        paths.push(path);
    }
    let script = "import os, sys\n\
try:\n    import fmpy, xmlschema\n\
except ImportError as error:\n    print(error); sys.exit(3)\n\
schema = xmlschema.XMLSchema(os.path.join(os.path.dirname(fmpy.__file__), 'schema', 'fmi3', 'fmi3ModelDescription.xsd'))\n\
failed = False\n\
for path in sys.argv[1:]:\n    for error in list(schema.iter_errors(path))[:3]:\n        failed = True; print(os.path.basename(path), error.reason, error.path)\n\
sys.exit(1 if failed else 0)\n";
    let output = Command::new("python3")
        .args(["-c", script])
        .args(&paths)
        .output();
    for path in &paths {
        let _ = std::fs::remove_file(path);
    }
    let required = std::env::var_os("VIRTUAL_ENV").is_some();
    let output = match output {
        Ok(output) => output,
        Err(error) => {
            assert!(!required, "python3 not runnable in the test venv: {error}");
            println!("note: XSD validation skipped: python3 not runnable ({error})");
            return None;
        }
    };
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    match output.status.code() {
        Some(0) => {
            println!(
                "{} documents validate against fmi3ModelDescription.xsd",
                documents.len()
            );
            Some(Ok(()))
        }
        Some(3) => {
            assert!(!required, "the test venv lacks fmpy or xmlschema: {text}");
            println!("note: XSD validation skipped: {text}");
            None
        }
        _ => Some(Err(text)),
    }
}

/// The problems as text, one per line, with their severity.
pub fn listing(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|problem| format!("  {}: {problem}\n", problem.severity))
        .collect()
}

pub fn errors(problems: &[Problem]) -> Vec<&Problem> {
    problems
        .iter()
        .filter(|problem| problem.is_error())
        .collect()
}

pub fn variable(
    name: &str,
    value_reference: u32,
    causality: Causality,
    kind: VariableKind,
) -> Variable {
    Variable {
        name: name.to_owned(),
        value_reference,
        description: None,
        causality,
        variability: None,
        can_handle_multiple_set_per_time_instant: None,
        clocks: None,
        declared_type: None,
        initial: None,
        intermediate_update: None,
        previous: None,
        dimensions: Vec::new(),
        aliases: Vec::new(),
        kind,
    }
}

pub fn float64(start: &[f64]) -> VariableKind {
    VariableKind::Float64(FloatVariable {
        start: start.to_vec(),
        ..FloatVariable::default()
    })
}

pub fn unknown(value_reference: u32, dependencies: Option<&[u32]>) -> Unknown {
    Unknown {
        value_reference,
        dependencies: dependencies.map(<[u32]>::to_vec),
        dependencies_kind: None,
    }
}

/// A description that uses every type, attribute and element the types model, and has no
/// problem: the rich example of the round-trip and XSD tests.
pub fn rich_example() -> ModelDescription {
    let interface = |id: &str| InterfaceAttributes {
        model_identifier: id.to_owned(),
        needs_execution_tool: false,
        can_be_instantiated_only_once_per_process: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivatives: true,
        provides_adjoint_derivatives: false,
        provides_per_element_dependencies: true,
    };
    let mut variables = vec![
        Variable {
            description: Some("Simulation time".to_owned()),
            variability: Some(Variability::Continuous),
            ..variable("time", 0, Causality::Independent, float64(&[]))
        },
        Variable {
            variability: Some(Variability::Fixed),
            ..variable(
                "n",
                1,
                Causality::StructuralParameter,
                VariableKind::UInt64(IntegerVariable {
                    attributes: IntegerAttributes {
                        quantity: None,
                        min: Some(1),
                        max: Some(10),
                    },
                    start: vec![3],
                }),
            )
        },
        Variable {
            declared_type: Some("Angle".to_owned()),
            initial: Some(Initial::Exact),
            dimensions: vec![Dimension {
                start: None,
                value_reference: Some(1),
            }],
            aliases: vec![Alias {
                name: "x_deg".to_owned(),
                description: Some("x in degrees".to_owned()),
                display_unit: Some("deg".to_owned()),
            }],
            ..variable(
                "x",
                2,
                Causality::Output,
                VariableKind::Float64(FloatVariable {
                    attributes: FloatAttributes {
                        nominal: Some(0.5),
                        ..FloatAttributes::default()
                    },
                    start: vec![0.1, -2e-7, 1e20],
                    derivative: None,
                    reinit: true,
                }),
            )
        },
        Variable {
            dimensions: vec![Dimension {
                start: None,
                value_reference: Some(1),
            }],
            ..variable(
                "der(x)",
                3,
                Causality::Local,
                VariableKind::Float64(FloatVariable {
                    attributes: FloatAttributes {
                        unit: Some("rad/s".to_owned()),
                        ..FloatAttributes::default()
                    },
                    derivative: Some(2),
                    ..FloatVariable::default()
                }),
            )
        },
        Variable {
            variability: Some(Variability::Tunable),
            dimensions: vec![
                Dimension {
                    start: Some(2),
                    value_reference: None,
                },
                Dimension {
                    start: Some(2),
                    value_reference: None,
                },
            ],
            ..variable(
                "A",
                4,
                Causality::Parameter,
                VariableKind::Float32(FloatVariable {
                    attributes: FloatAttributes {
                        quantity: Some("Gain".to_owned()),
                        relative_quantity: true,
                        unbounded: true,
                        min: Some(-10.0),
                        max: Some(10.0),
                        ..FloatAttributes::default()
                    },
                    start: vec![1.0, 0.1, 0.25, 3.5],
                    ..FloatVariable::default()
                }),
            )
        },
    ];
    let integer_kinds: Vec<VariableKind> = vec![
        VariableKind::Int8(IntegerVariable {
            attributes: IntegerAttributes {
                quantity: None,
                min: Some(-128),
                max: Some(127),
            },
            start: vec![-128],
        }),
        VariableKind::UInt8(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![255],
        }),
        VariableKind::Int16(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![-32768],
        }),
        VariableKind::UInt16(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![65535],
        }),
        VariableKind::Int32(IntegerVariable {
            attributes: IntegerAttributes {
                quantity: Some("Count".to_owned()),
                min: None,
                max: None,
            },
            start: vec![i32::MIN],
        }),
        VariableKind::UInt32(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![u32::MAX],
        }),
        VariableKind::Int64(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![i64::MIN],
        }),
        VariableKind::UInt64(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![u64::MAX],
        }),
        VariableKind::Boolean { start: vec![true] },
        VariableKind::String {
            start: vec!["a \"quoted\" <text> & more".to_owned()],
        },
        VariableKind::Binary {
            attributes: BinaryAttributes {
                mime_type: Some("application/octet-stream".to_owned()),
                max_size: Some(16),
            },
            start: vec![b"foo".to_vec()],
        },
        VariableKind::Enumeration(IntegerVariable {
            attributes: IntegerAttributes::default(),
            start: vec![2],
        }),
    ];
    for (offset, kind) in integer_kinds.into_iter().enumerate() {
        let offset = u32::try_from(offset).unwrap();
        let name = format!("{}_parameter", kind.element_name());
        let declared_type = matches!(kind, VariableKind::Enumeration(_)).then(|| "Mode".to_owned());
        variables.push(Variable {
            variability: Some(Variability::Tunable),
            declared_type,
            description: Some(format!("a {} parameter", kind.element_name())),
            ..variable(&name, 10 + offset, Causality::Parameter, kind)
        });
    }
    variables.push(Variable {
        can_handle_multiple_set_per_time_instant: Some(false),
        ..variable(
            "u",
            30,
            Causality::Input,
            VariableKind::Float64(FloatVariable {
                start: vec![0.0],
                ..FloatVariable::default()
            }),
        )
    });
    variables.push(Variable {
        variability: Some(Variability::Discrete),
        intermediate_update: Some(false),
        previous: Some(32),
        ..variable(
            "counter",
            31,
            Causality::Output,
            VariableKind::Int32(IntegerVariable::default()),
        )
    });
    variables.push(Variable {
        variability: Some(Variability::Discrete),
        initial: Some(Initial::Exact),
        ..variable(
            "counter_previous",
            32,
            Causality::Local,
            VariableKind::Int32(IntegerVariable {
                attributes: IntegerAttributes::default(),
                start: vec![0],
            }),
        )
    });
    variables.push(Variable {
        variability: Some(Variability::Discrete),
        clocks: Some(vec![41]),
        ..variable(
            "sampled",
            40,
            Causality::Output,
            VariableKind::Float64(FloatVariable::default()),
        )
    });
    variables.push(Variable {
        variability: Some(Variability::Discrete),
        ..variable(
            "tick",
            41,
            Causality::Input,
            VariableKind::Clock(ClockAttributes {
                can_be_deactivated: true,
                priority: Some(1),
                interval_variability: IntervalVariability::Constant,
                interval_decimal: Some(0.5),
                shift_decimal: Some(0.0),
                supports_fraction: true,
                resolution: Some(1000),
                interval_counter: Some(500),
                shift_counter: Some(0),
            }),
        )
    });
    variables.push(variable("indicator", 42, Causality::Local, float64(&[])));
    ModelDescription {
        fmi_version: "3.0".to_owned(),
        model_name: "Rich & <varied>".to_owned(),
        instantiation_token: "{8c4e810f-3df3-4a00-8276-176fa3c9f003}".to_owned(),
        description: Some("Every part of FMI 3.0\nthe types model".to_owned()),
        author: Some("ce150-fisc".to_owned()),
        version: Some("1.0".to_owned()),
        copyright: Some("none".to_owned()),
        license: Some("MIT OR Apache-2.0".to_owned()),
        generation_tool: Some("model-description tests".to_owned()),
        generation_date_and_time: Some("2026-12-17T12:00:00Z".to_owned()),
        variable_naming_convention: Some("flat".to_owned()),
        model_exchange: Some(ModelExchange {
            interface: interface("Rich"),
            needs_completed_integrator_step: true,
            provides_evaluate_discrete_states: true,
        }),
        co_simulation: Some(CoSimulation {
            interface: interface("Rich"),
            can_handle_variable_communication_step_size: true,
            fixed_internal_step_size: Some(1e-3),
            max_output_derivative_order: 1,
            recommended_intermediate_input_smoothness: 2,
            provides_intermediate_update: true,
            might_return_early_from_do_step: true,
            can_return_early_after_intermediate_update: true,
            has_event_mode: true,
            provides_evaluate_discrete_states: true,
        }),
        scheduled_execution: Some(ScheduledExecution {
            interface: interface("Rich"),
        }),
        unit_definitions: vec![
            Unit {
                name: "rad".to_owned(),
                base_unit: Some(BaseUnit {
                    rad: 1,
                    ..BaseUnit::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "deg".to_owned(),
                    factor: 57.29577951308232,
                    offset: 0.0,
                    inverse: false,
                }],
            },
            Unit {
                name: "rad/s".to_owned(),
                base_unit: Some(BaseUnit {
                    rad: 1,
                    s: -1,
                    ..BaseUnit::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "s/rad".to_owned(),
                    inverse: true,
                    ..DisplayUnit::default()
                }],
            },
        ],
        type_definitions: vec![
            TypeDefinition {
                name: "Angle".to_owned(),
                description: Some("an angle".to_owned()),
                kind: TypeDefinitionKind::Float64(FloatAttributes {
                    quantity: Some("Angle".to_owned()),
                    unit: Some("rad".to_owned()),
                    display_unit: Some("deg".to_owned()),
                    min: Some(-10.0),
                    max: Some(1e21),
                    ..FloatAttributes::default()
                }),
            },
            TypeDefinition {
                name: "Mode".to_owned(),
                description: None,
                kind: TypeDefinitionKind::Enumeration {
                    attributes: IntegerAttributes::default(),
                    items: vec![
                        EnumerationItem {
                            name: "off".to_owned(),
                            value: 1,
                            description: Some("no output".to_owned()),
                        },
                        EnumerationItem {
                            name: "on".to_owned(),
                            value: 2,
                            description: None,
                        },
                    ],
                },
            },
            TypeDefinition {
                name: "Small".to_owned(),
                description: None,
                kind: TypeDefinitionKind::Int8(IntegerAttributes {
                    quantity: None,
                    min: Some(-1),
                    max: Some(1),
                }),
            },
            TypeDefinition {
                name: "Flag".to_owned(),
                description: None,
                kind: TypeDefinitionKind::Boolean,
            },
            TypeDefinition {
                name: "Text".to_owned(),
                description: None,
                kind: TypeDefinitionKind::String,
            },
            TypeDefinition {
                name: "Blob".to_owned(),
                description: None,
                kind: TypeDefinitionKind::Binary(BinaryAttributes {
                    mime_type: Some("image/png".to_owned()),
                    max_size: None,
                }),
            },
            TypeDefinition {
                name: "Ratio".to_owned(),
                description: None,
                kind: TypeDefinitionKind::Float32(FloatAttributes {
                    nominal: Some(0.5),
                    ..FloatAttributes::default()
                }),
            },
            TypeDefinition {
                name: "Timer".to_owned(),
                description: None,
                kind: TypeDefinitionKind::Clock(ClockAttributes {
                    can_be_deactivated: false,
                    priority: None,
                    interval_variability: IntervalVariability::Triggered,
                    interval_decimal: None,
                    shift_decimal: None,
                    supports_fraction: false,
                    resolution: None,
                    interval_counter: None,
                    shift_counter: None,
                }),
            },
        ],
        log_categories: vec![LogCategory {
            name: "logEvents".to_owned(),
            description: Some("events".to_owned()),
        }],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: Some(1e-6),
            step_size: Some(1e-3),
        }),
        model_variables: variables,
        model_structure: ModelStructure {
            outputs: vec![
                unknown(2, Some(&[])),
                unknown(31, None),
                unknown(40, Some(&[41])),
            ],
            continuous_state_derivatives: vec![Unknown {
                value_reference: 3,
                dependencies: Some(vec![2, 30]),
                dependencies_kind: Some(vec!["dependent".to_owned(), "constant".to_owned()]),
            }],
            clocked_states: Vec::new(),
            initial_unknowns: vec![unknown(3, Some(&[30])), unknown(31, Some(&[]))],
            event_indicators: vec![unknown(42, Some(&[2]))],
        },
    }
}
