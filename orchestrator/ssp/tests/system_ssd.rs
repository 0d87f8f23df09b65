//! The SSP reader and resolver: the bundled CE150 system, malformed systems (each error with its
//! line), parameter sets, `.ssp` archives and locating FMUs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::panic_in_result_fn)] // tests: a panic is a failed test, slices index known ASCII

mod system_support;

use std::io::Write;
use std::path::{Path, PathBuf};

use model_description::{BaseType, ModelDescription};
use ssp_system::{
    FmuLocator, ParameterValue, ResolvedSystem, Source, SystemError, SystemErrorKind, Value,
    load_system, parse_ssd, parse_ssv, read_ssd, resolve,
};
use system_support::{VarExt, ce150, fisc, line_of, model, temp_dir, var};

fn bundled_ssd() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../systems/ce150-fisc.ssd")
}

fn resolve_ce150(ssd_path: &Path) -> Result<ResolvedSystem, SystemError> {
    let description = read_ssd(ssd_path)?;
    let (plant, controller) = (ce150(), fisc());
    let models: Vec<&ModelDescription> = description
        .components
        .iter()
        .map(|c| match c.name.as_str() {
            "plant" => &plant,
            "controller" => &controller,
            other => panic!("unexpected component {other}"),
        })
        .collect();
    resolve(&description, &models)
}

#[test]
fn bundled_ce150_system_parses_and_resolves() {
    let description = read_ssd(&bundled_ssd()).unwrap();
    assert_eq!(description.system_name, "ce150_fisc");
    let names: Vec<&str> = description
        .components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["plant", "controller"]);
    assert_eq!(
        description.components[0].source.as_deref(),
        Some("resources/CE150.fmu")
    );
    assert_eq!(
        description.components[1].source.as_deref(),
        Some("resources/FISC.fmu")
    );
    // 9 states + 2 actuators, all between the two components (ecos loads nothing else); the
    // references and disturbances are open inputs, fed by name.
    assert_eq!(description.connections.len(), 11);
    assert!(description.connectors.is_empty());
    assert!(
        description
            .connections
            .iter()
            .all(|c| c.start.element.is_some() && c.end.element.is_some())
    );
    let experiment = description.default_experiment.clone().unwrap();
    assert_eq!(experiment.start_time, Some(0.0));
    assert_eq!(experiment.stop_time, Some(50.0));
    assert_eq!(experiment.step_size, Some(0.001));

    let system = resolve_ce150(&bundled_ssd()).unwrap();
    let open: Vec<&str> = system
        .warnings
        .iter()
        .map(|w| w.unconnected_input.as_deref().unwrap_or(&w.message))
        .collect();
    assert_eq!(
        open,
        [
            "plant.d_psi",
            "plant.d_phi",
            "controller.psi_ref",
            "controller.dpsi_ref",
            "controller.ddpsi_ref",
            "controller.phi_ref",
            "controller.dphi_ref",
            "controller.ddphi_ref"
        ]
    );
    // The plant has no feedthrough, so it is evaluated first (docs/model.md section 6).
    assert_eq!(system.order, vec![0, 1]);
    assert!(!system.components[0].has_feedthrough());
    assert!(system.components[1].has_feedthrough());

    // controller.x[3] <- plant.x[3], resolved to value references.
    let controller = system.component_index("controller").unwrap();
    let x3 = system.components[controller].input_index("x[3]").unwrap();
    let connection = system.connection_into(controller, x3).unwrap();
    assert_eq!(system.components[controller].inputs[x3].value_reference, 3);
    let Source::Output { component, port } = connection.source else {
        panic!("x[3] should come from the plant");
    };
    assert_eq!(system.components[component].name, "plant");
    assert_eq!(
        system.components[component].outputs[port].value_reference,
        13
    );
    assert_eq!(connection.base_type, BaseType::Real);

    // plant.u1 <- controller.u1.
    let plant = system.component_index("plant").unwrap();
    let u1 = system.components[plant].input_index("u1").unwrap();
    assert_eq!(
        system.source_name(system.connection_into(plant, u1).unwrap().source),
        "controller.u1"
    );
    // No system connectors: the references and disturbances are not connected.
    assert!(system.system_inputs.is_empty() && system.system_outputs.is_empty());
    let d_phi = system.components[plant].input_index("d_phi").unwrap();
    assert!(system.connection_into(plant, d_phi).is_none());
}

