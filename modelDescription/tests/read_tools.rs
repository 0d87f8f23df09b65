//! Reading model descriptions in the style of other tools (Dymola, OpenModelica, PythonFMU, the
//! Reference FMUs): vendor annotations, unknown attributes, ModelExchange, comments, odd
//! formatting. The samples are in tests/data/ (written for these tests after those tools'
//! output; they validate against the FMI 2.0 XSD).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{listing, rules, validate_with_xsd};
use model_description::*;

fn sample(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

fn read(name: &str) -> ModelDescription {
    ModelDescription::from_xml(&sample(name)).unwrap_or_else(|error| panic!("{name}: {error}"))
}

fn real_start(md: &ModelDescription, name: &str) -> Option<f64> {
    match md.variable_by_name(name).unwrap().kind {
        VariableKind::Real { start, .. } => start,
        ref other => panic!("{name} is {other:?}"),
    }
}

#[test]
fn dymola_style_file_with_vendor_annotations() {
    let md = read("dymola_coupled_clutches.xml");
    assert_eq!(
        md.model_name,
        "Modelica.Mechanics.Rotational.Examples.CoupledClutches"
    );
    assert_eq!(md.guid, "{b6f5a5c3-6e1f-4f3b-9c1a-3f0e6e0c7c11}");
    assert_eq!(md.version.as_deref(), Some("3.2.3"));
    assert_eq!(md.number_of_event_indicators, Some(25));
    assert!(md.has_model_exchange);

    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "CoupledClutches");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_interpolate_inputs);
    assert_eq!(cs.max_output_derivative_order, 1);
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(cs.provides_directional_derivative);
    // Absent flags default to false.
    assert!(!cs.needs_execution_tool && !cs.can_run_asynchronuously);
    assert!(!cs.can_be_instantiated_only_once_per_process);
    assert!(!cs.can_not_use_memory_management_functions);
    assert_eq!(cs.source_files, vec!["all.c".to_owned()]);

    assert_eq!(md.unit_definitions.len(), 7);
    let rad = md.unit("rad").unwrap();
    assert_eq!(
        rad.base_unit,
        Some(BaseUnit {
            rad: 1,
            ..BaseUnit::default()
        })
    );
    assert_eq!(
        rad.display_units,
        vec![DisplayUnit {
            name: "deg".to_owned(),
            factor: 57.2957795130823,
            offset: 0.0
        }]
    );
    assert_eq!(
        md.unit("N.m").unwrap().base_unit,
        Some(BaseUnit {
            kg: 1,
            m: 2,
            s: -2,
            ..BaseUnit::default()
        })
    );

    let init = md.simple_type("Modelica.Blocks.Types.Init").unwrap();
    let SimpleTypeKind::Enumeration { items, quantity } = &init.kind else {
        panic!("{init:?}")
    };
    assert_eq!(quantity, &None);
    let names: Vec<(&str, i32)> = items
        .iter()
        .map(|item| (item.name.as_str(), item.value))
        .collect();
    assert_eq!(
        names,
        [
            ("NoInit", 1),
            ("SteadyState", 2),
            ("InitialState", 3),
            ("InitialOutput", 4)
        ]
    );

    assert_eq!(
        md.default_experiment,
        Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(1.5),
            tolerance: Some(1e-4),
            step_size: None
        })
    );

    assert_eq!(md.model_variables.len(), 14);
    let freq = md.variable_by_name("freqHz").unwrap();
    assert_eq!(freq.value_reference, 16_777_216);
    assert_eq!(
        (freq.causality, freq.variability),
        (Causality::Parameter, Variability::Tunable)
    );
    assert_eq!(
        freq.unit(&md),
        Some("Hz"),
        "unit inherited from the declared type"
    );
    assert_eq!(real_start(&md, "freqHz"), Some(0.2));

    // Absent causality/variability mean local/continuous; the <Annotations> child is skipped.
    let phi = md.variable_by_name("J1.phi").unwrap();
    assert_eq!(
        (phi.causality, phi.variability, phi.initial),
        (
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Exact)
        )
    );
    assert_eq!(phi.base_type(), BaseType::Real);
    // An alias: same value reference, no start.
    let flange = md.variable_by_name("J1.flange_a.phi").unwrap();
    assert_eq!(flange.value_reference, phi.value_reference);
    assert!(!flange.has_start());
    assert_eq!(flange.effective_initial(), Some(Initial::Calculated));

    match &md.variable_by_name("der(J1.w)").unwrap().kind {
        VariableKind::Real {
            derivative, unit, ..
        } => {
            assert_eq!((*derivative, unit.as_deref()), (Some(4), Some("rad/s2")));
        }
        other => panic!("{other:?}"),
    }
    let init_type = md.variable_by_name("sin1.initType").unwrap();
    assert_eq!(init_type.base_type(), BaseType::Integer);
    assert_eq!(
        init_type.kind,
        VariableKind::Enumeration {
            declared_type: "Modelica.Blocks.Types.Init".to_owned(),
            quantity: None,
            min: None,
            max: None,
            start: Some(3),
        }
    );
    assert_eq!(
        md.variable_by_name("clutch1.mode").unwrap().kind,
        VariableKind::Integer {
            declared_type: None,
            quantity: None,
            min: Some(-1),
            max: Some(3),
            start: None
        }
    );
    assert_eq!(
        md.variable_by_name("clutch1.useHeatPort")
            .unwrap()
            .start_as_string()
            .as_deref(),
        Some("false")
    );

    let structure = &md.model_structure;
    assert_eq!(structure.outputs.len(), 1);
    assert_eq!(structure.outputs[0].index, 10);
    assert_eq!(structure.outputs[0].dependencies, Some(vec![4]));
    assert_eq!(
        structure.outputs[0].dependencies_kind,
        Some(vec!["fixed".to_owned()])
    );
    assert_eq!(structure.derivatives[1].dependencies, Some(vec![3, 4, 9]));
    assert_eq!(
        structure
            .initial_unknowns
            .iter()
            .map(|unknown| unknown.index)
            .collect::<Vec<_>>(),
        [5, 6, 10]
    );

    let problems = md.check();
    assert!(problems.is_empty(), "{}", listing(&problems));
}

