//! Unit checks of the resolver (issue 11 item 12): a connection whose two ends declare different
//! units is refused, so is a connector whose `unit` differs from its FMU variable's; a unit
//! defined neither in the model description's UnitDefinitions nor in the SSD's Units is a
//! warning. Each error names the file, the line and both units.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod system_support;

use std::path::Path;

use model_description::{ModelDescription, Unit, VariableKind};
use ssp_system::{ResolvedSystem, SystemError, SystemErrorKind, parse_ssd, resolve};
use system_support::{VarExt, line_of, model, var};

/// Gives the Real variable `name` of `md` the unit `unit`, and defines the unit when `define`.
fn with_unit(mut md: ModelDescription, name: &str, unit: &str, define: bool) -> ModelDescription {
    let variable = md
        .model_variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap();
    let VariableKind::Real { unit: slot, .. } = &mut variable.kind else {
        panic!("{name} is not Real");
    };
    *slot = Some(unit.to_string());
    if define && md.unit(unit).is_none() {
        md.unit_definitions.push(Unit {
            name: unit.to_string(),
            base_unit: None,
            display_units: Vec::new(),
        });
    }
    md
}

/// A sensor with output `angle` and an actuator with input `u`, each without a unit.
fn sensor() -> ModelDescription {
    model("Sensor", vec![var("angle", 1).output().real(0.0)], &[])
}

fn actuator() -> ModelDescription {
    model("Actuator", vec![var("u", 1).input().real(0.0)], &[])
}

/// sensor.angle -> actuator.u; `angle_type` and `u_type` are the type elements of the two
/// component connectors; `extra` goes into the SystemStructureDescription (e.g. `<ssd:Units>`).
fn system(angle_type: &str, u_type: &str, extra: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="units">
  <ssd:System name="units">
    <ssd:Connectors>
      <ssd:Connector name="reference" kind="input"><ssc:Real unit="rad"/></ssd:Connector>
    </ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="sensor" source="Sensor.fmu">
        <ssd:Connectors>
          <ssd:Connector name="angle" kind="output">{angle_type}</ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="actuator" source="Actuator.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input">{u_type}</ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="sensor" startConnector="angle" endElement="actuator" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  {extra}
</ssd:SystemStructureDescription>
"#
    )
}

fn resolve_text(
    text: &str,
    sensor: &ModelDescription,
    actuator: &ModelDescription,
) -> Result<ResolvedSystem, SystemError> {
    let description = parse_ssd(text, Path::new("units.ssd"), Path::new(".")).unwrap();
    resolve(&description, &[sensor, actuator])
}

fn unit_mismatch(error: &SystemError) -> (&str, &str, &str, &str) {
    match error.kind() {
        SystemErrorKind::UnitMismatch {
            from,
            from_unit,
            to,
            to_unit,
        } => (
            from.as_str(),
            from_unit.as_str(),
            to.as_str(),
            to_unit.as_str(),
        ),
        other => panic!("expected a unit mismatch, got {other:?} ({error})"),
    }
}

#[test]
fn a_connection_between_different_units_is_refused_with_file_line_and_both_units() {
    let text = system("<ssc:Real/>", "<ssc:Real/>", "");
    let error = resolve_text(
        &text,
        &with_unit(sensor(), "angle", "rad", true),
        &with_unit(actuator(), "u", "MU", true),
    )
    .unwrap_err();
    assert_eq!(
        unit_mismatch(&error),
        ("sensor.angle", "rad", "actuator.u", "MU")
    );
    assert_eq!(
        error.location().line,
        Some(line_of(&text, "<ssd:Connection "))
    );
    let message = error.to_string();
    for word in [
        "units.ssd",
        "\"rad\"",
        "\"MU\"",
        "sensor.angle",
        "actuator.u",
    ] {
        assert!(message.contains(word), "{word} missing from: {message}");
    }
}

