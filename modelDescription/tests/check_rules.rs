//! Each semantic rule: a change to the (valid) rich example that breaks exactly that rule.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::index::*;
use common::{listing, rich_example, rules};
use model_description::*;

/// Applies `change` to the rich example and asserts that every problem found breaks `rule` (and
/// that there is at least one). Returns the problems.
fn only(rule: Rule, change: impl FnOnce(&mut ModelDescription)) -> Vec<Problem> {
    let mut md = rich_example();
    change(&mut md);
    let problems = md.check();
    assert!(
        !problems.is_empty() && problems.iter().all(|problem| problem.rule == rule),
        "expected only {rule:?}, got:\n{}",
        listing(&problems)
    );
    problems
}

/// Like `only`, but other rules may break too (the change has unavoidable side effects).
fn includes(rule: Rule, change: impl FnOnce(&mut ModelDescription)) -> Vec<Problem> {
    let mut md = rich_example();
    change(&mut md);
    let problems = md.check();
    assert!(
        rules(&problems).contains(&rule),
        "expected {rule:?}, got:\n{}",
        listing(&problems)
    );
    problems
}

fn var(md: &mut ModelDescription, index: u32) -> &mut ScalarVariable {
    &mut md.model_variables[index as usize - 1]
}

fn real_kind(md: &mut ModelDescription, index: u32) -> RealFields<'_> {
    match &mut var(md, index).kind {
        VariableKind::Real {
            declared_type,
            unit,
            display_unit,
            min,
            max,
            start,
            derivative,
            ..
        } => RealFields {
            declared_type,
            unit,
            display_unit,
            min,
            max,
            start,
            derivative,
        },
        other => panic!("{other:?}"),
    }
}

struct RealFields<'a> {
    declared_type: &'a mut Option<String>,
    unit: &'a mut Option<String>,
    display_unit: &'a mut Option<String>,
    min: &'a mut Option<f64>,
    max: &'a mut Option<f64>,
    start: &'a mut Option<f64>,
    derivative: &'a mut Option<u32>,
}

