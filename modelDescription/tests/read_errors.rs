//! Malformed input: each gives a `ReadError` whose message says what and where.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::string_slice)] // tests: a panic is a failed test, slices index known ASCII

use model_description::*;

fn error_of(xml: &str) -> ReadError {
    match ModelDescription::from_xml(xml) {
        Ok(md) => panic!("accepted: {md:?}"),
        Err(error) => error,
    }
}

/// A valid document with `variable` as its only ScalarVariable (on line 4 and following).
fn with_variable(variable: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n  <ModelVariables>\n{variable}\n  </ModelVariables>\n  <ModelStructure/>\n</fmiModelDescription>\n"
    )
}

#[test]
fn the_example_message_of_the_brief() {
    let xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"m\"\n  guid=\"g\">\n  <CoSimulation modelIdentifier=\"m\"/>\n  <ModelVariables>\n    <ScalarVariable name=\"y\" valueReference=\"0\">\n      <Real/>\n    </ScalarVariable>\n    <ScalarVariable name=\"x\"\n      valueReference=\"abc\">\n      <Real/>\n    </ScalarVariable>\n  </ModelVariables>\n</fmiModelDescription>\n";
    let error = error_of(xml);
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 12: <ScalarVariable name=\"x\">: attribute valueReference=\"abc\" is not an unsigned integer"
    );
    assert_eq!(error.line(), Some(12));
    assert_eq!(error.element(), Some("<ScalarVariable name=\"x\">"));
    assert_eq!(
        error.kind(),
        &ReadErrorKind::InvalidAttribute {
            attribute: "valueReference",
            value: "abc".to_owned(),
            expected: "an unsigned integer"
        }
    );
    // It is a std::error::Error.
    let boxed: Box<dyn std::error::Error> = Box::new(error);
    assert!(boxed.to_string().contains("valueReference"));
}

#[test]
fn empty_input_is_not_xml() {
    for text in ["", "   \n  "] {
        let error = error_of(text);
        assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
        assert!(error.to_string().contains("no root element"), "{error}");
    }
}

#[test]
fn plain_text_is_not_xml() {
    let error = error_of("this is not XML at all");
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 1: not well-formed XML: text outside the root element"
    );
}

#[test]
fn json_is_not_xml() {
    let error = error_of("{\n  \"fmiVersion\": \"2.0\"\n}\n");
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
}

#[test]
fn a_truncated_document_says_which_element_is_left_open() {
    let full = with_variable(
        "    <ScalarVariable name=\"x\" valueReference=\"0\">\n      <Real/>\n    </ScalarVariable>",
    );
    // Cut after the variable: <ModelVariables> (line 3) and the root (line 2) stay open.
    let cut = &full[..full.find("  </ModelVariables>").unwrap()];
    let error = error_of(cut);
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
    assert!(
        error
            .to_string()
            .contains("the document ends before <ModelVariables> (opened on line 3) is closed"),
        "{error}"
    );
    assert_eq!(error.line(), Some(7));

    // Cut in the middle of a tag.
    let cut = &full[..full.find("valueReference").unwrap() + 5];
    let error = error_of(cut);
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
    assert_eq!(error.line(), Some(4), "{error}");
}

#[test]
fn mismatched_end_tags_are_not_xml() {
    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n  <ModelVariables>\n  </ModelVariable>\n</fmiModelDescription>";
    let error = error_of(xml);
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
    assert_eq!(error.line(), Some(3), "{error}");
    assert!(error.to_string().contains("ModelVariable"), "{error}");
}

#[test]
fn duplicate_attributes_and_unknown_entities_are_not_xml() {
    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"x\" name=\"y\" valueReference=\"0\"><Real/></ScalarVariable>",
    ));
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
    assert_eq!(error.line(), Some(4), "{error}");

    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"x&nbsp;\" valueReference=\"0\"><Real/></ScalarVariable>",
    ));
    assert!(matches!(error.kind(), ReadErrorKind::NotXml(_)), "{error}");
    assert!(error.to_string().contains("nbsp"), "{error}");
}

#[test]
fn two_roots_are_not_xml() {
    let error = error_of(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables/></fmiModelDescription>\n<fmiModelDescription/>",
    );
    assert!(
        error.to_string().contains("a second root element"),
        "{error}"
    );
    assert_eq!(error.line(), Some(2));
}

#[test]
fn a_wrong_root_element_is_named() {
    let error = error_of("<?xml version=\"1.0\"?>\n<html><body/></html>");
    assert_eq!(
        error.kind(),
        &ReadErrorKind::WrongRoot {
            found: "html".to_owned()
        }
    );
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 2: the root element is <html>, expected <fmiModelDescription> (is this a modelDescription.xml?)"
    );
    // An SSP system description is not a model description either.
    let error = error_of(
        "<ssd:SystemStructureDescription xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" name=\"s\"/>",
    );
    assert_eq!(
        error.kind(),
        &ReadErrorKind::WrongRoot {
            found: "ssd:SystemStructureDescription".to_owned()
        }
    );
}

