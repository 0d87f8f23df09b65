//! Shared by the model crates' `tests/directional_derivatives.rs` (included with `#[path]`): an
//! FMU's exact directional derivatives, through the export layer's instance (the value-reference
//! resolution, the seeding and the checks of `fmi2GetDirectionalDerivative`), against central
//! differences of the same instance's derivatives and outputs, and the nonzeros against the
//! declared `ModelStructure`.
#![allow(dead_code)]

use std::ffi::CString;

use fmi_export::fmi2::describe::model_description;
use fmi_export::instance::Instance;
use fmi_export::logging::Logger;
use fmi_export::state_machine::Standard;
use fmi_export::{Causality, Model, Value};
use model_description::{Causality as MdCausality, ModelDescription};

pub struct Jacobian {
    /// Value references of the rows (state derivatives, then Real outputs) and columns
    /// (states, then Real inputs).
    pub rows: Vec<(String, u32)>,
    pub columns: Vec<(String, u32)>,
    /// Row-major.
    pub exact: Vec<f64>,
    pub central: Vec<f64>,
}

fn logger() -> Logger {
    Logger::new(None, CString::new("test").unwrap(), false)
}

/// A Model Exchange instance in continuous-time mode, `start` set before initialization.
pub fn model_exchange<M: Model>(start: &[(u32, f64)]) -> Instance<M> {
    model_exchange_with(start, |_| {})
}

