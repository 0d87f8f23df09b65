//! The SSP 1.0 System Structure Description (`.ssd`) as read, before any FMU is consulted.
//!
//! Read leniently: elements are matched by local name whatever their namespace prefix, unknown
//! elements and attributes (vendor annotations, geometry, metadata) are ignored. What this reader
//! does not implement is refused by name rather than misread: nested systems, SSD/SSP components,
//! signal dictionaries, connection transformations, parameter mappings.
//!
//! Checked here (they need no FMU): every connection names an existing element and a connector
//! that element declares; names are unique. The FMU-dependent checks are in
//! [`resolve`](mod@super::resolve).

use std::path::{Path, PathBuf};

use super::error::{Location, SystemError, SystemErrorKind};
use super::ssv::{self, ParameterSet, parse_xs_double};
use super::xml::{self, Element};

/// An element of an annotation's content: name, local name, attributes, children, line.
pub type XmlElement = Element;

/// The MIME type of an FMU component (the SSP default).
pub const FMU_MIME_TYPE: &str = "application/x-fmu-sharedlibrary";

/// The `type` of the `ssc:Annotation` that carries our master settings, e.g.
/// `<ssc:Annotation type="org.ce150-fisc.orchestrator"><FixedStepMaster stepSize="0.001"/>`.
/// A `FixedStepMaster stepSize=...` inside any annotation of the DefaultExperiment or of the
/// system is read (OMSimulator writes the same element name).
pub const MASTER_ANNOTATION_TYPE: &str = "org.ce150-fisc.orchestrator";

/// `kind` of a connector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Constant,
    Local,
    Inout,
    Unspecified,
}

impl ConnectorKind {
    fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "input" => Self::Input,
            "output" => Self::Output,
            "parameter" => Self::Parameter,
            "calculatedParameter" => Self::CalculatedParameter,
            "structuralParameter" => Self::StructuralParameter,
            "constant" => Self::Constant,
            "local" => Self::Local,
            "inout" => Self::Inout,
            "unspecified" => Self::Unspecified,
            _ => return None,
        })
    }

    /// The name as written in SSP.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Input => "input",
            Self::Output => "output",
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::StructuralParameter => "structuralParameter",
            Self::Constant => "constant",
            Self::Local => "local",
            Self::Inout => "inout",
            Self::Unspecified => "unspecified",
        }
    }
}

/// The type element of a connector (`<ssc:Real/>`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConnectorType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    Binary,
}

impl ConnectorType {
    fn parse(local: &str) -> Option<Self> {
        Some(match local {
            "Real" => Self::Real,
            "Integer" => Self::Integer,
            "Boolean" => Self::Boolean,
            "String" => Self::String,
            "Enumeration" => Self::Enumeration,
            "Binary" => Self::Binary,
            _ => return None,
        })
    }

    /// The name as written in SSP.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration => "Enumeration",
            Self::Binary => "Binary",
        }
    }
}

/// `<ssd:Connector>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// `None` when no type element is given: then the FMU variable's type is used (components) or
    /// the type is inferred from the connections (system connectors).
    pub connector_type: Option<ConnectorType>,
    /// The `unit` of the type element (`<ssc:Real unit="rad"/>`), as written.
    pub unit: Option<String>,
    pub line: usize,
    /// The element name as written, for messages.
    pub element: String,
}

/// Where a `<ssd:ParameterBinding>` takes its values from.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterSource {
    /// `source="robust.ssv"`, resolved against the SSD's directory, already read.
    File(PathBuf),
    /// `<ssd:ParameterValues><ssv:ParameterSet>` inline.
    Inline,
}

/// `<ssd:ParameterBinding>`, with its parameter set read.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterBinding {
    pub source: ParameterSource,
    /// `prefix`: prepended to every parameter name before matching.
    pub prefix: String,
    pub values: ParameterSet,
    pub line: usize,
}

/// `<ssd:Component>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub name: String,
    /// `source` as written (a URI relative to the SSD), `None` when absent.
    pub source: Option<String>,
    pub connectors: Vec<Connector>,
    pub parameter_bindings: Vec<ParameterBinding>,
    pub line: usize,
    pub element: String,
}

impl Component {
    /// The declared connector with this name.
    pub fn connector(&self, name: &str) -> Option<&Connector> {
        self.connectors.iter().find(|c| c.name == name)
    }
}