#[test]
fn openmodelica_style_file_with_spaces_around_equals_and_numeric_booleans() {
    let md = read("openmodelica_bouncing_ball.xml");
    assert_eq!(
        md.generation_tool.as_deref(),
        Some("OpenModelica Compiler OMCompiler v1.21.0")
    );
    assert_eq!(md.description.as_deref(), Some(""));
    assert!(md.has_model_exchange);
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_handle_variable_communication_step_size);
    // Written `canRunAsynchronuously = "false"`.
    assert!(!cs.can_run_asynchronuously);
    assert_eq!(cs.source_files.len(), 3);
    assert_eq!(md.log_categories.len(), 11);
    assert_eq!(
        md.log_categories[0],
        LogCategory {
            name: "logEvents".to_owned(),
            description: Some("logEvents".to_owned())
        }
    );
    assert_eq!(
        md.default_experiment.as_ref().unwrap().tolerance,
        Some(1e-6)
    );
    assert_eq!(
        md.default_experiment.as_ref().unwrap().step_size,
        Some(0.006)
    );

    // Booleans written as 1/0.
    assert_eq!(
        md.variable_by_name("flying").unwrap().kind,
        VariableKind::Boolean {
            declared_type: None,
            start: Some(true)
        }
    );
    assert_eq!(
        md.variable_by_name("impact").unwrap().kind,
        VariableKind::Boolean {
            declared_type: None,
            start: Some(false)
        }
    );
    assert_eq!(real_start(&md, "g"), Some(9.81));
    assert_eq!(md.variable_by_name("g").unwrap().unit(&md), Some("m/s2"));
    // Same value reference 0 for a Real, a Boolean and an Integer: different base types.
    let zero_vr: Vec<BaseType> = md
        .model_variables
        .iter()
        .filter(|variable| variable.value_reference == 0)
        .map(ScalarVariable::base_type)
        .collect();
    assert_eq!(
        zero_vr,
        [BaseType::Real, BaseType::Boolean, BaseType::Integer]
    );

    // dependencies="" means "depends on nothing", not "unknown".
    assert_eq!(md.model_structure.outputs[0].dependencies, Some(vec![]));
    assert_eq!(
        md.model_structure.outputs[0].dependencies_kind,
        Some(vec![])
    );
    assert_eq!(md.output_dependencies("h"), Some(vec![]));

    let problems = md.check();
    assert!(problems.is_empty(), "{}", listing(&problems));
}