#[test]
fn other_fmi_versions_are_refused() {
    for version in ["1.0", "3.0", "2.0.4", ""] {
        let xml = format!(
            "<fmiModelDescription\n  fmiVersion=\"{version}\" modelName=\"m\" guid=\"g\"><ModelVariables/></fmiModelDescription>"
        );
        let error = error_of(&xml);
        assert_eq!(
            error.kind(),
            &ReadErrorKind::UnsupportedFmiVersion {
                found: version.to_owned()
            },
            "{error}"
        );
        assert_eq!(error.line(), Some(2));
        assert!(error.to_string().contains("only FMI 2.0"), "{error}");
    }
}

#[test]
fn missing_required_attributes_are_named() {
    let cases = [
        (
            "<fmiModelDescription modelName=\"m\" guid=\"g\"><ModelVariables/></fmiModelDescription>",
            "fmiVersion",
        ),
        (
            "<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\"><ModelVariables/></fmiModelDescription>",
            "modelName",
        ),
        (
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\"><ModelVariables/></fmiModelDescription>",
            "guid",
        ),
    ];
    for (xml, attribute) in cases {
        let error = error_of(xml);
        assert_eq!(
            error.kind(),
            &ReadErrorKind::MissingAttribute { attribute },
            "{error}"
        );
        assert_eq!(
            error.to_string(),
            format!(
                "modelDescription.xml line 1: <fmiModelDescription>: the required attribute {attribute} is missing"
            )
        );
    }

    let error = error_of(&with_variable(
        "    <ScalarVariable valueReference=\"0\"><Real/></ScalarVariable>",
    ));
    assert_eq!(
        error.kind(),
        &ReadErrorKind::MissingAttribute { attribute: "name" }
    );
    assert_eq!(error.line(), Some(4));

    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"x\"><Real/></ScalarVariable>",
    ));
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 4: <ScalarVariable name=\"x\">: the required attribute valueReference is missing"
    );

    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"e\" valueReference=\"0\" variability=\"discrete\">\n      <Enumeration start=\"1\"/>\n    </ScalarVariable>",
    ));
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 5: <ScalarVariable name=\"e\"><Enumeration>: the required attribute declaredType is missing"
    );

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<CoSimulation/>\n<ModelVariables/></fmiModelDescription>";
    assert_eq!(
        error_of(xml).kind(),
        &ReadErrorKind::MissingAttribute {
            attribute: "modelIdentifier"
        }
    );

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables/>\n<ModelStructure><Outputs>\n<Unknown dependencies=\"1\"/></Outputs></ModelStructure></fmiModelDescription>";
    let error = error_of(xml);
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 3: <Outputs><Unknown>: the required attribute index is missing"
    );
}

#[test]
fn bad_numbers_name_the_attribute_the_value_and_the_variable() {
    let cases = [
        (
            "<Real start=\"1.0.0\"/>",
            "<Real>: attribute start=\"1.0.0\" is not a number",
        ),
        (
            "<Real start=\"\"/>",
            "<Real>: attribute start=\"\" is not a number",
        ),
        (
            "<Real start=\"1,5\"/>",
            "<Real>: attribute start=\"1,5\" is not a number",
        ),
        (
            "<Integer start=\"2.5\"/>",
            "<Integer>: attribute start=\"2.5\" is not a 32-bit integer",
        ),
        (
            "<Integer max=\"2147483648\"/>",
            "<Integer>: attribute max=\"2147483648\" is not a 32-bit integer",
        ),
        (
            "<Boolean start=\"yes\"/>",
            "<Boolean>: attribute start=\"yes\" is not a boolean (true, false, 1 or 0)",
        ),
        (
            "<Real derivative=\"-1\"/>",
            "<Real>: attribute derivative=\"-1\" is not an unsigned integer",
        ),
    ];
    for (type_element, message) in cases {
        let xml = with_variable(&format!(
            "    <ScalarVariable name=\"v\" valueReference=\"3\">\n      {type_element}\n    </ScalarVariable>"
        ));
        let error = error_of(&xml);
        assert_eq!(
            error.to_string(),
            format!("modelDescription.xml line 5: <ScalarVariable name=\"v\">{message}")
        );
    }

    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"v\" valueReference=\"4294967296\"><Real/></ScalarVariable>",
    ));
    assert!(
        error
            .to_string()
            .contains("valueReference=\"4294967296\" is not an unsigned integer"),
        "{error}"
    );
    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"v\" valueReference=\"-1\"><Real/></ScalarVariable>",
    ));
    assert!(
        error
            .to_string()
            .contains("valueReference=\"-1\" is not an unsigned integer"),
        "{error}"
    );
}