/// A two-component system in the shape of the CE150 one, with replaceable pieces.
struct Ssd {
    plant_connectors: String,
    controller_connectors: String,
    system_connectors: String,
    connections: String,
    controller_bindings: String,
    system_bindings: String,
}

impl Default for Ssd {
    fn default() -> Self {
        Self {
            plant_connectors: r#"
          <ssd:Connector name="u1" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x[1]" kind="output"><ssc:Real/></ssd:Connector>"#
                .to_string(),
            controller_connectors: r#"
          <ssd:Connector name="x[1]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="psi_ref" kind="input"/>
          <ssd:Connector name="u1" kind="output"><ssc:Real/></ssd:Connector>"#
                .to_string(),
            system_connectors: r#"
      <ssd:Connector name="psi_ref" kind="input"/>
      <ssd:Connector name="psi" kind="output"><ssc:Real/></ssd:Connector>"#
                .to_string(),
            connections: r#"
      <ssd:Connection startElement="plant" startConnector="x[1]" endElement="controller" endConnector="x[1]"/>
      <ssd:Connection startElement="controller" startConnector="u1" endElement="plant" endConnector="u1"/>
      <ssd:Connection startConnector="psi_ref" endElement="controller" endConnector="psi_ref"/>
      <ssd:Connection startElement="plant" startConnector="x[1]" endConnector="psi"/>"#
                .to_string(),
            controller_bindings: String::new(),
            system_bindings: String::new(),
        }
    }
}

impl Ssd {
    fn text(&self) -> String {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:vendor="urn:vendor" version="1.0" name="test">
  <ssd:System name="test">
    <ssd:Connectors>{}
    </ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="plant" source="resources/CE150.fmu">
        <ssd:Connectors>{}
        </ssd:Connectors>
        <ssd:ElementGeometry x1="0" y1="0" x2="1" y2="1"/>
      </ssd:Component>
      <ssd:Component name="controller" source="resources/FISC.fmu">
        <ssd:Connectors>{}
        </ssd:Connectors>{}
        <ssd:Annotations><ssc:Annotation type="vendor"><vendor:Anything a="b"/></ssc:Annotation></ssd:Annotations>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{}
    </ssd:Connections>{}
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"#,
            self.system_connectors,
            self.plant_connectors,
            self.controller_connectors,
            self.controller_bindings,
            self.connections,
            self.system_bindings
        )
    }

    /// Parses (files relative to `dir`) and resolves against the CE150/FISC interfaces.
    fn resolve_in(&self, dir: &Path) -> Result<ResolvedSystem, SystemError> {
        let file = dir.join("test.ssd");
        let description = parse_ssd(&self.text(), &file, dir)?;
        resolve(&description, &[&ce150(), &fisc()])
    }

    fn resolve(&self) -> Result<ResolvedSystem, SystemError> {
        self.resolve_in(Path::new("."))
    }
}

fn expect_error(ssd: &Ssd, needle: &str) -> (SystemError, usize) {
    let text = ssd.text();
    let error = ssd.resolve().expect_err("the system should be refused");
    (error, line_of(&text, needle))
}

#[test]
fn the_test_template_itself_is_valid() {
    let system = Ssd::default().resolve().unwrap();
    assert_eq!(system.order, vec![0, 1]);
    // Inputs of the plant and controller that no connection feeds are warnings, not errors.
    let warnings: Vec<String> = system.warnings.iter().map(|w| w.message.clone()).collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("'plant.d_psi' is not connected") && w.contains("start value 0")),
        "{warnings:?}"
    );
    assert!(warnings.iter().any(|w| w.contains("'controller.x[2]'")));
    // The untyped system input takes the type of what it feeds.
    assert_eq!(system.system_inputs[0].base_type, BaseType::Real);
}