/// One end of a connection: `element` is `None` for a connector of the system itself.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Endpoint {
    pub element: Option<String>,
    pub connector: String,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.element {
            Some(element) => write!(f, "{element}.{}", self.connector),
            None => write!(f, "{}", self.connector),
        }
    }
}

/// `<ssd:Connection>`. `start`/`end` do not imply the direction of the data flow (SSP): that
/// follows from the connectors' kinds (see [`resolve`](mod@super::resolve)).
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub start: Endpoint,
    pub end: Endpoint,
    pub line: usize,
    pub element: String,
}

/// `<ssd:DefaultExperiment>` (plus our step-size annotation).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Experiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// From a `FixedStepMaster stepSize=...` annotation.
    pub step_size: Option<f64>,
}

/// A parsed `.ssd`: one system of FMU components.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemDescription {
    /// The `.ssd` file (for messages).
    pub file: PathBuf,
    /// The directory that relative `source` URIs are resolved against.
    pub base_dir: PathBuf,
    /// `name` of `<ssd:SystemStructureDescription>`.
    pub name: String,
    /// `name` of `<ssd:System>`.
    pub system_name: String,
    /// The system's own connectors (its inputs and outputs).
    pub connectors: Vec<Connector>,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// Bindings on the system: names are `component.variable`, or a system connector's name.
    pub parameter_bindings: Vec<ParameterBinding>,
    pub default_experiment: Option<Experiment>,
    /// The names of the units the SSD defines (`<ssd:Units><ssc:Unit name="..."/>`).
    pub units: Vec<String>,
    /// The vendor annotations of the System, then of the SystemStructureDescription (the
    /// schema's order: the root's `Annotations` follow its `System`), each list in document
    /// order (SSP's extension point: tools read the types they know and ignore the rest).
    /// OMSimulator 2.1.3 refuses a root-level `Annotations`, so files meant for it keep theirs on
    /// the System.
    pub annotations: Vec<Annotation>,
}

/// One `<ssc:Annotation type="...">`: its type and its content, as an element tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Annotation {
    /// The `type` attribute, a reverse domain name (e.g. `org.ce150-fisc.study`).
    pub kind: String,
    /// The elements inside the annotation.
    pub content: Vec<XmlElement>,
    /// The line of the `<ssc:Annotation>` element.
    pub line: usize,
}

impl SystemDescription {
    /// The first annotation of this type, if any.
    pub fn annotation(&self, kind: &str) -> Option<&Annotation> {
        self.annotations.iter().find(|a| a.kind == kind)
    }

    /// The index of the component with this name.
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }

    /// The system connector with this name.
    pub fn connector(&self, name: &str) -> Option<&Connector> {
        self.connectors.iter().find(|c| c.name == name)
    }
}

/// Reads an `.ssd` file; relative sources are resolved against its directory.
pub fn read_ssd(path: &Path) -> Result<SystemDescription, SystemError> {
    let text = xml::read_text(path)?;
    let base_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    parse_ssd(&text, path, &base_dir)
}

/// Parses the text of an `.ssd`; `file` names it in messages, `base_dir` is where relative
/// sources (`.fmu`, `.ssv`) are found.
pub fn parse_ssd(
    text: &str,
    file: &Path,
    base_dir: &Path,
) -> Result<SystemDescription, SystemError> {
    let root = xml::parse(text, file)?;
    let reader = Reader { file, base_dir };
    reader.description(&root)
}

struct Reader<'a> {
    file: &'a Path,
    base_dir: &'a Path,
}

