//! Parameter values checked against the FMU variable they set, and converted for it.

use model_description::{
    BaseType, Causality, Initial, ModelDescription, ScalarVariable, SimpleTypeKind, Variability,
    VariableKind,
};

use super::error::{Location, SystemError, SystemErrorKind};
use super::resolved::BoundParameter;
use super::ssv::ParameterValue;
use super::value::{Value, base_type_name, causality_name, variable_base_type};

/// Whether a variable may be given a value before initialization, and why not.
fn settable(variable: &ScalarVariable) -> Result<(), String> {
    if variable.variability == Variability::Constant {
        return Err("it is a constant".to_string());
    }
    match variable.causality {
        Causality::Input | Causality::Parameter => Ok(()),
        Causality::Independent => Err("it is the independent variable".to_string()),
        causality => match variable.initial {
            Some(Initial::Exact | Initial::Approx) => Ok(()),
            initial => Err(format!(
                "causality=\"{}\" with initial=\"{}\" is computed by the FMU (only inputs, \
                 parameters and initial=\"exact\"/\"approx\" variables can be set)",
                causality_name(causality),
                match initial {
                    Some(Initial::Calculated) => "calculated",
                    _ => "(default: calculated)",
                }
            )),
        },
    }
}

/// A parameter value checked against and converted for `md.model_variables[index]`.
pub fn bind_value(
    md: &ModelDescription,
    index: usize,
    value: &ParameterValue,
    location: &Location,
) -> Result<BoundParameter, SystemError> {
    let variable = &md.model_variables[index];
    let error =
        |kind: ConversionError| SystemError::new(location.clone(), kind.named(&variable.name));
    settable(variable).map_err(|reason| {
        SystemError::new(
            location.clone(),
            SystemErrorKind::ParameterNotSettable {
                name: variable.name.clone(),
                reason,
            },
        )
    })?;
    let items = enumeration_items(md, variable);
    let converted =
        convert(value, variable_base_type(variable), Some(variable), &items).map_err(error)?;
    Ok(BoundParameter {
        name: variable.name.clone(),
        value_reference: variable.value_reference,
        value: converted,
        location: location.clone(),
    })
}

/// A value given as text (e.g. `--start-value NAME=VALUE`) for the variable `name`, parsed by the
/// variable's type (Booleans: true/false/1/0; Enumerations: item name or number).
pub fn bind_text_value(
    md: &ModelDescription,
    name: &str,
    text: &str,
    location: &Location,
) -> Result<BoundParameter, SystemError> {
    let Some(index) = md.model_variables.iter().position(|v| v.name == name) else {
        return Err(SystemError::new(
            location.clone(),
            SystemErrorKind::InvalidParameterValue {
                name: name.to_string(),
                message: format!("the model '{}' has no such variable", md.model_name),
            },
        ));
    };
    let variable = &md.model_variables[index];
    let invalid = |expected: &str| {
        SystemError::new(
            location.clone(),
            SystemErrorKind::InvalidParameterValue {
                name: name.to_string(),
                message: format!("'{text}' is not {expected}"),
            },
        )
    };
    let value = match &variable.kind {
        VariableKind::Real { .. } => {
            ParameterValue::Real(text.trim().parse().map_err(|_| invalid("a number"))?)
        }
        VariableKind::Integer { .. } => {
            ParameterValue::Integer(text.trim().parse().map_err(|_| invalid("an integer"))?)
        }
        VariableKind::Boolean { .. } => ParameterValue::Boolean(match text.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(invalid("true, false, 1 or 0")),
        }),
        VariableKind::String { .. } => ParameterValue::String(text.to_string()),
        VariableKind::Enumeration { .. } => ParameterValue::Enumeration(text.trim().to_string()),
    };
    bind_value(md, index, &value, location)
}

fn enumeration_items<'m>(
    md: &'m ModelDescription,
    variable: &ScalarVariable,
) -> Vec<(&'m str, i32)> {
    let VariableKind::Enumeration { declared_type, .. } = &variable.kind else {
        return Vec::new();
    };
    md.type_definitions
        .iter()
        .find(|t| &t.name == declared_type)
        .map(|t| match &t.kind {
            SimpleTypeKind::Enumeration { items, .. } => items
                .iter()
                .map(|item| (item.name.as_str(), item.value))
                .collect(),
            _ => Vec::new(),
        })
        .unwrap_or_default()
}

/// Why a value does not fit (named later by the caller).
pub(crate) enum ConversionError {
    Type {
        variable_type: &'static str,
        value_type: &'static str,
    },
    Invalid(String),
}

impl ConversionError {
    pub(crate) fn named(self, name: &str) -> SystemErrorKind {
        match self {
            Self::Type {
                variable_type,
                value_type,
            } => SystemErrorKind::ParameterType {
                name: name.to_string(),
                variable_type: variable_type.to_string(),
                value_type: value_type.to_string(),
            },
            Self::Invalid(message) => SystemErrorKind::InvalidParameterValue {
                name: name.to_string(),
                message,
            },
        }
    }
}

pub(crate) fn convert(
    value: &ParameterValue,
    base_type: BaseType,
    variable: Option<&ScalarVariable>,
    items: &[(&str, i32)],
) -> Result<Value, ConversionError> {
    let is_enumeration =
        variable.is_some_and(|v| matches!(v.kind, VariableKind::Enumeration { .. }));
    let mismatch = || ConversionError::Type {
        variable_type: if is_enumeration {
            "Enumeration"
        } else {
            base_type_name(base_type)
        },
        value_type: value.type_name(),
    };
    Ok(match (base_type, value) {
        (BaseType::Real, ParameterValue::Real(v)) => Value::Real(*v),
        // Lossless: an Integer value may set a Real variable.
        (BaseType::Real, ParameterValue::Integer(v)) => Value::Real(f64::from(*v)),
        (BaseType::Integer, ParameterValue::Integer(v)) => Value::Integer(*v),
        (BaseType::Integer, ParameterValue::Enumeration(text)) => {
            if let Some(&(_, v)) = items.iter().find(|(name, _)| *name == text) {
                Value::Integer(v)
            } else if let Ok(v) = text.parse::<i32>() {
                Value::Integer(v)
            } else {
                let names: Vec<&str> = items.iter().map(|(n, _)| *n).collect();
                return Err(ConversionError::Invalid(format!(
                    "'{text}' is not an item of the enumeration (items: {})",
                    if names.is_empty() {
                        "unknown".to_string()
                    } else {
                        names.join(", ")
                    }
                )));
            }
        }
        (BaseType::Boolean, ParameterValue::Boolean(v)) => Value::Boolean(*v),
        (BaseType::String, ParameterValue::String(v)) => Value::String(v.clone()),
        _ => return Err(mismatch()),
    })
}
