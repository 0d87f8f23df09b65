//! The PI sliding surface (3.2), the equivalent control (3.8) and the FISC law (3.10), design
//! note section 5, for a subsystem of dimension `N` with scalar input `u`:
//!
//! ```text
//! E = X - Xd                  sigma = alpha1 . E + alpha2 . z,   dz/dt = E,  z(0) = 0
//! u_eq = -(alpha1 . B)^-1 ( alpha1 Ahat E + alpha2 . E - alpha1 . dXd + alpha1 Ahat Xd )
//! u    = u_eq + (alpha1 . B)^-1 u_fs(sigma)       then limited to [u_min, u_max]
//! ```
//!
//! On the identifier's linear model `dX/dt = Ahat X + B u` the unlimited `u` makes
//! `dsigma/dt = u_fs` exactly; `u_fs` is in the units of `dsigma/dt`.

use nalgebra::{SMatrix, SVector};

use crate::switching::SwitchingParameters;

/// A scalar reference signal with its first two time derivatives (held over a step).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Reference {
    /// `r`.
    pub value: f64,
    /// `dr/dt`.
    pub rate: f64,
    /// `d2r/dt2`.
    pub acceleration: f64,
}

/// The desired state `Xd` and its derivative `dXd` built from a reference on the first state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesiredTrajectory<const N: usize> {
    /// `Xd`.
    pub state: SVector<f64, N>,
    /// `dXd/dt`.
    pub rate: SVector<f64, N>,
}

impl<const N: usize> DesiredTrajectory<N> {
    /// The paper's `Xd = [r, 0, ...]`, `dXd = [r', 0, ...]`; with `velocity_reference` (design
    /// note option, not in the paper) `Xd = [r, r', 0, ...]`, `dXd = [r', r'', 0, ...]`, so that a
    /// moving reference does not penalise the velocity it needs. `N >= 2`.
    pub fn from_reference(reference: &Reference, velocity_reference: bool) -> Self {
        let mut state = SVector::<f64, N>::zeros();
        let mut rate = SVector::<f64, N>::zeros();
        state[0] = reference.value;
        rate[0] = reference.rate;
        if velocity_reference {
            state[1] = reference.rate;
            rate[1] = reference.acceleration;
        }
        Self { state, rate }
    }
}

/// The PI sliding surface `sigma = alpha1 . E + alpha2 . z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingSurface<const N: usize> {
    /// `alpha1`: weights of the tracking error.
    pub alpha1: SVector<f64, N>,
    /// `alpha2`: weights of the integral of the tracking error.
    pub alpha2: SVector<f64, N>,
}

impl<const N: usize> SlidingSurface<N> {
    /// `sigma = alpha1 . E + alpha2 . z`.
    pub fn sigma(&self, error: &SVector<f64, N>, error_integral: &SVector<f64, N>) -> f64 {
        self.alpha1.dot(error) + self.alpha2.dot(error_integral)
    }

    /// `alpha1 . B`: how strongly the input moves sigma. The law needs it non-zero.
    pub fn input_gain(&self, input_vector: &SVector<f64, N>) -> f64 {
        self.alpha1.dot(input_vector)
    }

    /// The bracket of (3.8): `alpha1 Ahat E + alpha2 . E - alpha1 . dXd + alpha1 Ahat Xd`, i.e.
    /// `dsigma/dt` of the linear model without the input term.
    pub fn drift(
        &self,
        system_matrix: &SMatrix<f64, N, N>,
        error: &SVector<f64, N>,
        desired: &DesiredTrajectory<N>,
    ) -> f64 {
        self.alpha1.dot(&(system_matrix * error)) + self.alpha2.dot(error)
            - self.alpha1.dot(&desired.rate)
            + self.alpha1.dot(&(system_matrix * desired.state))
    }
}

/// The full law of one subsystem: surface, switching law and output limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiscLaw<const N: usize> {
    /// `alpha1`, `alpha2`.
    pub surface: SlidingSurface<N>,
    /// The switching law `u_fs` with `W` and `Phi`.
    pub switching: SwitchingParameters,
    /// Lower output limit (MU).
    pub u_min: f64,
    /// Upper output limit (MU).
    pub u_max: f64,
}