fn message_of(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn header_rules() {
    only(Rule::FmiVersion, |md| md.fmi_version = "1.0".to_owned());
    only(Rule::EmptyName, |md| md.guid = String::new());
    only(Rule::EmptyName, |md| md.model_name = "  ".to_owned());
    only(Rule::NamingConvention, |md| {
        md.variable_naming_convention = Some("hierarchical".to_owned())
    });
    let problems = only(Rule::DateTime, |md| {
        md.generation_date_and_time = Some("2024-05-01 12:00".to_owned())
    });
    assert_eq!(
        problems[0].to_string(),
        "fmiModelDescription: generationDateAndTime \"2024-05-01 12:00\" is not an xs:dateTime like 2024-05-01T12:00:00Z"
    );
    only(Rule::NoInterface, |md| md.co_simulation = None);
    // A Model-Exchange-only FMU has an interface.
    let mut md = rich_example();
    md.co_simulation = None;
    md.has_model_exchange = true;
    assert!(md.check().is_empty(), "{}", listing(&md.check()));
    let problems = only(Rule::ModelIdentifier, |md| {
        md.co_simulation.as_mut().unwrap().model_identifier = "CE-150".to_owned()
    });
    assert!(message_of(&problems).contains("\"CE-150\" is not a C identifier"));
    only(Rule::ModelIdentifier, |md| {
        md.co_simulation.as_mut().unwrap().model_identifier = "150CE".to_owned()
    });
}

#[test]
fn non_finite_numbers_and_unwritable_characters() {
    only(Rule::NonFiniteNumber, |md| {
        md.default_experiment.as_mut().unwrap().tolerance = Some(f64::NAN)
    });
    let problems = only(Rule::NonFiniteNumber, |md| {
        *real_kind(md, U2).start = Some(f64::INFINITY)
    });
    assert!(
        message_of(&problems).contains("ScalarVariable \"u2\" (index 3): start is inf"),
        "{}",
        message_of(&problems)
    );
    only(Rule::NonFiniteNumber, |md| {
        md.unit_definitions[0].display_units[0].offset = f64::NEG_INFINITY
    });
    let problems = only(Rule::XmlCharacter, |md| {
        var(md, U1).description = Some("bell \u{7}".to_owned())
    });
    assert!(
        message_of(&problems)
            .contains("ScalarVariable \"u1\" (index 2): description \"bell \\u{7}\""),
        "{}",
        message_of(&problems)
    );
    only(Rule::XmlCharacter, |md| {
        md.author = Some("\u{FFFF}".to_owned())
    });
}

#[test]
fn unit_and_type_definitions() {
    only(Rule::DuplicateUnit, |md| {
        let copy = md.unit_definitions[2].clone();
        md.unit_definitions.push(copy);
    });
    only(Rule::DuplicateUnit, |md| {
        let copy = md.unit_definitions[2].display_units[0].clone();
        md.unit_definitions[2].display_units.push(copy);
    });
    only(Rule::UnitFactor, |md| {
        md.unit_definitions[1].display_units[0].factor = 0.0
    });
    only(Rule::UnitFactor, |md| {
        md.unit_definitions[0].base_unit.as_mut().unwrap().factor = 0.0
    });
    only(Rule::DuplicateTypeName, |md| {
        let copy = md.type_definitions[3].clone();
        md.type_definitions.push(copy);
    });
    let problems = only(Rule::DuplicateTypeName, |md| {
        md.type_definitions.push(SimpleType {
            name: "u1".to_owned(),
            description: None,
            kind: SimpleTypeKind::Boolean,
        });
    });
    assert!(message_of(&problems).contains("a variable has the same name"));
    only(Rule::EnumerationItems, |md| {
        md.type_definitions.push(SimpleType {
            name: "Empty".to_owned(),
            description: None,
            kind: SimpleTypeKind::Enumeration {
                quantity: None,
                items: vec![],
            },
        });
    });
    let problems = only(Rule::EnumerationItems, |md| {
        let SimpleTypeKind::Enumeration { items, .. } = &mut md.type_definitions[5].kind else {
            panic!()
        };
        items[1].value = 3;
    });
    assert!(message_of(&problems).contains("two items have the value 3"));
    only(Rule::EnumerationItems, |md| {
        let SimpleTypeKind::Enumeration { items, .. } = &mut md.type_definitions[5].kind else {
            panic!()
        };
        items[1].name = "off".to_owned();
    });
    only(Rule::Range, |md| {
        let SimpleTypeKind::Real { min, max, .. } = &mut md.type_definitions[0].kind else {
            panic!()
        };
        (*min, *max) = (Some(1.0), Some(-1.0));
    });
    only(Rule::UndefinedUnit, |md| {
        md.type_definitions.push(SimpleType {
            name: "Temperature".to_owned(),
            description: None,
            kind: SimpleTypeKind::Real {
                quantity: None,
                unit: Some("K".to_owned()),
                display_unit: None,
                min: None,
                max: None,
                nominal: None,
            },
        });
    });
    let problems = only(Rule::UndefinedDisplayUnit, |md| {
        let SimpleTypeKind::Real { display_unit, .. } = &mut md.type_definitions[0].kind else {
            panic!()
        };
        *display_unit = Some("grad".to_owned());
    });
    // The type and the variable that repeats the type's display unit are fine, only the type is
    // reported.
    assert_eq!(problems.len(), 1, "{}", listing(&problems));
    only(Rule::DuplicateLogCategory, |md| {
        let copy = md.log_categories[0].clone();
        md.log_categories.push(copy);
    });
}

#[test]
fn default_experiment() {
    let problems = only(Rule::DefaultExperiment, |md| {
        let experiment = md.default_experiment.as_mut().unwrap();
        (experiment.start_time, experiment.stop_time) = (Some(50.0), Some(50.0));
    });
    assert_eq!(
        problems[0].to_string(),
        "DefaultExperiment: startTime 50 is not below stopTime 50"
    );
    only(Rule::DefaultExperiment, |md| {
        md.default_experiment.as_mut().unwrap().step_size = Some(0.0)
    });
    only(Rule::DefaultExperiment, |md| {
        md.default_experiment.as_mut().unwrap().step_size = Some(-1e-3)
    });
    only(Rule::DefaultExperiment, |md| {
        md.default_experiment.as_mut().unwrap().tolerance = Some(0.0)
    });
    // Only a stop time: nothing to compare.
    let mut md = rich_example();
    md.default_experiment = Some(DefaultExperiment {
        stop_time: Some(10.0),
        ..DefaultExperiment::default()
    });
    assert!(md.check().is_empty());
}

#[test]
fn variable_names() {
    only(Rule::NoVariables, |md| {
        md.model_variables.clear();
        md.model_structure = ModelStructure::default();
    });
    let problems = only(Rule::DuplicateVariableName, |md| {
        var(md, U2).name = "u1".to_owned()
    });
    assert_eq!(
        problems[0].to_string(),
        "ScalarVariable \"u1\" (index 3): the name is already used by the variable with index 2"
    );
    only(Rule::EmptyName, |md| {
        var(md, PHI_ALIAS).name = String::new()
    });
}

#[test]
fn value_references_are_unique_per_base_type_except_for_legal_aliases() {
    // The rich example reuses value reference 0 for Real, Integer, Boolean and String variables,
    // and has one legal alias (phi_alias shares phi's value reference): no problem.
    let md = rich_example();
    let zero: Vec<BaseType> = md
        .model_variables
        .iter()
        .filter(|variable| variable.value_reference == 0)
        .map(ScalarVariable::base_type)
        .collect();
    assert_eq!(
        zero,
        [
            BaseType::Real,
            BaseType::Integer,
            BaseType::Boolean,
            BaseType::String
        ]
    );
    assert_eq!(
        md.model_variables[PHI as usize - 1].value_reference,
        md.model_variables[PHI_ALIAS as usize - 1].value_reference
    );
    assert!(md.check().is_empty());

    // Two inputs on one value reference: both settable.
    let problems = only(Rule::DuplicateValueReference, |md| {
        var(md, U2).value_reference = 1
    });
    assert!(
        message_of(&problems).contains("are settable"),
        "{}",
        message_of(&problems)
    );
    // Integer and Enumeration share the Integer base type but are different types.
    let problems = only(Rule::DuplicateValueReference, |md| {
        var(md, COUNT).value_reference = 0
    });
    assert!(
        message_of(&problems).contains("different type (Integer vs Enumeration)"),
        "{}",
        message_of(&problems)
    );
    // Aliases with different variability.
    let problems = only(Rule::DuplicateValueReference, |md| {
        var(md, PHI_ALIAS).variability = Variability::Discrete
    });
    assert!(
        message_of(&problems).contains("different variability"),
        "{}",
        message_of(&problems)
    );
    // Aliases that both have a start value.
    let problems = only(Rule::DuplicateValueReference, |md| {
        var(md, PHI_ALIAS).initial = Some(Initial::Exact);
        *real_kind(md, PHI_ALIAS).start = Some(0.1);
    });
    assert!(
        message_of(&problems).contains("have a start value"),
        "{}",
        message_of(&problems)
    );
    // Two constants with the same value reference may both have (the same) start value.
    let mut md = rich_example();
    let mut twin = md.model_variables[PI_CONST as usize - 1].clone();
    twin.name = "pi_twin".to_owned();
    md.model_variables.push(twin);
    assert!(md.check().is_empty(), "{}", listing(&md.check()));
}

#[test]
fn causality_variability_initial_table() {
    let problems = only(Rule::CausalityVariability, |md| {
        var(md, U1).variability = Variability::Fixed
    });
    assert_eq!(
        problems[0].to_string(),
        "ScalarVariable \"u1\" (index 2): causality input with variability fixed is not allowed"
    );
    only(Rule::CausalityVariability, |md| {
        var(md, TIME).variability = Variability::Discrete
    });
    // y_omega as a continuous parameter: also no longer an output for <Outputs>/<InitialUnknowns>.
    includes(Rule::CausalityVariability, |md| {
        var(md, Y_OMEGA).causality = Causality::Parameter
    });
    // Side effects: without a legal combination there is no default initial, so k_p is no longer
    // an "initial exact" known that gain_total's InitialUnknown may depend on; a constant needs a
    // start value.
    includes(Rule::CausalityVariability, |md| {
        var(md, K_P).variability = Variability::Discrete
    });
    includes(Rule::CausalityVariability, |md| {
        var(md, GAIN_TOTAL).variability = Variability::Constant
    });

    let problems = only(Rule::Initial, |md| {
        var(md, U1).initial = Some(Initial::Exact)
    });
    assert!(
        message_of(&problems).contains("initial must not be given"),
        "{}",
        message_of(&problems)
    );
    only(Rule::Initial, |md| {
        var(md, TIME).initial = Some(Initial::Calculated)
    });
    // With side effects: a non-exact k_p is no known for gain_total's InitialUnknown; a calculated
    // constant must not have its start value; an exact calculated parameter needs one.
    let problems = includes(Rule::Initial, |md| {
        var(md, K_P).initial = Some(Initial::Approx)
    });
    assert!(
        message_of(&problems).contains("(allowed: exact)"),
        "{}",
        message_of(&problems)
    );
    includes(Rule::Initial, |md| {
        var(md, PI_CONST).initial = Some(Initial::Calculated)
    });
    includes(Rule::Initial, |md| {
        var(md, GAIN_TOTAL).initial = Some(Initial::Exact)
    });
}

#[test]
fn start_values() {
    let problems = only(Rule::StartRequired, |md| *real_kind(md, U2).start = None);
    assert_eq!(
        problems[0].to_string(),
        "ScalarVariable \"u2\" (index 3): a start value is required: causality is input"
    );
    only(Rule::StartRequired, |md| *real_kind(md, K_P).start = None);
    only(Rule::StartRequired, |md| *real_kind(md, PHI).start = None);
    only(Rule::StartRequired, |md| {
        *real_kind(md, Y_OMEGA).start = None
    });
    only(Rule::StartRequired, |md| {
        let VariableKind::Boolean { start, .. } = &mut var(md, ENABLE).kind else {
            panic!()
        };
        *start = None;
    });
    // A constant without start (and with the default initial, exact).
    only(Rule::StartRequired, |md| {
        var(md, PI_CONST).initial = None;
        *real_kind(md, PI_CONST).start = None;
    });

    // A parameter needs a start value even when its (illegal) initial says calculated.
    includes(Rule::StartRequired, |md| {
        var(md, K_P).initial = Some(Initial::Calculated);
        *real_kind(md, K_P).start = None;
    });
    // The default initial of an output is calculated: a start value needs initial exact/approx.
    let problems = only(Rule::StartForbidden, |md| {
        *real_kind(md, Y_PHI).start = Some(0.0)
    });
    assert!(
        message_of(&problems)
            .contains("the default for causality output with variability continuous"),
        "{}",
        message_of(&problems)
    );
    only(Rule::StartForbidden, |md| {
        *real_kind(md, GAIN_TOTAL).start = Some(1.0)
    });
    let problems = only(Rule::StartForbidden, |md| {
        *real_kind(md, TIME).start = Some(0.0)
    });
    assert!(message_of(&problems).contains("causality is independent"));
}

#[test]
fn the_independent_variable() {
    let problems = only(Rule::Independent, |md| {
        let mut second = md.model_variables[TIME as usize - 1].clone();
        second.name = "t2".to_owned();
        second.value_reference = 100;
        md.model_variables.push(second);
    });
    assert!(message_of(&problems).contains("already an independent variable (index 1)"));
    let problems = includes(Rule::Independent, |md| {
        var(md, TIME).kind = VariableKind::Integer {
            declared_type: None,
            quantity: None,
            min: None,
            max: None,
            start: None,
        };
    });
    assert!(message_of(&problems).contains("must be Real, not Integer"));
}

#[test]
fn only_reals_are_continuous() {
    let problems = only(Rule::ContinuousNonReal, |md| {
        var(md, COUNT).variability = Variability::Continuous
    });
    assert!(
        message_of(&problems).contains("an Integer variable cannot be continuous"),
        "{}",
        message_of(&problems)
    );
    only(Rule::ContinuousNonReal, |md| {
        var(md, ENABLE).variability = Variability::Continuous
    });
}

#[test]
fn declared_types() {
    let problems = only(Rule::DeclaredType, |md| {
        *real_kind(md, K_P).declared_type = Some("Nope".to_owned())
    });
    assert!(message_of(&problems).contains("declaredType \"Nope\" is not defined"));
    let problems = only(Rule::DeclaredType, |md| {
        *real_kind(md, K_P).declared_type = Some("Count".to_owned())
    });
    assert!(
        message_of(&problems)
            .contains("declaredType \"Count\" names an Integer type, but the variable is Real"),
        "{}",
        message_of(&problems)
    );
    // An Enumeration variable must name an Enumeration type.
    only(Rule::DeclaredType, |md| {
        let VariableKind::Enumeration { declared_type, .. } = &mut var(md, MODE).kind else {
            panic!()
        };
        *declared_type = "Flag".to_owned();
    });
    only(Rule::DeclaredType, |md| {
        let VariableKind::Boolean { declared_type, .. } = &mut var(md, ENABLE).kind else {
            panic!()
        };
        *declared_type = Some("Text".to_owned());
    });
}

#[test]
fn units_and_display_units() {
    let problems = only(Rule::UndefinedUnit, |md| {
        *real_kind(md, U1).unit = Some("kV".to_owned())
    });
    assert_eq!(
        problems[0].to_string(),
        "ScalarVariable \"u1\" (index 2): unit \"kV\" is not defined in <UnitDefinitions>"
    );
    // Reported even without any <UnitDefinitions>.
    let mut md = rich_example();
    md.unit_definitions.clear();
    let found = md.check();
    assert!(
        found
            .iter()
            .all(|problem| problem.rule == Rule::UndefinedUnit),
        "{}",
        listing(&found)
    );
    // u1, u2 (V), der(phi), y_omega (rad/s), and the Angle type (rad): a warning at the type,
    // an error at each variable of that type (phi, y_phi), as FMPy reports the unit a variable
    // ends up with.
    assert_eq!(found.len(), 7, "{}", listing(&found));
    let errors: Vec<&str> = found
        .iter()
        .filter(|problem| problem.is_error())
        .map(|problem| problem.location.as_str())
        .collect();
    assert_eq!(errors.len(), 6, "{}", listing(&found));
    assert!(found[0].location.contains("Angle") && !found[0].is_error());
    assert!(found[3].message.contains("(of its declaredType)"));

    let problems = only(Rule::UndefinedDisplayUnit, |md| {
        *real_kind(md, Y_OMEGA).display_unit = Some("deg".to_owned())
    });
    assert!(
        message_of(&problems)
            .contains("displayUnit \"deg\" is not a <DisplayUnit> of unit \"rad/s\"")
    );
    // A variable that changes the unit of its type must not keep the type's display unit.
    only(Rule::UndefinedDisplayUnit, |md| {
        *real_kind(md, PHI).unit = Some("rad/s".to_owned());
        *real_kind(md, PHI).display_unit = None;
    });
}

#[test]
fn display_unit_of_the_variables_own_unit_is_fine_without_it_is_not() {
    let mut md = rich_example();
    *real_kind(&mut md, U1).display_unit = Some("mV".to_owned());
    assert!(md.check().is_empty(), "{}", listing(&md.check()));
    let problems = only(Rule::UndefinedDisplayUnit, |md| {
        *real_kind(md, K_P).display_unit = Some("mV".to_owned());
    });
    assert!(message_of(&problems).contains("given without a unit"));
}

#[test]
fn ranges() {
    let problems = only(Rule::Range, |md| *real_kind(md, U1).start = Some(2.0));
    assert_eq!(
        problems[0].to_string(),
        "ScalarVariable \"u1\" (index 2): start 2 is above max 1"
    );
    only(Rule::Range, |md| *real_kind(md, U1).min = Some(1.5));
    // The declared type's bounds apply when the variable has none: Angle is [-3.2, 3.2].
    only(Rule::Range, |md| *real_kind(md, PHI).start = Some(4.0));
    // The variable's own bound wins over the type's.
    let mut md = rich_example();
    *real_kind(&mut md, PHI).max = Some(10.0);
    *real_kind(&mut md, PHI).start = Some(4.0);
    assert!(md.check().is_empty(), "{}", listing(&md.check()));
    // Integer through its type (Count is [-100, 100], the variable's max is 10).
    only(Rule::Range, |md| {
        let VariableKind::Integer { start, .. } = &mut var(md, COUNT).kind else {
            panic!()
        };
        *start = Some(-101);
    });
    only(Rule::Range, |md| {
        let VariableKind::Integer { start, .. } = &mut var(md, COUNT).kind else {
            panic!()
        };
        *start = Some(11);
    });
    // An enumeration start that is no item.
    let problems = only(Rule::Range, |md| {
        let VariableKind::Enumeration { start, max, .. } = &mut var(md, MODE).kind else {
            panic!()
        };
        *start = Some(0);
        *max = None;
    });
    assert!(
        message_of(&problems).contains("start 0 is not the value of an item"),
        "{}",
        message_of(&problems)
    );
}

#[test]
fn derivatives() {
    let problems = includes(Rule::Derivative, |md| {
        *real_kind(md, DER_PHI).derivative = Some(99)
    });
    assert!(
        message_of(&problems)
            .contains("derivative=\"99\" is not the index of a variable (1 to 18)")
    );
    includes(Rule::Derivative, |md| {
        *real_kind(md, DER_PHI).derivative = Some(LABEL)
    });
    includes(Rule::Derivative, |md| {
        *real_kind(md, DER_PHI).derivative = Some(DER_PHI)
    });
    let problems = only(Rule::Derivative, |md| {
        md.model_structure.derivatives.push(Unknown {
            index: Y_OMEGA,
            ..Unknown::default()
        })
    });
    assert!(
        message_of(&problems)
            .contains("\"y_omega\" is listed in <Derivatives> but has no derivative attribute")
    );
}

#[test]
fn unknown_indices() {
    let problems = only(Rule::UnknownIndex, |md| {
        md.model_structure.initial_unknowns.insert(
            0,
            Unknown {
                index: 0,
                ..Unknown::default()
            },
        )
    });
    assert_eq!(
        problems[0].to_string(),
        "ModelStructure/InitialUnknowns/Unknown index=0: index 0 is not the index of a variable (1 to 18)"
    );
    only(Rule::UnknownIndex, |md| {
        md.model_structure.outputs.push(Unknown {
            index: 19,
            ..Unknown::default()
        })
    });
}

#[test]
fn an_input_and_an_output_cannot_be_aliases() {
    // y_phi (output) takes the value reference of u1 (input): same base type and type element,
    // same variability, one settable, one start value; only the input/output pair is wrong.
    let problems = only(Rule::DuplicateValueReference, |md| {
        var(md, Y_PHI).value_reference = 1
    });
    assert_eq!(
        message_of(&problems),
        "ScalarVariable \"y_phi\" (index 12): it has the Real value reference 1 of \"u1\" (index 2), and it is an output while \"u1\" is an input (an input is set by the importer, an output computed by the FMU: they cannot share one value)"
    );
    // Either order: an input after the output (a new last variable, on y_phi's reference).
    let problems = only(Rule::DuplicateValueReference, |md| {
        let mut input = md.model_variables[U1 as usize - 1].clone();
        input.name = "u3".to_owned();
        input.value_reference = 12;
        md.model_variables.push(input);
    });
    assert!(
        message_of(&problems).contains("it is an input while \"y_phi\" is an output"),
        "{}",
        message_of(&problems)
    );
    // A local alias of an input is fine (Modelica tools write them for `Real x = u;`).
    let mut md = rich_example();
    let mut copy = md.model_variables[U1 as usize - 1].clone();
    copy.name = "u1_copy".to_owned();
    copy.causality = Causality::Local;
    if let VariableKind::Real { start, .. } = &mut copy.kind {
        *start = None;
    }
    md.model_variables.push(copy);
    assert!(md.check().is_empty(), "{}", listing(&md.check()));
}

#[test]
fn unknown_indices_at_the_ends_of_u32_read_and_are_reported() {
    // 0 and 2^32-1 are valid unsigned integers for the reader, out of range for the check.
    let xml = rich_example()
        .to_xml()
        .replacen("<Unknown index=\"12\"", "<Unknown index=\"0\"", 1)
        .replacen("<Unknown index=\"13\"", "<Unknown index=\"4294967295\"", 1);
    let md = ModelDescription::from_xml(&xml).unwrap();
    let problems = md.check();
    let out_of_range: Vec<String> = problems
        .iter()
        .filter(|problem| problem.rule == Rule::UnknownIndex)
        .map(ToString::to_string)
        .collect();
    assert_eq!(
        out_of_range,
        [
            "ModelStructure/Outputs/Unknown index=0: index 0 is not the index of a variable (1 to 18)",
            "ModelStructure/Outputs/Unknown index=4294967295: index 4294967295 is not the index of a variable (1 to 18)",
        ]
    );
    // And the outputs they replaced are now missing from <Outputs>.
    assert!(rules(&problems).contains(&Rule::Outputs));
    // A dependency of 2^32-1 too.
    let problems = only(Rule::DependencyIndex, |md| {
        md.model_structure.outputs[0].dependencies = Some(vec![u32::MAX])
    });
    assert!(message_of(&problems).contains("dependency 4294967295 is not the index"));
    // One more does not fit a u32: a read error, not a wrapped index.
    let xml = rich_example().to_xml().replacen(
        "<Unknown index=\"12\"",
        "<Unknown index=\"4294967296\"",
        1,
    );
    let error = ModelDescription::from_xml(&xml).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("index=\"4294967296\" is not an unsigned integer"),
        "{error}"
    );
}

