//! Writing: `from_xml(to_xml(md)) == md`, the form of the output, and XSD validity.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::string_slice)] // tests: a panic is a failed test, slices index known ASCII

mod common;

use common::{listing, rich_example, validate_with_xsd};
use model_description::*;

#[test]
fn the_rich_example_is_semantically_valid() {
    let problems = rich_example().check();
    assert!(
        problems.is_empty(),
        "unexpected problems:\n{}",
        listing(&problems)
    );
}

#[test]
fn reading_what_was_written_gives_the_same_model_description() {
    let original = rich_example();
    let xml = original.to_xml();
    let read = ModelDescription::from_xml(&xml).unwrap_or_else(|error| panic!("{error}\n{xml}"));
    assert_eq!(read, original);
    // Bit-exact numbers, not just equal (PartialEq on f64 would accept -0 for 0).
    for (read, original) in read.model_variables.iter().zip(&original.model_variables) {
        if let (
            VariableKind::Real { start: Some(a), .. },
            VariableKind::Real { start: Some(b), .. },
        ) = (&read.kind, &original.kind)
        {
            assert_eq!(a.to_bits(), b.to_bits(), "{}", read.name);
        }
    }
    // And writing again gives the same text.
    assert_eq!(read.to_xml(), xml);
}

#[test]
fn output_is_deterministic_pretty_and_in_xsd_order() {
    let xml = rich_example().to_xml();
    assert_eq!(xml, rich_example().to_xml());
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName="));
    assert!(xml.ends_with("</fmiModelDescription>\n"));

    // Indentation: every line is indented by an even number of spaces, never tabs.
    for line in xml.lines() {
        let indent = line.len() - line.trim_start_matches(' ').len();
        assert_eq!(indent % 2, 0, "odd indentation: {line:?}");
        assert!(!line.starts_with('\t'), "{line:?}");
    }

    // Root attributes in XSD order.
    let root_attributes = [
        "fmiVersion=",
        "modelName=",
        "guid=",
        "description=",
        "author=",
        "version=",
        "copyright=",
        "license=",
        "generationTool=",
        "generationDateAndTime=",
        "variableNamingConvention=",
        "numberOfEventIndicators=",
    ];
    assert_in_order(&xml, &root_attributes);
    // Children of the root in XSD order.
    assert_in_order(
        &xml,
        &[
            "\n  <CoSimulation",
            "\n  <UnitDefinitions>",
            "\n  <TypeDefinitions>",
            "\n  <LogCategories>",
            "\n  <DefaultExperiment",
            "\n  <ModelVariables>",
            "\n  <ModelStructure>",
        ],
    );
    assert_in_order(&xml, &["<Outputs>", "<Derivatives>", "<InitialUnknowns>"]);
    // CoSimulation attributes in XSD order, one per line.
    assert!(xml.contains(
        "  <CoSimulation\n    modelIdentifier=\"CE150_rich\"\n    needsExecutionTool=\"true\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    canInterpolateInputs=\"true\"\n    maxOutputDerivativeOrder=\"2\"\n    canRunAsynchronuously=\"true\"\n    canBeInstantiatedOnlyOncePerProcess=\"true\"\n    canNotUseMemoryManagementFunctions=\"true\"\n    canGetAndSetFMUstate=\"true\"\n    canSerializeFMUstate=\"true\"\n    providesDirectionalDerivative=\"true\">\n    <SourceFiles>\n      <File name=\"model.c\"/>\n      <File name=\"fmi2 &amp; friends.c\"/>\n    </SourceFiles>\n  </CoSimulation>\n"
    ), "{xml}");

    // A variable, with its index comment, attributes in XSD order, defaults left out.
    assert!(xml.contains(
        "    <!-- index 2 -->\n    <ScalarVariable name=\"u1\" valueReference=\"1\" description=\"Main motor voltage &quot;u1&quot; &lt;±1 V&gt; &amp; &apos;clipped&apos;\" causality=\"input\" variability=\"continuous\">\n      <Real unit=\"V\" min=\"-1\" max=\"1\" start=\"0\"/>\n    </ScalarVariable>\n"
    ), "{xml}");
    assert!(xml.contains("<Real declaredType=\"Angle\" displayUnit=\"deg\" start=\"0.1\"/>"));
    assert!(xml.contains("<Real unit=\"rad/s\" derivative=\"10\"/>"));
    assert!(xml.contains("<Enumeration declaredType=\"ControlMode\" quantity=\"Mode\" min=\"1\" max=\"3\" start=\"1\"/>"));
    assert!(xml.contains("canHandleMultipleSetPerTimeInstant=\"false\""));
    // Newlines, tabs and carriage returns survive attribute-value normalization.
    assert!(xml.contains("description=\"line one&#10;line two&#9;tabbed&#13;&#10;\""));
    // Numbers: shortest round-trip form, exponent outside [1e-4, 1e15).
    assert!(xml.contains("start=\"1e-7\""));
    assert!(
        xml.contains("start=\"6.02214076e23\" nominal=\"1e300\"")
            || xml.contains("nominal=\"1e300\" start=\"6.02214076e23\"")
    );
    assert!(xml.contains("valueReference=\"4294967295\""));
    assert!(xml.contains("start=\"2147483647\""));
    assert!(xml.contains("min=\"-2147483648\""));
    assert!(xml.contains("<DefaultExperiment startTime=\"0\" stopTime=\"50\" tolerance=\"0.000001\" stepSize=\"0.001\"/>") || xml.contains("<DefaultExperiment startTime=\"0\" stopTime=\"50\" tolerance=\"1e-6\" stepSize=\"0.001\"/>"));
    // Units: only non-default exponents, factor and offset.
    assert!(xml.contains("<BaseUnit kg=\"1\" m=\"2\" s=\"-3\" A=\"-1\"/>"));
    assert!(xml.contains("<BaseUnit K=\"1\" offset=\"273.15\"/>"));
    assert!(xml.contains("<BaseUnit mol=\"1\" cd=\"-1\" factor=\"0.001\"/>"));
    assert!(xml.contains("<Unit name=\"1\">\n      <BaseUnit/>\n    </Unit>"));
    assert!(xml.contains("<Unit name=\"bit\"/>"));
    assert!(xml.contains("<DisplayUnit name=\"degF\" factor=\"1.8\" offset=\"32\"/>"));
    // Dependencies: absent, empty, listed.
    assert!(xml.contains("<Unknown index=\"13\"/>"));
    assert!(xml.contains("<Unknown index=\"16\" dependencies=\"\" dependenciesKind=\"\"/>"));
    assert!(xml.contains(
        "<Unknown index=\"18\" dependencies=\"2 3\" dependenciesKind=\"discrete discrete\"/>"
    ));
    // Never a non-finite number.
    for bad in ["NaN", "inf", "INF"] {
        assert!(!xml.contains(&format!("\"{bad}")), "{bad}");
    }
}