#[test]
fn pythonfmu_style_file_on_one_line_with_single_quoted_declaration() {
    let md = read("pythonfmu_python_slave.xml");
    assert_eq!(md.model_name, "PythonSlave");
    assert_eq!(md.author.as_deref(), Some("John Doe"));
    assert_eq!(
        md.generation_date_and_time.as_deref(),
        Some("2023-07-10T08:15:30+00:00")
    );
    assert!(!md.has_model_exchange);
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "PythonSlave");
    assert!(cs.needs_execution_tool && cs.can_not_use_memory_management_functions);
    assert!(!cs.can_get_and_set_fmu_state);
    assert!(cs.source_files.is_empty());

    let names = |variables: Vec<&ScalarVariable>| {
        variables
            .iter()
            .map(|variable| variable.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(md.outputs().collect()), ["intOut", "realOut"]);
    assert_eq!(names(md.inputs().collect()), ["realIn"]);
    assert_eq!(
        names(md.parameters().collect()),
        ["booleanParameter", "stringParameter", "container.someReal"]
    );
    assert_eq!(
        md.variable_by_name("stringVariable")
            .unwrap()
            .start_as_string()
            .as_deref(),
        Some("Hello World!")
    );
    assert_eq!(
        md.variable_by_name("intOut")
            .unwrap()
            .start_as_string()
            .as_deref(),
        Some("23")
    );
    assert_eq!(
        md.variable_by_name("realOut")
            .unwrap()
            .start_as_string()
            .as_deref(),
        Some("3")
    );
    // No dependencies attribute: depends on all inputs, as far as anyone knows.
    assert_eq!(md.model_structure.outputs[0].dependencies, None);
    assert_eq!(md.output_dependencies("realOut"), None);
    assert!(md.model_structure.initial_unknowns.is_empty());

    let problems = md.check();
    assert!(problems.is_empty(), "{}", listing(&problems));
}

#[test]
fn reference_fmus_style_file_with_a_known_initial_unknowns_wart() {
    // Declared ISO-8859-1 (as some Reference FMUs are); the text is ASCII, already decoded.
    let md = read("reference_fmus_style_dahlquist.xml");
    assert!(md.has_model_exchange);
    let me = md.model_exchange.as_ref().unwrap();
    assert_eq!(me.model_identifier, "Dahlquist");
    assert!(me.can_get_and_set_fmu_state && me.can_serialize_fmu_state);
    assert!(!me.completed_integrator_step_not_needed && !me.provides_directional_derivative);
    let time = md.variable_by_name("time").unwrap();
    assert_eq!(time.causality, Causality::Independent);
    assert_eq!(time.effective_initial(), None);
    assert_eq!(md.variable_index_by_name("der(x)"), Some(3));
    // The exact state "x" is listed in InitialUnknowns, which FMI 2.0 section 2.2.8 does not
    // allow; that is the only problem.
    let problems = md.check();
    assert_eq!(
        rules(&problems),
        [Rule::InitialUnknowns],
        "{}",
        listing(&problems)
    );
    assert!(
        problems[0]
            .message
            .contains("\"x\" (index 2) must not be listed"),
        "{}",
        problems[0]
    );
}

