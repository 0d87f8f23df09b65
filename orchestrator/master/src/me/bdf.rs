//! The stiff integrator of the Model Exchange master: diffsol's variable-order (1-5),
//! variable-step BDF (NDF formulas of Shampine and Reichelt's ode15s, Newton with a dense LU),
//! driven one step at a time by the master's event loop (ARCHITECTURE.md, "The ODE solver").
//!
//! diffsol holds the right-hand side as closures for the whole run; here they reach the FMUs
//! through the master's shared [`Shared`] components, one call at a time. A failed FMI call
//! cannot be returned through diffsol: the first error is kept in [`BdfContext`], the
//! closure writes NaN (so diffsol gives the step up at once) and every later call returns at
//! once; the master's step reports the kept error. The Newton matrix is the system Jacobian of
//! [`SystemJacobian`] (directional derivatives where the FMUs provide them, forward differences
//! otherwise), computed once per point diffsol asks for and reused for its matrix-vector
//! products there.
//!
//! State events are the master's: after each step it evaluates the event indicators at the step
//! end and bisects on [`BdfIntegrator::interpolate`] (the BDF interpolating polynomial); after
//! an event the integrator is restarted at the event time ([`BdfIntegrator::restart`]: order 1,
//! a fresh step size). Time events and the stop time are diffsol stop times, reached exactly.

use std::cell::{Cell, RefCell};

use diffsol::{
    Bdf, Closure, ConstantClosure, NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverEquations,
    OdeSolverMethod, OdeSolverProblem, OdeSolverStopReason, UnitCallable, Vector,
};

use super::super::error::MasterError;
use super::Shared;
use super::jacobian::SystemJacobian;
use super::solver::{SolverSettings, SolverStatistics};

type Matrix = NalgebraMat<f64>;
type RhsFn<'c> = Box<dyn Fn(&[f64], &[f64], f64, &mut [f64]) + 'c>;
type JacobianFn<'c> = Box<dyn Fn(&[f64], &[f64], f64, &[f64], &mut [f64]) + 'c>;
type InitFn<'c> = Box<dyn Fn(&[f64], f64, &mut [f64]) + 'c>;
type Equations<'c> = OdeSolverEquations<
    Matrix,
    Closure<Matrix, RhsFn<'c>, JacobianFn<'c>>,
    ConstantClosure<Matrix, InitFn<'c>>,
    UnitCallable<Matrix>,
    UnitCallable<Matrix>,
    UnitCallable<Matrix>,
>;
/// The problem diffsol integrates: the master's right-hand side and its Jacobian.
pub(super) type BdfProblem<'c> = OdeSolverProblem<Equations<'c>>;
type Solver<'p, 'c> = Bdf<'p, Equations<'c>, NalgebraLU<f64>>;

/// What the closures share: the components, the system Jacobian with the point it was last
/// computed at, the first error, counters.
pub(super) struct BdfContext<'s, 'a> {
    components: &'s Shared<'a>,
    jacobian: RefCell<JacobianCache>,
    error: RefCell<Option<MasterError>>,
    rhs_evaluations: Cell<u64>,
    jacobian_evaluations: Cell<u64>,
}

struct JacobianCache {
    system: SystemJacobian,
    /// Row-major `n x n`.
    matrix: Vec<f64>,
    /// `(t, x)` of `matrix`, compared bit for bit.
    point: Option<(f64, Vec<f64>)>,
}

impl<'s, 'a> BdfContext<'s, 'a> {
    pub(super) fn new(components: &'s Shared<'a>, system: SystemJacobian) -> Self {
        let n = system.columns();
        Self {
            components,
            jacobian: RefCell::new(JacobianCache {
                system,
                matrix: vec![0.0; n * n],
                point: None,
            }),
            error: RefCell::new(None),
            rhs_evaluations: Cell::new(0),
            jacobian_evaluations: Cell::new(0),
        }
    }

    fn failed(&self) -> bool {
        self.error.borrow().is_some()
    }