/// The importer's one call: `check()` returns every problem at once, not the first.
#[test]
fn one_check_reports_every_problem_of_a_description() {
    let mut md = rich_example();
    var(&mut md, SATURATED).name = "time".to_owned();
    *real_kind(&mut md, Y_PHI).declared_type = Some("Undefined".to_owned());
    var(&mut md, Y_OMEGA).value_reference = 1;
    md.model_structure.derivatives.push(Unknown {
        index: 0,
        ..Unknown::default()
    });
    md.model_structure.derivatives.push(Unknown {
        index: u32::MAX,
        ..Unknown::default()
    });
    let problems = md.check();
    let found = rules(&problems);
    for rule in [
        Rule::DuplicateVariableName,
        Rule::DeclaredType,
        Rule::DuplicateValueReference,
        Rule::UnknownIndex,
    ] {
        assert!(
            found.contains(&rule),
            "{rule:?} missing:\n{}",
            listing(&problems)
        );
    }
    assert_eq!(
        problems
            .iter()
            .filter(|problem| problem.rule == Rule::UnknownIndex)
            .count(),
        2,
        "{}",
        listing(&problems)
    );
}

#[test]
fn outputs_are_listed_exactly_once() {
    let problems = only(Rule::Outputs, |md| {
        md.model_structure
            .outputs
            .retain(|unknown| unknown.index != COUNT);
    });
    assert_eq!(
        problems[0].to_string(),
        "ScalarVariable \"count\" (index 16): the output is not listed in <ModelStructure><Outputs>"
    );
    let problems = only(Rule::Outputs, |md| {
        let copy = md.model_structure.outputs[0].clone();
        md.model_structure.outputs.push(copy);
    });
    assert!(message_of(&problems).contains("listed 2 times"));
    let problems = only(Rule::Outputs, |md| {
        md.model_structure.outputs.push(Unknown {
            index: PHI,
            dependencies: Some(vec![]),
            dependencies_kind: None,
        });
    });
    assert!(
        message_of(&problems).contains("\"phi\" is listed in <Outputs> but has causality local")
    );
}

