//! Hostile documents: deep nesting, huge elements, huge variable lists. Each must give a clear
//! error or a correct result, never a crash, and in time linear in its length.
//!
//! Speed is not asserted as wall-clock. The large cases are sized so that a quadratic reader or
//! checker would not finish in any reasonable test time (the reader before these tests took 5 s
//! for 50,000 attributes on one element, growing with the square; the checker took 6 s for
//! 30,000 variables naming one of 30,000 types), while the linear code takes well under a second
//! each: a regression shows up as a suite that hangs, not as a flaky timing assertion.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::fmt::Write as _;
use std::thread;

use model_description::*;

const HEAD: &str = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n  <CoSimulation modelIdentifier=\"m\"/>\n";

/// Runs `read` on a thread with a 256 KiB stack: a reader that recursed once per nesting level
/// would overflow it (and abort the test binary) long before a million levels.
fn on_small_stack<T: Send + 'static>(read: impl FnOnce() -> T + Send + 'static) -> T {
    thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(read)
        .unwrap()
        .join()
        .unwrap()
}

/// `depth` elements `<a>` nested inside `<ModelVariables>` (which starts on line 4; the `<a>`s
/// start on line 5).
fn nested(depth: usize) -> String {
    let mut xml = String::with_capacity(HEAD.len() + 7 * depth + 100);
    xml.push_str(HEAD);
    xml.push_str("  <ModelVariables>\n");
    xml.push_str(&"<a>".repeat(depth));
    xml.push_str(&"</a>".repeat(depth));
    xml.push_str("\n    <ScalarVariable name=\"x\" valueReference=\"0\"><Real/></ScalarVariable>\n  </ModelVariables>\n</fmiModelDescription>\n");
    xml
}

#[test]
fn a_million_nested_elements_are_a_clear_error_not_a_stack_overflow() {
    let xml = nested(1_000_000);
    let error = on_small_stack(move || ModelDescription::from_xml(&xml).unwrap_err());
    assert_eq!(
        error.kind(),
        &ReadErrorKind::TooDeep {
            limit: MAX_NESTING_DEPTH
        }
    );
    assert_eq!(error.line(), Some(5));
    assert_eq!(
        error.to_string(),
        "modelDescription.xml line 5: elements nested deeper than 256 levels (a model description needs fewer than 20)"
    );
}

#[test]
fn nesting_is_refused_exactly_beyond_the_limit() {
    // The root and <ModelVariables> are two levels: the <a>s may take the rest.
    let deepest = MAX_NESTING_DEPTH - 2;
    let xml = nested(deepest);
    let md = on_small_stack(move || ModelDescription::from_xml(&xml).unwrap());
    assert_eq!(md.model_variables.len(), 1);
    assert!(md.check().is_empty(), "{:?}", md.check());

    let error = ModelDescription::from_xml(&nested(deepest + 1)).unwrap_err();
    assert!(
        matches!(error.kind(), ReadErrorKind::TooDeep { .. }),
        "{error}"
    );
    // An empty element counts as a level too.
    let xml = nested(deepest).replacen("<a></a>", "<a><b/></a>", 1);
    let error = ModelDescription::from_xml(&xml).unwrap_err();
    assert!(
        matches!(error.kind(), ReadErrorKind::TooDeep { .. }),
        "{error}"
    );
}

#[test]
fn a_document_longer_than_the_limit_is_refused_before_parsing() {
    let mut xml = nested(1);
    xml.push_str(&" ".repeat(MAX_DOCUMENT_BYTES + 1 - xml.len()));
    let error = ModelDescription::from_xml(&xml).unwrap_err();
    assert_eq!(
        error.kind(),
        &ReadErrorKind::TooLarge {
            size: MAX_DOCUMENT_BYTES + 1,
            limit: MAX_DOCUMENT_BYTES
        }
    );
    assert_eq!(error.line(), None);
    assert!(
        error.to_string().contains("536870913 bytes long"),
        "{error}"
    );
    // One byte less is read.
    xml.pop();
    assert!(ModelDescription::from_xml(&xml).is_ok());
}

