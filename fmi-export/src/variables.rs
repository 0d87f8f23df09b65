//! What every model's adapter used to write itself, done once from the declaration: saving and
//! restoring the variables in an FMU state, and setting a variable by name.
//!
//! The variables an FMU state holds are those with a setter (parameters, inputs, outputs with
//! `initial="exact"`, and the locals a model exposes for Model Exchange), in declaration order,
//! through their own getters and setters: nothing can be forgotten, and a model only saves what
//! no variable shows ([`Model::save_internal_state`](crate::Model::save_internal_state)).

use crate::declaration::{Value, Variable};
use crate::model::Model;
use crate::snapshot::{StateReader, StateWriter};

/// A value of one of the declaration's types (an Enumeration takes an `Integer`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VariableValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// The variables an FMU state holds: every one with a setter, in declaration order.
pub fn saved<M: Model>() -> impl Iterator<Item = &'static Variable<M>> {
    M::declaration().variables.iter().filter(|variable| {
        matches!(
            variable.value,
            Value::Real { set: Some(_), .. }
                | Value::Integer { set: Some(_), .. }
                | Value::Enumeration { set: Some(_), .. }
                | Value::Boolean { set: Some(_), .. }
        )
    })
}

/// Writes the count of [`saved`] variables (`u32`), then each value: `f64` for a Real, `i32`
/// for an Integer or Enumeration, one byte for a Boolean.
pub fn save<M: Model>(model: &M, out: &mut StateWriter) {
    // A declaration has far fewer than 2^32 variables: the count always fits.
    out.u32(u32::try_from(saved::<M>().count()).unwrap_or(u32::MAX));
    for variable in saved::<M>() {
        match variable.value {
            Value::Real { get, .. } => out.f64(get(model)),
            Value::Integer { get, .. } | Value::Enumeration { get, .. } => out.i32(get(model)),
            Value::Boolean { get, .. } => out.bool(get(model)),
        }
    }
}

/// Reads what [`save`] wrote into `model` through the setters. A count that is not this
/// declaration's, or a value a setter does not take (it reads back otherwise, e.g. an unknown
/// enumeration item), is an error; `model` may then be half-written (the caller discards it).
pub fn load<M: Model>(model: &mut M, input: &mut StateReader<'_>) -> Result<(), String> {
    let expected = saved::<M>().count();
    let count = input.u32()? as usize;
    if count != expected {
        return Err(format!(
            "serialized {} state holds {count} variables, this FMU saves {expected}",
            M::declaration().model_identifier
        ));
    }
    for variable in saved::<M>() {
        let value = match variable.value {
            Value::Real { .. } => VariableValue::Real(input.f64()?),
            Value::Integer { .. } | Value::Enumeration { .. } => {
                VariableValue::Integer(input.i32()?)
            }
            Value::Boolean { .. } => VariableValue::Boolean(input.bool()?),
        };
        if !set(model, variable, value)? {
            return Err(format!(
                "serialized {} state holds a value of {} that the variable does not take",
                M::declaration().model_identifier,
                variable.name
            ));
        }
    }
    Ok(())
}

/// Sets `variable` to `value` through its setter; `Ok(false)` if the variable then reads back
/// another value (its setter did not take it), `Err` if it has no setter or another type.
fn set<M: Model>(
    model: &mut M,
    variable: &Variable<M>,
    value: VariableValue,
) -> Result<bool, String> {
    let taken = match (&variable.value, value) {
        (
            Value::Real {
                get,
                set: Some(set),
                ..
            },
            VariableValue::Real(v),
        ) => {
            set(model, v);
            get(model).to_bits() == v.to_bits()
        }
        (
            Value::Integer {
                get,
                set: Some(set),
                ..
            }
            | Value::Enumeration {
                get,
                set: Some(set),
                ..
            },
            VariableValue::Integer(v),
        ) => {
            set(model, v);
            get(model) == v
        }
        (
            Value::Boolean {
                get,
                set: Some(set),
                ..
            },
            VariableValue::Boolean(v),
        ) => {
            set(model, v);
            get(model) == v
        }
        _ => {
            return Err(format!(
                "{} cannot be set to {value:?} (not settable or of another type)",
                variable.name
            ));
        }
    };
    Ok(taken)
}

/// Sets the variable `name` of `model` through its setter, as a tool sets a start value (no
/// state-machine rules: for a model driven from Rust, presets, tests). Validation is the
/// caller's ([`Model::validate`]).
pub fn set_by_name<M: Model>(
    model: &mut M,
    name: &str,
    value: VariableValue,
) -> Result<(), String> {
    let declaration = M::declaration();
    let variable = declaration
        .variables
        .iter()
        .find(|variable| variable.name == name)
        .ok_or_else(|| format!("{} has no variable {name:?}", declaration.model_identifier))?;
    if set(model, variable, value)? {
        Ok(())
    } else {
        Err(format!("{name} does not take the value {value:?}"))
    }
}

/// Everything of `model` an FMU state holds: its variables ([`save`]), then what the model
/// saves beyond them ([`Model::save_internal_state`]).
pub fn save_model<M: Model>(model: &M, out: &mut StateWriter) {
    save(model, out);
    model.save_internal_state(out);
}

/// Reads what [`save_model`] wrote into `model` (one built by `M::new()`); on `Err` the model is
/// as it was.
pub fn load_model<M: Model>(model: &mut M, input: &mut StateReader<'_>) -> Result<(), String> {
    let mut restored = model.clone();
    load(&mut restored, input)?;
    restored.load_internal_state(input)?;
    *model = restored;
    Ok(())
}

/// What [`save_model`] wrote, read into a fresh `M::new()`.
pub fn loaded_model<M: Model>(input: &mut StateReader<'_>) -> Result<M, String> {
    let mut model = M::new();
    load(&mut model, input)?;
    model.load_internal_state(input)?;
    Ok(model)
}
