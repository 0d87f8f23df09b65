//! The integrators of the Model Exchange master: fixed-step forward Euler and classical RK4, and
//! the adaptive Dormand-Prince 5(4) pair with its fourth-order continuous extension (Hairer,
//! Norsett, Wanner, *Solving ODEs I*, section II.5 and II.6; the coefficients are the published
//! ones of Dormand and Prince 1980 and of Hairer's dense output).
//!
//! Each integrator takes one step from `(t, x)` and leaves the new state in `x_new` together with
//! what [`Integrator::interpolate`] needs to evaluate the solution anywhere inside the step (the
//! master locates state events and records output points on it). All scratch vectors are
//! allocated once, in [`Integrator::new`]: a step allocates nothing.

// The stage formulas index several vectors by the same state index; loops over `0..n` say so
// more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::super::error::MasterError;

/// Which integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Solver {
    /// Forward Euler with a fixed step (order 1; linear interpolation inside a step).
    Euler,
    /// Classical fourth-order Runge-Kutta with a fixed step (cubic Hermite interpolation inside a
    /// step, from the derivatives at both ends).
    Rk4,
    /// Dormand-Prince 5(4): adaptive step from the embedded error estimate, local extrapolation
    /// (the fifth-order solution is kept), first-same-as-last, continuous extension of order 4.
    DormandPrince,
    /// Variable-order (1-5), variable-step BDF for stiff systems (diffsol, `me/bdf.rs`), with the
    /// Newton matrix from the system Jacobian. Not an [`Integrator`]: the master drives it
    /// through `me/bdf.rs`.
    #[default]
    Bdf,
}

/// A right-hand side `dx = f(t, x)`.
pub trait RightHandSide {
    /// Writes `f(t, x)` into `dx` (both of the system's state dimension).
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), MasterError>;
}

/// Settings of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    pub solver: Solver,
    /// The step of the fixed-step solvers (steps are still cut at output points and events).
    pub fixed_step: f64,
    /// Dormand-Prince: relative tolerance of the local error. The absolute tolerance of state
    /// `i` is `relative_tolerance * nominal_i` (the FMU's nominals; 1 when it gives none), as
    /// FMI 2.0 section 3.2.2 suggests.
    pub relative_tolerance: f64,
    /// The largest step of any solver (infinite: no limit).
    pub max_step: f64,
}

/// Counters of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverStatistics {
    pub right_hand_side_evaluations: u64,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    /// System Jacobians computed (the BDF's Newton matrix; 0 for the explicit solvers).
    pub jacobian_evaluations: u64,
}

/// The integrator's working memory and the last step, for interpolation.
#[derive(Debug)]
pub struct Integrator {
    settings: SolverSettings,
    n: usize,
    /// `k[0]` = f at the step start, ..., `k[6]` = f at the step end (Dormand-Prince).
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    /// Start and end of the last step.
    pub x_old: Vec<f64>,
    pub x_new: Vec<f64>,
    pub t_old: f64,
    pub h: f64,
    /// The end of the last step: exactly the target when the step reached it.
    t_end: f64,
    /// Dense-output coefficients of the last step (Dormand-Prince), or of the Hermite cubic.
    dense: [Vec<f64>; 5],
    /// `k[6]` holds f(t_old + h, x_new): first same as last for the next step.
    end_derivative_valid: bool,
    /// Absolute tolerance per state.
    absolute_tolerance: Vec<f64>,
    /// The step the controller proposes next (Dormand-Prince).
    proposed: Option<f64>,
    pub statistics: SolverStatistics,
}

const DP_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const DP_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order minus fourth-order weights: the local error estimate.
const DP_E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Hairer's continuous extension (dopri5 `contd5`).
const DP_D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// More rejections than this in one step means the problem cannot be solved at this tolerance.
const MAX_REJECTIONS: u32 = 60;

