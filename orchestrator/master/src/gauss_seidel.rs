//! Fixed-step Gauss-Seidel at the communication point (see [`Algorithm::GaussSeidel`]).
//!
//! At each t_k:
//! 1. signals are evaluated at t_k;
//! 2. for each component in the order: its inputs whose sources are already evaluated at t_k are
//!    set (one batch), then its outputs are read into the buffer (one batch);
//! 3. the inputs whose sources come later in the order are set (one batch per component);
//! 4. t_k is recorded;
//! 5. every component steps from t_k with h (in the order).
//!
//! For the CE150 system (order plant, controller; the plant has no feedthrough, the controller
//! has) this is exactly the scheme of docs/model.md section 6: get plant x_k; set x_k and the references on
//! the controller; get u_k; set u_k and the disturbances on the plant; doStep both.
//!
//! [`Algorithm::GaussSeidel`]: super::Algorithm::GaussSeidel

use super::algorithm::MasterAlgorithm;
use super::buffers::{Buffers, InputValues};
use super::error::MasterError;
use super::plan::Plan;
use super::recorder::Recorder;
use super::settings::TimeGrid;
use super::unit::CoSimulationUnit;

/// Gauss-Seidel's batch layout: per component, the values of the inputs set before its
/// evaluation (sources already evaluated at t_k) and after (sources later in the order).
pub(crate) struct GaussSeidel {
    before: Vec<InputValues>,
    after: Vec<InputValues>,
}

impl GaussSeidel {
    pub fn new(plan: &Plan) -> Self {
        Self {
            before: plan.units.iter().map(|io| io.before.values()).collect(),
            after: plan.units.iter().map(|io| io.after.values()).collect(),
        }
    }

    /// Steps 2-3: evaluates every component at `t` in the order (also the master's initial
    /// exchange, for every algorithm).
    pub fn exchange<U: CoSimulationUnit>(
        &mut self,
        units: &mut [U],
        plan: &Plan,
        buffers: &mut Buffers,
        t: f64,
    ) -> Result<(), MasterError> {
        for &c in &plan.order {
            let (unit, io) = (&mut units[c], &plan.units[c]);
            io.before
                .set(unit, buffers, &mut self.before[c])
                .map_err(|(call, e)| MasterError::unit(&io.name, call, t, e))?;
            io.outputs
                .get(unit, buffers)
                .map_err(|(call, e)| MasterError::unit(&io.name, call, t, e))?;
        }
        for &c in &plan.order {
            let (unit, io) = (&mut units[c], &plan.units[c]);
            io.after
                .set(unit, buffers, &mut self.after[c])
                .map_err(|(call, e)| MasterError::unit(&io.name, call, t, e))?;
        }
        Ok(())
    }
}

/// Step 5.
fn step_all<U: CoSimulationUnit>(
    units: &mut [U],
    plan: &Plan,
    t: f64,
    h: f64,
) -> Result<(), MasterError> {
    for &c in &plan.order {
        units[c]
            .do_step(t, h)
            .map_err(|e| MasterError::unit(&plan.units[c].name, "fmi2DoStep", t, e))?;
    }
    Ok(())
}

impl<U: CoSimulationUnit + Send> MasterAlgorithm<U> for GaussSeidel {
    /// The run from t_0 to t_n (after initialization).
    fn run(
        &mut self,
        units: &mut [U],
        plan: &Plan,
        buffers: &mut Buffers,
        grid: &TimeGrid,
        recorder: &mut Recorder<'_>,
    ) -> Result<(), MasterError> {
        for k in 0..=grid.steps() {
            let t = grid.time(k);
            plan.write_signals(t, buffers);
            self.exchange(units, plan, buffers, t)?;
            recorder.record(k, t, buffers)?;
            if k == grid.steps() {
                break;
            }
            step_all(units, plan, t, grid.step_size(k))?;
        }
        Ok(())
    }
}