/// Everything one evaluation of the law computes.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LawEvaluation {
    /// `sigma`.
    pub sigma: f64,
    /// The switching output `u_fs(sigma)`.
    pub switching: f64,
    /// The equivalent control `u_eq` (3.8).
    pub equivalent: f64,
    /// `u_eq + (alpha1 . B)^-1 u_fs` before the output limits.
    pub unlimited: f64,
    /// The output: `unlimited` clamped to `[u_min, u_max]`.
    pub limited: f64,
}

impl<const N: usize> FiscLaw<N> {
    /// Evaluates (3.2), (3.8) and (3.10) at one instant. `input_gain = alpha1 . B` must be
    /// non-zero (the controller validates it); a zero gives non-finite outputs, not a panic.
    pub fn evaluate(
        &self,
        x: &SVector<f64, N>,
        error_integral: &SVector<f64, N>,
        system_matrix: &SMatrix<f64, N, N>,
        input_vector: &SVector<f64, N>,
        desired: &DesiredTrajectory<N>,
    ) -> LawEvaluation {
        let error = x - desired.state;
        let sigma = self.surface.sigma(&error, error_integral);
        let input_gain = self.surface.input_gain(input_vector);
        let drift = self.surface.drift(system_matrix, &error, desired);
        let switching = self.switching.switching_output(sigma);
        let equivalent = -drift / input_gain;
        let unlimited = -(drift - switching) / input_gain;
        LawEvaluation {
            sigma,
            switching,
            equivalent,
            unlimited,
            limited: limit(unlimited, self.u_min, self.u_max),
        }
    }
}

impl<const N: usize> FiscLaw<N> {
    /// The directional derivative of [`FiscLaw::evaluate`] at the point it was evaluated
    /// (`at`), along `dx`, `d_error_integral`, `d_system_matrix` and `d_desired` (the
    /// derivatives are exact: the law is linear in `E`, `z`, `Xd` and bilinear in `Ahat` and
    /// `E + Xd`; the switching law is differentiated forward, [`dual`]). At a switching point
    /// the derivative is the evaluated branch's: 0 beyond an output limit (`at.unlimited`
    /// outside `[u_min, u_max]`), the rule breakpoints as [`crate::switching`] evaluates them.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate_tangent(
        &self,
        x: &SVector<f64, N>,
        system_matrix: &SMatrix<f64, N, N>,
        input_vector: &SVector<f64, N>,
        desired: &DesiredTrajectory<N>,
        at: &LawEvaluation,
        dx: &SVector<f64, N>,
        d_error_integral: &SVector<f64, N>,
        d_system_matrix: &SMatrix<f64, N, N>,
        d_desired: &DesiredTrajectory<N>,
    ) -> LawEvaluation {
        let surface = &self.surface;
        let error = x - desired.state;
        let d_error = dx - d_desired.state;
        let d_sigma = surface.alpha1.dot(&d_error) + surface.alpha2.dot(d_error_integral);
        let input_gain = surface.input_gain(input_vector);
        let d_drift = surface
            .alpha1
            .dot(&(d_system_matrix * error + system_matrix * d_error))
            + surface.alpha2.dot(&d_error)
            - surface.alpha1.dot(&d_desired.rate)
            + surface
                .alpha1
                .dot(&(d_system_matrix * desired.state + system_matrix * d_desired.state));
        let slope = self
            .switching
            .switching_output(dual::Dual::new(at.sigma, 1.0))
            .derivative;
        let d_switching = slope * d_sigma;
        let d_unlimited = -(d_drift - d_switching) / input_gain;
        let saturated = at.unlimited > self.u_max || at.unlimited < self.u_min;
        LawEvaluation {
            sigma: d_sigma,
            switching: d_switching,
            equivalent: -d_drift / input_gain,
            unlimited: d_unlimited,
            limited: if saturated { 0.0 } else { d_unlimited },
        }
    }
}

/// `u` clamped to `[u_min, u_max]`. A NaN passes through (a broken input must show, not hide
/// behind a limit); never panics, even with crossed limits (which the controller rejects).
fn limit(u: f64, u_min: f64, u_max: f64) -> f64 {
    if u > u_max {
        u_max
    } else if u < u_min {
        u_min
    } else {
        u
    }
}
