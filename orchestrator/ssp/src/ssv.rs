//! SSP parameter sets (`.ssv` files, or `<ssv:ParameterSet>` inline in an SSD).
//!
//! `<ssv:ParameterSet name=...><ssv:Parameters><ssv:Parameter name="W_h"><ssv:Real value="2"/>`.
//! Each parameter has one type element: `Real`, `Integer`, `Boolean`, `String` or `Enumeration`
//! (SSP 1.0); the SSP 2.0 sized types are accepted too (`Float64`, `Float32` as Real; `Int8` ..
//! `UInt64` as Integer, when the value fits FMI 2.0's 32-bit integer). The `unit` attribute of a
//! Real is not converted: values are taken in the unit of the FMU variable.

use std::path::Path;

use super::error::{Location, SystemError, SystemErrorKind};
use super::xml::{self, Element};

/// A parameter value as written in the parameter set (not yet checked against any FMU).
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// An enumeration value: the item name (SSP 1.0 writes names), or its number as text.
    Enumeration(String),
}

impl ParameterValue {
    /// The SSP type element name of this value, for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Self::Real(_) => "Real",
            Self::Integer(_) => "Integer",
            Self::Boolean(_) => "Boolean",
            Self::String(_) => "String",
            Self::Enumeration(_) => "Enumeration",
        }
    }
}

/// One `<ssv:Parameter>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: ParameterValue,
    /// Where it is written (for errors when the value does not fit the FMU variable).
    pub location: Location,
}

/// One `<ssv:ParameterSet>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub parameters: Vec<Parameter>,
    pub location: Location,
}

/// Reads a `.ssv` file.
pub fn read_ssv(path: &Path) -> Result<ParameterSet, SystemError> {
    let text = xml::read_text(path)?;
    parse_ssv(&text, path)
}

/// Parses the text of a `.ssv` file; `file` names it in errors.
pub fn parse_ssv(text: &str, file: &Path) -> Result<ParameterSet, SystemError> {
    let root = xml::parse(text, file)?;
    if root.local != "ParameterSet" {
        return Err(SystemError::new(
            root.location(file),
            SystemErrorKind::UnexpectedRoot {
                expected: "ssv:ParameterSet",
                found: root.name.clone(),
            },
        ));
    }
    parameter_set(&root, file)
}

/// Reads a `<ssv:ParameterSet>` element (from a file or inline in an SSD).
pub(crate) fn parameter_set(element: &Element, file: &Path) -> Result<ParameterSet, SystemError> {
    let mut parameters = Vec::new();
    for list in element.children_named("Parameters") {
        for parameter in list.children_named("Parameter") {
            parameters.push(read_parameter(parameter, file)?);
        }
    }
    Ok(ParameterSet {
        name: element.attr("name").unwrap_or_default().to_string(),
        parameters,
        location: element.location(file),
    })
}

fn read_parameter(element: &Element, file: &Path) -> Result<Parameter, SystemError> {
    let error = |at: &Element, kind| SystemError::new(at.location(file), kind);
    let name = element
        .attr("name")
        .ok_or_else(|| error(element, SystemErrorKind::MissingAttribute("name")))?;
    let typed = element
        .children
        .iter()
        .find(|c| is_value_element(&c.local))
        .ok_or_else(|| {
            let unsupported = element
                .children
                .iter()
                .find(|c| !matches!(c.local.as_str(), "Annotations" | "MetaData"));
            match unsupported {
                Some(child) => error(
                    child,
                    SystemErrorKind::Unsupported(format!(
                        "parameter type <{}> (parameter '{name}')",
                        child.name
                    )),
                ),
                None => error(
                    element,
                    SystemErrorKind::MissingElement("ssv:Real|Integer|Boolean|String|Enumeration"),
                ),
            }
        })?;
    let text = typed
        .attr("value")
        .ok_or_else(|| error(typed, SystemErrorKind::MissingAttribute("value")))?;
    let invalid = |expected: &'static str| {
        error(
            typed,
            SystemErrorKind::InvalidAttribute {
                attribute: "value",
                value: text.to_string(),
                expected,
            },
        )
    };
    let value = match typed.local.as_str() {
        "Real" | "Float64" | "Float32" => ParameterValue::Real(
            parse_xs_double(text).ok_or_else(|| invalid("a floating-point number"))?,
        ),
        "Integer" | "Int8" | "UInt8" | "Int16" | "UInt16" | "Int32" | "UInt32" | "Int64"
        | "UInt64" => ParameterValue::Integer(
            text.trim()
                .parse::<i64>()
                .ok()
                .and_then(|v| i32::try_from(v).ok())
                .ok_or_else(|| invalid("an integer that fits 32 bits"))?,
        ),
        "Boolean" => ParameterValue::Boolean(match text.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(invalid("true, false, 1 or 0")),
        }),
        "String" => ParameterValue::String(text.to_string()),
        _ => ParameterValue::Enumeration(text.trim().to_string()),
    };
    Ok(Parameter {
        name: name.to_string(),
        value,
        location: typed.location(file),
    })
}

fn is_value_element(local: &str) -> bool {
    matches!(
        local,
        "Real"
            | "Float64"
            | "Float32"
            | "Integer"
            | "Int8"
            | "UInt8"
            | "Int16"
            | "UInt16"
            | "Int32"
            | "UInt32"
            | "Int64"
            | "UInt64"
            | "Boolean"
            | "String"
            | "Enumeration"
    )
}

/// `xs:double`: a decimal number, or `INF`, `-INF`, `NaN`.
pub(crate) fn parse_xs_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        other => {
            // Rust accepts "inf"/"nan" spellings that XML Schema does not; refuse them.
            let looks_numeric = other
                .chars()
                .all(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E'));
            if looks_numeric {
                other.parse().ok()
            } else {
                None
            }
        }
    }
}