/// A variable with `count` extra attributes `a0="0" a1="1" ...` before `tail`.
fn many_attributes(element: &str, count: usize, tail: &str) -> String {
    let mut tag = String::with_capacity(16 * count);
    for i in 0..count {
        write!(tag, " a{i}=\"{i}\"").unwrap();
    }
    let variable = match element {
        "ScalarVariable" => {
            format!(
                "<ScalarVariable name=\"x\" valueReference=\"0\"{tag}{tail}><Real/></ScalarVariable>"
            )
        }
        // A vendor element that the reader skips, inside the variable.
        _ => format!(
            "<ScalarVariable name=\"x\" valueReference=\"0\"><Real/><{element}{tag}{tail}/></ScalarVariable>"
        ),
    };
    format!(
        "{HEAD}  <ModelVariables>\n    {variable}\n  </ModelVariables>\n</fmiModelDescription>\n"
    )
}

#[test]
fn two_hundred_thousand_attributes_on_one_element_are_read_in_linear_time() {
    // Unknown attributes are ignored (the reader is lenient), on kept and skipped elements.
    for element in ["ScalarVariable", "VendorAnnotation"] {
        let md = ModelDescription::from_xml(&many_attributes(element, 200_000, "")).unwrap();
        assert_eq!(md.model_variables.len(), 1, "{element}");
        assert_eq!(md.model_variables[0].name, "x");
    }
    // A duplicate after all of them is still found, with quick-xml's message: the positions are
    // those of the two names inside the tag.
    let xml = many_attributes("ScalarVariable", 200_000, " a7=\"again\"");
    let error = ModelDescription::from_xml(&xml).unwrap_err();
    let tag_start = xml.find("<ScalarVariable").unwrap() + 1;
    let second = xml.find(" a7=\"again\"").unwrap() + 1 - tag_start;
    let first = xml.find(" a7=\"7\"").unwrap() + 1 - tag_start;
    assert_eq!(
        error.to_string(),
        format!(
            "modelDescription.xml line 5: not well-formed XML: <ScalarVariable>: position {second}: duplicated attribute, previous declaration at position {first}"
        )
    );
}

#[test]
fn duplicate_attributes_are_found_among_few_and_among_many() {
    for count in [0, 1, 15, 16, 17, 40] {
        let xml = many_attributes("ScalarVariable", count, " name=\"y\"");
        let error = ModelDescription::from_xml(&xml).unwrap_err();
        assert!(
            error.to_string().contains("duplicated attribute"),
            "{count}: {error}"
        );
        let xml = many_attributes("VendorAnnotation", count, " a0=\"y\"");
        let result = ModelDescription::from_xml(&xml);
        if count == 0 {
            assert!(result.is_ok(), "{result:?}");
        } else {
            let error = result.unwrap_err();
            assert!(
                error.to_string().contains("duplicated attribute"),
                "{count}: {error}"
            );
        }
    }
}