#[test]
fn initial_unknowns_are_exactly_the_required_set_in_order() {
    let problems = only(Rule::InitialUnknowns, |md| {
        md.model_structure
            .initial_unknowns
            .retain(|unknown| unknown.index != GAIN_TOTAL);
    });
    assert!(
        message_of(&problems).contains("\"gain_total\" (index 14) is missing"),
        "{}",
        message_of(&problems)
    );
    // The state derivative of <Derivatives> with initial calculated is required too.
    only(Rule::InitialUnknowns, |md| {
        md.model_structure
            .initial_unknowns
            .retain(|unknown| unknown.index != DER_PHI)
    });
    // An output with initial exact must not be listed.
    let problems = only(Rule::InitialUnknowns, |md| {
        md.model_structure.initial_unknowns.push(Unknown {
            index: COUNT,
            ..Unknown::default()
        });
        md.model_structure
            .initial_unknowns
            .sort_by_key(|unknown| unknown.index);
    });
    assert!(
        message_of(&problems).contains("\"count\" (index 16) must not be listed"),
        "{}",
        message_of(&problems)
    );
    let problems = only(Rule::InitialUnknowns, |md| {
        md.model_structure.initial_unknowns.swap(0, 1)
    });
    assert!(message_of(&problems).contains("not in ascending index order"));
    let problems = only(Rule::InitialUnknowns, |md| {
        let copy = md.model_structure.initial_unknowns[4].clone();
        md.model_structure.initial_unknowns.push(copy);
    });
    assert!(
        message_of(&problems).contains("listed twice"),
        "{}",
        message_of(&problems)
    );
    // Making the exact state phi approx puts it in the required set (and makes it no known that
    // other initial unknowns may depend on).
    let problems = includes(Rule::InitialUnknowns, |md| {
        var(md, PHI).initial = Some(Initial::Approx)
    });
    assert!(
        message_of(&problems).contains("\"phi\" (index 10) is missing"),
        "{}",
        message_of(&problems)
    );
}

