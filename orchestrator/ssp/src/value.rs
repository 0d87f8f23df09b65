//! Typed values and what a model description says about a variable's type and start value:
//! shared by the resolver and the parameter binding.

use model_description::{BaseType, Causality, ScalarVariable, VariableKind};

/// A typed value for a variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn base_type(&self) -> BaseType {
        match self {
            Self::Real(_) => BaseType::Real,
            Self::Integer(_) => BaseType::Integer,
            Self::Boolean(_) => BaseType::Boolean,
            Self::String(_) => BaseType::String,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Real(v) => write!(f, "{v}"),
            Self::Integer(v) => write!(f, "{v}"),
            Self::Boolean(v) => write!(f, "{v}"),
            Self::String(v) => write!(f, "\"{v}\""),
        }
    }
}

/// The FMI base type of a variable (Enumeration is accessed as Integer).
pub fn variable_base_type(variable: &ScalarVariable) -> BaseType {
    match variable.kind {
        VariableKind::Real { .. } => BaseType::Real,
        VariableKind::Integer { .. } | VariableKind::Enumeration { .. } => BaseType::Integer,
        VariableKind::Boolean { .. } => BaseType::Boolean,
        VariableKind::String { .. } => BaseType::String,
    }
}

/// The start value of a variable, if it declares one.
pub fn variable_start(variable: &ScalarVariable) -> Option<Value> {
    match &variable.kind {
        VariableKind::Real { start, .. } => start.map(Value::Real),
        VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
            start.map(Value::Integer)
        }
        VariableKind::Boolean { start, .. } => start.map(Value::Boolean),
        VariableKind::String { start, .. } => start.clone().map(Value::String),
    }
}

pub(crate) fn base_type_name(base_type: BaseType) -> &'static str {
    match base_type {
        BaseType::Real => "Real",
        BaseType::Integer => "Integer",
        BaseType::Boolean => "Boolean",
        BaseType::String => "String",
    }
}

pub(crate) fn causality_name(causality: Causality) -> &'static str {
    match causality {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}
