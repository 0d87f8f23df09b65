//! FMI 3.0 model descriptions: the Reference FMUs' files read, checked and written back; the
//! writer's output against FMPy's FMI 3.0 XSD; reading errors with their lines.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod fmi3_support;

use fmi3_support::*;
use model_description::fmi3::*;
use model_description::{ReadErrorKind, fmi3};

#[test]
fn every_reference_fmu_reads_checks_without_errors_and_round_trips() {
    let descriptions = reference_model_descriptions();
    if descriptions.is_empty() {
        return;
    }
    let names: Vec<&str> = descriptions.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(
        names,
        [
            "BouncingBall",
            "Clocks",
            "Dahlquist",
            "Feedthrough",
            "Resource",
            "Stair",
            "StateSpace",
            "VanDerPol"
        ]
    );
    let mut documents = Vec::new();
    for (name, xml) in &descriptions {
        let md =
            fmi3::ModelDescription::from_xml(xml).unwrap_or_else(|error| panic!("{name}: {error}"));
        let problems = md.check();
        assert!(
            errors(&problems).is_empty(),
            "{name} has errors:\n{}",
            listing(&problems)
        );
        if !problems.is_empty() {
            println!("{name} warnings:\n{}", listing(&problems));
        }
        let written = md.to_xml();
        let back = fmi3::ModelDescription::from_xml(&written).unwrap();
        assert_eq!(back, md, "{name} does not round-trip");
        assert_eq!(
            back.to_xml(),
            written,
            "{name}: writing is not deterministic"
        );
        // Our writing of their description is valid FMI 3.0, like theirs.
        documents.push((format!("{name}-original"), xml.clone()));
        documents.push((format!("{name}-written"), written));
    }
    if let Some(result) = validate_with_fmi3_xsd(&documents) {
        result.unwrap_or_else(|error| panic!("the XSD refuses:\n{error}"));
    }
}

