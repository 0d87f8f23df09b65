//! Decentralized design: each input-output pair gets its own subsystem of states, and the
//! couplings between subsystems are dropped (each channel is designed as if the other
//! subsystems stayed at their operating point).
//!
//! **The nearest-output rule.** A state belongs to the pair whose output it reaches in the
//! fewest steps through the structure of the linear model: state `j` reaches output `o` in 0
//! steps when `C[o, j] != 0`, and in `1 + k` steps when it drives (`A[i, j] != 0`) a state `i`
//! that reaches `o` in `k`. A state that reaches two paired outputs equally soon, or none, makes
//! the rule refuse (give the partition explicitly). On the CE150 at a trim this puts `x1`..`x4`
//! with `u1 -> psi` and `x5`..`x9` with `u2 -> phi`: the gyroscopic coupling of `x6` into `dx2`
//! is two steps from psi but one from phi, so it is cut, as docs/model.md section 10 explains.

use crate::LinearError;
use crate::state_space::StateSpace;

/// The number of steps from each state to output `o` through the model's structure (`None`:
/// never).
pub fn distances_to_output(model: &StateSpace, o: usize) -> Vec<Option<usize>> {
    let n = model.states.len();
    let mut distance: Vec<Option<usize>> = (0..n)
        .map(|j| (model.c[(o, j)] != 0.0).then_some(0))
        .collect();
    let mut frontier: Vec<usize> = (0..n).filter(|&j| distance[j] == Some(0)).collect();
    let mut steps = 0;
    while !frontier.is_empty() {
        steps += 1;
        let mut next = Vec::new();
        for &i in &frontier {
            for (j, d) in distance.iter_mut().enumerate() {
                if d.is_none() && model.a[(i, j)] != 0.0 {
                    *d = Some(steps);
                    next.push(j);
                }
            }
        }
        frontier = next;
    }
    distance
}

/// The states of each pair `(input, output)` by the nearest-output rule (indices into the
/// model's states, in order). A state that reaches no paired output belongs to no subsystem.
pub fn nearest_output(
    model: &StateSpace,
    pairs: &[(usize, usize)],
) -> Result<Vec<Vec<usize>>, LinearError> {
    let distances: Vec<Vec<Option<usize>>> = pairs
        .iter()
        .map(|&(_, o)| distances_to_output(model, o))
        .collect();
    let mut subsystems = vec![Vec::new(); pairs.len()];
    for j in 0..model.states.len() {
        let best = distances.iter().filter_map(|d| d[j]).min();
        let Some(best) = best else {
            continue;
        };
        let nearest: Vec<usize> = (0..pairs.len())
            .filter(|&p| distances[p][j] == Some(best))
            .collect();
        if nearest.len() > 1 {
            let outputs: Vec<&str> = nearest
                .iter()
                .map(|&p| model.outputs[pairs[p].1].as_str())
                .collect();
            return Err(LinearError(format!(
                "the state {} is {best} steps from each of {}: the nearest-output rule cannot \
                 place it; give the partition explicitly",
                model.states[j],
                outputs.join(" and ")
            )));
        }
        subsystems[nearest[0]].push(j);
    }
    Ok(subsystems)
}

/// The decentralized channel of pair `(input, output)` on `states`: the model restricted to
/// them (the couplings from every other state dropped).
pub fn channel(model: &StateSpace, states: &[usize], input: usize, output: usize) -> StateSpace {
    model.restrict(states, &[input], &[output])
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;

    fn names(prefix: &str, n: usize) -> Vec<String> {
        (1..=n).map(|i| format!("{prefix}{i}")).collect()
    }

    /// The structure of the CE150 at a trim with `x6 = 0` (docs/model.md section 2.1): which
    /// entries are non-zero is what matters here, the values are of the right order.
    fn ce150_like() -> StateSpace {
        let mut a = DMatrix::zeros(9, 9);
        let mut b = DMatrix::zeros(9, 2);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -7.7;
        a[(1, 1)] = -1.14;
        a[(1, 2)] = 28.6;
        a[(1, 5)] = -1.4; // gyroscopic: -k_gyro cos(x1) u1 / I_psi
        a[(2, 2)] = -10.0;
        a[(2, 3)] = 10.0;
        a[(3, 3)] = -10.0;
        b[(3, 0)] = 10.0;
        a[(4, 5)] = 1.0;
        a[(5, 5)] = -2.1;
        a[(5, 6)] = 4.4;
        a[(5, 8)] = -241.5;
        b[(5, 0)] = 7.7; // reaction torque
        a[(6, 6)] = -4.0;
        a[(6, 7)] = 4.0;
        a[(7, 7)] = -4.0;
        b[(7, 1)] = 4.0;
        a[(8, 8)] = -1.33;
        b[(8, 0)] = -0.03;
        let mut c = DMatrix::zeros(2, 9);
        c[(0, 0)] = 1.0;
        c[(1, 4)] = 1.0;
        StateSpace::new(
            names("x", 9),
            vec!["u1".into(), "u2".into()],
            vec!["psi".into(), "phi".into()],
            a,
            b,
            c,
            DMatrix::zeros(2, 2),
        )
        .unwrap()
    }

    #[test]
    fn the_ce150_splits_into_elevation_and_azimuth() {
        let model = ce150_like();
        let d = distances_to_output(&model, 0);
        assert_eq!(
            d,
            [
                Some(0),
                Some(1),
                Some(2),
                Some(3),
                None,
                Some(2),
                Some(3),
                Some(4),
                Some(3)
            ]
        );
        let parts = nearest_output(&model, &[(0, 0), (1, 1)]).unwrap();
        assert_eq!(parts, vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7, 8]]);
        // The elevation channel drops the gyroscopic term: its poles are the subsystem's.
        let g = channel(&model, &parts[0], 0, 0);
        assert_eq!(g.states, ["x1", "x2", "x3", "x4"]);
        assert_eq!(g.a, model.a.view((0, 0), (4, 4)).into_owned());
        // The full channel u1 -> psi differs (through x6 and x9).
        let all: Vec<usize> = (0..9).collect();
        let full = model.restrict(&all, &[0], &[0]);
        let w = 2.0;
        let (gd, gf) = (
            g.frequency_response(w).unwrap()[(0, 0)],
            full.frequency_response(w).unwrap()[(0, 0)],
        );
        assert!((gd - gf).norm() > 1e-3 * gd.norm(), "{gd} {gf}");
    }

    #[test]
    fn a_tie_is_refused() {
        let mut model = ce150_like();
        // x6 one step from psi too: equally near both outputs.
        model.a[(0, 5)] = 1.0;
        let e = nearest_output(&model, &[(0, 0), (1, 1)]).unwrap_err();
        assert!(
            e.0.contains("x6 is 1 steps from each of psi and phi"),
            "{}",
            e.0
        );
    }
}
