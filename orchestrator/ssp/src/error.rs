//! Errors and warnings of the system layer, each with the file, the line and the element.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where something was found: the file, the 1-based line and the element (as written, with its
/// namespace prefix, e.g. `ssd:Connection`).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Location {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub element: Option<String>,
}

impl Location {
    /// A location in `file` with no line (e.g. the file cannot be read).
    pub fn file(file: &Path) -> Self {
        Self {
            file: file.to_path_buf(),
            line: None,
            element: None,
        }
    }

    /// A location at `line` of `file`, on `element`.
    pub fn at(file: &Path, line: usize, element: &str) -> Self {
        Self {
            file: file.to_path_buf(),
            line: Some(line),
            element: Some(element.to_string()),
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(element) = &self.element {
            write!(f, ": <{element}>")?;
        }
        Ok(())
    }
}

/// What went wrong (see [`SystemError`] for where).
#[derive(Debug)]
pub enum SystemErrorKind {
    /// A file cannot be read.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    NotUtf8,
    /// The file is not well-formed XML (the parser's message).
    Xml(String),
    /// The root element is not the expected one.
    UnexpectedRoot {
        expected: &'static str,
        found: String,
    },
    MissingAttribute(&'static str),
    InvalidAttribute {
        attribute: &'static str,
        value: String,
        expected: &'static str,
    },
    MissingElement(&'static str),
    /// A feature of SSP this reader does not implement (named), rather than a silent misreading.
    Unsupported(String),
    /// Two elements of the same kind with the same name.
    DuplicateName {
        what: &'static str,
        name: String,
        first_line: Option<usize>,
    },
    /// A connection or binding names a component that the system does not have.
    UnknownComponent {
        name: String,
        known: Vec<String>,
    },
    /// An FMU is given (`COMPONENT=PATH`) for a component the system does not have.
    UnknownOverride {
        name: String,
        known: Vec<String>,
    },
    /// A connection names a connector that its element does not declare.
    DanglingConnection {
        endpoint: String,
        declared: Vec<String>,
    },
    /// A component connector that the FMU's model description does not have.
    UnknownConnector {
        component: String,
        connector: String,
    },
    /// A connector's kind does not match the FMU variable's causality.
    KindMismatch {
        connector: String,
        kind: String,
        causality: String,
    },
    /// Two things that must have the same FMI base type do not.
    TypeMismatch {
        from: String,
        from_type: String,
        to: String,
        to_type: String,
    },
    /// Two things that must have the same unit do not (a connection's two ends, or a connector
    /// and its FMU variable). Units are compared by name, as declared.
    UnitMismatch {
        from: String,
        from_unit: String,
        to: String,
        to_unit: String,
    },
    /// A connection that does not join one output (source) to one input (sink).
    ConnectionDirection {
        start: String,
        end: String,
        problem: &'static str,
    },
    /// An input (or system output) with more than one incoming connection.
    InputConnectedTwice {
        input: String,
        first_line: Option<usize>,
    },
    /// A system output connector that no connection feeds.
    UnconnectedSystemOutput {
        name: String,
    },
    /// A parameter value whose type does not match the variable.
    ParameterType {
        name: String,
        variable_type: String,
        value_type: String,
    },
    /// A parameter value for a variable that may not be set before initialization.
    ParameterNotSettable {
        name: String,
        reason: String,
    },
    /// An invalid parameter value (e.g. an unknown enumeration item).
    InvalidParameterValue {
        name: String,
        message: String,
    },
    /// A cycle of direct feedthrough through connections: the variables, in flow order, with the
    /// first repeated at the end.
    AlgebraicLoop {
        path: Vec<String>,
    },
    /// Components that depend on each other's outputs through feedthrough inputs, although no
    /// variable-level loop exists: one evaluation per component and communication point cannot
    /// order them.
    ComponentCycle {
        components: Vec<String>,
    },
    /// The `.ssp` archive cannot be read.
    Archive(String),
    /// No FMU file found for a component.
    FmuNotFound {
        component: String,
        source: Option<String>,
        looked_in: Vec<PathBuf>,
    },
    /// `resolve` was given a number of model descriptions different from the number of components.
    ModelDescriptionCount {
        components: usize,
        given: usize,
    },
}

impl fmt::Display for SystemErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, source } => write!(f, "cannot read {}: {source}", path.display()),
            Self::NotUtf8 => write!(f, "not a UTF-8 text file (not an XML document?)"),
            Self::Xml(message) => write!(f, "not well-formed XML: {message}"),
            Self::UnexpectedRoot { expected, found } => {
                write!(f, "the root element is <{found}>, expected <{expected}>")
            }
            Self::MissingAttribute(attribute) => {
                write!(f, "missing required attribute '{attribute}'")
            }
            Self::InvalidAttribute {
                attribute,
                value,
                expected,
            } => write!(
                f,
                "attribute {attribute}=\"{value}\" is invalid: expected {expected}"
            ),
            Self::MissingElement(element) => write!(f, "missing required element <{element}>"),
            Self::Unsupported(what) => write!(f, "not supported: {what}"),
            Self::DuplicateName {
                what,
                name,
                first_line,
            } => {
                write!(f, "duplicate {what} name '{name}'")?;
                if let Some(line) = first_line {
                    write!(f, " (first declared at line {line})")?;
                }
                Ok(())
            }
            Self::UnknownComponent { name, known } => write!(
                f,
                "unknown component '{name}' (the system has: {})",
                list(known)
            ),
            Self::UnknownOverride { name, known } => write!(
                f,
                "an FMU is given for component '{name}', which the system does not have (it has: \
                 {})",
                list(known)
            ),
            Self::DanglingConnection { endpoint, declared } => write!(
                f,
                "dangling connection: connector '{endpoint}' is not declared (declared: {})",
                list(declared)
            ),
            Self::UnknownConnector {
                component,
                connector,
            } => write!(
                f,
                "unknown connector '{component}.{connector}': the FMU of '{component}' has no \
                 variable named '{connector}'"
            ),
            Self::KindMismatch {
                connector,
                kind,
                causality,
            } => write!(
                f,
                "connector '{connector}' is declared kind=\"{kind}\" but the FMU variable has \
                 causality=\"{causality}\""
            ),
            Self::TypeMismatch {
                from,
                from_type,
                to,
                to_type,
            } => write!(
                f,
                "type mismatch: '{from}' is {from_type} but '{to}' is {to_type}"
            ),
            Self::UnitMismatch {
                from,
                from_unit,
                to,
                to_unit,
            } => write!(
                f,
                "unit mismatch: '{from}' is in \"{from_unit}\" but '{to}' is in \"{to_unit}\" \
                 (the master copies values unconverted)"
            ),
            Self::ConnectionDirection {
                start,
                end,
                problem,
            } => write!(f, "connection '{start}' -> '{end}' {problem}"),
            Self::InputConnectedTwice { input, first_line } => {
                write!(f, "input '{input}' is connected twice")?;
                if let Some(line) = first_line {
                    write!(f, " (first connection at line {line})")?;
                }
                Ok(())
            }
            Self::UnconnectedSystemOutput { name } => write!(
                f,
                "system output '{name}' is not connected: no connection gives it a value"
            ),
            Self::ParameterType {
                name,
                variable_type,
                value_type,
            } => write!(
                f,
                "parameter '{name}': the variable is {variable_type} but the value is {value_type}"
            ),
            Self::ParameterNotSettable { name, reason } => {
                write!(f, "parameter '{name}' cannot be set: {reason}")
            }
            Self::InvalidParameterValue { name, message } => {
                write!(f, "parameter '{name}': {message}")
            }
            Self::AlgebraicLoop { path } => write!(f, "algebraic loop: {}", path.join(" -> ")),
            Self::ComponentCycle { components } => write!(
                f,
                "components {} feed each other's feedthrough inputs (no algebraic loop between \
                 variables, but Gauss-Seidel evaluates each component once per communication \
                 point); use the Jacobi algorithm",
                list(components)
            ),
            Self::Archive(message) => write!(f, "cannot read the SSP archive: {message}"),
            Self::FmuNotFound {
                component,
                source,
                looked_in,
            } => {
                write!(f, "no FMU found for component '{component}'")?;
                if let Some(source) = source {
                    write!(f, " (source=\"{source}\")")?;
                }
                let places: Vec<String> =
                    looked_in.iter().map(|p| p.display().to_string()).collect();
                write!(f, "; looked for: {}", list(&places))
            }
            Self::ModelDescriptionCount { components, given } => write!(
                f,
                "the system has {components} components but {given} model descriptions were given"
            ),
        }
    }
}