#[test]
fn dependencies() {
    let problems = only(Rule::DependencyIndex, |md| {
        md.model_structure.outputs[1].dependencies = Some(vec![77])
    });
    assert_eq!(
        problems[0].to_string(),
        "ModelStructure/Outputs/Unknown index=13: dependency 77 is not the index of a variable (1 to 18)"
    );
    // An output may not depend on a parameter in <Outputs>...
    let problems = only(Rule::DependencyTarget, |md| {
        md.model_structure.outputs[1].dependencies = Some(vec![K_P])
    });
    assert!(
        message_of(&problems)
            .contains("dependency 7 (\"k_p\", causality parameter) is not a known of <Outputs>"),
        "{}",
        message_of(&problems)
    );
    // ...nor on another output or a derivative.
    only(Rule::DependencyTarget, |md| {
        md.model_structure.derivatives[0].dependencies = Some(vec![Y_PHI]);
        md.model_structure.derivatives[0].dependencies_kind = None;
    });
    // In <InitialUnknowns> a parameter is a known, a calculated variable is not.
    let mut md = rich_example();
    md.model_structure.initial_unknowns[2].dependencies = Some(vec![K_P, PI_CONST, TIME, U1]);
    assert!(md.check().is_empty(), "{}", listing(&md.check()));
    only(Rule::DependencyTarget, |md| {
        md.model_structure.initial_unknowns[2].dependencies = Some(vec![Y_PHI])
    });
}

