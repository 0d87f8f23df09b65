//! Operating points and linear models of anything with states, inputs and outputs that can be
//! evaluated and differentiated: the [`Plant`] trait (an ME FMU, a system of them, or a model in
//! a test). [`trim`] finds a steady state by Newton ([`crate::trim`]); [`linearize`] gives the
//! named [`StateSpace`] there; [`Linearization`] is the JSON the CLI writes.

use nalgebra::DMatrix;
use serde::Serialize;

use crate::LinearError;
use crate::state_space::StateSpace;
use crate::trim::{self, NewtonOptions};

/// A model to trim and linearize: `dx = f(x, u)`, `y = g(x, u)` at time `t` fixed.
pub trait Plant {
    fn states(&self) -> &[String];
    fn inputs(&self) -> &[String];
    fn outputs(&self) -> &[String];
    /// `f(x, u)` into `dx` and `g(x, u)` into `y`.
    fn evaluate(
        &mut self,
        x: &[f64],
        u: &[f64],
        dx: &mut [f64],
        y: &mut [f64],
    ) -> Result<(), LinearError>;
    /// The Jacobians at `(x, u)`: `A = df/dx`, `B = df/du`, `C = dg/dx`, `D = dg/du`.
    fn jacobians(&mut self, x: &[f64], u: &[f64]) -> Result<[DMatrix<f64>; 4], LinearError>;
}

/// A state, input or output by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variable {
    State(usize),
    Input(usize),
    Output(usize),
}

/// Finds the variable called `name` among the plant's states, inputs and outputs (in that
/// order: an output that is also a state is taken as the state).
pub fn variable(plant: &dyn Plant, name: &str) -> Result<Variable, LinearError> {
    if let Some(i) = plant.states().iter().position(|n| n == name) {
        return Ok(Variable::State(i));
    }
    if let Some(i) = plant.inputs().iter().position(|n| n == name) {
        return Ok(Variable::Input(i));
    }
    if let Some(i) = plant.outputs().iter().position(|n| n == name) {
        return Ok(Variable::Output(i));
    }
    Err(LinearError(format!(
        "no state, input or output \"{name}\" (states {}; inputs {}; outputs {})",
        list(plant.states()),
        list(plant.inputs()),
        list(plant.outputs())
    )))
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

/// A steady state or a point on a trajectory: the states and every input.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OperatingPoint {
    pub x: Vec<f64>,
    pub u: Vec<f64>,
    /// The outputs there.
    pub y: Vec<f64>,
    /// The state derivatives there (zero at a trim, to the tolerance).
    pub dx: Vec<f64>,
}

/// What a trim asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimRequest {
    /// `(variable, value)` held: a held state or output is an equation, a held input is fixed.
    pub held: Vec<(Variable, f64)>,
    /// The inputs that are unknowns (a free input not held); the other inputs stay at `u0`.
    pub free_inputs: Vec<usize>,
    /// The start of the iteration.
    pub x0: Vec<f64>,
    pub u0: Vec<f64>,
    pub options: NewtonOptions,
}