fn list(items: &[String]) -> String {
    if items.is_empty() {
        "none".to_string()
    } else {
        items.join(", ")
    }
}

/// An error of the system layer: what, and where.
#[derive(Debug)]
pub struct SystemError {
    // Boxed: errors are rare, and a small `Result` keeps the happy path cheap.
    inner: Box<(Location, SystemErrorKind)>,
}

impl SystemError {
    pub fn new(location: Location, kind: SystemErrorKind) -> Self {
        Self {
            inner: Box::new((location, kind)),
        }
    }

    /// Where: file, line, element.
    pub fn location(&self) -> &Location {
        &self.inner.0
    }

    /// What.
    pub fn kind(&self) -> &SystemErrorKind {
        &self.inner.1
    }
}

impl fmt::Display for SystemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location(), self.kind())
    }
}

impl std::error::Error for SystemError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self.kind() {
            SystemErrorKind::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Something worth telling the user that does not stop the run (e.g. an unconnected input, which
/// keeps its start value).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SystemWarning {
    pub location: Location,
    pub message: String,
    /// `component.input` when the warning is that this input is not connected (a signal may
    /// still feed it: then a front end drops the warning).
    pub unconnected_input: Option<String>,
}

impl fmt::Display for SystemWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: warning: {}", self.location, self.message)
    }
}