#[test]
fn dependencies_kind() {
    let problems = only(Rule::DependenciesKind, |md| {
        md.model_structure.outputs[1].dependencies_kind = Some(vec!["dependent".to_owned()])
    });
    assert!(message_of(&problems).contains("dependenciesKind is given without dependencies"));
    let problems = only(Rule::DependenciesKind, |md| {
        md.model_structure.outputs[0].dependencies_kind = Some(vec![])
    });
    assert!(
        message_of(&problems).contains("dependenciesKind has 0 entries but dependencies has 1")
    );
    let problems = only(Rule::DependenciesKind, |md| {
        md.model_structure.outputs[0].dependencies_kind = Some(vec!["linear".to_owned()])
    });
    assert!(message_of(&problems).contains(
        "dependenciesKind \"linear\" is not one of dependent, constant, fixed, tunable, discrete"
    ));
}

/// One breaking change per rule, all in one place, so that a rule added to `Rule::ALL` without a
/// test makes this test fail.
#[test]
fn every_rule_can_be_broken() {
    type Change = fn(&mut ModelDescription);
    let changes: Vec<(Rule, Change)> = vec![
        (Rule::FmiVersion, |md| md.fmi_version = "2".to_owned()),
        (Rule::EmptyName, |md| {
            md.unit_definitions[0].name = String::new()
        }),
        (Rule::NamingConvention, |md| {
            md.variable_naming_convention = Some("Flat".to_owned())
        }),
        (Rule::DateTime, |md| {
            md.generation_date_and_time = Some("1.5.2024".to_owned())
        }),
        (Rule::NoInterface, |md| md.co_simulation = None),
        (Rule::ModelIdentifier, |md| {
            md.co_simulation.as_mut().unwrap().model_identifier = String::new()
        }),
        (Rule::NonFiniteNumber, |md| {
            *real_kind(md, BIG).start = Some(f64::NAN)
        }),
        (Rule::XmlCharacter, |md| {
            md.log_categories[0].description = Some("\u{0}".to_owned())
        }),
        (Rule::DuplicateUnit, |md| {
            md.unit_definitions[1].name = "V".to_owned()
        }),
        (Rule::UnitFactor, |md| {
            md.unit_definitions[3].display_units[0].factor = 0.0
        }),
        (Rule::DuplicateTypeName, |md| {
            md.type_definitions[4].name = "Flag".to_owned()
        }),
        (Rule::EnumerationItems, |md| {
            let SimpleTypeKind::Enumeration { items, .. } = &mut md.type_definitions[5].kind else {
                panic!()
            };
            items[2].value = 1;
        }),
        (Rule::DuplicateLogCategory, |md| {
            md.log_categories[1].name = "logAll".to_owned()
        }),
        (Rule::DefaultExperiment, |md| {
            md.default_experiment.as_mut().unwrap().stop_time = Some(-1.0)
        }),
        (Rule::NoVariables, |md| {
            md.model_variables.clear();
            md.model_structure = ModelStructure::default();
        }),
        (Rule::DuplicateVariableName, |md| {
            var(md, SATURATED).name = "time".to_owned()
        }),
        (Rule::DuplicateValueReference, |md| {
            var(md, N_SUB).value_reference = 2
        }),
        (Rule::CausalityVariability, |md| {
            var(md, U1).variability = Variability::Tunable
        }),
        (Rule::Initial, |md| {
            var(md, U2).initial = Some(Initial::Approx)
        }),
        (Rule::StartRequired, |md| *real_kind(md, U1).start = None),
        (Rule::StartForbidden, |md| {
            *real_kind(md, DER_PHI).start = Some(1.0)
        }),
        (Rule::Independent, |md| {
            let mut second = md.model_variables[0].clone();
            second.name = "time2".to_owned();
            second.value_reference = 99;
            md.model_variables.push(second);
        }),
        (Rule::ContinuousNonReal, |md| {
            var(md, MODE).variability = Variability::Continuous
        }),
        (Rule::DeclaredType, |md| {
            *real_kind(md, Y_PHI).declared_type = Some("Gain ".to_owned())
        }),
        (Rule::UndefinedUnit, |md| {
            *real_kind(md, DER_PHI).unit = Some("rad/sec".to_owned())
        }),
        (Rule::UndefinedDisplayUnit, |md| {
            *real_kind(md, U1).display_unit = Some("kV".to_owned())
        }),
        (Rule::Range, |md| *real_kind(md, K_P).start = Some(-1.0)),
        (Rule::Derivative, |md| {
            md.model_structure.derivatives.push(Unknown {
                index: U1,
                ..Unknown::default()
            })
        }),
        (Rule::UnknownIndex, |md| {
            md.model_structure.derivatives.push(Unknown {
                index: 1000,
                ..Unknown::default()
            })
        }),
        (Rule::Outputs, |md| md.model_structure.outputs.clear()),
        (Rule::InitialUnknowns, |md| {
            md.model_structure.initial_unknowns.clear()
        }),
        (Rule::DependencyIndex, |md| {
            md.model_structure.initial_unknowns[0].dependencies = Some(vec![0])
        }),
        (Rule::DependencyTarget, |md| {
            md.model_structure.outputs[0].dependencies = Some(vec![GAIN_TOTAL])
        }),
        (Rule::DependenciesKind, |md| {
            md.model_structure.outputs[3].dependencies_kind = Some(vec!["discrete".to_owned()])
        }),
        (Rule::VariableName, |md| {
            var(md, SATURATED).name = "previous(saturated)".to_owned()
        }),
    ];
    let mut broken = Vec::new();
    for (rule, change) in changes {
        let mut md = rich_example();
        change(&mut md);
        let found = md.check();
        assert!(
            rules(&found).contains(&rule),
            "{rule:?} not found after its change:\n{}",
            listing(&found)
        );
        broken.push(rule);
    }
    assert_eq!(broken, Rule::ALL);
}