    fn keep(&self, error: MasterError) {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(error);
        }
    }

    /// `dx = f(t, x)`, or NaN after a failure.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        if !self.failed() {
            self.rhs_evaluations.set(self.rhs_evaluations.get() + 1);
            match self.components.derivatives(t, x, dx) {
                Ok(()) => return,
                Err(e) => self.keep(e),
            }
        }
        dx.fill(f64::NAN);
    }

    /// `y = J(t, x) v`.
    fn jacobian_times(&self, t: f64, x: &[f64], v: &[f64], y: &mut [f64]) {
        if self.failed() {
            y.fill(f64::NAN);
            return;
        }
        let mut cache = self.jacobian.borrow_mut();
        let cache = &mut *cache;
        let current = cache
            .point
            .as_ref()
            .is_some_and(|(tc, xc)| tc.to_bits() == t.to_bits() && bits_equal(xc, x));
        if !current {
            self.jacobian_evaluations
                .set(self.jacobian_evaluations.get() + 1);
            if let Err(e) = self
                .components
                .jacobian(&mut cache.system, t, x, &mut cache.matrix)
            {
                self.keep(e);
                cache.point = None;
                y.fill(f64::NAN);
                return;
            }
            match &mut cache.point {
                Some((tc, xc)) => {
                    *tc = t;
                    xc.copy_from_slice(x);
                }
                None => cache.point = Some((t, x.to_vec())),
            }
        }
        let n = v.len();
        for (i, out) in y.iter_mut().enumerate() {
            let row = &cache.matrix[i * n..(i + 1) * n];
            *out = row.iter().zip(v).map(|(a, b)| a * b).sum();
        }
    }

    /// The kept error, if any (taken).
    fn take_error(&self) -> Option<MasterError> {
        self.error.borrow_mut().take()
    }

    /// Forgets the cached Jacobian (after an event the FMUs' equations may have changed).
    fn invalidate(&self) {
        self.jacobian.borrow_mut().point = None;
    }
}

fn bits_equal(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
}

fn diffsol_error(what: &str, t: f64, error: impl std::fmt::Display) -> MasterError {
    MasterError::InvalidSettings(format!("the BDF solver {what} at t = {t}: {error}"))
}

/// The absolute tolerance of each state: `rtol x nominal` (1 for an unusable nominal), as the
/// other adaptive solver.
fn absolute_tolerances(relative_tolerance: f64, nominals: &[f64]) -> Vec<f64> {
    nominals
        .iter()
        .map(|&n| {
            let n = if n.is_finite() && n != 0.0 {
                n.abs()
            } else {
                1.0
            };
            relative_tolerance * n
        })
        .collect()
}

/// Builds the problem: the right-hand side and Jacobian through `context`, the initial state
/// `x0` at `t0`.
pub(super) fn problem<'c>(
    context: &'c BdfContext<'_, '_>,
    settings: &SolverSettings,
    nominals: &[f64],
    t0: f64,
    x0: &[f64],
) -> Result<BdfProblem<'c>, MasterError> {
    let initial = x0.to_vec();
    let rhs: RhsFn<'c> = Box::new(move |x, _p, t, dx| context.rhs(t, x, dx));
    let jacobian: JacobianFn<'c> =
        Box::new(move |x, _p, t, v, y| context.jacobian_times(t, x, v, y));
    let init: InitFn<'c> = Box::new(move |_p, _t, y| y.copy_from_slice(&initial));
    OdeBuilder::<Matrix>::new()
        .t0(t0)
        .rtol(settings.relative_tolerance)
        .atol(absolute_tolerances(settings.relative_tolerance, nominals))
        .rhs_implicit(rhs, jacobian)
        .init(init, x0.len())
        .build()
        .map_err(|e| diffsol_error("could not be set up", t0, e))
}