#[test]
fn unknown_component_in_a_connection() {
    let ssd = Ssd {
        connections: Ssd::default().connections.replace(
            r#"startElement="controller" startConnector="u1""#,
            r#"startElement="controler" startConnector="u1""#,
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, "startElement=\"controler\"");
    assert!(
        matches!(error.kind(), SystemErrorKind::UnknownComponent { name, .. } if name == "controler"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line), "{error}");
    assert_eq!(error.location().element.as_deref(), Some("ssd:Connection"));
    let message = error.to_string();
    assert!(message.contains("test.ssd:"), "{message}");
    assert!(message.contains("plant, controller"), "{message}");
}

#[test]
fn dangling_connection_to_an_undeclared_connector() {
    let ssd = Ssd {
        connections: format!(
            "{}\n      <ssd:Connection startElement=\"plant\" startConnector=\"x[10]\" \
             endElement=\"controller\" endConnector=\"x[2]\"/>",
            Ssd::default().connections
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, "x[10]");
    assert!(
        matches!(error.kind(), SystemErrorKind::DanglingConnection { endpoint, .. } if endpoint == "plant.x[10]"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
}

#[test]
fn connector_unknown_to_the_fmu() {
    let ssd = Ssd {
        plant_connectors: format!(
            "{}\n          <ssd:Connector name=\"thrust\" kind=\"input\"><ssc:Real/></ssd:Connector>",
            Ssd::default().plant_connectors
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, "name=\"thrust\"");
    assert!(
        matches!(error.kind(), SystemErrorKind::UnknownConnector { component, connector }
            if component == "plant" && connector == "thrust"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
    assert_eq!(error.location().element.as_deref(), Some("ssd:Connector"));
}

#[test]
fn connector_kind_must_match_causality() {
    let ssd = Ssd {
        plant_connectors: Ssd::default()
            .plant_connectors
            .replace(r#"name="u1" kind="input""#, r#"name="u1" kind="output""#),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, r#"name="u1" kind="output""#);
    assert!(
        matches!(error.kind(), SystemErrorKind::KindMismatch { .. }),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
}

/// A plant whose `n` output is an Integer, to connect it to a Real input.
fn plant_with_integer_output() -> ModelDescription {
    let mut md = ce150();
    md.model_variables.push(var("n", 90).output().integer(0));
    let index = md.model_variables.len() as u32;
    md.model_structure.outputs.push(model_description::Unknown {
        index,
        dependencies: Some(Vec::new()),
        dependencies_kind: None,
    });
    md
}

#[test]
fn type_mismatch_between_connected_variables() {
    let ssd = Ssd {
        plant_connectors: format!(
            "{}\n          <ssd:Connector name=\"n\" kind=\"output\"><ssc:Integer/></ssd:Connector>",
            Ssd::default().plant_connectors
        ),
        controller_connectors: format!(
            "{}\n          <ssd:Connector name=\"x[2]\" kind=\"input\"/>",
            Ssd::default().controller_connectors
        ),
        connections: format!(
            "{}\n      <ssd:Connection startElement=\"plant\" startConnector=\"n\" \
             endElement=\"controller\" endConnector=\"x[2]\"/>",
            Ssd::default().connections
        ),
        ..Ssd::default()
    };
    let text = ssd.text();
    let description = parse_ssd(&text, Path::new("t.ssd"), Path::new(".")).unwrap();
    let error = resolve(&description, &[&plant_with_integer_output(), &fisc()]).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::TypeMismatch { from, from_type, to, to_type }
            if from == "plant.n" && from_type == "Integer" && to == "controller.x[2]" && to_type == "Real"),
        "{error}"
    );
    assert_eq!(
        error.location().line,
        Some(line_of(&text, r#"startConnector="n""#))
    );
}

#[test]
fn declared_connector_type_must_match_the_fmu() {
    let ssd = Ssd {
        plant_connectors: Ssd::default().plant_connectors.replace(
            r#"name="u1" kind="input"><ssc:Real/>"#,
            r#"name="u1" kind="input"><ssc:Boolean/>"#,
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, "<ssc:Boolean/>");
    assert!(
        matches!(error.kind(), SystemErrorKind::TypeMismatch { .. }),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
}

#[test]
fn input_connected_twice() {
    let ssd = Ssd {
        system_connectors: format!(
            "{}\n      <ssd:Connector name=\"u1_manual\" kind=\"input\"/>",
            Ssd::default().system_connectors
        ),
        connections: format!(
            "{}\n      <ssd:Connection startConnector=\"u1_manual\" endElement=\"plant\" \
             endConnector=\"u1\"/>",
            Ssd::default().connections
        ),
        ..Ssd::default()
    };
    let text = ssd.text();
    let (error, line) = expect_error(&ssd, "startConnector=\"u1_manual\"");
    let first = line_of(&text, r#"startElement="controller" startConnector="u1""#);
    assert!(
        matches!(error.kind(), SystemErrorKind::InputConnectedTwice { input, first_line }
            if input == "plant.u1" && *first_line == Some(first)),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
}

#[test]
fn direction_follows_kinds_not_start_and_end() {
    // Written end -> start: still controller.u1 feeds plant.u1.
    let ssd = Ssd {
        connections: Ssd::default().connections.replace(
            r#"<ssd:Connection startElement="controller" startConnector="u1" endElement="plant" endConnector="u1"/>"#,
            r#"<ssd:Connection startElement="plant" startConnector="u1" endElement="controller" endConnector="u1"/>"#,
        ),
        ..Ssd::default()
    };
    let system = ssd.resolve().unwrap();
    let u1 = system.components[0].input_index("u1").unwrap();
    assert_eq!(
        system.source_name(system.connection_into(0, u1).unwrap().source),
        "controller.u1"
    );
    // Two outputs joined: refused.
    let ssd = Ssd {
        connections: format!(
            "{}\n      <ssd:Connection startElement=\"plant\" startConnector=\"x[1]\" \
             endElement=\"controller\" endConnector=\"u1\"/>",
            Ssd::default().connections
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, r#"endElement="controller" endConnector="u1""#);
    assert!(
        matches!(error.kind(), SystemErrorKind::ConnectionDirection { .. }),
        "{error}"
    );
    assert!(error.to_string().contains("two sources"), "{error}");
    assert_eq!(error.location().line, Some(line));
}

#[test]
fn unconnected_system_output_is_an_error() {
    let ssd = Ssd {
        connections: Ssd::default().connections.replace(
            r#"<ssd:Connection startElement="plant" startConnector="x[1]" endConnector="psi"/>"#,
            "",
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, r#"name="psi" kind="output""#);
    assert!(
        matches!(error.kind(), SystemErrorKind::UnconnectedSystemOutput { name } if name == "psi"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
}

#[test]
fn not_xml_and_malformed_xml() {
    let error = parse_ssd("this is not XML\n", Path::new("notes.ssd"), Path::new(".")).unwrap_err();
    assert!(matches!(error.kind(), SystemErrorKind::Xml(_)), "{error}");
    assert_eq!(error.location().line, Some(1));
    assert!(error.to_string().starts_with("notes.ssd:1:"), "{error}");

    // A mismatched end tag on line 9.
    let text = Ssd::default()
        .text()
        .replacen("</ssd:Component>", "</ssd:Componnent>", 1);
    let error = parse_ssd(&text, Path::new("t.ssd"), Path::new(".")).unwrap_err();
    assert!(matches!(error.kind(), SystemErrorKind::Xml(_)), "{error}");
    assert_eq!(
        error.location().line,
        Some(line_of(&text, "</ssd:Componnent>"))
    );

    // Well-formed XML that is not an SSD.
    let error = parse_ssd(
        "<?xml version=\"1.0\"?>\n<fmiModelDescription/>\n",
        Path::new("md.xml"),
        Path::new("."),
    )
    .unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::UnexpectedRoot { found, .. } if found == "fmiModelDescription"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(2));
}

#[test]
fn unsupported_features_are_refused_by_name() {
    let ssd = Ssd {
        connections: Ssd::default().connections.replace(
            r#"endConnector="psi_ref"/>"#,
            r#"endConnector="psi_ref"><ssc:LinearTransformation factor="2"/></ssd:Connection>"#,
        ),
        ..Ssd::default()
    };
    let (error, line) = expect_error(&ssd, "<ssc:LinearTransformation");
    assert!(
        matches!(error.kind(), SystemErrorKind::Unsupported(_)),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line));
}

/// A component with one input and one output, `y` depending on `u` when `feedthrough`.
fn block(name: &str, feedthrough: bool) -> ModelDescription {
    let deps: &[&str] = if feedthrough { &["u"] } else { &[] };
    model(
        name,
        vec![
            var("u", 1).input().real(0.0),
            var("y", 2).output().real(0.0),
        ],
        &[("y", Some(deps))],
    )
}

fn loop_ssd(names: &[&str]) -> String {
    let components: String = names
        .iter()
        .map(|n| {
            format!(
                r#"
      <ssd:Component name="{n}" source="{n}.fmu"><ssd:Connectors>
        <ssd:Connector name="u" kind="input"/><ssd:Connector name="y" kind="output"/>
      </ssd:Connectors></ssd:Component>"#
            )
        })
        .collect();
    let connections: String = (0..names.len())
        .map(|i| {
            format!(
                r#"
      <ssd:Connection startElement="{}" startConnector="y" endElement="{}" endConnector="u"/>"#,
                names[i],
                names[(i + 1) % names.len()]
            )
        })
        .collect();
    format!(
        r#"<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="loop">
  <ssd:System name="loop">
    <ssd:Elements>{components}
    </ssd:Elements>
    <ssd:Connections>{connections}
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#
    )
}

#[test]
fn algebraic_loop_is_reported_with_its_variables() {
    let text = loop_ssd(&["a", "b", "c"]);
    let description = parse_ssd(&text, Path::new("loop.ssd"), Path::new(".")).unwrap();
    let (a, b, c) = (block("A", true), block("B", true), block("C", true));
    // Resolving succeeds (Jacobi can run it); Gauss-Seidel cannot be ordered.
    let system = resolve(&description, &[&a, &b, &c]).unwrap();
    assert!(system.order_problem.is_some());
    let error = system.gauss_seidel_order().unwrap_err();
    let SystemErrorKind::AlgebraicLoop { path } = error.kind() else {
        panic!("expected an algebraic loop, got {error}");
    };
    assert_eq!(
        path.join(" -> "),
        "a.y -> b.u -> b.y -> c.u -> c.y -> a.u -> a.y",
        "{error}"
    );
    assert!(
        error
            .to_string()
            .contains("algebraic loop: a.y -> b.u -> b.y -> c.u -> c.y -> a.u -> a.y")
    );
    // Located at the connection a.y -> b.u.
    assert_eq!(
        error.location().line,
        Some(line_of(&text, r#"startElement="a" startConnector="y""#))
    );

    // One component without feedthrough breaks the loop: it is evaluated first.
    let b_delay = block("B", false);
    let system = resolve(&description, &[&a, &b_delay, &c]).unwrap();
    assert_eq!(system.gauss_seidel_order().unwrap(), [1, 2, 0]);
    assert!(system.order_problem.is_none());
}

#[test]
fn outputs_without_dependency_information_are_feedthrough() {
    // `dependencies` absent = depends on all knowns: two such blocks in a loop are a loop.
    let text = loop_ssd(&["a", "b"]);
    let description = parse_ssd(&text, Path::new("loop.ssd"), Path::new(".")).unwrap();
    let unknown = |name: &str| {
        model(
            name,
            vec![
                var("u", 1).input().real(0.0),
                var("y", 2).output().real(0.0),
            ],
            &[("y", None)],
        )
    };
    let system = resolve(&description, &[&unknown("A"), &unknown("B")]).unwrap();
    let error = system.gauss_seidel_order().unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::AlgebraicLoop { .. }),
        "{error}"
    );
}

const ROBUST_SSV: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="robust">
  <ssv:Parameters>
    <ssv:Parameter name="W_h"><ssv:Real value="2"/></ssv:Parameter>
    <ssv:Parameter name="switching"><ssv:Enumeration value="mamdani"/></ssv:Parameter>
    <ssv:Parameter name="adapt"><ssv:Boolean value="false"/></ssv:Parameter>
    <ssv:Parameter name="label"><ssv:String value="robust &amp; safe"/></ssv:Parameter>
    <ssv:Parameter name="not_a_variable"><ssv:Integer value="3"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#;

#[test]
fn parameter_sets_parse() {
    let set = parse_ssv(ROBUST_SSV, Path::new("robust.ssv")).unwrap();
    assert_eq!(set.name, "robust");
    let values: Vec<(&str, &ParameterValue)> = set
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), &p.value))
        .collect();
    assert_eq!(
        values,
        [
            ("W_h", &ParameterValue::Real(2.0)),
            (
                "switching",
                &ParameterValue::Enumeration("mamdani".to_string())
            ),
            ("adapt", &ParameterValue::Boolean(false)),
            (
                "label",
                &ParameterValue::String("robust & safe".to_string())
            ),
            ("not_a_variable", &ParameterValue::Integer(3)),
        ]
    );
    assert_eq!(
        set.parameters[1].location.line,
        Some(line_of(ROBUST_SSV, "mamdani"))
    );

    let bad = ROBUST_SSV.replace(r#"<ssv:Real value="2"/>"#, r#"<ssv:Real value="two"/>"#);
    let error = parse_ssv(&bad, Path::new("robust.ssv")).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::InvalidAttribute { value, .. } if value == "two"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(line_of(&bad, "two")));
    assert!(error.to_string().starts_with("robust.ssv:"), "{error}");
}

#[test]
fn parameter_bindings_are_checked_and_applied() {
    let dir = temp_dir();
    std::fs::write(dir.path().join("robust.ssv"), ROBUST_SSV).unwrap();
    let ssd = Ssd {
        controller_bindings: r#"
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="robust.ssv"/>
        </ssd:ParameterBindings>"#
            .to_string(),
        // System-level values take precedence; a system input gets its start value.
        system_bindings: r#"
    <ssd:ParameterBindings>
      <ssd:ParameterBinding>
        <ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="overrides">
            <ssv:Parameters>
              <ssv:Parameter name="controller.W_h"><ssv:Real value="2.5"/></ssv:Parameter>
              <ssv:Parameter name="plant.x[1]"><ssv:Real value="0.1"/></ssv:Parameter>
              <ssv:Parameter name="psi_ref"><ssv:Real value="0.5"/></ssv:Parameter>
            </ssv:Parameters>
          </ssv:ParameterSet>
        </ssd:ParameterValues>
      </ssd:ParameterBinding>
    </ssd:ParameterBindings>"#
            .to_string(),
        ..Ssd::default()
    };
    let system = ssd.resolve_in(dir.path()).unwrap();
    let controller = &system.components[1];
    let value = |name: &str| {
        controller
            .parameters
            .iter()
            .find(|p| p.name == name)
            .map(|p| (p.value_reference, p.value.clone()))
    };
    assert_eq!(value("W_h"), Some((50, Value::Real(2.5))));
    assert_eq!(value("switching"), Some((51, Value::Integer(2))));
    assert_eq!(value("adapt"), Some((52, Value::Boolean(false))));
    assert_eq!(
        value("label"),
        Some((53, Value::String("robust & safe".to_string())))
    );
    assert_eq!(controller.parameters.len(), 4);
    // plant.x[1] is an output with initial="exact": its start value (the initial state) is set.
    assert_eq!(system.components[0].parameters[0].value, Value::Real(0.1));
    assert_eq!(system.system_inputs[0].start, Some(Value::Real(0.5)));
    // The unknown name is ignored with a warning that says where it is.
    let warning = system
        .warnings
        .iter()
        .find(|w| w.message.contains("not_a_variable"))
        .unwrap();
    assert_eq!(
        warning.location.line,
        Some(line_of(ROBUST_SSV, r#"<ssv:Integer value="3"/>"#))
    );
}

#[test]
fn parameter_errors_name_the_parameter_file_and_line() {
    let dir = temp_dir();
    let binding = r#"
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="p.ssv"/>
        </ssd:ParameterBindings>"#;
    let ssd = Ssd {
        controller_bindings: binding.to_string(),
        ..Ssd::default()
    };
    let write = |body: &str| {
        let text = format!(
            "<ssv:ParameterSet xmlns:ssv=\"x\" version=\"1.0\" name=\"p\">\n<ssv:Parameters>\n{body}\n</ssv:Parameters>\n</ssv:ParameterSet>\n"
        );
        std::fs::write(dir.path().join("p.ssv"), text).unwrap();
    };

    write(r#"<ssv:Parameter name="adapt"><ssv:Real value="1"/></ssv:Parameter>"#);
    let error = ssd.resolve_in(dir.path()).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::ParameterType { name, variable_type, value_type }
            if name == "adapt" && variable_type == "Boolean" && value_type == "Real"),
        "{error}"
    );
    assert_eq!(error.location().line, Some(3));
    assert!(error.location().file.ends_with("p.ssv"), "{error}");

    write(r#"<ssv:Parameter name="switching"><ssv:Enumeration value="fuzzy"/></ssv:Parameter>"#);
    let error = ssd.resolve_in(dir.path()).unwrap_err();
    assert!(
        error.to_string().contains("takagi_sugeno, mamdani, sign"),
        "{error}"
    );

    // An output computed by the FMU cannot be given a value.
    write(r#"<ssv:Parameter name="u1"><ssv:Real value="1"/></ssv:Parameter>"#);
    let error = ssd.resolve_in(dir.path()).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::ParameterNotSettable { name, .. } if name == "u1"),
        "{error}"
    );

    // A missing parameter file is reported at the binding that references it.
    std::fs::remove_file(dir.path().join("p.ssv")).unwrap();
    let error = ssd.resolve_in(dir.path()).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::Io { path, .. } if path.ends_with("p.ssv")),
        "{error}"
    );
    assert!(error.location().file.ends_with("test.ssd"), "{error}");
    assert_eq!(
        error.location().line,
        Some(line_of(&ssd.text(), "<ssd:ParameterBinding source"))
    );
}

fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    for (name, data) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(data).unwrap();
    }
    zip.finish().unwrap();
}

#[test]
fn ssp_archives_are_extracted_and_their_sources_resolved() {
    let dir = temp_dir();
    let ssd = Ssd {
        controller_bindings: r#"
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="resources/robust.ssv"/>
        </ssd:ParameterBindings>"#
            .to_string(),
        ..Ssd::default()
    }
    .text();
    let archive = dir.path().join("ce150.ssp");
    write_zip(
        &archive,
        &[
            ("SystemStructure.ssd", ssd.as_bytes()),
            ("resources/robust.ssv", ROBUST_SSV.as_bytes()),
            ("resources/CE150.fmu", b"plant fmu bytes"),
            ("resources/FISC.fmu", b"controller fmu bytes"),
        ],
    );
    let loaded = load_system(&archive).unwrap();
    let extracted = loaded.extracted_dir().unwrap().to_path_buf();
    assert!(extracted.is_dir());
    let fmus = FmuLocator::default()
        .locate_all(&loaded.description)
        .unwrap();
    assert_eq!(fmus[0], extracted.join("resources/CE150.fmu"));
    assert_eq!(std::fs::read(&fmus[1]).unwrap(), b"controller fmu bytes");
    let system = resolve(&loaded.description, &[&ce150(), &fisc()]).unwrap();
    assert_eq!(system.components[1].parameters[0].value, Value::Real(2.0));
    // Errors name the file inside the archive.
    assert!(
        loaded
            .description
            .file
            .ends_with("ce150.ssp/SystemStructure.ssd")
    );
    drop(loaded);
    assert!(
        !extracted.exists(),
        "the extraction directory is removed on drop"
    );
}

#[test]
fn ssp_entries_escaping_the_archive_are_refused() {
    let dir = temp_dir();
    let archive = dir.path().join("evil.ssp");
    write_zip(
        &archive,
        &[
            ("SystemStructure.ssd", Ssd::default().text().as_bytes()),
            ("../escaped.txt", b"x"),
        ],
    );
    let error = load_system(&archive).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::Archive(_)),
        "{error}"
    );
    assert!(error.to_string().contains("outside"), "{error}");
    assert!(!dir.path().parent().unwrap().join("escaped.txt").exists());

    let corrupt = dir.path().join("corrupt.ssp");
    std::fs::write(&corrupt, b"PK\x03\x04 but not really a zip").unwrap();
    let error = load_system(&corrupt).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::Archive(_)),
        "{error}"
    );
}

#[test]
fn fmus_are_found_by_override_then_source_then_search_path() {
    let repo = temp_dir();
    let systems = repo.path().join("systems");
    let built = repo.path().join("target/fmu");
    std::fs::create_dir_all(&systems).unwrap();
    std::fs::create_dir_all(&built).unwrap();
    let ssd_path = systems.join("ce150-fisc.ssd");
    std::fs::copy(bundled_ssd(), &ssd_path).unwrap();
    std::fs::write(built.join("CE150.fmu"), b"p").unwrap();
    std::fs::write(built.join("FISC.fmu"), b"c").unwrap();

    let loaded = load_system(&ssd_path).unwrap();
    assert!(loaded.extracted_dir().is_none());
    let description = &loaded.description;

    let error = FmuLocator::default().locate_all(description).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::FmuNotFound { component, .. } if component == "plant"),
        "{error}"
    );
    assert!(error.to_string().contains("resources/CE150.fmu"), "{error}");

    let search = FmuLocator {
        search_path: vec![built.clone()],
        ..FmuLocator::default()
    };
    assert_eq!(
        search.locate_all(description).unwrap(),
        [built.join("CE150.fmu"), built.join("FISC.fmu")]
    );

    // The SSP layout next to the SSD wins over the search path.
    std::fs::create_dir_all(systems.join("resources")).unwrap();
    std::fs::write(systems.join("resources/CE150.fmu"), b"p").unwrap();
    assert_eq!(
        search.locate(description, 0).unwrap(),
        systems.join("resources/CE150.fmu")
    );

    // An override wins over everything.
    let custom = repo.path().join("my-controller.fmu");
    let overridden = FmuLocator {
        overrides: vec![("controller".to_string(), custom.clone())],
        ..search
    };
    assert_eq!(overridden.locate(description, 1).unwrap(), custom);

    // An override for a component the system does not have is refused, naming it and the
    // components there are (issue 15: `--fmu nocomp=x` was ignored).
    let misspelt = FmuLocator {
        overrides: vec![("nocomp".to_string(), custom.clone())],
        ..overridden
    };
    let error = misspelt.locate_all(description).unwrap_err();
    assert!(
        matches!(error.kind(), SystemErrorKind::UnknownOverride { name, .. } if name == "nocomp"),
        "{error}"
    );
    let message = error.to_string();
    for word in ["'nocomp'", "plant, controller", "ce150-fisc.ssd"] {
        assert!(message.contains(word), "{word}: {message}");
    }
}

/// The root's `version` must be an SSP 1.x version, as the SSP 1.0 schema's pattern allows
/// (`1[.][0-9]+(-.*)?`); another version is refused with its line, not read as 1.0 (issue 15).
#[test]
fn an_unsupported_ssp_version_is_refused() {
    let text = std::fs::read_to_string(bundled_ssd()).unwrap();
    let file = Path::new("versioned.ssd");
    let with = |version: &str| text.replace("version=\"1.0\" name=\"ce150_fisc\"", version);
    for accepted in ["1.0", "1.0-beta2", "1.1"] {
        let changed = with(&format!("version=\"{accepted}\" name=\"ce150_fisc\""));
        parse_ssd(&changed, file, Path::new(".")).unwrap_or_else(|e| panic!("{accepted}: {e}"));
    }
    for refused in ["7.3", "2.0", "Draft20180219", "1.", "1.x", "", " 1.0"] {
        let changed = with(&format!("version=\"{refused}\" name=\"ce150_fisc\""));
        assert_ne!(changed, text, "{refused}: the replacement applies");
        let error = parse_ssd(&changed, file, Path::new(".")).unwrap_err();
        let message = error.to_string();
        assert!(
            message.contains(&format!("version=\"{refused}\""))
                && message.contains("SSP 1.0")
                && message.contains("versioned.ssd:"),
            "{refused}: {message}"
        );
    }
    let missing = with("name=\"ce150_fisc\"");
    let message = parse_ssd(&missing, file, Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(message.contains("'version'"), "{message}");
}

/// The study annotation of the bundled systems is on the System, after OMSimulator's own
/// (OMSimulator 2.1.3 refuses a root-level `Annotations` and reads only the first annotation
/// of a list); the reader finds annotations there and at the root.
#[test]
fn annotations_are_read_from_the_system_and_the_root() {
    let description = read_ssd(&bundled_ssd()).unwrap();
    let kinds: Vec<&str> = description
        .annotations
        .iter()
        .map(|a| a.kind.as_str())
        .collect();
    assert_eq!(kinds, ["org.openmodelica", "org.ce150-fisc.study"]);
    let text = std::fs::read_to_string(bundled_ssd()).unwrap();
    let root_level = text.replace(
        "</ssd:SystemStructureDescription>",
        "<ssd:Annotations><ssc:Annotation type=\"org.example.root\"><X/></ssc:Annotation>\
         </ssd:Annotations></ssd:SystemStructureDescription>",
    );
    let description = parse_ssd(&root_level, Path::new("root.ssd"), Path::new(".")).unwrap();
    let kinds: Vec<&str> = description
        .annotations
        .iter()
        .map(|a| a.kind.as_str())
        .collect();
    assert_eq!(
        kinds,
        [
            "org.openmodelica",
            "org.ce150-fisc.study",
            "org.example.root"
        ]
    );
}

#[test]
fn a_single_fmu_is_a_system_too() {
    let system = ResolvedSystem::single_component("plant", &ce150()).unwrap();
    assert_eq!(system.components.len(), 1);
    assert_eq!(system.order, vec![0]);
    assert!(system.connections.is_empty());
    assert!(system.warnings.is_empty());
    assert_eq!(system.components[0].inputs.len(), 4);
    assert_eq!(system.components[0].outputs.len(), 11);
}

#[test]
fn text_values_for_start_values() {
    use ssp_system::{Location, bind_text_value};
    let md = fisc();
    let at = Location::default();
    assert_eq!(
        bind_text_value(&md, "W_h", "2", &at).unwrap().value,
        Value::Real(2.0)
    );
    assert_eq!(
        bind_text_value(&md, "switching", "sign", &at)
            .unwrap()
            .value,
        Value::Integer(3)
    );
    assert_eq!(
        bind_text_value(&md, "adapt", "0", &at).unwrap().value,
        Value::Boolean(false)
    );
    let error = bind_text_value(&md, "nope", "1", &at).unwrap_err();
    assert!(error.to_string().contains("no such variable"), "{error}");
    let error = bind_text_value(&md, "W_h", "lots", &at).unwrap_err();
    assert!(error.to_string().contains("not a number"), "{error}");
}
