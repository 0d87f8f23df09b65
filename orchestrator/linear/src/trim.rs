//! Newton's method for a trim (a steady state): `r(z) = 0` for as many unknowns as equations,
//! with the residual's Jacobian supplied by the caller (from the FMU's directional derivatives
//! or finite differences: this module computes none).
//!
//! Damped: each Newton step is halved until `|r|^2` decreases (at most 30 halvings), so a start
//! far from the solution does not throw the iteration away. It ends when a step is below the
//! resolution of the unknowns (`4 eps (1 + |z|)` in the max norm) or the residual is exactly
//! zero, and the result is accepted when `max |r_i| <= tolerance`. A Jacobian whose smallest
//! singular value is below `1e-12` of its largest is singular: the error names the unknowns of
//! the direction the equations do not determine (the right singular vector of the smallest
//! singular value), which says what to hold or fix.

use nalgebra::{DMatrix, DVector};

use crate::LinearError;

/// The residual and its Jacobian (equations x unknowns) at `z`.
pub type Residual<'a> = dyn FnMut(&[f64]) -> Result<(Vec<f64>, DMatrix<f64>), LinearError> + 'a;

/// Options of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOptions {
    pub max_iterations: usize,
    /// The largest residual component accepted at the end.
    pub tolerance: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-9,
        }
    }
}

/// A converged trim.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub z: Vec<f64>,
    /// The residual at `z`.
    pub residual: Vec<f64>,
    pub iterations: usize,
}