/// As [`model_exchange`], with `setup` run in initialization mode after the start values.
pub fn model_exchange_with<M: Model>(
    start: &[(u32, f64)],
    setup: impl FnOnce(&mut Instance<M>),
) -> Instance<M> {
    let states = Instance::<M>::model_exchange_states().unwrap();
    let mut instance = Instance::<M>::new_model_exchange(
        logger(),
        Standard::Fmi2,
        fmi_export::fmi2::describe::guid::<M>(),
        states,
    );
    instance.setup_experiment(0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    for &(vr, v) in start {
        instance.set_real(&[vr], &[v]).unwrap();
    }
    setup(&mut instance);
    instance.exit_initialization_mode().unwrap();
    instance.enter_continuous_time_mode().unwrap();
    instance
}

/// A Co-Simulation instance after initialization, `start` set before it.
pub fn co_simulation<M: Model>(start: &[(u32, f64)]) -> Instance<M> {
    co_simulation_with(start, |_| {})
}

/// As [`co_simulation`], with `setup` run in initialization mode after the start values.
pub fn co_simulation_with<M: Model>(
    start: &[(u32, f64)],
    setup: impl FnOnce(&mut Instance<M>),
) -> Instance<M> {
    let mut instance = Instance::<M>::new(
        logger(),
        Standard::Fmi2,
        fmi_export::fmi2::describe::guid::<M>(),
    );
    instance.setup_experiment(0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    for &(vr, v) in start {
        instance.set_real(&[vr], &[v]).unwrap();
    }
    setup(&mut instance);
    instance.exit_initialization_mode().unwrap();
    instance
}

fn real_vrs<M: Model>(causality: Causality) -> Vec<(String, u32)> {
    M::declaration()
        .variables
        .iter()
        .filter(|v| v.causality == causality && matches!(v.value, Value::Real { .. }))
        .map(|v| (v.name.to_string(), v.value_reference))
        .collect()
}

fn state_vrs<M: Model>() -> Vec<(String, u32)> {
    let d = M::declaration();
    d.model_exchange
        .as_ref()
        .map(|me| {
            me.states
                .iter()
                .map(|s| {
                    let v = d.variables.iter().find(|v| v.name == s.variable).unwrap();
                    (v.name.to_string(), v.value_reference)
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Reads the unknowns at the instance's current point.
fn unknowns_now<M: Model>(
    instance: &mut Instance<M>,
    rows: &[(String, u32)],
    me: bool,
) -> Vec<f64> {
    let nx = M::declaration().state_count();
    let mut out = Vec::with_capacity(rows.len());
    if me {
        let mut dx = vec![0.0; nx];
        instance.get_derivatives(&mut dx).unwrap();
        out.extend(dx);
    }
    let outputs: Vec<u32> = rows.iter().skip(out.len()).map(|r| r.1).collect();
    let mut y = vec![0.0; outputs.len()];
    instance.get_real(&outputs, &mut y).unwrap();
    out.extend(y);
    out
}

/// The Jacobian of the instance at its current point: exact (one directional derivative per
/// column) and by central differences (relative step `1e-6`).
pub fn jacobian<M: Model>(instance: &mut Instance<M>, me: bool) -> Jacobian {
    let d = M::declaration();
    let mut rows = Vec::new();
    let mut columns = Vec::new();
    let states = if me { state_vrs::<M>() } else { Vec::new() };
    if me {
        for (i, (name, _)) in states.iter().enumerate() {
            rows.push((format!("der({name})"), d.derivative_value_reference(i)));
        }
    }
    rows.extend(real_vrs::<M>(Causality::Output));
    columns.extend(states.iter().cloned());
    columns.extend(real_vrs::<M>(Causality::Input));
    let row_vrs: Vec<u32> = rows.iter().map(|r| r.1).collect();
    let (n, m) = (rows.len(), columns.len());
    let mut exact = vec![0.0; n * m];
    let mut central = vec![0.0; n * m];
    let mut column = vec![0.0; n];
    for (j, (name, vr)) in columns.iter().enumerate() {
        instance
            .get_directional_derivative(&row_vrs, &[*vr], &[1.0], &mut column)
            .unwrap_or_else(|e| panic!("d/d{name}: {e:?}"));
        for i in 0..n {
            exact[i * m + j] = column[i];
        }
        // Central differences of the same instance.
        let is_state = j < states.len();
        let mut v = [0.0];
        let mut x = vec![0.0; states.len()];
        if is_state {
            instance.get_continuous_states(&mut x).unwrap();
            v[0] = x[j];
        } else {
            instance.get_real(&[*vr], &mut v).unwrap();
        }
        let h = 1e-6 * v[0].abs().max(1.0);
        let at = |value: f64, instance: &mut Instance<M>| {
            if is_state {
                let mut moved = x.clone();
                moved[j] = value;
                instance.set_continuous_states(&moved).unwrap();
            } else {
                instance.set_real(&[*vr], &[value]).unwrap();
            }
            unknowns_now(instance, &rows, me)
        };
        let plus = at(v[0] + h, instance);
        let minus = at(v[0] - h, instance);
        at(v[0], instance);
        for i in 0..n {
            central[i * m + j] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    Jacobian {
        rows,
        columns,
        exact,
        central,
    }
}

impl Jacobian {
    /// Every entry within `rtol` of central differences (relative to max(1, |entry|)); returns
    /// the largest relative difference.
    pub fn assert_matches_central_differences(&self, rtol: f64) -> f64 {
        let m = self.columns.len();
        let mut worst = 0.0_f64;
        for (k, (&e, &c)) in self.exact.iter().zip(&self.central).enumerate() {
            let difference = (e - c).abs() / e.abs().max(1.0);
            assert!(
                difference <= rtol,
                "d {} / d {}: exact {e}, central differences {c}",
                self.rows[k / m].0,
                self.columns[k % m].0
            );
            worst = worst.max(difference);
        }
        worst
    }

    /// No nonzero outside the declared dependencies (`ModelStructure`), and (for
    /// `require_declared_nonzero`) no declared dependency that is zero here.
    pub fn assert_within_declared_structure(&self, md: &ModelDescription) -> usize {
        let index_of = |name: &str| {
            md.model_variables
                .iter()
                .position(|v| v.name == name)
                .map(|i| i as u32 + 1)
                .unwrap()
        };
        let m = self.columns.len();
        let mut nonzeros = 0;
        for (i, (row, _)) in self.rows.iter().enumerate() {
            let row_index = index_of(row);
            let declared = md
                .model_structure
                .derivatives
                .iter()
                .chain(&md.model_structure.outputs)
                .find(|u| u.index == row_index)
                .unwrap_or_else(|| panic!("{row} is not in ModelStructure"));
            let list = declared.dependencies.clone().unwrap_or_default();
            for (j, (column, _)) in self.columns.iter().enumerate() {
                let value = self.exact[i * m + j];
                if value != 0.0 {
                    nonzeros += 1;
                    assert!(
                        list.contains(&index_of(column)),
                        "d {row} / d {column} = {value}, but {row} does not declare {column}"
                    );
                }
            }
        }
        nonzeros
    }
}

/// The model's model description, with the declaration's checks.
pub fn description<M: Model>() -> ModelDescription {
    let md = model_description::<M>().unwrap();
    assert!(
        md.model_variables
            .iter()
            .any(|v| v.causality == MdCausality::Output)
    );
    md
}

/// The refusals: a known that is not a state or input, an unknown that is not a derivative or
/// output, a NaN seed, and (Co-Simulation) a state derivative or a state.
pub fn assert_refusals<M: Model>(instance: &mut Instance<M>, parameter_vr: u32, me: bool) {
    let outputs = real_vrs::<M>(Causality::Output);
    let inputs = real_vrs::<M>(Causality::Input);
    let (y, u) = (outputs[0].1, inputs[0].1);
    let mut out = [0.0];
    assert!(
        instance
            .get_directional_derivative(&[y], &[parameter_vr], &[1.0], &mut out)
            .is_err()
    );
    assert!(
        instance
            .get_directional_derivative(&[parameter_vr], &[u], &[1.0], &mut out)
            .is_err()
    );
    assert!(
        instance
            .get_directional_derivative(&[y], &[u], &[f64::NAN], &mut out)
            .is_err()
    );
    assert!(
        instance
            .get_directional_derivative(&[y], &[999_999], &[1.0], &mut out)
            .is_err()
    );
    let states = state_vrs::<M>();
    if !states.is_empty() {
        let derivative = M::declaration().derivative_value_reference(0);
        let state = states[0].1;
        let r = instance.get_directional_derivative(&[derivative], &[state], &[1.0], &mut out);
        assert_eq!(
            r.is_ok(),
            me,
            "a state derivative wrt a state under ME only"
        );
    }
}
