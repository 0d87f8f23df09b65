//! The FMI 3.0 check: each rule found on a description that breaks only it, with its severity;
//! what FMPy 0.3.32 reports is an error here (checked against FMPy itself when the test venv is
//! on PATH) but for the three rules the FMI 2.0 check makes warnings too; the
//! letter-of-the-standard cases exporters ship are warnings.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod fmi3_support;

use std::process::Command;

use fmi3_support::*;
use model_description::fmi3::*;

/// One way to break the rich example, and what the check must say.
struct Case {
    name: &'static str,
    rule: Rule,
    severity: Severity,
    /// Whether FMPy's `validate_fmu` reports it too (then it must be an error here).
    fmpy_reports: bool,
    mutate: fn(&mut ModelDescription),
}

/// The XML of a mutated description, as FMPy gets it. The writer always writes
/// `fmiVersion="3.0"`, so the version case is given to FMPy as text.
fn xml_of(case: &Case, md: &ModelDescription) -> String {
    let xml = md.to_xml();
    if case.rule == Rule::FmiVersion {
        xml.replacen(
            "fmiVersion=\"3.0\"",
            &format!("fmiVersion=\"{}\"", md.fmi_version),
            1,
        )
    } else {
        xml
    }
}

fn var<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut Variable {
    md.model_variables
        .iter_mut()
        .find(|variable| variable.name == name)
        .unwrap()
}