/// The ratio of the smallest to the largest singular value below which the Jacobian is singular.
const SINGULAR: f64 = 1e-12;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn squared(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// The names of the largest components of `v` (at least a third of the largest).
fn direction(v: &DVector<f64>, names: &[String]) -> String {
    let largest = v.amax();
    let mut parts: Vec<(f64, &str)> = v
        .iter()
        .zip(names)
        .filter(|(x, _)| x.abs() >= largest / 3.0)
        .map(|(x, n)| (*x, n.as_str()))
        .collect();
    parts.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
    parts
        .iter()
        .map(|(x, n)| format!("{n} ({x:+.2})"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Solves `r(z) = 0` from `z0`; `unknowns` and `equations` name the components for messages.
pub fn solve(
    residual: &mut Residual<'_>,
    z0: &[f64],
    unknowns: &[String],
    equations: &[String],
    options: NewtonOptions,
) -> Result<Solution, LinearError> {
    let n = z0.len();
    if unknowns.len() != n || equations.len() != n {
        return Err(LinearError(format!(
            "the trim has {} equations ({}) for {} unknowns ({}): hold as many outputs or \
             states as there are free inputs",
            equations.len(),
            equations.join(", "),
            unknowns.len(),
            unknowns.join(", ")
        )));
    }
    let mut z = z0.to_vec();
    let (mut r, mut jacobian) = residual(&z)?;
    for iteration in 0..options.max_iterations {
        if r.iter().any(|x| !x.is_finite()) {
            return Err(LinearError(format!(
                "the trim equations are not finite at iteration {iteration} (z = {z:?})"
            )));
        }
        if max_abs(&r) == 0.0 {
            return Ok(Solution {
                z,
                residual: r,
                iterations: iteration,
            });
        }
        let svd = jacobian.clone().svd(true, true);
        let values = &svd.singular_values;
        let (high, low) = (values.max(), values.min());
        // NaN singular values count as singular too.
        if low.is_nan() || low <= SINGULAR * high {
            let which = values.imin();
            let free = match &svd.v_t {
                Some(v_t) => direction(&v_t.row(which).transpose(), unknowns),
                None => String::new(),
            };
            return Err(LinearError(format!(
                "the trim's Jacobian is singular (smallest singular value {low:.3e} of largest \
                 {high:.3e}) at iteration {iteration}: the equations do not determine the \
                 direction {free}; hold one of those (--trim) or free another input"
            )));
        }
        let step = svd
            .solve(&DVector::from_column_slice(&r), 0.0)
            .map_err(|e| LinearError(format!("the Newton step: {e}")))?;
        let before = squared(&r);
        let mut factor = 1.0;
        let mut accepted = None;
        for _ in 0..=30 {
            let candidate: Vec<f64> = z
                .iter()
                .zip(step.iter())
                .map(|(z, s)| z - factor * s)
                .collect();
            let (r_new, j_new) = residual(&candidate)?;
            if r_new.iter().all(|x| x.is_finite()) && squared(&r_new) < before {
                accepted = Some((candidate, r_new, j_new));
                break;
            }
            factor *= 0.5;
        }
        let Some((candidate, r_new, j_new)) = accepted else {
            // No decrease along the Newton direction: at the resolution of the unknowns this
            // is convergence; otherwise a local minimum of |r| that is not a root.
            return finish(
                z,
                r,
                iteration,
                unknowns,
                equations,
                options,
                "no step decreases it",
            );
        };
        let moved = z
            .iter()
            .zip(&candidate)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let size = 1.0 + max_abs(&candidate);
        z = candidate;
        r = r_new;
        jacobian = j_new;
        if moved <= 4.0 * f64::EPSILON * size {
            return finish(
                z,
                r,
                iteration + 1,
                unknowns,
                equations,
                options,
                "the step vanished",
            );
        }
    }
    finish(
        z,
        r,
        options.max_iterations,
        unknowns,
        equations,
        NewtonOptions {
            tolerance: -1.0,
            ..options
        },
        &format!("{} iterations", options.max_iterations),
    )
}

fn finish(
    z: Vec<f64>,
    r: Vec<f64>,
    iterations: usize,
    _unknowns: &[String],
    equations: &[String],
    options: NewtonOptions,
    why: &str,
) -> Result<Solution, LinearError> {
    let worst = max_abs(&r);
    if worst <= options.tolerance {
        return Ok(Solution {
            z,
            residual: r,
            iterations,
        });
    }
    let which = r
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map_or(0, |(i, _)| i);
    Err(LinearError(format!(
        "the trim did not converge ({why}): the largest residual is {worst:.3e} in {} after {iterations} \
         iterations; give a --guess nearer the steady state",
        equations.get(which).map_or("?", String::as_str)
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn newton_finds_the_root_of_a_nonlinear_system_to_the_last_bits() {
        // x^2 + y^2 = 4, x y = 1: a root near (1.93, 0.52).
        let mut r = |z: &[f64]| {
            let (x, y) = (z[0], z[1]);
            Ok((
                vec![x * x + y * y - 4.0, x * y - 1.0],
                DMatrix::from_row_slice(2, 2, &[2.0 * x, 2.0 * y, y, x]),
            ))
        };
        let s = solve(
            &mut r,
            &[2.0, 0.3],
            &names(&["x", "y"]),
            &names(&["c", "h"]),
            NewtonOptions::default(),
        )
        .unwrap();
        let (x, y) = (s.z[0], s.z[1]);
        assert!((x * x + y * y - 4.0).abs() < 1e-14 && (x * y - 1.0).abs() < 1e-15);
        let exact = (2.0 + 3f64.sqrt()).sqrt();
        assert!((x - exact).abs() < 1e-14, "{x} {exact}");
    }

    #[test]
    fn a_far_start_is_damped_into_convergence() {
        // atan(x) = 0 diverges undamped from |x| > 1.39.
        let mut r = |z: &[f64]| {
            Ok((
                vec![z[0].atan()],
                DMatrix::from_element(1, 1, 1.0 / (1.0 + z[0] * z[0])),
            ))
        };
        let s = solve(
            &mut r,
            &[10.0],
            &names(&["x"]),
            &names(&["r"]),
            NewtonOptions::default(),
        )
        .unwrap();
        assert!(s.z[0].abs() < 1e-15, "{}", s.z[0]);
    }

    #[test]
    fn singular_and_non_converging_problems_name_what_is_wrong() {
        // y does not enter: the direction y is free.
        let mut r = |z: &[f64]| {
            Ok((
                vec![z[0] - 1.0, 2.0 * (z[0] - 1.0)],
                DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 2.0, 0.0]),
            ))
        };
        let e = solve(
            &mut r,
            &[0.0, 0.0],
            &names(&["x", "y"]),
            &names(&["a", "b"]),
            NewtonOptions::default(),
        )
        .unwrap_err();
        assert!(
            e.0.contains("singular") && e.0.contains("y (+1.00)") || e.0.contains("y (-1.00)"),
            "{}",
            e.0
        );
        // x^2 + 1 = 0 has no real root: the iteration stalls at the minimum of |r|.
        let mut r = |z: &[f64]| {
            Ok((
                vec![z[0] * z[0] + 1.0],
                DMatrix::from_element(1, 1, 2.0 * z[0]),
            ))
        };
        let e = solve(
            &mut r,
            &[0.5],
            &names(&["x"]),
            &names(&["der(x)"]),
            NewtonOptions::default(),
        )
        .unwrap_err();
        assert!(
            e.0.contains("did not converge") && e.0.contains("der(x)"),
            "{}",
            e.0
        );
        // More equations than unknowns.
        let mut r = |_: &[f64]| Ok((vec![0.0], DMatrix::zeros(1, 1)));
        let e = solve(
            &mut r,
            &[0.0],
            &names(&["x"]),
            &names(&["a", "b"]),
            NewtonOptions::default(),
        )
        .unwrap_err();
        assert!(e.0.contains("2 equations"), "{}", e.0);
    }
}
