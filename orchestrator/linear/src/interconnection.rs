//! Linear models of connected components: the components' own linear models stacked, every
//! connection closed (`u_to = y_from`), and a connection broken to read its loop.
//!
//! **Breaking a loop.** A controller's output `c` feeds a plant input `u`. Cut that connection,
//! drive `u` from outside and read `c` with every other connection closed: `c = T(s) u`. In
//! the negative-feedback convention of [`crate::frequency`] (closed loop `1 / (1 + L)`) the
//! loop transfer function at that input is `L = -T` (the controller's own minus sign, its
//! `r - y`, is inside `T`). Its margins say how much gain or delay the loop at that input
//! tolerates with the other loops closed; the closed-loop poles are the eigenvalues of the
//! model with every connection closed.

use serde::Serialize;

use crate::LinearError;
use crate::frequency::{Margins, log_grid, margins};
use crate::state_space::StateSpace;

/// A component's linear model, its variables named without the component.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub name: String,
    pub model: StateSpace,
}

/// `from.output -> to.input`, by component index and variable index in its model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from: (usize, usize),
    pub to: (usize, usize),
}

/// The components stacked: block-diagonal, names prefixed `component.`; nothing connected.
pub fn stack(components: &[Component]) -> Result<StateSpace, LinearError> {
    let (mut n, mut m, mut p) = (0, 0, 0);
    for c in components {
        n += c.model.states.len();
        m += c.model.inputs.len();
        p += c.model.outputs.len();
    }
    let mut a = nalgebra::DMatrix::zeros(n, n);
    let mut b = nalgebra::DMatrix::zeros(n, m);
    let mut cm = nalgebra::DMatrix::zeros(p, n);
    let mut d = nalgebra::DMatrix::zeros(p, m);
    let (mut states, mut inputs, mut outputs) = (Vec::new(), Vec::new(), Vec::new());
    let (mut i, mut j, mut k) = (0, 0, 0);
    for c in components {
        let s = &c.model;
        let (ni, mi, pi) = (s.states.len(), s.inputs.len(), s.outputs.len());
        a.view_mut((i, i), (ni, ni)).copy_from(&s.a);
        b.view_mut((i, j), (ni, mi)).copy_from(&s.b);
        cm.view_mut((k, i), (pi, ni)).copy_from(&s.c);
        d.view_mut((k, j), (pi, mi)).copy_from(&s.d);
        let prefix = |names: &[String]| {
            names
                .iter()
                .map(|v| format!("{}.{v}", c.name))
                .collect::<Vec<_>>()
        };
        states.extend(prefix(&s.states));
        inputs.extend(prefix(&s.inputs));
        outputs.extend(prefix(&s.outputs));
        i += ni;
        j += mi;
        k += pi;
    }
    StateSpace::new(states, inputs, outputs, a, b, cm, d)
}

/// The offsets of each component's inputs and outputs in the stacked model.
fn offsets(components: &[Component]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let (mut j, mut k) = (0, 0);
    for c in components {
        out.push((j, k));
        j += c.model.inputs.len();
        k += c.model.outputs.len();
    }
    out
}

/// The stacked model with `connections` closed (all inputs and outputs kept: a connected input
/// keeps its name as an additive input).
pub fn connect(
    components: &[Component],
    connections: &[Connection],
) -> Result<StateSpace, LinearError> {
    let stacked = stack(components)?;
    let offsets = offsets(components);
    let pairs: Vec<(usize, usize, f64)> = connections
        .iter()
        .map(|c| {
            (
                offsets[c.to.0].0 + c.to.1,
                offsets[c.from.0].1 + c.from.1,
                1.0,
            )
        })
        .collect();
    stacked.feedback(&pairs)
}

/// The loop broken at one connection.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BrokenLoop {
    /// `component.input` where the loop is cut (driven from outside).
    pub input: String,
    /// `component.output` that fed it (read).
    pub output: String,
    /// `L = -T`, SISO from `input` to `output`, every other connection closed.
    #[serde(skip)]
    pub transfer: StateSpace,
    pub margins: Margins,
}