fn cases() -> Vec<Case> {
    use Rule as R;
    use Severity::{Error as E, Warning as W};
    vec![
        Case {
            name: "fmi_version",
            rule: R::FmiVersion,
            severity: E,
            fmpy_reports: true,
            mutate: |md| md.fmi_version = "3.01".into(),
        },
        Case {
            name: "naming_convention",
            rule: R::NamingConvention,
            severity: E,
            fmpy_reports: true,
            mutate: |md| md.variable_naming_convention = Some("tree".into()),
        },
        Case {
            name: "structured_name",
            rule: R::VariableName,
            severity: W,
            fmpy_reports: true,
            mutate: |md| {
                md.variable_naming_convention = Some("structured".into());
                var(md, "counter_previous").name = "counter previous".into();
            },
        },
        Case {
            name: "flat_name",
            rule: R::VariableName,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "counter_previous").name = "counter\tprevious".into(),
        },
        Case {
            name: "date_time",
            rule: R::DateTime,
            severity: E,
            fmpy_reports: true,
            mutate: |md| md.generation_date_and_time = Some("yesterday".into()),
        },
        Case {
            name: "no_interface",
            rule: R::NoInterface,
            severity: E,
            fmpy_reports: false,
            mutate: |md| {
                md.model_exchange = None;
                md.co_simulation = None;
                md.scheduled_execution = None;
            },
        },
        Case {
            name: "model_identifier",
            rule: R::ModelIdentifier,
            severity: E,
            fmpy_reports: false,
            mutate: |md| {
                if let Some(cs) = &mut md.co_simulation {
                    cs.interface.model_identifier = "../../evil".into();
                }
            },
        },
        Case {
            name: "duplicate_name",
            rule: R::DuplicateVariableName,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "indicator").name = "u".into(),
        },
        Case {
            name: "alias_name",
            rule: R::DuplicateVariableName,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "x").aliases[0].name = "u".into(),
        },
        Case {
            name: "duplicate_value_reference",
            rule: R::DuplicateValueReference,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "indicator").value_reference = 30,
        },
        Case {
            name: "causality_variability",
            rule: R::CausalityVariability,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "u").variability = Some(Variability::Fixed),
        },
        Case {
            name: "initial",
            rule: R::Initial,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "u").initial = Some(Initial::Calculated),
        },
        Case {
            name: "start_required",
            rule: R::StartRequired,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                if let VariableKind::Float64(kind) = &mut var(md, "u").kind {
                    kind.start.clear();
                }
            },
        },
        Case {
            name: "start_forbidden",
            rule: R::StartForbidden,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                if let VariableKind::Float64(kind) = &mut var(md, "indicator").kind {
                    kind.start = vec![1.0];
                }
            },
        },
        Case {
            name: "two_independents",
            rule: R::Independent,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                let v = var(md, "indicator");
                v.causality = Causality::Independent;
            },
        },
        Case {
            name: "continuous_integer",
            rule: R::ContinuousNonFloat,
            severity: W,
            fmpy_reports: true,
            mutate: |md| var(md, "counter").variability = Some(Variability::Continuous),
        },
        Case {
            name: "undefined_type",
            rule: R::DeclaredType,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "x").declared_type = Some("Nothing".into()),
        },
        Case {
            name: "enumeration_without_type",
            rule: R::DeclaredType,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "Enumeration_parameter").declared_type = None,
        },
        Case {
            name: "undefined_unit",
            rule: R::UndefinedUnit,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                if let VariableKind::Float64(kind) = &mut var(md, "der(x)").kind {
                    kind.attributes.unit = Some("furlong".into());
                }
            },
        },
        Case {
            name: "undefined_display_unit",
            rule: R::UndefinedDisplayUnit,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                if let VariableKind::Float64(kind) = &mut var(md, "der(x)").kind {
                    kind.attributes.display_unit = Some("deg".into());
                }
            },
        },
        Case {
            name: "alias_display_unit",
            rule: R::UndefinedDisplayUnit,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "x").aliases[0].display_unit = Some("grad".into()),
        },
        Case {
            name: "unknown_dimension",
            rule: R::Dimension,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "x").dimensions[0].value_reference = Some(999),
        },
        Case {
            name: "huge_array",
            rule: R::Dimension,
            severity: E,
            fmpy_reports: false,
            mutate: |md| {
                var(md, "A").dimensions[0].start = Some(1 << 40);
            },
        },
        Case {
            name: "derivative_target",
            rule: R::Derivative,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                if let VariableKind::Float64(kind) = &mut var(md, "der(x)").kind {
                    kind.derivative = Some(999);
                }
            },
        },
        Case {
            name: "derivative_missing",
            rule: R::Derivative,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                if let VariableKind::Float64(kind) = &mut var(md, "der(x)").kind {
                    kind.derivative = None;
                }
            },
        },
        Case {
            name: "structure_reference",
            rule: R::UnknownReference,
            severity: E,
            fmpy_reports: true,
            mutate: |md| md.model_structure.event_indicators[0].value_reference = 999,
        },
        Case {
            name: "dependency_reference",
            rule: R::UnknownReference,
            severity: E,
            fmpy_reports: true,
            mutate: |md| md.model_structure.outputs[0].dependencies = Some(vec![999]),
        },
        Case {
            name: "clocks_reference",
            rule: R::UnknownReference,
            severity: E,
            fmpy_reports: true,
            mutate: |md| var(md, "sampled").clocks = Some(vec![999]),
        },
        Case {
            name: "output_missing",
            rule: R::Outputs,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                md.model_structure.outputs.remove(1);
            },
        },
        Case {
            name: "output_not_an_output",
            rule: R::Outputs,
            severity: E,
            fmpy_reports: true,
            mutate: |md| md.model_structure.outputs.push(unknown(30, None)),
        },
        Case {
            name: "initial_unknown_missing",
            rule: R::InitialUnknowns,
            severity: W,
            fmpy_reports: true,
            mutate: |md| {
                md.model_structure.initial_unknowns.remove(0);
            },
        },
        Case {
            name: "initial_unknown_extra",
            rule: R::InitialUnknowns,
            severity: W,
            fmpy_reports: true,
            mutate: |md| md.model_structure.initial_unknowns.push(unknown(2, None)),
        },
        Case {
            name: "kinds_without_dependencies",
            rule: R::DependenciesKind,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                md.model_structure.outputs[1].dependencies_kind = Some(vec!["constant".into()])
            },
        },
        Case {
            name: "kinds_length",
            rule: R::DependenciesKind,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                md.model_structure.continuous_state_derivatives[0].dependencies_kind =
                    Some(vec!["constant".into()])
            },
        },
        Case {
            name: "kinds_value",
            rule: R::DependenciesKind,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                md.model_structure.continuous_state_derivatives[0].dependencies_kind =
                    Some(vec!["dependent".into(), "sometimes".into()])
            },
        },
        Case {
            name: "event_indicator_type",
            rule: R::StructureType,
            severity: E,
            fmpy_reports: false,
            mutate: |md| md.model_structure.event_indicators[0].value_reference = 31,
        },
        Case {
            name: "no_items",
            rule: R::EnumerationItems,
            severity: E,
            fmpy_reports: true,
            mutate: |md| {
                for definition in &mut md.type_definitions {
                    if let TypeDefinitionKind::Enumeration { items, .. } = &mut definition.kind {
                        items.clear();
                    }
                }
                var(md, "Enumeration_parameter").kind =
                    VariableKind::Enumeration(IntegerVariable {
                        attributes: IntegerAttributes::default(),
                        start: vec![1],
                    });
            },
        },
        // Warnings: the letter of the standard, commonly broken, run by FMPy and fmusim.
        Case {
            name: "dependency_on_parameter",
            rule: R::DependencyTarget,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                md.model_structure.continuous_state_derivatives[0].dependencies = Some(vec![2, 4])
            },
        },
        Case {
            name: "output_twice",
            rule: R::Outputs,
            severity: W,
            fmpy_reports: false,
            mutate: |md| md.model_structure.outputs.push(unknown(2, Some(&[]))),
        },
        Case {
            name: "start_out_of_range",
            rule: R::Range,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                if let VariableKind::Float32(kind) = &mut var(md, "A").kind {
                    kind.start[0] = 20.0;
                }
            },
        },
        Case {
            name: "enumeration_start",
            rule: R::Range,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                if let VariableKind::Enumeration(kind) = &mut var(md, "Enumeration_parameter").kind
                {
                    kind.start = vec![7];
                }
            },
        },
        Case {
            name: "start_count",
            rule: R::StartCount,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                if let VariableKind::Float32(kind) = &mut var(md, "A").kind {
                    kind.start.pop();
                }
            },
        },
        Case {
            name: "duplicate_unit",
            rule: R::DuplicateUnit,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                let copy = md.unit_definitions[0].clone();
                md.unit_definitions.push(copy);
            },
        },
        Case {
            name: "duplicate_type",
            rule: R::DuplicateTypeName,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                let copy = md.type_definitions[2].clone();
                md.type_definitions.push(copy);
            },
        },
        Case {
            name: "wrong_type_kind",
            rule: R::DeclaredType,
            severity: W,
            fmpy_reports: false,
            mutate: |md| var(md, "der(x)").declared_type = Some("Small".into()),
        },
        Case {
            name: "default_experiment",
            rule: R::DefaultExperiment,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                if let Some(experiment) = &mut md.default_experiment {
                    experiment.stop_time = Some(0.0);
                }
            },
        },
        Case {
            name: "empty_token",
            rule: R::EmptyName,
            severity: W,
            fmpy_reports: false,
            mutate: |md| md.instantiation_token.clear(),
        },
        Case {
            name: "zero_size",
            rule: R::Dimension,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                let v = var(md, "A");
                v.dimensions[0].start = Some(0);
                if let VariableKind::Float32(kind) = &mut v.kind {
                    kind.start.truncate(1);
                }
            },
        },
        Case {
            name: "duplicate_item",
            rule: R::EnumerationItems,
            severity: W,
            fmpy_reports: false,
            mutate: |md| {
                for definition in &mut md.type_definitions {
                    if let TypeDefinitionKind::Enumeration { items, .. } = &mut definition.kind {
                        items[1].value = 1;
                    }
                }
                if let VariableKind::Enumeration(kind) = &mut var(md, "Enumeration_parameter").kind
                {
                    kind.start = vec![1];
                }
            },
        },
    ]
}