/// The steady state `dx = 0` with the held variables at their values; the unknowns are every
/// state and the free inputs.
pub fn trim(plant: &mut dyn Plant, request: &TrimRequest) -> Result<OperatingPoint, LinearError> {
    let nx = plant.states().len();
    let ny = plant.outputs().len();
    let mut x0 = request.x0.clone();
    let mut u0 = request.u0.clone();
    let mut free = request.free_inputs.clone();
    let mut equations: Vec<String> = plant.states().iter().map(|s| format!("der({s})")).collect();
    let mut held_rows = Vec::new();
    for &(variable, value) in &request.held {
        match variable {
            Variable::Input(i) => {
                u0[i] = value;
                free.retain(|&j| j != i);
            }
            Variable::State(i) => {
                x0[i] = value;
                equations.push(format!("{} = {value}", plant.states()[i]));
                held_rows.push((variable, value));
            }
            Variable::Output(i) => {
                equations.push(format!("{} = {value}", plant.outputs()[i]));
                held_rows.push((variable, value));
            }
        }
    }
    let mut unknowns: Vec<String> = plant.states().to_vec();
    unknowns.extend(free.iter().map(|&i| plant.inputs()[i].clone()));
    let mut z0 = x0.clone();
    z0.extend(free.iter().map(|&i| u0[i]));
    let u_fixed = u0.clone();
    let split = |z: &[f64]| {
        let x = z[..nx].to_vec();
        let mut u = u_fixed.clone();
        for (k, &i) in free.iter().enumerate() {
            u[i] = z[nx + k];
        }
        (x, u)
    };
    let rows = nx + held_rows.len();
    let mut residual = |z: &[f64]| -> Result<(Vec<f64>, DMatrix<f64>), LinearError> {
        let (x, u) = split(z);
        let mut dx = vec![0.0; nx];
        let mut y = vec![0.0; ny];
        plant.evaluate(&x, &u, &mut dx, &mut y)?;
        let [a, b, c, _d] = plant.jacobians(&x, &u)?;
        let d = &_d;
        let mut r = dx.clone();
        let mut j = DMatrix::zeros(rows, z.len());
        for i in 0..nx {
            for k in 0..nx {
                j[(i, k)] = a[(i, k)];
            }
            for (f, &input) in free.iter().enumerate() {
                j[(i, nx + f)] = b[(i, input)];
            }
        }
        for (row, &(variable, value)) in held_rows.iter().enumerate() {
            let i = nx + row;
            match variable {
                Variable::State(s) => {
                    r.push(x[s] - value);
                    j[(i, s)] = 1.0;
                }
                Variable::Output(o) => {
                    r.push(y[o] - value);
                    for k in 0..nx {
                        j[(i, k)] = c[(o, k)];
                    }
                    for (f, &input) in free.iter().enumerate() {
                        j[(i, nx + f)] = d[(o, input)];
                    }
                }
                Variable::Input(_) => {}
            }
        }
        Ok((r, j))
    };
    let solution = trim::solve(&mut residual, &z0, &unknowns, &equations, request.options)?;
    let (x, u) = split(&solution.z);
    point(plant, x, u)
}

/// The operating point of `plant` at `(x, u)` (outputs and derivatives evaluated there).
pub fn point(
    plant: &mut dyn Plant,
    x: Vec<f64>,
    u: Vec<f64>,
) -> Result<OperatingPoint, LinearError> {
    let mut dx = vec![0.0; plant.states().len()];
    let mut y = vec![0.0; plant.outputs().len()];
    plant.evaluate(&x, &u, &mut dx, &mut y)?;
    Ok(OperatingPoint { x, u, y, dx })
}

/// The linear model at `point` from the inputs `inputs` to the outputs `outputs` (indices; the
/// other inputs are held at the operating point).
pub fn linearize(
    plant: &mut dyn Plant,
    point: &OperatingPoint,
    inputs: &[usize],
    outputs: &[usize],
) -> Result<StateSpace, LinearError> {
    let [a, b, c, d] = plant.jacobians(&point.x, &point.u)?;
    let all: Vec<usize> = (0..plant.states().len()).collect();
    let full = StateSpace::new(
        plant.states().to_vec(),
        plant.inputs().to_vec(),
        plant.outputs().to_vec(),
        a,
        b,
        c,
        d,
    )?;
    Ok(full.restrict(&all, inputs, outputs))
}

/// The JSON of `orchestrator linearize --output-file`: the names, the operating point, the
/// matrices as row-major lists and the eigenvalues as `[re, im]` pairs.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Linearization {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub operating_point: OperatingPointJson,
    pub A: Vec<Vec<f64>>,
    pub B: Vec<Vec<f64>>,
    pub C: Vec<Vec<f64>>,
    pub D: Vec<Vec<f64>>,
    pub eigenvalues: Vec<[f64; 2]>,
    /// How the Jacobians were obtained (`directional derivatives` or `central differences`).
    pub jacobian: String,
}

/// The operating point in the JSON: every state, and the linearization's inputs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OperatingPointJson {
    /// Where it is: `trim` or `t = T`.
    pub kind: String,
    pub x: Vec<f64>,
    /// The values of the model's `inputs`.
    pub u: Vec<f64>,
    /// Every input of the plant by name (the held ones too).
    pub all_inputs: Vec<(String, f64)>,
    /// The outputs by name.
    pub y: Vec<(String, f64)>,
    /// `max |dx|` there.
    pub max_abs_derivative: f64,
}

/// A matrix as row-major nested lists.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

