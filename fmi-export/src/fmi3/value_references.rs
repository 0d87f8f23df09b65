//! FMI 3.0 value references, derived from the FMI 2.0 ones of the same declaration.
//!
//! FMI 2.0 numbers value references per base type (the FISC's Real `x[1]`, Boolean `adapt` and
//! Enumeration `switching` all have 1); FMI 3.0 requires them unique across every variable, and
//! an independent variable `time`. So, for FMI 3.0:
//! - every Real keeps its value reference, and `der(NAME)` keeps its own (after the largest
//!   Real): a Float64 call passes the host's value references to the core unchanged (the hot
//!   path translates nothing);
//! - `time` comes next: [`time`], one past the last `der(...)` (or the largest Real);
//! - every other variable (Integer, Enumeration, Boolean), in declaration order, follows:
//!   `time() + 1 + k` for the `k`-th of them ([`of_index`]). Their calls (`fmi3GetInt32`,
//!   `fmi3GetInt64` for Enumerations, `fmi3GetBoolean`) translate a value reference back to the
//!   FMI 2.0 one by [`declared`].

use crate::declaration::Value;
use crate::model::Model;

/// The value reference of `time`.
pub fn time<M: Model>() -> u32 {
    let d = M::declaration();
    d.derivative_value_reference(d.state_count())
}

fn is_real<M>(value: &Value<M>) -> bool {
    matches!(value, Value::Real { .. })
}

/// The FMI 3.0 value reference of the declaration's variable `i`.
pub fn of_index<M: Model>(i: usize) -> u32 {
    let variables = M::declaration().variables;
    match variables.get(i) {
        Some(v) if is_real(&v.value) => v.value_reference,
        _ => {
            let before = variables
                .iter()
                .take(i)
                .filter(|v| !is_real(&v.value))
                .count();
            time::<M>() + 1 + before as u32
        }
    }
}

/// The FMI 3.0 value reference of the declared variable (or `der(...)` of a state) `name`.
pub fn by_name<M: Model>(name: &str) -> Option<u32> {
    let d = M::declaration();
    if let Some(i) = d.variables.iter().position(|v| v.name == name) {
        return Some(of_index::<M>(i));
    }
    let me = d.model_exchange.as_ref()?;
    me.states
        .iter()
        .position(|s| format!("der({})", s.variable) == name)
        .map(|i| d.derivative_value_reference(i))
}

/// The declaration index of the non-Real variable with FMI 3.0 value reference `vr`.
pub fn declared<M: Model>(vr: u32) -> Option<usize> {
    let k = vr.checked_sub(time::<M>() + 1)? as usize;
    M::declaration()
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| !is_real(&v.value))
        .nth(k)
        .map(|(i, _)| i)
}

/// The names the declared output `i` depends on (`<Output dependencies>` and
/// `fmi3GetVariableDependencies`: one place for both).
pub fn output_dependencies<M: Model>(i: usize) -> &'static [&'static str] {
    M::declaration()
        .variables
        .get(i)
        .map_or(&[], |v| v.depends_on)
}

/// The names `der(states[i])` depends on (`<ContinuousStateDerivative dependencies>` and
/// `fmi3GetVariableDependencies`).
pub fn derivative_dependencies<M: Model>(i: usize) -> &'static [&'static str] {
    M::declaration()
        .model_exchange
        .as_ref()
        .and_then(|me| me.states.get(i))
        .map_or(&[], |s| s.derivative_depends_on)
}