#[test]
fn each_rule_is_found_with_its_severity_and_nothing_else_is_an_error() {
    assert!(rich_example().check().is_empty());
    for case in cases() {
        let mut md = rich_example();
        (case.mutate)(&mut md);
        let problems = md.check();
        assert!(
            problems
                .iter()
                .any(|problem| problem.rule == case.rule && problem.severity == case.severity),
            "{}: expected {:?} as {:?}, found:\n{}",
            case.name,
            case.rule,
            case.severity,
            listing(&problems)
        );
        if case.severity == Severity::Warning {
            assert!(
                errors(&problems).is_empty(),
                "{}: a warning case has errors:\n{}",
                case.name,
                listing(&problems)
            );
        }
        // What FMPy reports is an error, but for the three rules the FMI 2.0 check also makes
        // warnings (exporters ship them, fmusim runs them).
        let exceptions = [
            Rule::InitialUnknowns,
            Rule::ContinuousNonFloat,
            Rule::VariableName,
        ];
        if case.fmpy_reports && !exceptions.contains(&case.rule) {
            assert_eq!(case.severity, Severity::Error, "{}", case.name);
        }
    }
}

/// The rich example as FMPy 0.3.32 can read it: its reader fails with a TypeError on a
/// `<BinaryType>` with `mimeType` (a legal attribute), so the copy given to FMPy has none.
fn for_fmpy(mut md: ModelDescription) -> ModelDescription {
    for definition in &mut md.type_definitions {
        if let TypeDefinitionKind::Binary(attributes) = &mut definition.kind {
            *attributes = BinaryAttributes::default();
        }
    }
    md
}