/// The loop at connection `index` of `connections`, its margins over `[low, high]` rad/s.
pub fn break_loop(
    components: &[Component],
    connections: &[Connection],
    index: usize,
    (low, high): (f64, f64),
) -> Result<BrokenLoop, LinearError> {
    let cut = *connections
        .get(index)
        .ok_or_else(|| LinearError(format!("no connection {index}")))?;
    let others: Vec<Connection> = connections
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != index)
        .map(|(_, c)| *c)
        .collect();
    let open = connect(components, &others)?;
    let offsets = offsets(components);
    let input = offsets[cut.to.0].0 + cut.to.1;
    let output = offsets[cut.from.0].1 + cut.from.1;
    let all: Vec<usize> = (0..open.states.len()).collect();
    let mut transfer = open.restrict(&all, &[input], &[output]);
    transfer.c *= -1.0;
    transfer.d *= -1.0;
    let grid = log_grid(low, high);
    let m = margins(&mut |w| Ok(transfer.frequency_response(w)?[(0, 0)]), &grid)?;
    Ok(BrokenLoop {
        input: open.inputs[input].clone(),
        output: open.outputs[output].clone(),
        transfer,
        margins: m,
    })
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    /// Plant `y'' + 2 z w y' + w^2 y = k w^2 u` and a PI controller `c = Kp (r - y) + Ki I`,
    /// `dI = r - y`.
    fn plant_and_pi(kp: f64, ki: f64) -> (Vec<Component>, Vec<Connection>) {
        let (w, z, k) = (1.0, 0.5, 1.0);
        let plant = StateSpace::new(
            names(&["x1", "x2"]),
            names(&["u"]),
            names(&["y"]),
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            DMatrix::from_row_slice(2, 1, &[0.0, k * w * w]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let pi = StateSpace::new(
            names(&["I"]),
            names(&["r", "y"]),
            names(&["c"]),
            DMatrix::zeros(1, 1),
            DMatrix::from_row_slice(1, 2, &[1.0, -1.0]),
            DMatrix::from_element(1, 1, ki),
            DMatrix::from_row_slice(1, 2, &[kp, -kp]),
        )
        .unwrap();
        (
            vec![
                Component {
                    name: "plant".into(),
                    model: plant,
                },
                Component {
                    name: "controller".into(),
                    model: pi,
                },
            ],
            vec![
                Connection {
                    from: (1, 0),
                    to: (0, 0),
                },
                Connection {
                    from: (0, 0),
                    to: (1, 1),
                },
            ],
        )
    }

    #[test]
    fn the_closed_loop_poles_are_the_roots_of_the_characteristic_polynomial() {
        let (kp, ki) = (2.0, 1.0);
        let (components, connections) = plant_and_pi(kp, ki);
        let closed = connect(&components, &connections).unwrap();
        // s (s^2 + s + 1) + kp s + ki = s^3 + s^2 + (1 + kp) s + ki.
        let poles = closed.eigenvalues().unwrap();
        for p in &poles {
            let value = p * p * p + p * p + p * (1.0 + kp) + ki;
            assert!(value.norm() < 1e-12, "{p}: {value}");
        }
        assert_eq!(closed.states, ["plant.x1", "plant.x2", "controller.I"]);
    }

    #[test]
    fn the_loop_at_the_plant_input_is_the_controller_times_the_plant() {
        let (kp, ki) = (0.5, 1.0);
        let (components, connections) = plant_and_pi(kp, ki);
        let l = break_loop(&components, &connections, 0, (1e-2, 1e2)).unwrap();
        assert_eq!(
            (l.input.as_str(), l.output.as_str()),
            ("plant.u", "controller.c")
        );
        for w in [0.1, 1.0, 3.0] {
            let s = nalgebra::Complex::new(0.0, w);
            let expected = (s * kp + ki) / (s * (s * s + s + 1.0));
            let got = l.transfer.frequency_response(w).unwrap()[(0, 0)];
            assert!(
                (got - expected).norm() < 1e-12 * expected.norm(),
                "{w}: {got} {expected}"
            );
        }
        // With a gain g in the loop the characteristic polynomial is
        // s^3 + s^2 + (1 + g kp) s + g ki; it has roots +-j w where w^2 = g ki = 1 + g kp, so
        // g = 1 / (ki - kp) = 2 and w = sqrt(2): the gain margin and the phase crossover.
        let gm = l.margins.gain_margin.unwrap();
        let wpc = l.margins.phase_crossover.unwrap();
        assert!((gm - 2.0).abs() < 1e-12, "{gm}");
        assert!((wpc - 2f64.sqrt()).abs() < 1e-12, "{wpc}");
        // Stable at g = 1 (Routh: 1 x 1.5 > 1): a positive phase margin at |L| = 1.
        let wc = l.margins.gain_crossover.unwrap();
        let lc = l.transfer.frequency_response(wc).unwrap()[(0, 0)];
        assert!((lc.norm() - 1.0).abs() < 1e-12);
        let pm = l.margins.phase_margin_deg.unwrap();
        assert!(
            (pm - (180.0 + lc.arg().to_degrees())).abs() < 1e-9 && pm > 0.0,
            "{pm}"
        );
    }
}