impl Reader<'_> {
    fn error(&self, element: &Element, kind: SystemErrorKind) -> SystemError {
        SystemError::new(element.location(self.file), kind)
    }

    fn required<'e>(
        &self,
        element: &'e Element,
        attribute: &'static str,
    ) -> Result<&'e str, SystemError> {
        element
            .attr(attribute)
            .ok_or_else(|| self.error(element, SystemErrorKind::MissingAttribute(attribute)))
    }

    fn description(&self, root: &Element) -> Result<SystemDescription, SystemError> {
        if root.local != "SystemStructureDescription" {
            return Err(self.error(
                root,
                SystemErrorKind::UnexpectedRoot {
                    expected: "ssd:SystemStructureDescription",
                    found: root.name.clone(),
                },
            ));
        }
        self.check_version(root)?;
        let mut systems = root.children_named("System");
        let system = systems
            .next()
            .ok_or_else(|| self.error(root, SystemErrorKind::MissingElement("ssd:System")))?;
        if let Some(second) = systems.next() {
            return Err(self.error(
                second,
                SystemErrorKind::Unsupported(
                    "more than one <ssd:System> in a SystemStructureDescription".to_string(),
                ),
            ));
        }

        let connectors = self.connectors(system)?;
        let mut components: Vec<Component> = Vec::new();
        if let Some(elements) = system.child("Elements") {
            for element in &elements.children {
                match element.local.as_str() {
                    "Component" => {
                        let component = self.component(element)?;
                        if let Some(first) = components.iter().find(|c| c.name == component.name) {
                            return Err(self.error(
                                element,
                                SystemErrorKind::DuplicateName {
                                    what: "element",
                                    name: component.name.clone(),
                                    first_line: Some(first.line),
                                },
                            ));
                        }
                        components.push(component);
                    }
                    "System" => {
                        return Err(self.error(
                            element,
                            SystemErrorKind::Unsupported(
                                "nested systems (flatten the hierarchy)".to_string(),
                            ),
                        ));
                    }
                    "SignalDictionaryReference" => {
                        return Err(self.error(
                            element,
                            SystemErrorKind::Unsupported("signal dictionaries".to_string()),
                        ));
                    }
                    _ => {}
                }
            }
        }

        let mut connections = Vec::new();
        if let Some(list) = system.child("Connections") {
            for element in list.children_named("Connection") {
                connections.push(self.connection(element)?);
            }
        }

        let default_experiment = root
            .child("DefaultExperiment")
            .map(|e| self.experiment(e, system))
            .transpose()?;

        let description = SystemDescription {
            file: self.file.to_path_buf(),
            base_dir: self.base_dir.to_path_buf(),
            name: root.attr("name").unwrap_or_default().to_string(),
            system_name: system.attr("name").unwrap_or_default().to_string(),
            connectors,
            components,
            connections,
            parameter_bindings: self.bindings(system)?,
            default_experiment,
            units: root
                .child("Units")
                .map(|list| {
                    list.children_named("Unit")
                        .filter_map(|unit| unit.attr("name"))
                        .map(str::to_string)
                        .collect()
                })
                .unwrap_or_default(),
            annotations: [system, root]
                .iter()
                .filter_map(|owner| owner.child("Annotations"))
                .flat_map(|list| list.children_named("Annotation"))
                .map(|a| Annotation {
                    kind: a.attr("type").unwrap_or_default().to_string(),
                    content: a.children.clone(),
                    line: a.line,
                })
                .collect(),
        };
        self.check_connections(&description)?;
        Ok(description)
    }

    /// `version` is an SSP 1.x version, as the SSP 1.0 schema writes it (`1[.][0-9]+(-.*)?`:
    /// "1.0", "1.0-beta"); anything else (SSP 2.0, OMSimulator's "Draft20180219", "7.3") is
    /// refused rather than read as if it were 1.0. The attribute is required by the schema.
    fn check_version(&self, root: &Element) -> Result<(), SystemError> {
        let version = self.required(root, "version")?;
        let (release, _suffix) = version.split_once('-').unwrap_or((version, ""));
        let supported = release
            .strip_prefix("1.")
            .is_some_and(|minor| !minor.is_empty() && minor.bytes().all(|b| b.is_ascii_digit()));
        if supported {
            Ok(())
        } else {
            Err(self.error(
                root,
                SystemErrorKind::InvalidAttribute {
                    attribute: "version",
                    value: version.to_string(),
                    expected: "an SSP 1.x version such as \"1.0\" (this reader implements SSP 1.0)",
                },
            ))
        }
    }

    fn connectors(&self, owner: &Element) -> Result<Vec<Connector>, SystemError> {
        let mut connectors: Vec<Connector> = Vec::new();
        let Some(list) = owner.child("Connectors") else {
            return Ok(connectors);
        };
        for element in list.children_named("Connector") {
            let name = self.required(element, "name")?;
            let kind_text = self.required(element, "kind")?;
            let kind = ConnectorKind::parse(kind_text).ok_or_else(|| {
                self.error(
                    element,
                    SystemErrorKind::InvalidAttribute {
                        attribute: "kind",
                        value: kind_text.to_string(),
                        expected: "input, output, parameter, calculatedParameter, \
                                   structuralParameter, constant, local, inout or unspecified",
                    },
                )
            })?;
            let type_element = element
                .children
                .iter()
                .find(|c| ConnectorType::parse(&c.local).is_some());
            let connector_type = type_element.and_then(|c| ConnectorType::parse(&c.local));
            let unit = type_element
                .and_then(|c| c.attr("unit"))
                .map(str::to_string);
            if let Some(first) = connectors.iter().find(|c| c.name == name) {
                return Err(self.error(
                    element,
                    SystemErrorKind::DuplicateName {
                        what: "connector",
                        name: name.to_string(),
                        first_line: Some(first.line),
                    },
                ));
            }
            connectors.push(Connector {
                name: name.to_string(),
                kind,
                connector_type,
                unit,
                line: element.line,
                element: element.name.clone(),
            });
        }
        Ok(connectors)
    }

    fn component(&self, element: &Element) -> Result<Component, SystemError> {
        let name = self.required(element, "name")?;
        let mime_type = element.attr("type").unwrap_or(FMU_MIME_TYPE);
        if mime_type != FMU_MIME_TYPE {
            return Err(self.error(
                element,
                SystemErrorKind::Unsupported(format!(
                    "component '{name}' of type \"{mime_type}\" (only FMUs, \"{FMU_MIME_TYPE}\")"
                )),
            ));
        }
        if let Some(implementation) = element.attr("implementation")
            && !matches!(implementation, "any" | "CoSimulation")
        {
            return Err(self.error(
                element,
                SystemErrorKind::Unsupported(format!(
                    "component '{name}' with implementation=\"{implementation}\" (this master \
                     runs FMI 2.0 Co-Simulation)"
                )),
            ));
        }
        Ok(Component {
            name: name.to_string(),
            source: element.attr("source").map(str::to_string),
            connectors: self.connectors(element)?,
            parameter_bindings: self.bindings(element)?,
            line: element.line,
            element: element.name.clone(),
        })
    }

    fn connection(&self, element: &Element) -> Result<Connection, SystemError> {
        if let Some(transformation) = element.children.iter().find(|c| {
            matches!(
                c.local.as_str(),
                "LinearTransformation"
                    | "BooleanMappingTransformation"
                    | "IntegerMappingTransformation"
                    | "EnumerationMappingTransformation"
            )
        }) {
            return Err(self.error(
                transformation,
                SystemErrorKind::Unsupported(format!(
                    "connection transformations (<{}>)",
                    transformation.name
                )),
            ));
        }
        Ok(Connection {
            start: Endpoint {
                element: element.attr("startElement").map(str::to_string),
                connector: self.required(element, "startConnector")?.to_string(),
            },
            end: Endpoint {
                element: element.attr("endElement").map(str::to_string),
                connector: self.required(element, "endConnector")?.to_string(),
            },
            line: element.line,
            element: element.name.clone(),
        })
    }

    fn bindings(&self, owner: &Element) -> Result<Vec<ParameterBinding>, SystemError> {
        let mut bindings = Vec::new();
        let Some(list) = owner.child("ParameterBindings") else {
            return Ok(bindings);
        };
        for element in list.children_named("ParameterBinding") {
            if let Some(mime_type) = element.attr("type")
                && mime_type != "application/x-ssp-parameter-set"
            {
                return Err(self.error(
                    element,
                    SystemErrorKind::Unsupported(format!(
                        "parameter binding of type \"{mime_type}\""
                    )),
                ));
            }
            if let Some(mapping) = element.child("ParameterMapping") {
                return Err(self.error(
                    mapping,
                    SystemErrorKind::Unsupported("parameter mappings".to_string()),
                ));
            }
            if element.attr("sourceBase") == Some("component") {
                return Err(self.error(
                    element,
                    SystemErrorKind::Unsupported(
                        "parameter sources inside the component (sourceBase=\"component\")"
                            .to_string(),
                    ),
                ));
            }
            let inline = element.child("ParameterValues");
            let (source, values) = match (element.attr("source"), inline) {
                (Some(_), Some(values)) => {
                    return Err(self.error(
                        values,
                        SystemErrorKind::Unsupported(
                            "a parameter binding with both a source and inline values".to_string(),
                        ),
                    ));
                }
                (Some(source), None) => {
                    let path = resolve_uri(self.base_dir, source).ok_or_else(|| {
                        self.error(
                            element,
                            SystemErrorKind::Unsupported(format!(
                                "source URI \"{source}\" (use a relative path or file: URI)"
                            )),
                        )
                    })?;
                    // A parameter file that cannot be read is reported where it is referenced.
                    let text = fmi_import::archive::read_xml_file(&path)
                        .and_then(|bytes| {
                            String::from_utf8(bytes).map_err(|_| {
                                std::io::Error::new(
                                    std::io::ErrorKind::InvalidData,
                                    "not UTF-8 text",
                                )
                            })
                        })
                        .map_err(|source| {
                            self.error(
                                element,
                                SystemErrorKind::Io {
                                    path: path.clone(),
                                    source,
                                },
                            )
                        })?;
                    let values = ssv::parse_ssv(text.trim_start_matches('\u{feff}'), &path)?;
                    (ParameterSource::File(path), values)
                }
                (None, Some(values)) => {
                    let set = values.child("ParameterSet").ok_or_else(|| {
                        self.error(values, SystemErrorKind::MissingElement("ssv:ParameterSet"))
                    })?;
                    (ParameterSource::Inline, ssv::parameter_set(set, self.file)?)
                }
                (None, None) => {
                    return Err(self.error(element, SystemErrorKind::MissingAttribute("source")));
                }
            };
            bindings.push(ParameterBinding {
                source,
                prefix: element.attr("prefix").unwrap_or_default().to_string(),
                values,
                line: element.line,
            });
        }
        Ok(bindings)
    }

    fn experiment(&self, element: &Element, system: &Element) -> Result<Experiment, SystemError> {
        let time = |attribute: &'static str| -> Result<Option<f64>, SystemError> {
            element
                .attr(attribute)
                .map(|text| {
                    parse_xs_double(text).ok_or_else(|| {
                        self.error(
                            element,
                            SystemErrorKind::InvalidAttribute {
                                attribute,
                                value: text.to_string(),
                                expected: "a number",
                            },
                        )
                    })
                })
                .transpose()
        };
        let annotated = element
            .descendant("FixedStepMaster")
            .or_else(|| system.child("Annotations")?.descendant("FixedStepMaster"));
        let step_size = match annotated.and_then(|m| m.attr("stepSize").map(|s| (m, s))) {
            Some((master, text)) => Some(
                parse_xs_double(text)
                    .filter(|h| *h > 0.0 && h.is_finite())
                    .ok_or_else(|| {
                        self.error(
                            master,
                            SystemErrorKind::InvalidAttribute {
                                attribute: "stepSize",
                                value: text.to_string(),
                                expected: "a positive number",
                            },
                        )
                    })?,
            ),
            None => None,
        };
        Ok(Experiment {
            start_time: time("startTime")?,
            stop_time: time("stopTime")?,
            step_size,
        })
    }

    /// Every endpoint names an existing element and a connector it declares.
    fn check_connections(&self, description: &SystemDescription) -> Result<(), SystemError> {
        for connection in &description.connections {
            let location = Location::at(self.file, connection.line, &connection.element);
            for endpoint in [&connection.start, &connection.end] {
                let declared: Vec<&Connector> = match &endpoint.element {
                    None => description.connectors.iter().collect(),
                    Some(name) => match description.components.iter().find(|c| &c.name == name) {
                        Some(component) => component.connectors.iter().collect(),
                        None => {
                            return Err(SystemError::new(
                                location,
                                SystemErrorKind::UnknownComponent {
                                    name: name.clone(),
                                    known: description
                                        .components
                                        .iter()
                                        .map(|c| c.name.clone())
                                        .collect(),
                                },
                            ));
                        }
                    },
                };
                if !declared.iter().any(|c| c.name == endpoint.connector) {
                    return Err(SystemError::new(
                        location,
                        SystemErrorKind::DanglingConnection {
                            endpoint: endpoint.to_string(),
                            declared: declared.iter().map(|c| c.name.clone()).collect(),
                        },
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A `source` URI as a path: relative paths against `base_dir`, `file:` URIs as absolute paths.
/// Other schemes (http, ...) are not supported (`None`).
pub(crate) fn resolve_uri(base_dir: &Path, uri: &str) -> Option<PathBuf> {
    if let Some(rest) = uri.strip_prefix("file://") {
        // file:///abs/path (empty authority) or file://localhost/abs/path.
        let path = rest.strip_prefix("localhost").unwrap_or(rest);
        return Some(PathBuf::from(path));
    }
    if let Some(rest) = uri.strip_prefix("file:") {
        return Some(PathBuf::from(rest));
    }
    let has_scheme = uri.split_once(':').is_some_and(|(scheme, _)| {
        scheme.len() > 1 && scheme.chars().all(|c| c.is_ascii_alphabetic())
    });
    if has_scheme {
        return None;
    }
    Some(base_dir.join(uri))
}