/// The cases written out and read by FMPy's `read_model_description(..., validate=True)` (the
/// XSD and `validation.py`, as `validate_fmu` calls it): FMPy must report a problem exactly for
/// the cases marked `fmpy_reports`, and accept the rich example. This pins the policy "what FMPy
/// reports is an error" to FMPy's real behaviour, not to a reading of its source.
#[test]
fn fmpy_reports_exactly_the_cases_marked_as_its_own() {
    let mut documents = vec![("rich".to_owned(), for_fmpy(rich_example()).to_xml())];
    let cases = cases();
    for case in &cases {
        let mut md = for_fmpy(rich_example());
        (case.mutate)(&mut md);
        documents.push((case.name.to_owned(), xml_of(case, &md)));
    }
    let dir = std::env::temp_dir().join(format!("fmi3-fmpy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut paths = Vec::new();
    for (name, xml) in &documents {
        let path = dir.join(format!("{name}.xml"));
        std::fs::write(&path, xml).unwrap();
        paths.push(path);
    }
    let script = "import os, sys\n\
try:\n    from fmpy import read_model_description\n    from fmpy.model_description import ValidationError\n\
except ImportError as error:\n    print(error); sys.exit(3)\n\
for path in sys.argv[1:]:\n    name = os.path.basename(path)[:-4]\n    try:\n        read_model_description(path, validate=True, validate_variable_names=True, validate_model_structure=True)\n        print(name, 'ok')\n    except ValidationError as e:\n        print(name, 'problems', len(e.problems))\n    except Exception as e:\n        print(name, 'exception', type(e).__name__)\n";
    let output = Command::new("python3")
        .args(["-c", script])
        .args(&paths)
        .output();
    let _ = std::fs::remove_dir_all(&dir);
    let required = std::env::var_os("VIRTUAL_ENV").is_some();
    let Ok(output) = output else {
        assert!(!required, "python3 not runnable in the test venv");
        println!("note: skipped: python3 not runnable");
        return;
    };
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    if output.status.code() == Some(3) {
        assert!(!required, "the test venv lacks fmpy: {text}");
        println!("note: skipped: FMPy is not importable by python3 ({text})");
        return;
    }
    assert!(
        output.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let verdict = |name: &str| -> bool {
        let line = text
            .lines()
            .find(|line| line.split(' ').next() == Some(name))
            .unwrap_or_else(|| panic!("no verdict for {name}:\n{text}"));
        !line.ends_with(" ok")
    };
    assert!(!verdict("rich"), "FMPy refuses the rich example:\n{text}");
    let mismatched: Vec<String> = cases
        .iter()
        .filter(|case| verdict(case.name) != case.fmpy_reports)
        .map(|case| {
            format!(
                "{} (marked {}, FMPy {})",
                case.name, case.fmpy_reports, !case.fmpy_reports
            )
        })
        .collect();
    assert!(
        mismatched.is_empty(),
        "FMPy disagrees on: {mismatched:?}\n{text}"
    );
}

#[test]
fn checking_is_linear_in_the_number_of_variables() {
    // 100,000 variables each naming one of 100,000 types and depending on the previous output:
    // a quadratic look-up would not finish in any reasonable test time.
    let count = 100_000u32;
    let mut md = rich_example();
    md.model_structure = ModelStructure::default();
    md.model_variables
        .retain(|variable| variable.causality == Causality::Independent);
    for index in 0..count {
        md.type_definitions.push(TypeDefinition {
            name: format!("T{index}"),
            description: None,
            kind: TypeDefinitionKind::Float64(FloatAttributes::default()),
        });
        md.model_variables.push(Variable {
            declared_type: Some(format!("T{index}")),
            ..variable(
                &format!("y{index}"),
                index + 1,
                Causality::Output,
                float64(&[]),
            )
        });
        md.model_structure
            .outputs
            .push(unknown(index + 1, Some(&[0])));
        md.model_structure
            .initial_unknowns
            .push(unknown(index + 1, Some(&[])));
    }
    let problems = md.check();
    assert!(
        problems.is_empty(),
        "{}",
        listing(&problems[..problems.len().min(5)])
    );
}
