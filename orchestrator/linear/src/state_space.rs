//! A named continuous-time state-space model `dx = A x + B u`, `y = C x + D u` (deviations from
//! an operating point), with what a control engineer asks of it first: eigenvalues, the
//! frequency response `G(jw) = C (jw I - A)^-1 B + D`, sub-models, and the loop closed or
//! broken.

use nalgebra::{Complex, DMatrix, DVector, Schur};

use crate::LinearError;

/// A linear model with names for its states, inputs and outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// The most iterations the Schur decomposition may take (it converges in a few per eigenvalue).
const SCHUR_ITERATIONS: usize = 10_000;

impl StateSpace {
    /// A model from its matrices; the dimensions must agree with the names and every entry must
    /// be finite.
    pub fn new(
        states: Vec<String>,
        inputs: Vec<String>,
        outputs: Vec<String>,
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Result<Self, LinearError> {
        let (n, m, p) = (states.len(), inputs.len(), outputs.len());
        for (name, matrix, rows, columns) in [
            ("A", &a, n, n),
            ("B", &b, n, m),
            ("C", &c, p, n),
            ("D", &d, p, m),
        ] {
            if matrix.shape() != (rows, columns) {
                return Err(LinearError(format!(
                    "{name} is {}x{}, expected {rows}x{columns} ({n} states, {m} inputs, {p} \
                     outputs)",
                    matrix.nrows(),
                    matrix.ncols()
                )));
            }
            if let Some((k, v)) = matrix.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                // Column-major storage: entry k is (k % rows, k / rows).
                return Err(LinearError(format!(
                    "{name}[{}, {}] is {v}: the model is not finite there",
                    k % rows.max(1),
                    k / rows.max(1)
                )));
            }
        }
        Ok(Self {
            states,
            inputs,
            outputs,
            a,
            b,
            c,
            d,
        })
    }

    /// The eigenvalues of `A` (the poles), sorted by real part, then imaginary part.
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, LinearError> {
        eigenvalues(&self.a)
    }

    /// `G(jw)`, outputs x inputs.
    pub fn frequency_response(&self, w: f64) -> Result<DMatrix<Complex<f64>>, LinearError> {
        self.response_at(Complex::new(0.0, w))
    }

    /// `G(s) = C (s I - A)^-1 B + D`, outputs x inputs.
    pub fn response_at(&self, s: Complex<f64>) -> Result<DMatrix<Complex<f64>>, LinearError> {
        let n = self.states.len();
        let complex = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
        let mut g = complex(&self.d);
        if n == 0 {
            return Ok(g);
        }
        let shifted = DMatrix::from_diagonal_element(n, n, s) - complex(&self.a);
        let x = shifted
            .lu()
            .solve(&complex(&self.b))
            .ok_or_else(|| LinearError(format!("s I - A is singular at s = {s} (a pole)")))?;
        g += complex(&self.c) * x;
        Ok(g)
    }

    /// The index of input `name`.
    pub fn input(&self, name: &str) -> Result<usize, LinearError> {
        position(&self.inputs, name, "input")
    }

    /// The index of output `name`.
    pub fn output(&self, name: &str) -> Result<usize, LinearError> {
        position(&self.outputs, name, "output")
    }

    /// The index of state `name`.
    pub fn state(&self, name: &str) -> Result<usize, LinearError> {
        position(&self.states, name, "state")
    }

    /// The model restricted to `states`, `inputs` and `outputs` (indices): every coupling to
    /// the other states is dropped (`A` keeps the block of `states` only; the other states are
    /// held at their operating point). With all states it is the sub-model from those inputs to
    /// those outputs.
    pub fn restrict(&self, states: &[usize], inputs: &[usize], outputs: &[usize]) -> Self {
        let pick = |m: &DMatrix<f64>, rows: &[usize], columns: &[usize]| {
            DMatrix::from_fn(rows.len(), columns.len(), |i, j| m[(rows[i], columns[j])])
        };
        let names = |all: &[String], picked: &[usize]| {
            picked.iter().map(|&i| all[i].clone()).collect::<Vec<_>>()
        };
        Self {
            states: names(&self.states, states),
            inputs: names(&self.inputs, inputs),
            outputs: names(&self.outputs, outputs),
            a: pick(&self.a, states, states),
            b: pick(&self.b, states, inputs),
            c: pick(&self.c, outputs, states),
            d: pick(&self.d, outputs, inputs),
        }
    }

    /// The model with `u = k y + v` for the pairs `(input, output, k)` (output `output` fed
    /// back into input `input` with gain `k`; `k = -1` is unit negative feedback): the inputs
    /// stay (as `v`), the outputs stay. Refused when `I - D K` is singular (an algebraic loop
    /// with no solution).
    pub fn feedback(&self, pairs: &[(usize, usize, f64)]) -> Result<Self, LinearError> {
        let (m, p) = (self.inputs.len(), self.outputs.len());
        let mut k = DMatrix::zeros(m, p);
        for &(input, output, gain) in pairs {
            k[(input, output)] += gain;
        }
        // y = C x + D (K y + v)  =>  y = E (C x + D v), E = (I - D K)^-1.
        let e = (DMatrix::identity(p, p) - &self.d * &k)
            .try_inverse()
            .ok_or_else(|| {
                LinearError("I - D K is singular: the feedback has no solution".to_string())
            })?;
        let c = &e * &self.c;
        let d = &e * &self.d;
        let a = &self.a + &self.b * &k * &c;
        let b = &self.b + &self.b * &k * &d;
        Self::new(
            self.states.clone(),
            self.inputs.clone(),
            self.outputs.clone(),
            a,
            b,
            c,
            d,
        )
    }