impl Linearization {
    pub fn new(
        model: &StateSpace,
        plant: &dyn Plant,
        point: &OperatingPoint,
        kind: &str,
        jacobian: &str,
    ) -> Result<Self, LinearError> {
        let u = model
            .inputs
            .iter()
            .map(|name| {
                plant
                    .inputs()
                    .iter()
                    .position(|n| n == name)
                    .map(|i| point.u[i])
                    .ok_or_else(|| LinearError(format!("no input {name}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            states: model.states.clone(),
            inputs: model.inputs.clone(),
            outputs: model.outputs.clone(),
            operating_point: OperatingPointJson {
                kind: kind.to_string(),
                x: point.x.clone(),
                u,
                all_inputs: plant
                    .inputs()
                    .iter()
                    .cloned()
                    .zip(point.u.iter().copied())
                    .collect(),
                y: plant
                    .outputs()
                    .iter()
                    .cloned()
                    .zip(point.y.iter().copied())
                    .collect(),
                max_abs_derivative: point.dx.iter().fold(0.0, |m, v| m.max(v.abs())),
            },
            A: rows(&model.a),
            B: rows(&model.b),
            C: rows(&model.c),
            D: rows(&model.d),
            eigenvalues: model.eigenvalues()?.iter().map(|e| [e.re, e.im]).collect(),
            jacobian: jacobian.to_string(),
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A pendulum with a torque input and a quadratic actuator: `dx1 = x2`,
    /// `dx2 = -sin(x1) - 0.5 x2 + u^2 + 0.2 u`, `y = x1`; analytic Jacobians.
    pub(crate) struct Pendulum {
        pub names: [Vec<String>; 3],
    }

    impl Pendulum {
        pub(crate) fn new() -> Self {
            Self {
                names: [
                    vec!["x1".into(), "x2".into()],
                    vec!["u".into(), "d".into()],
                    vec!["y".into()],
                ],
            }
        }
    }

    impl Plant for Pendulum {
        fn states(&self) -> &[String] {
            &self.names[0]
        }
        fn inputs(&self) -> &[String] {
            &self.names[1]
        }
        fn outputs(&self) -> &[String] {
            &self.names[2]
        }
        fn evaluate(
            &mut self,
            x: &[f64],
            u: &[f64],
            dx: &mut [f64],
            y: &mut [f64],
        ) -> Result<(), LinearError> {
            dx[0] = x[1];
            dx[1] = -x[0].sin() - 0.5 * x[1] + u[0] * u[0] + 0.2 * u[0] + u[1];
            y[0] = x[0];
            Ok(())
        }
        fn jacobians(&mut self, x: &[f64], u: &[f64]) -> Result<[DMatrix<f64>; 4], LinearError> {
            Ok([
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -x[0].cos(), -0.5]),
                DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 2.0 * u[0] + 0.2, 1.0]),
                DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
                DMatrix::zeros(1, 2),
            ])
        }
    }

    #[test]
    fn the_trim_holds_the_output_with_the_free_input_and_the_other_at_its_value() {
        let mut plant = Pendulum::new();
        let request = TrimRequest {
            held: vec![(variable(&plant, "y").unwrap(), 0.5)],
            free_inputs: vec![0, 1],
            x0: vec![0.0, 0.0],
            u0: vec![1.0, 0.0],
            options: NewtonOptions::default(),
        };
        // Two free inputs for one held output: one too many unknowns.
        let e = trim(&mut plant, &request).unwrap_err();
        assert!(
            e.0.contains("3 equations") && e.0.contains("4 unknowns"),
            "{}",
            e.0
        );
        let request = TrimRequest {
            held: vec![
                (variable(&plant, "y").unwrap(), 0.5),
                (variable(&plant, "d").unwrap(), 0.0),
            ],
            ..request
        };
        let op = trim(&mut plant, &request).unwrap();
        assert!((op.x[0] - 0.5).abs() < 1e-15 && op.x[1].abs() < 1e-15);
        let u = op.u[0];
        assert!((u * u + 0.2 * u - 0.5f64.sin()).abs() < 1e-15, "{u}");
        assert!(u > 0.0, "from u0 = 1 Newton finds the positive root");
        let model = linearize(&mut plant, &op, &[0], &[0]).unwrap();
        assert_eq!(model.inputs, ["u"]);
        assert_eq!(model.b[(1, 0)], 2.0 * u + 0.2);
        let json = Linearization::new(&model, &plant, &op, "trim", "analytic").unwrap();
        assert_eq!(json.A, vec![vec![0.0, 1.0], vec![-(0.5f64.cos()), -0.5]]);
        assert_eq!(json.operating_point.u, vec![u]);
        assert_eq!(json.eigenvalues.len(), 2);
        let text = serde_json::to_string(&json).unwrap();
        for key in [
            "\"states\"",
            "\"operating_point\"",
            "\"A\"",
            "\"D\"",
            "\"eigenvalues\"",
        ] {
            assert!(text.contains(key), "{key}");
        }
    }
}