/// One BDF integration, stepped by the master.
pub(super) struct BdfIntegrator<'p, 'c, 's, 'a> {
    solver: Solver<'p, 'c>,
    context: &'c BdfContext<'s, 'a>,
    max_step: f64,
    /// The stop time diffsol has been given and not yet reached.
    stop_time: Option<f64>,
    /// Start of the last step (interpolation is valid on `[t_old, t_new]`).
    pub t_old: f64,
    pub x_new: Vec<f64>,
}

impl<'p, 'c, 's, 'a> BdfIntegrator<'p, 'c, 's, 'a> {
    pub(super) fn new(
        problem: &'p BdfProblem<'c>,
        context: &'c BdfContext<'s, 'a>,
        settings: &SolverSettings,
    ) -> Result<Self, MasterError> {
        let t0 = problem.t0;
        let solver = problem.bdf::<NalgebraLU<f64>>();
        if let Some(error) = context.take_error() {
            return Err(error);
        }
        let solver = solver.map_err(|e| diffsol_error("could not start", t0, e))?;
        let x_new = solver.state().y.clone_as_vec();
        Ok(Self {
            solver,
            context,
            max_step: settings.max_step,
            stop_time: None,
            t_old: t0,
            x_new,
        })
    }

    /// The end of the last step.
    pub fn t_new(&self) -> f64 {
        self.solver.state().t
    }

    pub fn statistics(&self) -> SolverStatistics {
        let s = self.solver.get_statistics();
        SolverStatistics {
            right_hand_side_evaluations: self.context.rhs_evaluations.get(),
            accepted_steps: s.number_of_steps as u64,
            rejected_steps: (s.number_of_error_test_failures + s.number_of_nonlinear_solver_fails)
                as u64,
            jacobian_evaluations: self.context.jacobian_evaluations.get(),
        }
    }

    /// One step from the solver's current point, never past `t_target` (landing on it exactly
    /// when it is reached).
    pub fn step(&mut self, t: f64, t_target: f64) -> Result<(), MasterError> {
        let target = if self.max_step.is_finite() {
            t_target.min(t + self.max_step)
        } else {
            t_target
        };
        if self.stop_time != Some(target) && target > t {
            self.solver
                .set_stop_time(target)
                .map_err(|e| diffsol_error("refused the stop time", t, e))?;
            self.stop_time = Some(target);
        }
        self.t_old = self.t_new();
        let reason = self.solver.step();
        if let Some(error) = self.context.take_error() {
            return Err(error);
        }
        match reason {
            Ok(OdeSolverStopReason::TstopReached) => self.stop_time = None,
            Ok(_) => {}
            Err(e) => return Err(diffsol_error("failed", self.t_old, e)),
        }
        self.x_new
            .copy_from_slice(self.solver.state().y.batch_as_slice(0));
        Ok(())
    }

    /// The solution at `t` in `[t_old, t_new]`, from the BDF interpolating polynomial.
    pub fn interpolate(&self, t: f64, x: &mut [f64]) -> Result<(), MasterError> {
        let values = self
            .solver
            .interpolate(t)
            .map_err(|e| diffsol_error("could not interpolate", t, e))?;
        x.copy_from_slice(values.batch_as_slice(0));
        Ok(())
    }

    /// Restarts at `(t, x)` after an event: order 1, a step size chosen afresh, the Jacobian
    /// recomputed.
    pub fn restart(&mut self, t: f64, x: &[f64]) -> Result<(), MasterError> {
        let mut dx = vec![0.0; x.len()];
        self.context.rhs(t, x, &mut dx);
        if let Some(error) = self.context.take_error() {
            return Err(error);
        }
        self.context.invalidate();
        let problem = self.solver.problem();
        let mut state = self.solver.state_mut();
        state.y.batch_as_mut_slice(0).copy_from_slice(x);
        state.dy.batch_as_mut_slice(0).copy_from_slice(&dx);
        *state.t = t;
        state.set_step_size(problem.h0, &problem.atol, problem.rtol, &problem.eqn, 1);
        if let Some(error) = self.context.take_error() {
            return Err(error);
        }
        self.stop_time = None;
        self.t_old = t;
        self.x_new.copy_from_slice(x);
        Ok(())
    }
}