/// Each needle must occur, and after the previous one.
fn assert_in_order(haystack: &str, needles: &[&str]) {
    let mut from = 0;
    for needle in needles {
        match haystack[from..].find(needle) {
            Some(position) => from += position + needle.len(),
            None => panic!("{needle:?} missing or out of order in:\n{haystack}"),
        }
    }
}

#[test]
fn a_minimal_model_description_keeps_the_required_elements() {
    let minimal = ModelDescription {
        fmi_version: "2.0".to_owned(),
        model_name: "M".to_owned(),
        guid: "g".to_owned(),
        ..ModelDescription::default()
    };
    let xml = minimal.to_xml();
    assert_eq!(
        xml,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"M\"\n  guid=\"g\">\n  <ModelVariables/>\n  <ModelStructure/>\n</fmiModelDescription>\n"
    );
    assert_eq!(ModelDescription::from_xml(&xml).unwrap(), minimal);
}

#[test]
fn fmi_version_is_always_written_as_2_0() {
    let mut md = rich_example();
    md.fmi_version = String::new();
    let read = ModelDescription::from_xml(&md.to_xml()).unwrap();
    assert_eq!(read.fmi_version, "2.0");
}

#[test]
fn non_finite_numbers_are_left_out_and_reported() {
    let mut md = rich_example();
    let VariableKind::Real { max, start, .. } = &mut md.model_variables[1].kind else {
        panic!()
    };
    *max = Some(f64::INFINITY);
    *start = Some(f64::NAN);
    let xml = md.to_xml();
    assert!(xml.contains("<Real unit=\"V\" min=\"-1\"/>"), "{xml}");
    let read = ModelDescription::from_xml(&xml).unwrap();
    let VariableKind::Real { max, start, .. } = &read.model_variables[1].kind else {
        panic!()
    };
    assert_eq!((*max, *start), (None, None));
    let problems = md.check();
    assert!(
        problems
            .iter()
            .filter(|problem| problem.rule == Rule::NonFiniteNumber)
            .count()
            == 2,
        "{}",
        listing(&problems)
    );
}

#[test]
fn the_written_rich_example_validates_against_the_fmi2_xsd() {
    let xml = rich_example().to_xml();
    match validate_with_xsd(&xml, "rich_example") {
        None => {}
        Some(Ok(())) => println!("rich example validates against fmi2ModelDescription.xsd"),
        Some(Err(output)) => panic!("XSD validation failed:\n{output}\n{xml}"),
    }
}
