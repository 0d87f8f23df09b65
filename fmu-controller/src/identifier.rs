//! The series-parallel identifier of paper (2.4) and (2.11), docs/model.md section 4:
//!
//! ```text
//! dXhat/dt = A_m Xhat + (Ahat - A_m) X + B u        A_m = -lambda I
//! dAhat/dt = gamma (e X^T) .* M                     e = X - Xhat
//! ```
//!
//! With `A_m = -lambda I`, `P = I` solves the Lyapunov equation (2.8) (with `Q = 2 lambda I`), so
//! the update law (2.11), which the paper derives for that `P`, makes
//! `V = e^T e + tr(Atilde^T Atilde) / gamma` non-increasing (`dV/dt = -2 lambda |e|^2`) on a
//! linear plant whose unadapted entries are known exactly. The mask `M` (0/1 entries) selects the
//! adapted entries; `B` is known and not adapted (paper section 5).

use nalgebra::{SMatrix, SVector};

/// Which entries of `Ahat` adapt.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Adaptation {
    /// `Ahat` stays at its initial value (option `adapt = false`).
    Frozen,
    /// Only the subsystem's physically uncertain entries adapt (the masks of docs/model.md section 4).
    Masked,
    /// Every entry adapts (option `adapt_full_matrix`).
    FullMatrix,
}

impl Adaptation {
    /// The mode the FMU's two Boolean options select; `adapt = false` wins.
    pub fn from_options(adapt: bool, adapt_full_matrix: bool) -> Self {
        match (adapt, adapt_full_matrix) {
            (false, _) => Self::Frozen,
            (true, false) => Self::Masked,
            (true, true) => Self::FullMatrix,
        }
    }

    /// The 0/1 mask `M` for this mode, given the entries (0-based `(row, column)`) that adapt in
    /// [`Adaptation::Masked`] mode.
    pub fn mask<const N: usize>(self, masked_entries: &[(usize, usize)]) -> SMatrix<f64, N, N> {
        match self {
            Self::Frozen => SMatrix::zeros(),
            Self::FullMatrix => SMatrix::repeat(1.0),
            // Built on every control step (the subsystem is derived from the configuration):
            // set the listed entries rather than search the list for each of the N^2.
            Self::Masked => {
                let mut mask = SMatrix::zeros();
                for &(row, column) in masked_entries {
                    if row < N && column < N {
                        mask[(row, column)] = 1.0;
                    }
                }
                mask
            }
        }
    }
}

/// The identifier's design: gains, adaptation mask and the known input vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Identifier<const N: usize> {
    /// Adaptation gain `gamma >= 0`.
    pub gamma: f64,
    /// Pole of the reference model `A_m = -lambda I`, `lambda > 0` (1/s).
    pub lambda: f64,
    /// The 0/1 mask `M` of adapted entries.
    pub mask: SMatrix<f64, N, N>,
    /// The known input vector `B`.
    pub input_vector: SVector<f64, N>,
}

/// What the identifier integrates: the state estimate and the system-matrix estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifierEstimate<const N: usize> {
    /// `Xhat`.
    pub state: SVector<f64, N>,
    /// `Ahat`.
    pub system_matrix: SMatrix<f64, N, N>,
}

/// Time derivatives of an [`IdentifierEstimate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifierRates<const N: usize> {
    /// `dXhat/dt`.
    pub state: SVector<f64, N>,
    /// `dAhat/dt`.
    pub system_matrix: SMatrix<f64, N, N>,
}

impl<const N: usize> Identifier<N> {
    /// `A_m = -lambda I`.
    pub fn reference_model(&self) -> SMatrix<f64, N, N> {
        SMatrix::identity() * -self.lambda
    }

    /// `(dXhat/dt, dAhat/dt)` for the measured state `x` and the applied input `u`.
    pub fn rates(
        &self,
        estimate: &IdentifierEstimate<N>,
        x: &SVector<f64, N>,
        u: f64,
    ) -> IdentifierRates<N> {
        let reference_model = self.reference_model();
        let state_rate = reference_model * estimate.state
            + (estimate.system_matrix - reference_model) * x
            + self.input_vector * u;
        let estimation_error = x - estimate.state;
        let matrix_rate = (estimation_error * x.transpose()).component_mul(&self.mask) * self.gamma;
        IdentifierRates {
            state: state_rate,
            system_matrix: matrix_rate,
        }
    }

    /// One forward-Euler step of length `h` with `x` and `u` held (docs/model.md section 6).
    pub fn euler_step(
        &self,
        estimate: &mut IdentifierEstimate<N>,
        x: &SVector<f64, N>,
        u: f64,
        h: f64,
    ) {
        let rates = self.rates(estimate, x, u);
        estimate.state += rates.state * h;
        estimate.system_matrix += rates.system_matrix * h;
    }
}

impl<const N: usize> Identifier<N> {
    /// The directional derivative of [`Identifier::rates`] along `d_estimate`, `dx`, `du`
    /// (exact: the rates are bilinear in the estimate and `x`, linear in `u`).
    pub fn rates_tangent(
        &self,
        estimate: &IdentifierEstimate<N>,
        x: &SVector<f64, N>,
        d_estimate: &IdentifierEstimate<N>,
        dx: &SVector<f64, N>,
        du: f64,
    ) -> IdentifierRates<N> {
        let reference_model = self.reference_model();
        let state_rate = reference_model * d_estimate.state
            + d_estimate.system_matrix * x
            + (estimate.system_matrix - reference_model) * dx
            + self.input_vector * du;
        let estimation_error = x - estimate.state;
        let d_estimation_error = dx - d_estimate.state;
        let matrix_rate = (d_estimation_error * x.transpose() + estimation_error * dx.transpose())
            .component_mul(&self.mask)
            * self.gamma;
        IdentifierRates {
            state: state_rate,
            system_matrix: matrix_rate,
        }
    }
}

impl<const N: usize> IdentifierEstimate<N> {
    /// `Xhat = x`, `Ahat = a`: the estimate at the start of a run.
    pub fn new(state: SVector<f64, N>, system_matrix: SMatrix<f64, N, N>) -> Self {
        Self {
            state,
            system_matrix,
        }
    }

    /// `e = X - Xhat`.
    pub fn estimation_error(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        x - self.state
    }
}