#[test]
fn bad_enumerated_attributes_list_the_allowed_values() {
    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"v\" valueReference=\"0\" causality=\"inputs\"><Real/></ScalarVariable>",
    ));
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 4: <ScalarVariable name=\"v\">: attribute causality=\"inputs\" is not a causality (parameter, calculatedParameter, input, output, local or independent)"
    );
    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"v\" valueReference=\"0\" variability=\"Continuous\"><Real/></ScalarVariable>",
    ));
    assert!(error.to_string().contains("variability=\"Continuous\" is not a variability (constant, fixed, tunable, discrete or continuous)"), "{error}");
    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"v\" valueReference=\"0\" initial=\"guess\"><Real/></ScalarVariable>",
    ));
    assert!(
        error
            .to_string()
            .contains("initial=\"guess\" is not an initial (exact, approx or calculated)"),
        "{error}"
    );
}

#[test]
fn bad_values_elsewhere_are_located_too() {
    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\" numberOfEventIndicators=\"many\"><ModelVariables/></fmiModelDescription>";
    assert!(error_of(xml).to_string().contains("<fmiModelDescription>: attribute numberOfEventIndicators=\"many\" is not an unsigned integer"));

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<CoSimulation modelIdentifier=\"m\"\n  canGetAndSetFMUstate=\"yes\"/><ModelVariables/></fmiModelDescription>";
    let error = error_of(xml);
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 3: <CoSimulation>: attribute canGetAndSetFMUstate=\"yes\" is not a boolean (true, false, 1 or 0)"
    );

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<UnitDefinitions><Unit name=\"rad\">\n<BaseUnit rad=\"one\"/></Unit></UnitDefinitions><ModelVariables/></fmiModelDescription>";
    assert_eq!(
        error_of(xml).to_string(),
        "modelDescription.xml line 3: <Unit name=\"rad\"><BaseUnit>: attribute rad=\"one\" is not a 32-bit integer"
    );

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<TypeDefinitions><SimpleType name=\"E\"><Enumeration>\n<Item name=\"a\" value=\"first\"/></Enumeration></SimpleType></TypeDefinitions><ModelVariables/></fmiModelDescription>";
    assert_eq!(
        error_of(xml).to_string(),
        "modelDescription.xml line 3: <SimpleType name=\"E\"><Enumeration><Item name=\"a\">: attribute value=\"first\" is not a 32-bit integer"
    );

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<DefaultExperiment stopTime=\"ten\"/><ModelVariables/></fmiModelDescription>";
    assert_eq!(
        error_of(xml).to_string(),
        "modelDescription.xml line 2: <DefaultExperiment>: attribute stopTime=\"ten\" is not a number"
    );

    let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables/>\n<ModelStructure><InitialUnknowns><Unknown index=\"1\" dependencies=\"1 two\"/></InitialUnknowns></ModelStructure></fmiModelDescription>";
    assert_eq!(
        error_of(xml).to_string(),
        "modelDescription.xml line 2: <InitialUnknowns><Unknown index=\"1\">: attribute dependencies=\"1 two\" is not a space-separated list of unsigned integers"
    );
}

#[test]
fn missing_elements_are_named() {
    let error = error_of(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n  <ModelStructure/>\n</fmiModelDescription>",
    );
    assert_eq!(
        error.kind(),
        &ReadErrorKind::MissingElement {
            expected: "<ModelVariables>"
        }
    );
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 1: <fmiModelDescription>: the required element <ModelVariables> is missing"
    );

    let error = error_of(&with_variable(
        "    <ScalarVariable name=\"v\" valueReference=\"0\">\n      <Annotations/>\n    </ScalarVariable>",
    ));
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 4: <ScalarVariable name=\"v\">: the required element type element (<Real>, <Integer>, <Boolean>, <String> or <Enumeration>) is missing"
    );
}

#[test]
fn attribute_lines_are_exact_in_multi_line_tags() {
    let xml = "<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"m\"\n  guid=\"g\"\n  numberOfEventIndicators=\"x\">\n<ModelVariables/></fmiModelDescription>";
    assert_eq!(error_of(xml).line(), Some(5));
    let xml = "<fmiModelDescription\n  fmiVersion=\"3.0\"\n  modelName=\"m\"\n  guid=\"g\"><ModelVariables/></fmiModelDescription>";
    assert_eq!(error_of(xml).line(), Some(2));
}