/// `count` outputs, each with a unit, display unit and declared type, listed in `<Outputs>` and
/// `<InitialUnknowns>`: a valid description when `name_of` gives distinct names.
fn many_variables(count: usize, name_of: impl Fn(usize) -> String) -> String {
    let mut xml = String::with_capacity(250 * count);
    xml.push_str(HEAD);
    xml.push_str("  <UnitDefinitions><Unit name=\"m\"><DisplayUnit name=\"mm\" factor=\"1000\"/></Unit></UnitDefinitions>\n");
    xml.push_str("  <TypeDefinitions><SimpleType name=\"Length\"><Real unit=\"m\"/></SimpleType></TypeDefinitions>\n");
    xml.push_str("  <ModelVariables>\n");
    for i in 0..count {
        writeln!(
            xml,
            "    <ScalarVariable name=\"{}\" valueReference=\"{i}\" causality=\"output\"><Real declaredType=\"Length\" unit=\"m\" displayUnit=\"mm\"/></ScalarVariable>",
            name_of(i)
        )
        .unwrap();
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for index in 1..=count {
        writeln!(xml, "      <Unknown index=\"{index}\" dependencies=\"\"/>").unwrap();
    }
    xml.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for index in 1..=count {
        writeln!(xml, "      <Unknown index=\"{index}\" dependencies=\"\"/>").unwrap();
    }
    xml.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    xml
}

#[test]
fn two_hundred_thousand_variables_are_read_and_checked_in_linear_time() {
    let count = 200_000;
    let md = ModelDescription::from_xml(&many_variables(count, |i| format!("x{i}"))).unwrap();
    assert_eq!(md.model_variables.len(), count);
    assert_eq!(md.model_structure.outputs.len(), count);
    let last = md.model_variables.last().unwrap();
    assert_eq!(
        (last.name.as_str(), last.value_reference),
        ("x199999", 199_999)
    );
    assert!(md.check().is_empty(), "{:?}", &md.check()[..3]);
}

#[test]
fn problems_in_a_huge_description_are_all_reported() {
    // Every variable: an undefined declared type and display unit, and every second one has the
    // name of the one before. Each problem is reported once per variable.
    let count = 100_000;
    let xml = many_variables(count, |i| format!("x{}", i / 2))
        .replace("declaredType=\"Length\"", "declaredType=\"Width\"")
        .replace("displayUnit=\"mm\"", "displayUnit=\"km\"");
    let md = ModelDescription::from_xml(&xml).unwrap();
    let problems = md.check();
    let count_of = |rule: Rule| problems.iter().filter(|p| p.rule == rule).count();
    assert_eq!(count_of(Rule::DeclaredType), count);
    assert_eq!(count_of(Rule::UndefinedDisplayUnit), count);
    assert_eq!(count_of(Rule::DuplicateVariableName), count / 2);
    let second = problems
        .iter()
        .find(|p| p.rule == Rule::DuplicateVariableName)
        .unwrap();
    assert_eq!(
        second.to_string(),
        "ScalarVariable \"x0\" (index 2): the name is already used by the variable with index 1"
    );
}

#[test]
fn many_types_units_and_items_are_looked_up_in_linear_time() {
    // 30,000 types, units, display units and enumeration items; 30,000 variables each naming
    // the last of them (a linear search per variable would be 30,000 x 30,000 comparisons).
    let count = 30_000;
    let mut xml = String::from(HEAD);
    xml.push_str("  <UnitDefinitions>\n");
    for i in 0..count {
        writeln!(xml, "    <Unit name=\"u{i}\"/>").unwrap();
    }
    xml.push_str("    <Unit name=\"last\">\n");
    for i in 0..count {
        writeln!(xml, "      <DisplayUnit name=\"d{i}\"/>").unwrap();
    }
    xml.push_str("    </Unit>\n  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for i in 0..count {
        writeln!(
            xml,
            "    <SimpleType name=\"T{i}\"><Real unit=\"last\"/></SimpleType>"
        )
        .unwrap();
    }
    xml.push_str("    <SimpleType name=\"E\"><Enumeration>\n");
    for i in 0..count {
        writeln!(xml, "      <Item name=\"i{i}\" value=\"{i}\"/>").unwrap();
    }
    xml.push_str("    </Enumeration></SimpleType>\n  </TypeDefinitions>\n  <ModelVariables>\n");
    let last = count - 1;
    for i in 0..count {
        writeln!(
            xml,
            "    <ScalarVariable name=\"r{i}\" valueReference=\"{i}\"><Real declaredType=\"T{last}\" unit=\"last\" displayUnit=\"d{last}\"/></ScalarVariable>\n    <ScalarVariable name=\"e{i}\" valueReference=\"{i}\" variability=\"discrete\" initial=\"exact\"><Enumeration declaredType=\"E\" start=\"{last}\"/></ScalarVariable>"
        )
        .unwrap();
    }
    xml.push_str("  </ModelVariables>\n</fmiModelDescription>\n");
    let md = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.model_variables.len(), 2 * count);
    assert!(md.check().is_empty(), "{:?}", &md.check()[..3]);
}