/// The severity of each problem: what exporters commonly ship (the four patterns of issue 15,
/// and the other letter-of-the-standard slips FMPy and fmusim run) is a warning; what makes a
/// description unusable, or FMPy's `validate_fmu` reports, is an error.
#[test]
fn severities_split_what_the_field_runs_from_what_it_refuses() {
    let severities = |change: &dyn Fn(&mut ModelDescription)| -> Vec<(Rule, Severity)> {
        let mut md = rich_example();
        change(&mut md);
        md.check()
            .into_iter()
            .map(|problem| (problem.rule, problem.severity))
            .collect()
    };
    let warning_only = |change: &dyn Fn(&mut ModelDescription), rule: Rule| {
        let found = severities(change);
        assert!(
            !found.is_empty()
                && found
                    .iter()
                    .all(|&(r, s)| r == rule && s == Severity::Warning),
            "{rule:?}: {found:?}"
        );
    };
    // Dymola 2020: a Real value reference shared by variables of different variability.
    warning_only(
        &|md| var(md, PHI_ALIAS).variability = Variability::Discrete,
        Rule::DuplicateValueReference,
    );
    // Dymola 2025x, Simulink: <InitialUnknowns> with an extra variable, or missing one...
    warning_only(
        &|md| {
            md.model_structure
                .initial_unknowns
                .retain(|unknown| unknown.index != GAIN_TOTAL)
        },
        Rule::InitialUnknowns,
    );
    // ...and dependencies on a local there.
    warning_only(
        &|md| md.model_structure.initial_unknowns[2].dependencies = Some(vec![Y_PHI]),
        Rule::DependencyTarget,
    );
    // Simulink: an Enumeration with the default variability continuous.
    warning_only(
        &|md| var(md, MODE).variability = Variability::Continuous,
        Rule::ContinuousNonReal,
    );
    // The Reference FMU BouncingBall: a <Derivatives> dependency on a parameter.
    warning_only(
        &|md| {
            md.model_structure.derivatives[0].dependencies = Some(vec![K_P]);
            md.model_structure.derivatives[0].dependencies_kind = None;
        },
        Rule::DependencyTarget,
    );
    // OpenModelica: previous(x) under the structured convention.
    warning_only(
        &|md| var(md, SATURATED).name = "previous(saturated)".to_owned(),
        Rule::VariableName,
    );
    // An output listed twice in <Outputs> (FMPy compares sets).
    warning_only(
        &|md| {
            let copy = md.model_structure.outputs[0].clone();
            md.model_structure.outputs.push(copy);
        },
        Rule::Outputs,
    );
    // An input's explicit initial="exact" (FMPy's table allows it).
    warning_only(
        &|md| var(md, U1).initial = Some(Initial::Exact),
        Rule::Initial,
    );

    let has_error = |change: &dyn Fn(&mut ModelDescription), rule: Rule| {
        let found = severities(change);
        assert!(
            found.contains(&(rule, Severity::Error)),
            "{rule:?} not an error: {found:?}"
        );
    };
    has_error(&|md| md.co_simulation = None, Rule::NoInterface);
    has_error(&|md| *real_kind(md, U1).start = None, Rule::StartRequired);
    has_error(
        &|md| var(md, U1).variability = Variability::Tunable,
        Rule::CausalityVariability,
    );
    has_error(&|md| md.model_structure.outputs.clear(), Rule::Outputs);
    has_error(
        &|md| {
            md.model_structure.derivatives.push(Unknown {
                index: 1000,
                ..Unknown::default()
            })
        },
        Rule::UnknownIndex,
    );
    has_error(
        &|md| md.model_structure.initial_unknowns[0].dependencies = Some(vec![0]),
        Rule::DependencyIndex,
    );
    has_error(
        &|md| var(md, SATURATED).name = "time".to_owned(),
        Rule::DuplicateVariableName,
    );
    has_error(
        &|md| *real_kind(md, DER_PHI).unit = Some("rad/sec".to_owned()),
        Rule::UndefinedUnit,
    );
    has_error(
        &|md| {
            md.variable_naming_convention = Some("flat".to_owned());
            var(md, SATURATED).name = "a\nb".to_owned();
        },
        Rule::VariableName,
    );
}