#[test]
fn what_is_read_is_written_back_to_the_same_model_description() {
    for name in [
        "dymola_coupled_clutches.xml",
        "openmodelica_bouncing_ball.xml",
        "pythonfmu_python_slave.xml",
        "reference_fmus_style_dahlquist.xml",
    ] {
        let md = read(name);
        let xml = md.to_xml();
        let again = ModelDescription::from_xml(&xml)
            .unwrap_or_else(|error| panic!("{name}: {error}\n{xml}"));
        // <ModelExchange> is written back with its flags (its <SourceFiles> are not read).
        assert_eq!(again.has_model_exchange, md.model_exchange.is_some());
        assert_eq!(again, md, "{name}");
        match validate_with_xsd(&xml, name.trim_end_matches(".xml")) {
            None | Some(Ok(())) => {}
            Some(Err(output)) => panic!("{name} rewritten does not validate:\n{output}\n{xml}"),
        }
    }
}

#[test]
fn the_samples_themselves_validate_against_the_fmi2_xsd() {
    for name in [
        "dymola_coupled_clutches.xml",
        "openmodelica_bouncing_ball.xml",
        "pythonfmu_python_slave.xml",
        "reference_fmus_style_dahlquist.xml",
    ] {
        match validate_with_xsd(
            &sample(name),
            &format!("sample_{}", name.trim_end_matches(".xml")),
        ) {
            None | Some(Ok(())) => {}
            Some(Err(output)) => panic!("{name} does not validate:\n{output}"),
        }
    }
}

#[test]
fn the_xsd_validation_can_fail() {
    // Guard against a validation test that always passes: an element out of XSD order.
    let xml = common::rich_example()
        .to_xml()
        .replace("<ModelStructure>", "<ModelStructur>")
        .replace("</ModelStructure>", "</ModelStructur>");
    if let Some(result) = validate_with_xsd(&xml, "invalid") {
        assert!(result.is_err(), "xmllint accepted an invalid document");
    }
}

#[test]
fn unknown_elements_attributes_comments_and_processing_instructions_are_ignored() {
    let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE fmiModelDescription>
<?some-tool processing instruction?>
<!-- a comment before the root -->
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion=" 2.0 "
    modelName="m" guid="g" vendorAttribute="x" xsi:noNamespaceSchemaLocation="fmi2ModelDescription.xsd">
  <VendorAnnotations><Tool name="t"><Anything deep="1"><Deeper/></Anything></Tool></VendorAnnotations>
  <CoSimulation modelIdentifier="m" canHandleVariableCommunicationStepSize="1" unknownFlag="true"/>
  <SomethingNew attribute="1">text <b>bold</b> <![CDATA[ <not markup> ]]></SomethingNew>
  <ModelVariables>
    <!-- comment -->
    <ScalarVariable name="x" valueReference="7" causality="output" variability="discrete" extra="?">
      <Annotations><Tool name="t"/></Annotations>
      <Integer start=" 42 " unit="ignored"/>
      <Real start="1"/>
    </ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
"#;
    let md = ModelDescription::from_xml(xml).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert!(
        md.co_simulation
            .as_ref()
            .unwrap()
            .can_handle_variable_communication_step_size
    );
    assert_eq!(md.model_variables.len(), 1);
    // The first type element counts; whitespace around numbers is accepted.
    assert_eq!(
        md.model_variables[0].kind,
        VariableKind::Integer {
            declared_type: None,
            quantity: None,
            min: None,
            max: None,
            start: Some(42)
        }
    );
    // No <ModelStructure>: read as empty.
    assert_eq!(md.model_structure, ModelStructure::default());
}

#[test]
fn special_numbers_and_entities_are_read() {
    let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="a&amp;b &#x263A; &#65;" guid="&lt;g&gt;">
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0">
      <Real start="-1.5E+3" min="-INF" max="INF" nominal=".5"/>
    </ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
    let md = ModelDescription::from_xml(xml).unwrap();
    assert_eq!(md.model_name, "a&b \u{263A} A");
    assert_eq!(md.guid, "<g>");
    let VariableKind::Real {
        start,
        min,
        max,
        nominal,
        ..
    } = md.model_variables[0].kind
    else {
        panic!()
    };
    assert_eq!(start, Some(-1500.0));
    assert_eq!(min, Some(f64::NEG_INFINITY));
    assert_eq!(max, Some(f64::INFINITY));
    assert_eq!(nominal, Some(0.5));
}