#[test]
fn the_reference_fmus_read_as_their_files_say() {
    let descriptions = reference_model_descriptions();
    if descriptions.is_empty() {
        return;
    }
    let get = |name: &str| {
        let xml = &descriptions.iter().find(|(n, _)| n == name).unwrap().1;
        fmi3::ModelDescription::from_xml(xml).unwrap()
    };
    let ball = get("BouncingBall");
    assert_eq!(
        ball.instantiation_token,
        "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
    );
    let cs = ball.co_simulation.as_ref().unwrap();
    assert!(cs.interface.can_get_and_set_fmu_state && cs.has_event_mode);
    assert!(cs.might_return_early_from_do_step);
    assert_eq!(cs.fixed_internal_step_size, Some(1e-3));
    let h = ball.variable_by_name("h").unwrap();
    assert_eq!(h.aliases[0].name, "h_ft");
    assert_eq!(h.aliases[0].display_unit.as_deref(), Some("ft"));
    assert_eq!(h.unit(&ball), Some("m"));
    assert_eq!(ball.variable_by_name_or_alias("h_ft").unwrap().name, "h");
    let v_min = ball.variable_by_name("v_min").unwrap();
    assert_eq!(v_min.effective_variability(), Variability::Constant);
    assert_eq!(v_min.effective_initial(), Some(Initial::Exact));
    assert_eq!(ball.model_structure.event_indicators.len(), 1);
    // The Reference FMUs list the parameter g among the dependencies of der(v): a warning.
    let problems = ball.check();
    assert!(
        problems
            .iter()
            .any(|p| p.rule == Rule::DependencyTarget && p.severity == Severity::Warning),
        "{}",
        listing(&problems)
    );

    let space = get("StateSpace");
    let a = space.variable_by_name("A").unwrap();
    let sizes = space
        .dimension_sizes(
            a,
            |vr| space.variable_by_value_reference(vr),
            MAX_ARRAY_ELEMENTS,
        )
        .unwrap();
    assert_eq!(sizes, [3, 3]);
    assert_eq!(a.kind.start_count(), 9);
    let n = space.variable_by_name("n").unwrap();
    assert_eq!(n.causality, Causality::StructuralParameter);
    assert_eq!(n.effective_variability(), Variability::Tunable);
    let u = space.variable_by_name("u").unwrap();
    assert_eq!(u.effective_variability(), Variability::Continuous);
    assert_eq!(u.effective_initial(), Some(Initial::Exact));
    assert_eq!(element_names("y", &[3]), ["y[1]", "y[2]", "y[3]"]);

    let feedthrough = get("Feedthrough");
    let kinds: Vec<&str> = feedthrough
        .model_variables
        .iter()
        .map(|variable| variable.kind.element_name())
        .collect();
    for kind in [
        "Float32",
        "Float64",
        "Int8",
        "UInt8",
        "Int16",
        "UInt16",
        "Int32",
        "UInt32",
        "Int64",
        "UInt64",
        "Boolean",
        "String",
        "Binary",
        "Enumeration",
    ] {
        assert!(kinds.contains(&kind), "{kind}");
    }
    let binary = feedthrough.variable_by_name("Binary_input").unwrap();
    assert_eq!(
        binary.kind,
        VariableKind::Binary {
            attributes: BinaryAttributes::default(),
            start: vec![b"foo".to_vec()]
        }
    );
    let string = feedthrough.variable_by_name("String_input").unwrap();
    assert_eq!(string.kind.start_as_strings(), ["Set me!"]);
    let int8 = feedthrough.variable_by_name("Int8_output").unwrap();
    assert_eq!(int8.effective_variability(), Variability::Discrete);

    let clocks = get("Clocks");
    assert!(clocks.scheduled_execution.is_some());
    assert!(clocks.co_simulation.is_none() && clocks.model_exchange.is_none());
    let in_clock = clocks.variable_by_name("inClock3").unwrap();
    match &in_clock.kind {
        VariableKind::Clock(clock) => {
            assert_eq!(clock.interval_variability, IntervalVariability::Countdown);
            assert_eq!(clock.priority, Some(2));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(in_clock.clocks, Some(vec![1001]));
}

#[test]
fn the_rich_example_has_no_problem_round_trips_and_validates() {
    let md = rich_example();
    let problems = md.check();
    assert!(problems.is_empty(), "{}", listing(&problems));
    let xml = md.to_xml();
    let back =
        fmi3::ModelDescription::from_xml(&xml).unwrap_or_else(|error| panic!("{error}\n{xml}"));
    assert_eq!(back, md);
    assert_eq!(back.to_xml(), xml);
    // The validation can fail: an <Alias> before a <Dimension> breaks the XSD's order.
    let broken = xml.replacen(
        "<Dimension valueReference=\"1\"/>\n      <Alias name=\"x_deg\" description=\"x in degrees\" displayUnit=\"deg\"/>",
        "<Alias name=\"x_deg\" description=\"x in degrees\" displayUnit=\"deg\"/>\n      <Dimension valueReference=\"1\"/>",
        1,
    );
    assert_ne!(broken, xml);
    let documents = [
        ("rich".to_owned(), xml.clone()),
        ("broken".to_owned(), broken),
    ];
    if let Some(result) = validate_with_fmi3_xsd(&documents) {
        let error = result.unwrap_err();
        assert!(
            error.contains("1-broken.xml") && !error.contains("0-rich.xml"),
            "{error}"
        );
    }
    // Spot checks of the form: XSD order of elements and attributes, escaping, lists.
    let order = [
        "<ModelExchange",
        "<CoSimulation",
        "<ScheduledExecution",
        "<UnitDefinitions",
        "<TypeDefinitions",
        "<LogCategories",
        "<DefaultExperiment",
        "<ModelVariables",
        "<ModelStructure",
        "<Output ",
        "<ContinuousStateDerivative",
        "<InitialUnknown",
        "<EventIndicator",
    ];
    let positions: Vec<usize> = order.iter().map(|tag| xml.find(tag).unwrap()).collect();
    assert!(positions.windows(2).all(|pair| pair[0] < pair[1]), "{xml}");
    assert!(xml.contains("modelName=\"Rich &amp; &lt;varied&gt;\""));
    assert!(xml.contains("description=\"Every part of FMI 3.0&#10;the types model\""));
    assert!(xml.contains("start=\"0.1 -2e-7 1e20\""));
    assert!(xml.contains("<Float64 name=\"x\" valueReference=\"2\" causality=\"output\" declaredType=\"Angle\" initial=\"exact\" nominal=\"0.5\" start=\"0.1 -2e-7 1e20\" reinit=\"true\">"));
    assert!(xml.contains("<Dimension valueReference=\"1\"/>"));
    assert!(xml.contains("<Start value=\"666F6F\"/>"));
    assert!(xml.contains("<DisplayUnit name=\"s/rad\" inverse=\"true\"/>"));
    assert!(xml.contains("fmiVersion=\"3.0\""));
}

#[test]
fn reading_errors_say_where_and_what() {
    let head = "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"t\">\n<CoSimulation modelIdentifier=\"m\"/>\n<ModelVariables>\n";
    let tail = "</ModelVariables>\n</fmiModelDescription>";
    let read =
        |variables: &str| fmi3::ModelDescription::from_xml(&format!("{head}{variables}{tail}"));
    let error = read("<Int8 name=\"x\" valueReference=\"1\" start=\"300\"/>\n").unwrap_err();
    assert_eq!(error.line(), Some(4));
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 4: <Int8 name=\"x\">: attribute start=\"300\" is not a space-separated list of Int8 values (-128 to 127)"
    );
    let error = read("<Binary name=\"b\" valueReference=\"1\"><Start value=\"abc\"/></Binary>\n")
        .unwrap_err();
    assert!(error.to_string().contains("hexadecimal"), "{error}");
    let error = read("<Clock name=\"c\" valueReference=\"1\"/>\n").unwrap_err();
    assert_eq!(
        error.kind(),
        &ReadErrorKind::MissingAttribute {
            attribute: "intervalVariability"
        }
    );
    let error = read("<Float64 name=\"x\" causality=\"input\"/>\n").unwrap_err();
    assert_eq!(
        error.kind(),
        &ReadErrorKind::MissingAttribute {
            attribute: "valueReference"
        }
    );
    let error =
        read("<Float64 name=\"x\" valueReference=\"1\" causality=\"Input\"/>\n").unwrap_err();
    assert!(matches!(
        error.kind(),
        ReadErrorKind::InvalidAttribute {
            attribute: "causality",
            ..
        }
    ));
    let error =
        read("<Float64 name=\"x\" valueReference=\"1\"><Dimension start=\"-1\"/></Float64>\n")
            .unwrap_err();
    assert!(
        error
            .to_string()
            .contains("<Float64 name=\"x\"><Dimension>"),
        "{error}"
    );

    let error = fmi3::ModelDescription::from_xml(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables/></fmiModelDescription>",
    )
    .unwrap_err();
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 1: <fmiModelDescription>: fmiVersion=\"2.0\" is not supported here: expected 3.0 (or a later 3.x)"
    );
    // The FMI 2.0 reader says the same of an FMI 3.0 file, in its words.
    let error =
        model_description::ModelDescription::from_xml(&format!("{head}{tail}")).unwrap_err();
    assert!(matches!(
        error.kind(),
        ReadErrorKind::UnsupportedFmiVersion { .. }
    ));
    // Unknown elements and attributes, annotations and terminals are ignored.
    let md = read("<Float64 name=\"x\" valueReference=\"1\" vendor:thing=\"1\"><Annotations><Annotation type=\"t\"><deep><deeper/></deep></Annotation></Annotations></Float64>\n<Unknown/>\n").unwrap();
    assert_eq!(md.model_variables.len(), 1);
}
