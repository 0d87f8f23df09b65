//! One decentralized subsystem of dimension `N` (4 for elevation, 5 for azimuth): its FISC law,
//! its identifier, and the time stepping of docs/model.md section 6.
//!
//! The output at `t_k` is a pure function of the inputs at `t_k` and the subsystem state
//! `c_k = (z, Xhat, Ahat)` ([`Subsystem::control`]); a step advances `c` by one forward-Euler step
//! with `x_k` and `u_k` held ([`Subsystem::advance`]).

use nalgebra::{SMatrix, SVector};

use crate::identifier::{Identifier, IdentifierEstimate};
use crate::sliding::{DesiredTrajectory, FiscLaw, LawEvaluation, Reference};

/// A subsystem ready to run: the law, the identifier and the reference option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subsystem<const N: usize> {
    /// Surface, switching law and output limits.
    pub law: FiscLaw<N>,
    /// Gains, mask and the known input vector `B` (which the law uses too).
    pub identifier: Identifier<N>,
    /// Option `velocity_reference` (see [`DesiredTrajectory::from_reference`]).
    pub velocity_reference: bool,
}

/// The internal state `c = (z, Xhat, Ahat)` of one subsystem: `N + N + N^2` numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubsystemState<const N: usize> {
    /// `z`, the integral of the tracking error `E`.
    pub error_integral: SVector<f64, N>,
    /// `Xhat` and `Ahat`.
    pub estimate: IdentifierEstimate<N>,
}

impl<const N: usize> SubsystemState<N> {
    /// How many numbers the state holds.
    pub const LEN: usize = N + N + N * N;

    /// The state at the start of a run: `z = 0`, `Xhat = x`, `Ahat = initial_system_matrix`.
    pub fn initial(x: SVector<f64, N>, initial_system_matrix: SMatrix<f64, N, N>) -> Self {
        Self {
            error_integral: SVector::zeros(),
            estimate: IdentifierEstimate::new(x, initial_system_matrix),
        }
    }

    /// Writes `z`, `Xhat`, then `Ahat` (column-major) into `out[..Self::LEN]`; returns the rest.
    pub fn write_into<'a>(&self, out: &'a mut [f64]) -> &'a mut [f64] {
        let (head, rest) = out.split_at_mut(Self::LEN);
        let (z, tail) = head.split_at_mut(N);
        let (xhat, ahat) = tail.split_at_mut(N);
        z.copy_from_slice(self.error_integral.as_slice());
        xhat.copy_from_slice(self.estimate.state.as_slice());
        ahat.copy_from_slice(self.estimate.system_matrix.as_slice());
        rest
    }

    /// Reads what [`Self::write_into`] wrote from `input[..Self::LEN]`; returns the rest.
    pub fn read_from<'a>(&mut self, input: &'a [f64]) -> &'a [f64] {
        let (head, rest) = input.split_at(Self::LEN);
        let (z, tail) = head.split_at(N);
        let (xhat, ahat) = tail.split_at(N);
        self.error_integral.copy_from_slice(z);
        self.estimate.state.copy_from_slice(xhat);
        self.estimate.system_matrix.copy_from_slice(ahat);
        rest
    }
}

impl<const N: usize> Subsystem<N> {
    /// The desired trajectory this subsystem tracks for `reference`.
    pub fn desired(&self, reference: &Reference) -> DesiredTrajectory<N> {
        DesiredTrajectory::from_reference(reference, self.velocity_reference)
    }

    /// The law's outputs at one instant (pure: the state is not changed).
    pub fn control(
        &self,
        state: &SubsystemState<N>,
        x: &SVector<f64, N>,
        reference: &Reference,
    ) -> LawEvaluation {
        self.law.evaluate(
            x,
            &state.error_integral,
            &state.estimate.system_matrix,
            &self.identifier.input_vector,
            &self.desired(reference),
        )
    }

    /// The rates of `c = (z, Xhat, Ahat)`: `dz/dt = E`, and the identifier's `dXhat/dt`,
    /// `dAhat/dt` for the measured `x` and the applied input `u`. What [`Subsystem::advance`]
    /// multiplies by `h`; the continuous-time law of Model Exchange integrates them.
    pub fn rates(
        &self,
        state: &SubsystemState<N>,
        x: &SVector<f64, N>,
        reference: &Reference,
        u: f64,
    ) -> SubsystemState<N> {
        let rates = self.identifier.rates(&state.estimate, x, u);
        SubsystemState {
            error_integral: x - self.desired(reference).state,
            estimate: IdentifierEstimate::new(rates.state, rates.system_matrix),
        }
    }

    /// One forward-Euler step of `c` with `x`, `reference` and the applied input `u` held:
    /// `z += h E`, then the identifier's step (both from the values at the start of the step).
    /// The directional derivative of [`Subsystem::control`] at `at` (its value there) along
    /// `d_state`, `dx` and `d_reference`.
    #[allow(clippy::too_many_arguments)]
    pub fn control_tangent(
        &self,
        state: &SubsystemState<N>,
        x: &SVector<f64, N>,
        reference: &Reference,
        at: &LawEvaluation,
        d_state: &SubsystemState<N>,
        dx: &SVector<f64, N>,
        d_reference: &Reference,
    ) -> LawEvaluation {
        self.law.evaluate_tangent(
            x,
            &state.estimate.system_matrix,
            &self.identifier.input_vector,
            &self.desired(reference),
            at,
            dx,
            &d_state.error_integral,
            &d_state.estimate.system_matrix,
            &self.desired(d_reference),
        )
    }

    /// The directional derivative of [`Subsystem::rates`] along `d_state`, `dx`,
    /// `d_reference` and `du` (the desired trajectory is linear in the reference).
    pub fn rates_tangent(
        &self,
        state: &SubsystemState<N>,
        x: &SVector<f64, N>,
        d_state: &SubsystemState<N>,
        dx: &SVector<f64, N>,
        d_reference: &Reference,
        du: f64,
    ) -> SubsystemState<N> {
        let rates = self
            .identifier
            .rates_tangent(&state.estimate, x, &d_state.estimate, dx, du);
        SubsystemState {
            error_integral: dx - self.desired(d_reference).state,
            estimate: IdentifierEstimate::new(rates.state, rates.system_matrix),
        }
    }

    pub fn advance(
        &self,
        state: &mut SubsystemState<N>,
        x: &SVector<f64, N>,
        reference: &Reference,
        u: f64,
        h: f64,
    ) {
        let error = x - self.desired(reference).state;
        state.error_integral += error * h;
        self.identifier.euler_step(&mut state.estimate, x, u, h);
    }
}
