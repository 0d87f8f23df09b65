//! The Model Exchange options: `--interface-type me`, `--solver`, `--relative-tolerance`,
//! `--solver-step`, turned into the master's settings.

use cosim_master::me::solver::SolverSettings;
use cosim_master::{ModelExchangeRun, ModelExchangeSettings, Solver};

use super::{CliError, CliResult, InterfaceArgs, SolverArg};

/// The solver's relative tolerance when `--relative-tolerance` is not given (fmusim's default).
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-6;

/// Settings of a Model Exchange run from `start` to `stop`, recording every `interval`.
pub fn settings(
    args: &InterfaceArgs,
    relative_tolerance: Option<f64>,
    start: f64,
    stop: f64,
    interval: f64,
) -> CliResult<ModelExchangeSettings> {
    let rtol = relative_tolerance.unwrap_or(DEFAULT_RELATIVE_TOLERANCE);
    if !(rtol.is_finite() && rtol > 0.0 && rtol < 1.0) {
        return Err(CliError(format!(
            "--relative-tolerance {rtol}: expected a number in (0, 1)"
        )));
    }
    let mut settings = ModelExchangeSettings::new(start, stop, interval);
    settings.solver = SolverSettings {
        solver: match args.solver {
            SolverArg::Euler => Solver::Euler,
            SolverArg::Rk4 => Solver::Rk4,
            SolverArg::Dopri5 => Solver::DormandPrince,
            SolverArg::Bdf => Solver::Bdf,
        },
        fixed_step: args.solver_step.unwrap_or(interval),
        relative_tolerance: rtol,
        max_step: f64::INFINITY,
    };
    // What fmusim passes: the tolerance the solver works to.
    settings.tolerance = Some(rtol);
    Ok(settings)
}

/// One line on stderr about the integration (unless quiet): steps, right-hand-side evaluations,
/// events, and where a component ended the run early.
pub fn report(run: &ModelExchangeRun, quiet: bool) {
    if quiet {
        return;
    }
    let s = &run.statistics;
    let mut line = format!(
        "orchestrator: model exchange: {} steps ({} rejected), {} right-hand-side evaluations, \
         events: {} state, {} time, {} step",
        s.solver.accepted_steps,
        s.solver.rejected_steps,
        s.solver.right_hand_side_evaluations,
        s.state_events,
        s.time_events,
        s.step_events
    );
    if s.solver.jacobian_evaluations > 0 {
        line.push_str(&format!(", {} Jacobians", s.solver.jacobian_evaluations));
    }
    if let Some(t) = s.terminated_at {
        line.push_str(&format!("; terminated by the FMU at t = {t}"));
    }
    eprintln!("{line}");
}