impl Integrator {
    pub fn new(settings: SolverSettings, nominals: &[f64]) -> Result<Self, MasterError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(settings.fixed_step) || settings.max_step.is_nan() || settings.max_step <= 0.0
        {
            return Err(MasterError::InvalidSettings(format!(
                "the step size ({}) must be finite and positive, the largest step ({}) positive",
                settings.fixed_step, settings.max_step
            )));
        }
        if !positive(settings.relative_tolerance) || settings.relative_tolerance >= 1.0 {
            return Err(MasterError::InvalidSettings(format!(
                "the relative tolerance {} is not in (0, 1)",
                settings.relative_tolerance
            )));
        }
        let n = nominals.len();
        let vector = || vec![0.0; n];
        Ok(Self {
            settings,
            n,
            k: std::array::from_fn(|_| vector()),
            stage: vector(),
            x_old: vector(),
            x_new: vector(),
            t_old: 0.0,
            h: 0.0,
            t_end: 0.0,
            dense: std::array::from_fn(|_| vector()),
            end_derivative_valid: false,
            absolute_tolerance: nominals
                .iter()
                .map(|&nominal| {
                    let nominal = if positive(nominal.abs()) {
                        nominal.abs()
                    } else {
                        1.0
                    };
                    settings.relative_tolerance * nominal
                })
                .collect(),
            proposed: None,
            statistics: SolverStatistics::default(),
        })
    }

    /// Forgets what was carried from the previous step (after an event changed the states or the
    /// equations): the next step re-evaluates f at its start and, for Dormand-Prince, chooses its
    /// first step size afresh.
    pub fn restart(&mut self) {
        self.end_derivative_valid = false;
        self.proposed = None;
    }

    /// The end of the last step.
    pub fn t_new(&self) -> f64 {
        self.t_end
    }

    /// Updates the absolute tolerances from new nominals (`nominalsOfContinuousStatesChanged`).
    pub fn set_nominals(&mut self, nominals: &[f64]) {
        for (tolerance, &nominal) in self.absolute_tolerance.iter_mut().zip(nominals) {
            let nominal = if nominal.is_finite() && nominal != 0.0 {
                nominal.abs()
            } else {
                1.0
            };
            *tolerance = self.settings.relative_tolerance * nominal;
        }
    }

    fn evaluate(
        &mut self,
        rhs: &mut dyn RightHandSide,
        t: f64,
        stage: usize,
        use_stage_vector: bool,
    ) -> Result<(), MasterError> {
        self.statistics.right_hand_side_evaluations += 1;
        let x = if use_stage_vector {
            &self.stage
        } else {
            &self.x_old
        };
        rhs.derivatives(t, x, &mut self.k[stage])
    }

    /// One accepted step from `(t, x)` towards `t_target` (the next output point, time event or
    /// stop time), never past it. Afterwards `t_old = t`, `x_old = x`, `x_new` is the state at
    /// [`t_new`](Self::t_new), which is exactly `t_target` when the step reached it. A step that
    /// starts where the last one ended reuses f there.
    pub fn step(
        &mut self,
        rhs: &mut dyn RightHandSide,
        t: f64,
        x: &[f64],
        t_target: f64,
    ) -> Result<(), MasterError> {
        let h_max = t_target - t;
        let continues = self.end_derivative_valid && t == self.t_new() && self.x_new == x;
        self.end_derivative_valid = false;
        self.x_old.copy_from_slice(x);
        self.t_old = t;
        if continues {
            self.k.swap(0, 6);
        } else {
            self.evaluate(rhs, t, 0, false)?;
        }
        let h_max = h_max.min(self.settings.max_step);
        if h_max.is_nan() || h_max <= 0.0 {
            return Err(MasterError::InvalidSettings(format!(
                "no integration step from t = {t} to t = {t_target}"
            )));
        }
        match self.settings.solver {
            Solver::Euler => {
                let h = self.fixed_step(t, h_max)?;
                for i in 0..self.n {
                    self.x_new[i] = self.x_old[i] + h * self.k[0][i];
                }
                self.h = h;
                self.finite_states("euler", t)?;
                self.statistics.accepted_steps += 1;
            }
            Solver::Rk4 => {
                let h = self.fixed_step(t, h_max)?;
                self.rk4(rhs, t, h)?;
                self.h = h;
                self.finite_states("rk4", t)?;
                self.statistics.accepted_steps += 1;
            }
            Solver::DormandPrince => self.dormand_prince(rhs, t, h_max)?,
            Solver::Bdf => {
                return Err(MasterError::InvalidSettings(
                    "the BDF solver is not one of the explicit integrators".to_string(),
                ));
            }
        }
        self.t_end = if self.h >= h_max {
            t_target
        } else {
            t + self.h
        };
        Ok(())
    }

    /// The step of a fixed-step solver from `t`: the fixed step, cut to `h_max` (the target).
    /// A step that would not move the time (below its resolution at `t`) is an error, not an
    /// endless loop.
    fn fixed_step(&self, t: f64, h_max: f64) -> Result<f64, MasterError> {
        let h = h_max.min(self.settings.fixed_step);
        if t + h <= t {
            return Err(MasterError::InvalidSettings(format!(
                "the fixed step {h:e} does not advance the time at t = {t} (below its \
                 resolution there): give a larger --solver-step"
            )));
        }
        Ok(h)
    }

    /// A fixed-step solver refuses a state that became NaN or infinite in the step from `t`
    /// (Dormand-Prince's error control rejects such a step instead).
    fn finite_states(&self, solver: &'static str, t: f64) -> Result<(), MasterError> {
        match self.x_new.iter().position(|value| !value.is_finite()) {
            None => Ok(()),
            Some(state) => Err(MasterError::NonFiniteState {
                solver,
                time: t,
                step: self.h,
                state,
                name: String::new(),
                value: self.x_new[state],
            }),
        }
    }

    /// Makes [`interpolate`](Self::interpolate) available for the last step: RK4's Hermite
    /// cubic needs f at the step end (one evaluation, reused by the next step).
    pub fn prepare_interpolation(
        &mut self,
        rhs: &mut dyn RightHandSide,
    ) -> Result<(), MasterError> {
        if self.settings.solver == Solver::Rk4 && !self.end_derivative_valid {
            self.statistics.right_hand_side_evaluations += 1;
            rhs.derivatives(self.t_new(), &self.x_new, &mut self.k[6])?;
            self.end_derivative_valid = true;
        }
        Ok(())
    }

    /// The solution at `t` inside the last step (`t_old <= t <= t_new`), into `x`. Euler:
    /// linear; RK4: the Hermite cubic (after [`prepare_interpolation`](Self::prepare_interpolation));
    /// Dormand-Prince: its continuous extension of order 4.
    pub fn interpolate(&self, t: f64, x: &mut [f64]) {
        let theta = if self.h > 0.0 {
            ((t - self.t_old) / self.h).clamp(0.0, 1.0)
        } else {
            1.0
        };
        if theta == 1.0 {
            x.copy_from_slice(&self.x_new);
            return;
        }
        let h = self.h;
        match self.settings.solver {
            // (An explicit integrator never runs as Bdf: `step` refuses it.)
            Solver::Euler | Solver::Bdf => {
                for i in 0..self.n {
                    x[i] = self.x_old[i] + theta * (self.x_new[i] - self.x_old[i]);
                }
            }
            Solver::Rk4 => {
                // Hairer, Norsett, Wanner I, eq. (II.6.7).
                for i in 0..self.n {
                    let (y0, y1) = (self.x_old[i], self.x_new[i]);
                    x[i] = (1.0 - theta) * y0
                        + theta * y1
                        + theta
                            * (theta - 1.0)
                            * ((1.0 - 2.0 * theta) * (y1 - y0)
                                + (theta - 1.0) * h * self.k[0][i]
                                + theta * h * self.k[6][i]);
                }
            }
            Solver::DormandPrince => {
                let theta1 = 1.0 - theta;
                let d = &self.dense;
                for i in 0..self.n {
                    x[i] = d[0][i]
                        + theta
                            * (d[1][i] + theta1 * (d[2][i] + theta * (d[3][i] + theta1 * d[4][i])));
                }
            }
        }
    }

    fn rk4(&mut self, rhs: &mut dyn RightHandSide, t: f64, h: f64) -> Result<(), MasterError> {
        for (stage, (fraction, from)) in [(0.5, 0), (0.5, 1), (1.0, 2)].into_iter().enumerate() {
            for i in 0..self.n {
                self.stage[i] = self.x_old[i] + fraction * h * self.k[from][i];
            }
            self.evaluate(rhs, t + fraction * h, stage + 1, true)?;
        }
        for i in 0..self.n {
            self.x_new[i] = self.x_old[i]
                + h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
        }
        Ok(())
    }

    /// The weighted RMS norm of `v` with the step's tolerances.
    fn error_norm(&self, v: impl Fn(usize) -> f64) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let mut sum = 0.0;
        for i in 0..self.n {
            let scale = self.absolute_tolerance[i]
                + self.settings.relative_tolerance * self.x_old[i].abs().max(self.x_new[i].abs());
            let ratio = v(i) / scale;
            sum += ratio * ratio;
        }
        (sum / self.n as f64).sqrt()
    }

    /// Hairer's starting step (Solving ODEs I, II.4), from f at the start and one Euler step.
    fn initial_step(&mut self, rhs: &mut dyn RightHandSide, t: f64) -> Result<f64, MasterError> {
        let scale = |s: &Self, i: usize| {
            s.absolute_tolerance[i] + s.settings.relative_tolerance * s.x_old[i].abs()
        };
        let rms = |s: &Self, f: &dyn Fn(usize) -> f64| {
            if s.n == 0 {
                return 0.0;
            }
            let sum: f64 = (0..s.n).map(|i| (f(i) / scale(s, i)).powi(2)).sum();
            (sum / s.n as f64).sqrt()
        };
        let d0 = rms(self, &|i| self.x_old[i]);
        let d1 = rms(self, &|i| self.k[0][i]);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        for i in 0..self.n {
            self.stage[i] = self.x_old[i] + h0 * self.k[0][i];
        }
        self.evaluate(rhs, t + h0, 1, true)?;
        let d2 = rms(self, &|i| self.k[1][i] - self.k[0][i]) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 5.0)
        };
        Ok((100.0 * h0).min(h1))
    }

    fn dormand_prince(
        &mut self,
        rhs: &mut dyn RightHandSide,
        t: f64,
        h_max: f64,
    ) -> Result<(), MasterError> {
        let proposed = match self.proposed {
            Some(h) => h,
            None => self.initial_step(rhs, t)?,
        };
        let mut h = proposed.min(h_max);
        let mut rejections = 0;
        loop {
            // A step that no longer moves the time would repeat forever.
            if t + h <= t {
                return Err(MasterError::InvalidSettings(format!(
                    "Dormand-Prince: the step size fell to {h:e} at t = {t}, below the time's \
                     resolution (a stiff or discontinuous right-hand side?)"
                )));
            }
            for s in 1..7 {
                for i in 0..self.n {
                    let mut sum = 0.0;
                    for (j, a) in DP_A[s].iter().enumerate().take(s) {
                        sum += a * self.k[j][i];
                    }
                    self.stage[i] = self.x_old[i] + h * sum;
                }
                if s == 6 {
                    self.x_new.copy_from_slice(&self.stage);
                }
                self.evaluate(rhs, t + DP_C[s] * h, s, true)?;
            }
            let error =
                self.error_norm(|i| h * (0..7).map(|j| DP_E[j] * self.k[j][i]).sum::<f64>());
            if error.is_finite() && error <= 1.0 {
                let factor = if error == 0.0 {
                    10.0
                } else {
                    (0.9 * error.powf(-0.2)).clamp(0.2, 10.0)
                };
                // A step cut short by the target says nothing against the proposal.
                self.proposed = Some(if rejections == 0 && h_max < proposed {
                    (h * factor).max(proposed)
                } else {
                    h * factor
                });
                self.h = h;
                self.statistics.accepted_steps += 1;
                self.prepare_dense_dormand_prince(h);
                // First same as last: f at the new point is k[6]; it becomes k[0] when the next
                // step starts here (`step` checks that it does).
                self.end_derivative_valid = true;
                return Ok(());
            }
            self.statistics.rejected_steps += 1;
            rejections += 1;
            if rejections > MAX_REJECTIONS || !error.is_finite() && h < 1e-300 {
                return Err(MasterError::InvalidSettings(format!(
                    "Dormand-Prince: no step from t = {t} meets the relative tolerance {} \
                     (last try h = {h:e})",
                    self.settings.relative_tolerance
                )));
            }
            let factor = if error.is_finite() {
                (0.9 * error.powf(-0.2)).clamp(0.2, 1.0)
            } else {
                0.1
            };
            h *= factor;
        }
    }

    /// Hairer's dopri5 `contd5` coefficients of the accepted step of length `h`.
    fn prepare_dense_dormand_prince(&mut self, h: f64) {
        for i in 0..self.n {
            let (y0, y1) = (self.x_old[i], self.x_new[i]);
            let difference = y1 - y0;
            let b = h * self.k[0][i] - difference;
            self.dense[0][i] = y0;
            self.dense[1][i] = difference;
            self.dense[2][i] = b;
            self.dense[3][i] = difference - h * self.k[6][i] - b;
            self.dense[4][i] = h * (0..7).map(|j| DP_D[j] * self.k[j][i]).sum::<f64>();
        }
    }
}