    /// The state vector's entries as a vector (for operating points).
    pub fn zeros_state(&self) -> DVector<f64> {
        DVector::zeros(self.states.len())
    }
}

fn position(names: &[String], name: &str, what: &str) -> Result<usize, LinearError> {
    names.iter().position(|n| n == name).ok_or_else(|| {
        LinearError(format!(
            "no {what} \"{name}\" (the {what}s are {})",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        ))
    })
}

/// The eigenvalues of a square matrix, sorted by real part, then imaginary part.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LinearError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(LinearError("the matrix is not finite".to_string()));
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, SCHUR_ITERATIONS).ok_or_else(|| {
        LinearError("the eigenvalues did not converge (Schur decomposition)".to_string())
    })?;
    let mut values: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    values.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(prefix: &str, n: usize) -> Vec<String> {
        (1..=n).map(|i| format!("{prefix}{i}")).collect()
    }

    /// A mass-spring-damper `y'' + 2 z w y' + w^2 y = w^2 u`, `w = 2`, `z = 0.25`.
    fn oscillator() -> StateSpace {
        let (w, z) = (2.0, 0.25);
        StateSpace::new(
            names("x", 2),
            names("u", 1),
            names("y", 1),
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
            DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
    }

    #[test]
    fn eigenvalues_of_an_oscillator_are_its_damped_poles() {
        let poles = oscillator().eigenvalues().unwrap();
        let (w, z): (f64, f64) = (2.0, 0.25);
        let wd = w * (1.0 - z * z).sqrt();
        assert!((poles[0].re + z * w).abs() < 1e-12 && (poles[0].im + wd).abs() < 1e-12);
        assert!((poles[1].re + z * w).abs() < 1e-12 && (poles[1].im - wd).abs() < 1e-12);
    }

    #[test]
    fn the_frequency_response_is_the_transfer_function_on_the_axis() {
        let model = oscillator();
        for w in [0.01, 0.5, 2.0, 7.0] {
            let g = model.frequency_response(w).unwrap()[(0, 0)];
            let s = Complex::new(0.0, w);
            let expected = Complex::new(4.0, 0.0) / (s * s + s * 1.0 + 4.0);
            assert!(
                (g - expected).norm() < 1e-13 * expected.norm(),
                "{w}: {g} {expected}"
            );
        }
    }

    #[test]
    fn unit_feedback_of_an_integrator_is_a_first_order_lag() {
        // dx = u, y = x; u = -y + v: dx = -x + v.
        let model = StateSpace::new(
            names("x", 1),
            names("u", 1),
            names("y", 1),
            DMatrix::zeros(1, 1),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let closed = model.feedback(&[(0, 0, -1.0)]).unwrap();
        assert_eq!(closed.a[(0, 0)], -1.0);
        assert_eq!(closed.b[(0, 0)], 1.0);
        // A direct feedthrough of 1 with unit positive feedback: no solution.
        let mut algebraic = model.clone();
        algebraic.d[(0, 0)] = 1.0;
        let message = algebraic.feedback(&[(0, 0, 1.0)]).unwrap_err().0;
        assert!(message.contains("singular"), "{message}");
    }

    #[test]
    fn restriction_keeps_the_block_and_names() {
        let model = oscillator();
        let sub = model.restrict(&[1], &[0], &[0]);
        assert_eq!(sub.states, ["x2"]);
        assert_eq!(sub.a[(0, 0)], model.a[(1, 1)]);
        assert_eq!(sub.c[(0, 0)], 0.0);
    }

    #[test]
    fn bad_dimensions_and_non_finite_entries_are_refused() {
        let m = oscillator();
        let e = StateSpace::new(
            m.states.clone(),
            m.inputs.clone(),
            m.outputs.clone(),
            m.a.clone(),
            DMatrix::zeros(3, 1),
            m.c.clone(),
            m.d.clone(),
        )
        .unwrap_err();
        assert!(e.0.contains("B is 3x1, expected 2x1"), "{}", e.0);
        let mut a = m.a.clone();
        a[(1, 0)] = f64::NAN;
        let e = StateSpace::new(m.states, m.inputs, m.outputs, a, m.b, m.c, m.d).unwrap_err();
        assert!(e.0.contains("A[1, 0] is NaN"), "{}", e.0);
        assert!(model_input_error().contains("no input \"u9\""));
    }

    fn model_input_error() -> String {
        oscillator().input("u9").unwrap_err().0
    }
}