#[test]
fn the_same_unit_on_both_ends_resolves_without_warnings() {
    let text = system("<ssc:Real/>", "<ssc:Real/>", "");
    let resolved = resolve_text(
        &text,
        &with_unit(sensor(), "angle", "rad", true),
        &with_unit(actuator(), "u", "rad", true),
    )
    .unwrap();
    assert_eq!(resolved.connections.len(), 1);
    assert!(
        resolved
            .warnings
            .iter()
            .all(|w| !w.message.contains("unit")),
        "{:?}",
        resolved.warnings
    );
}

#[test]
fn a_unit_on_one_end_only_is_not_a_mismatch() {
    let text = system("<ssc:Real/>", "<ssc:Real/>", "");
    let resolved = resolve_text(
        &text,
        &with_unit(sensor(), "angle", "rad", true),
        &actuator(),
    );
    assert!(resolved.is_ok(), "{:?}", resolved.err());
}

#[test]
fn a_connector_unit_that_differs_from_its_fmu_variable_is_refused() {
    // The connector says rad, the FMU's input is in MU.
    let text = system("<ssc:Real/>", r#"<ssc:Real unit="rad"/>"#, "");
    let error =
        resolve_text(&text, &sensor(), &with_unit(actuator(), "u", "MU", true)).unwrap_err();
    assert_eq!(
        unit_mismatch(&error),
        ("connector actuator.u", "rad", "FMU variable u", "MU")
    );
    assert_eq!(
        error.location().line,
        Some(line_of(&text, r#"<ssd:Connector name="u""#))
    );
    assert!(error.to_string().contains("units.ssd:"), "{error}");
}

#[test]
fn a_connector_unit_equal_to_its_fmu_variable_is_accepted() {
    let text = system(r#"<ssc:Real unit="rad"/>"#, r#"<ssc:Real unit="rad"/>"#, "");
    let resolved = resolve_text(
        &text,
        &with_unit(sensor(), "angle", "rad", true),
        &with_unit(actuator(), "u", "rad", true),
    );
    assert!(resolved.is_ok(), "{:?}", resolved.err());
}

#[test]
fn a_unit_defined_nowhere_is_a_warning() {
    let text = system("<ssc:Real/>", "<ssc:Real/>", "");
    let resolved = resolve_text(
        &text,
        &with_unit(sensor(), "angle", "furlong/fortnight", false),
        &with_unit(actuator(), "u", "furlong/fortnight", false),
    )
    .unwrap();
    let warnings: Vec<String> = resolved
        .warnings
        .iter()
        .map(ToString::to_string)
        .filter(|w| w.contains("furlong/fortnight"))
        .collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("sensor.angle") && warnings[0].contains("UnitDefinitions"));
    assert!(warnings[1].contains("actuator.u"));
    assert!(warnings[0].starts_with("units.ssd:"), "{}", warnings[0]);
}

#[test]
fn a_unit_defined_in_the_ssd_units_is_not_a_warning() {
    let text = system(
        "<ssc:Real/>",
        "<ssc:Real/>",
        r#"<ssd:Units><ssc:Unit name="furlong/fortnight"><ssc:BaseUnit m="1" s="-1" factor="1.663e-4"/></ssc:Unit></ssd:Units>"#,
    );
    let resolved = resolve_text(
        &text,
        &with_unit(sensor(), "angle", "furlong/fortnight", false),
        &with_unit(actuator(), "u", "furlong/fortnight", false),
    )
    .unwrap();
    assert!(
        resolved
            .warnings
            .iter()
            .all(|w| !w.message.contains("furlong")),
        "{:?}",
        resolved.warnings
    );
}

#[test]
fn a_system_connector_unit_is_checked_against_what_it_feeds() {
    // The system input `reference` is in rad (its type element); wired to the actuator's MU input.
    let text = system("<ssc:Real/>", "<ssc:Real/>", "").replace(
        r#"<ssd:Connection startElement="sensor" startConnector="angle" endElement="actuator" endConnector="u"/>"#,
        r#"<ssd:Connection startConnector="reference" endElement="actuator" endConnector="u"/>"#,
    );
    let error =
        resolve_text(&text, &sensor(), &with_unit(actuator(), "u", "MU", true)).unwrap_err();
    assert_eq!(
        unit_mismatch(&error),
        ("reference", "rad", "actuator.u", "MU")
    );
}
