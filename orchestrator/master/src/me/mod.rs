//! The Model Exchange master: every component of a system is an FMI 2.0 Model Exchange instance,
//! and one integrator ([`solver`]) advances all their continuous states together.
//!
//! # One right-hand-side evaluation
//! The state vector is the concatenation of the components' states (document order). For
//! `f(t, x)`: the signals are evaluated at `t`; every component gets `fmi2SetTime(t)` and its
//! slice of `x`; then one Gauss-Seidel exchange in feedthrough order (the same batches as the
//! co-simulation master: each component's inputs from outputs already evaluated, then its outputs
//! read); then every component's `fmi2GetDerivatives`. So a direct-feedthrough output (the FISC's
//! `u`) is computed from the states of the same instant: the loop is continuous, with no
//! sample-and-hold.
//!
//! # Events (FMI 2.0 section 3.2.3)
//! - **time events**: the smallest `nextEventTime` of the components; a step never passes it and
//!   lands on it exactly;
//! - **state events**: after each accepted step the event indicators are evaluated at its end; an
//!   indicator whose domain (`z > 0` or `z <= 0`) changed since the start is located by bisection
//!   on the integrator's continuous extension, to [`EVENT_TIME_TOLERANCE`] (relative), ending on
//!   the side after the crossing; the step is cut there;
//! - **step events**: `fmi2CompletedIntegratorStep` asking for event mode.
//!
//! At an event the results get a row with the values before it (left limit), every component
//! enters event mode, `fmi2NewDiscreteStates` is iterated (with an exchange before each pass)
//! until no component needs another pass, the components return to continuous-time mode, states
//! and nominals are re-read when they changed, and a row with the values after the event is
//! recorded (at the same time), as fmusim writes them. `terminateSimulation` from either call
//! ends the run at that time; at an event that ends it, the row before the event is the last
//! (FMPy and fmusim write the same rows). Results are otherwise recorded at
//! `start + k * output_interval` (the stop time always): Dormand-Prince steps over them and
//! evaluates the components at the state of its continuous extension there; the fixed-step
//! solvers land on each.
//!
//! # Results
//! Rows go through the co-simulation master's recorder (`recorder.rs`): every recorded column
//! is streamed as CSV to the output stream as the row is recorded, and only the columns of
//! [`ModelExchangeSettings::retain`] are kept in memory, at most
//! [`MAX_RETAINED_VALUES`](crate::MAX_RETAINED_VALUES) numbers (a run whose output points alone
//! would need more is refused before it starts; one whose events add rows past the bound stops
//! with the same error). A run that keeps nothing streams for any length.
//!
//! # Fixed steps
//! Euler and RK4 have the co-simulation master's limits ([`TimeGrid`]: a finite, positive step,
//! finite times) and fewer than [`MAX_FIXED_STEPS`] (10^12) steps of `fixed_step` from start to
//! stop, a step that advances the time, and a state that stays finite (a step that makes one
//! NaN or infinite is an error naming the state and the time).
//!
//! Inputs fed by signals are evaluated at every `f(t, x)`; a discontinuous signal (a CSV held
//! value) is not an event here.

mod bdf;
pub mod jacobian;
pub mod solver;
pub mod system;

use std::cell::RefCell;
use std::io::Write;

use fmi_import::jacobian::JacobianMethod;
use fmi_import::{AnyInstance as Instance, FmiError};
use ssp_system::{BoundParameter, ResolvedSystem, Value};

use self::bdf::{BdfContext, BdfIntegrator, BdfProblem};
use self::jacobian::SystemJacobian;
use self::solver::{Integrator, RightHandSide, SolverSettings, SolverStatistics};
use super::buffers::Buffers;
use super::error::MasterError;
use super::gauss_seidel::GaussSeidel;
use super::plan::Plan;
use super::recorder::{Progress, Recorder};
use super::results::Retain;
use super::results::{MAX_RETAINED_VALUES, Results};
use super::settings::{Recording, TimeGrid};
use super::signals::Signals;
use super::unit::{CoSimulationUnit, UnitError};

pub use self::jacobian::OpenInput;
pub use self::solver::Solver;
pub use self::system::ContinuousSystem;

/// Bisection of a state event stops when its bracket is this narrow, relative to
/// `max(1, |t|)` (about 100 ulp at t = 1 s).
pub const EVENT_TIME_TOLERANCE: f64 = 1e-14;

/// A fixed-step solver (Euler, RK4) takes fewer steps than this from start to stop.
pub const MAX_FIXED_STEPS: f64 = 1e12;

/// More passes of `fmi2NewDiscreteStates` than this at one instant is taken as a model that
/// never settles.
pub const MAX_EVENT_ITERATIONS: usize = 1000;

/// Settings of a Model Exchange run.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelExchangeSettings {
    pub start_time: f64,
    pub stop_time: f64,
    /// Results are recorded every `output_interval` (and at events).
    pub output_interval: f64,
    pub solver: SolverSettings,
    /// Passed to `fmi2SetupExperiment` (`None`: not defined).
    pub tolerance: Option<f64>,
    /// The recorded columns: what the output stream gets (as the co-simulation master's).
    pub recording: Recording,
    /// What the returned results keep in memory (as the co-simulation master's; the default
    /// keeps every recorded column).
    pub retain: Retain,
}

impl ModelExchangeSettings {
    /// BDF at relative tolerance 1e-6 (fmusim's CVode default is 1e-4; this is tighter because
    /// it costs little), results every `output_interval`.
    pub fn new(start_time: f64, stop_time: f64, output_interval: f64) -> Self {
        Self {
            start_time,
            stop_time,
            output_interval,
            solver: SolverSettings {
                solver: Solver::Bdf,
                fixed_step: output_interval,
                relative_tolerance: 1e-6,
                max_step: f64::INFINITY,
            },
            tolerance: None,
            recording: Recording::Default,
            retain: Retain::All,
        }
    }

    /// Checks the times, the output interval and the fixed-step solvers' limits (what
    /// [`ModelExchangeMaster::new`] refuses before anything is instantiated or written).
    pub fn check(&self) -> Result<(), MasterError> {
        TimeGrid::new(self.start_time, self.stop_time, self.output_interval)?;
        fixed_step_limits(self)
    }
}

/// What happened during a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ModelExchangeStatistics {
    pub solver: SolverStatistics,
    pub state_events: u64,
    pub time_events: u64,
    pub step_events: u64,
    /// The time at which a component asked to terminate, if one did before the stop time.
    pub terminated_at: Option<f64>,
}

/// A finished Model Exchange run.
#[derive(Debug)]
pub struct ModelExchangeRun {
    /// The columns [`ModelExchangeSettings::retain`] keeps (no rows when it keeps nothing).
    pub results: Results,
    pub statistics: ModelExchangeStatistics,
    /// Rows recorded (streamed or kept).
    pub rows: usize,
}

/// Where each component's states and event indicators sit in the system's vectors.
#[derive(Clone, Debug)]
struct Layout {
    states: std::ops::Range<usize>,
    indicators: std::ops::Range<usize>,
}

/// The instances, the exchange plan and the buffers: everything one evaluation touches.
struct Components<'a> {
    units: &'a mut [Instance],
    plan: &'a Plan,
    buffers: &'a mut Buffers,
    exchange: GaussSeidel,
    layout: &'a [Layout],
}

fn unit_error(plan: &Plan, c: usize, call: &'static str, t: f64, e: FmiError) -> MasterError {
    MasterError::unit(&plan.units[c].name, call, t, UnitError::from_error(e))
}

impl Components<'_> {
    /// Time, states and the exchange at `(t, x)` (continuous-time mode).
    fn set_point(&mut self, t: f64, x: &[f64]) -> Result<(), MasterError> {
        for (c, layout) in self.layout.iter().enumerate() {
            let unit = &mut self.units[c];
            unit.set_time(t)
                .map_err(|e| unit_error(self.plan, c, "fmi2SetTime", t, e))?;
            if !layout.states.is_empty() {
                unit.set_continuous_states(&x[layout.states.clone()])
                    .map_err(|e| unit_error(self.plan, c, "fmi2SetContinuousStates", t, e))?;
            }
        }
        self.exchange_at(t)
    }

    /// Signals at `t`, then one exchange in feedthrough order.
    fn exchange_at(&mut self, t: f64) -> Result<(), MasterError> {
        self.plan.write_signals(t, self.buffers);
        self.exchange
            .exchange(self.units, self.plan, self.buffers, t)
    }

    fn indicators(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> Result<(), MasterError> {
        self.set_point(t, x)?;
        for (c, layout) in self.layout.iter().enumerate() {
            if !layout.indicators.is_empty() {
                self.units[c]
                    .get_event_indicators(&mut z[layout.indicators.clone()])
                    .map_err(|e| unit_error(self.plan, c, "fmi2GetEventIndicators", t, e))?;
            }
        }
        Ok(())
    }

    fn states(&mut self, t: f64, x: &mut [f64]) -> Result<(), MasterError> {
        for (c, layout) in self.layout.iter().enumerate() {
            if !layout.states.is_empty() {
                self.units[c]
                    .get_continuous_states(&mut x[layout.states.clone()])
                    .map_err(|e| unit_error(self.plan, c, "fmi2GetContinuousStates", t, e))?;
            }
        }
        Ok(())
    }

    fn nominals(&mut self, t: f64, nominals: &mut [f64]) -> Result<(), MasterError> {
        for (c, layout) in self.layout.iter().enumerate() {
            if !layout.states.is_empty() {
                self.units[c]
                    .get_nominals_of_continuous_states(&mut nominals[layout.states.clone()])
                    .map_err(|e| {
                        unit_error(self.plan, c, "fmi2GetNominalsOfContinuousStates", t, e)
                    })?;
            }
        }
        Ok(())
    }

    fn for_each(
        &mut self,
        t: f64,
        call: &'static str,
        f: fn(&mut Instance) -> Result<(), FmiError>,
    ) -> Result<(), MasterError> {
        for c in 0..self.units.len() {
            f(&mut self.units[c]).map_err(|e| unit_error(self.plan, c, call, t, e))?;
        }
        Ok(())
    }

    /// `fmi2CompletedIntegratorStep` on every component: (step event, terminate).
    fn completed_integrator_step(&mut self, t: f64) -> Result<(bool, bool), MasterError> {
        let (mut event, mut terminate) = (false, false);
        for c in 0..self.units.len() {
            let completion = self.units[c]
                .completed_integrator_step(true)
                .map_err(|e| unit_error(self.plan, c, "fmi2CompletedIntegratorStep", t, e))?;
            event |= completion.enter_event_mode;
            terminate |= completion.terminate_simulation;
        }
        Ok((event, terminate))
    }

    /// The event iteration at `t` (every component in event mode).
    fn event_iteration(
        &mut self,
        t: f64,
        next_time_events: &mut [Option<f64>],
    ) -> Result<EventOutcome, MasterError> {
        let mut outcome = EventOutcome::default();
        for _ in 0..MAX_EVENT_ITERATIONS {
            self.exchange_at(t)?;
            let mut again = false;
            for (c, next_time_event) in next_time_events.iter_mut().enumerate() {
                let info = self.units[c]
                    .new_discrete_states()
                    .map_err(|e| unit_error(self.plan, c, "fmi2NewDiscreteStates", t, e))?;
                again |= info.new_discrete_states_needed;
                outcome.terminate |= info.terminate_simulation;
                outcome.states_changed |= info.values_of_continuous_states_changed;
                outcome.nominals_changed |= info.nominals_of_continuous_states_changed;
                *next_time_event = info.next_event_time;
            }
            if outcome.terminate || !again {
                // The last pass may have changed discrete outputs: deliver them.
                self.exchange_at(t)?;
                return Ok(outcome);
            }
        }
        Err(MasterError::InvalidSettings(format!(
            "the event iteration at t = {t} did not settle in {MAX_EVENT_ITERATIONS} passes of \
             fmi2NewDiscreteStates"
        )))
    }
}

/// Records a row at `t` (output point `k` reached, for progress); refuses a row past the memory
/// bound of the kept results (`max_rows`).
fn record(
    recorder: &mut Recorder<'_>,
    buffers: &Buffers,
    k: usize,
    t: f64,
    max_rows: usize,
) -> Result<(), MasterError> {
    if recorder.keep_rows && recorder.results.len() >= max_rows {
        return Err(MasterError::TooManyValues {
            rows: recorder.results.len() + 1,
            columns: recorder.kept.len() + 1,
        });
    }
    recorder.record(k, t, buffers)
}

#[derive(Clone, Copy, Debug, Default)]
struct EventOutcome {
    terminate: bool,
    states_changed: bool,
    nominals_changed: bool,
}

impl RightHandSide for Components<'_> {
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), MasterError> {
        self.set_point(t, x)?;
        for (c, layout) in self.layout.iter().enumerate() {
            if !layout.states.is_empty() {
                self.units[c]
                    .get_derivatives(&mut dx[layout.states.clone()])
                    .map_err(|e| unit_error(self.plan, c, "fmi2GetDerivatives", t, e))?;
            }
        }
        Ok(())
    }
}

impl Components<'_> {
    /// The system Jacobian at `(t, x)` into `jacobian` (see [`SystemJacobian::evaluate`]).
    fn jacobian(
        &mut self,
        system: &mut SystemJacobian,
        t: f64,
        x: &[f64],
        jacobian: &mut [f64],
    ) -> Result<(), MasterError> {
        self.set_point(t, x)?;
        system.evaluate(self.units, t, jacobian)
    }
}

/// The components shared, one call at a time, by the event loop and the BDF solver's
/// right-hand side (closures that diffsol keeps for the whole run). Single-threaded and never
/// re-entered: a method borrows the components for its own call only.
struct Shared<'a>(RefCell<Components<'a>>);

impl<'a> Shared<'a> {
    fn set_point(&self, t: f64, x: &[f64]) -> Result<(), MasterError> {
        self.0.borrow_mut().set_point(t, x)
    }
    fn exchange_at(&self, t: f64) -> Result<(), MasterError> {
        self.0.borrow_mut().exchange_at(t)
    }
    fn indicators(&self, t: f64, x: &[f64], z: &mut [f64]) -> Result<(), MasterError> {
        self.0.borrow_mut().indicators(t, x, z)
    }
    fn states(&self, t: f64, x: &mut [f64]) -> Result<(), MasterError> {
        self.0.borrow_mut().states(t, x)
    }
    fn nominals(&self, t: f64, nominals: &mut [f64]) -> Result<(), MasterError> {
        self.0.borrow_mut().nominals(t, nominals)
    }
    fn for_each(
        &self,
        t: f64,
        call: &'static str,
        f: fn(&mut Instance) -> Result<(), FmiError>,
    ) -> Result<(), MasterError> {
        self.0.borrow_mut().for_each(t, call, f)
    }
    fn completed_integrator_step(&self, t: f64) -> Result<(bool, bool), MasterError> {
        self.0.borrow_mut().completed_integrator_step(t)
    }
    fn event_iteration(
        &self,
        t: f64,
        next_time_events: &mut [Option<f64>],
    ) -> Result<EventOutcome, MasterError> {
        self.0.borrow_mut().event_iteration(t, next_time_events)
    }
    fn record(
        &self,
        recorder: &mut Recorder<'_>,
        k: usize,
        t: f64,
        max_rows: usize,
    ) -> Result<(), MasterError> {
        record(recorder, self.0.borrow().buffers, k, t, max_rows)
    }
    fn unit_count(&self) -> usize {
        self.0.borrow().units.len()
    }
    fn derivatives(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), MasterError> {
        self.0.borrow_mut().derivatives(t, x, dx)
    }
    fn jacobian(
        &self,
        system: &mut SystemJacobian,
        t: f64,
        x: &[f64],
        jacobian: &mut [f64],
    ) -> Result<(), MasterError> {
        self.0.borrow_mut().jacobian(system, t, x, jacobian)
    }
}

impl RightHandSide for &Shared<'_> {
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), MasterError> {
        Shared::derivatives(self, t, x, dx)
    }
}

/// The integrator of a run: one of the explicit methods of [`solver`], or the BDF.
enum Stepper<'p, 'c, 's, 'a> {
    Explicit(Box<Integrator>),
    Bdf(Box<BdfIntegrator<'p, 'c, 's, 'a>>),
}

impl Stepper<'_, '_, '_, '_> {
    fn step(
        &mut self,
        components: &Shared<'_>,
        t: f64,
        x: &[f64],
        t_target: f64,
    ) -> Result<(), MasterError> {
        match self {
            Self::Explicit(integrator) => integrator.step(&mut &*components, t, x, t_target),
            Self::Bdf(bdf) => bdf.step(t, t_target),
        }
    }
    fn t_old(&self) -> f64 {
        match self {
            Self::Explicit(integrator) => integrator.t_old,
            Self::Bdf(bdf) => bdf.t_old,
        }
    }
    fn t_new(&self) -> f64 {
        match self {
            Self::Explicit(integrator) => integrator.t_new(),
            Self::Bdf(bdf) => bdf.t_new(),
        }
    }
    fn x_new(&self) -> &[f64] {
        match self {
            Self::Explicit(integrator) => &integrator.x_new,
            Self::Bdf(bdf) => &bdf.x_new,
        }
    }
    fn prepare_interpolation(&mut self, components: &Shared<'_>) -> Result<(), MasterError> {
        match self {
            Self::Explicit(integrator) => integrator.prepare_interpolation(&mut &*components),
            Self::Bdf(_) => Ok(()),
        }
    }
    fn interpolate(&self, t: f64, x: &mut [f64]) -> Result<(), MasterError> {
        match self {
            Self::Explicit(integrator) => {
                integrator.interpolate(t, x);
                Ok(())
            }
            Self::Bdf(bdf) => bdf.interpolate(t, x),
        }
    }
    /// After an event, at `(t, x)`.
    fn restart(&mut self, t: f64, x: &[f64]) -> Result<(), MasterError> {
        match self {
            Self::Explicit(integrator) => {
                integrator.restart();
                Ok(())
            }
            Self::Bdf(bdf) => bdf.restart(t, x),
        }
    }
    fn set_nominals(&mut self, nominals: &[f64]) {
        // The BDF keeps the absolute tolerances of the start (diffsol fixes them in the problem).
        if let Self::Explicit(integrator) = self {
            integrator.set_nominals(nominals);
        }
    }
    fn statistics(&self) -> SolverStatistics {
        match self {
            Self::Explicit(integrator) => integrator.statistics,
            Self::Bdf(bdf) => bdf.statistics(),
        }
    }
}

/// Whether an indicator left its domain (`z > 0` or `z <= 0`, FMI 2.0 section 3.1).
fn crossed(before: &[f64], now: &[f64]) -> bool {
    before
        .iter()
        .zip(now)
        .any(|(&b, &z)| (b > 0.0) != (z > 0.0))
}

/// A Model Exchange run of a [`ResolvedSystem`]: `units[i]` is a Model Exchange instance of
/// `system.components[i]` (see [`Instance::instantiate_model_exchange`]).
pub struct ModelExchangeMaster {
    units: Vec<Instance>,
    plan: Plan,
    buffers: Buffers,
    layout: Vec<Layout>,
    /// `component.variable` of each state of the system's state vector (for messages).
    state_names: Vec<String>,
    /// The most rows the kept results may hold.
    max_rows: usize,
    parameters: Vec<Vec<BoundParameter>>,
    grid: TimeGrid,
    settings: ModelExchangeSettings,
    states: usize,
    indicators: usize,
    /// The system Jacobian, planned for the BDF solver.
    jacobian: Option<SystemJacobian>,
}

impl ModelExchangeMaster {
    /// Plans the run. Each component's number of states is the length of its ModelStructure's
    /// `<Derivatives>`, its number of event indicators `numberOfEventIndicators`.
    pub fn new(
        system: &ResolvedSystem,
        units: Vec<Instance>,
        model_descriptions: &[&model_description::ModelDescription],
        signals: Signals,
        settings: ModelExchangeSettings,
    ) -> Result<Self, MasterError> {
        if units.len() != system.components.len() || model_descriptions.len() != units.len() {
            return Err(MasterError::UnitCount {
                components: system.components.len(),
                units: units.len(),
            });
        }
        system.gauss_seidel_order().map_err(MasterError::System)?;
        settings.check()?;
        let grid = TimeGrid::new(
            settings.start_time,
            settings.stop_time,
            settings.output_interval,
        )?;
        let plan = Plan::new(system, signals, &settings.recording, &settings.retain)?;
        // The output points alone must fit the memory bound of what is kept.
        let columns = plan.kept.len() + 1;
        let max_rows = if plan.keep_rows {
            let rows = grid.steps().saturating_add(1);
            if rows.saturating_mul(columns) > MAX_RETAINED_VALUES {
                return Err(MasterError::TooManyValues { rows, columns });
            }
            MAX_RETAINED_VALUES / columns
        } else {
            usize::MAX
        };
        let mut layout = Vec::with_capacity(units.len());
        let mut state_names = Vec::new();
        let (mut states, mut indicators) = (0, 0);
        for (md, component) in model_descriptions.iter().zip(&system.components) {
            let nx = md.model_structure.derivatives.len();
            let nz = md.number_of_event_indicators.unwrap_or(0) as usize;
            layout.push(Layout {
                states: states..states + nx,
                indicators: indicators..indicators + nz,
            });
            states += nx;
            indicators += nz;
            // The i-th state is the variable the i-th <Derivatives> entry is the derivative of.
            for unknown in &md.model_structure.derivatives {
                let state = md
                    .variable_by_index(unknown.index)
                    .and_then(|derivative| match derivative.kind {
                        model_description::VariableKind::Real {
                            derivative: Some(state),
                            ..
                        } => md.variable_by_index(state),
                        _ => None,
                    })
                    .map_or_else(
                        || format!("state {}", state_names.len() + 1),
                        |state| state.name.clone(),
                    );
                state_names.push(format!("{}.{state}", component.name));
            }
        }
        let jacobian = if settings.solver.solver == Solver::Bdf {
            Some(SystemJacobian::new(
                system,
                model_descriptions,
                &[],
                &[],
                true,
                JacobianMethod::ForwardDifference,
            )?)
        } else {
            None
        };
        Ok(Self {
            units,
            buffers: plan.buffers.clone(),
            plan,
            layout,
            state_names,
            max_rows,
            parameters: system
                .components
                .iter()
                .map(|c| c.parameters.clone())
                .collect(),
            grid,
            settings,
            states,
            indicators,
            jacobian,
        })
    }

    /// What the user should know before running (e.g. system inputs without a signal).
    pub fn warnings(&self) -> &[String] {
        &self.plan.warnings
    }

    /// The number of continuous states of the whole system.
    pub fn state_count(&self) -> usize {
        self.states
    }

    /// The names of the recorded columns (after `time`), as the output stream gets them.
    pub fn column_names(&self) -> impl Iterator<Item = &str> {
        self.plan.columns[..self.plan.streamed]
            .iter()
            .map(|(name, _)| name.as_str())
    }

    /// Renames the recorded columns before the run (e.g. to drop the `component.` prefix of a
    /// one-FMU run): the output stream's header and the results use the new names.
    pub fn rename_columns(&mut self, mut rename: impl FnMut(&str) -> String) {
        self.plan.rename_columns(&mut rename);
    }

    /// Initializes, integrates to the stop time (or until a component terminates) and
    /// terminates every component; the results keep what the settings retain.
    pub fn run(self) -> Result<ModelExchangeRun, MasterError> {
        self.run_streaming(None, |_| {})
    }

    /// [`run`](Self::run), writing every recorded row to `stream` as CSV as it is recorded (the
    /// header first, in the bytes of [`Results::write_csv`]) and calling `progress` about a
    /// hundred times along the way. The stream is flushed at the end.
    pub fn run_streaming(
        self,
        stream: Option<&mut dyn Write>,
        progress: impl FnMut(Progress),
    ) -> Result<ModelExchangeRun, MasterError> {
        let state_names = self.state_names.clone();
        self.integrate(stream, progress)
            .map_err(|error| match error {
                MasterError::NonFiniteState {
                    solver,
                    time,
                    step,
                    state,
                    value,
                    ..
                } => MasterError::NonFiniteState {
                    solver,
                    time,
                    step,
                    state,
                    name: state_names.get(state).cloned().unwrap_or_default(),
                    value,
                },
                other => other,
            })
    }

    fn integrate(
        mut self,
        mut stream: Option<&mut dyn Write>,
        mut progress: impl FnMut(Progress),
    ) -> Result<ModelExchangeRun, MasterError> {
        let start = self.settings.start_time;
        let stop = self.grid.time(self.grid.steps());
        for (c, unit) in self.units.iter_mut().enumerate() {
            let plan = &self.plan;
            let fail = |call| move |e| unit_error(plan, c, call, start, e);
            unit.setup_experiment(self.settings.tolerance, start, Some(stop))
                .map_err(fail("fmi2SetupExperiment"))?;
            set_parameters(unit, &self.parameters[c])
                .map_err(|(call, e)| MasterError::unit(&self.plan.units[c].name, call, start, e))?;
            unit.enter_initialization_mode()
                .map_err(fail("fmi2EnterInitializationMode"))?;
        }
        let streamed = self.plan.streamed;
        if let Some(writer) = stream.as_deref_mut() {
            self.plan.write_header(writer)?;
        }
        let kept_names = self.plan.result_names();
        let capacity = if self.plan.keep_rows {
            self.grid.steps().saturating_add(1).min(self.max_rows)
        } else {
            0
        };
        let mut results = Results::with_capacity(kept_names, capacity);
        let max_rows = self.max_rows;
        let steps = self.grid.steps();
        let mut recorder = Recorder::every_call(
            &self.plan.columns,
            match stream.as_mut() {
                Some(writer) => Some((&mut **writer as &mut dyn Write, streamed)),
                None => None,
            },
            &mut results,
            &self.plan.kept,
            self.plan.keep_rows,
            &mut progress,
            steps,
        );
        let mut statistics = ModelExchangeStatistics::default();
        let components = Shared(RefCell::new(Components {
            units: &mut self.units,
            plan: &self.plan,
            buffers: &mut self.buffers,
            exchange: GaussSeidel::new(&self.plan),
            layout: &self.layout,
        }));
        components.exchange_at(start)?;
        components.for_each(start, "fmi2ExitInitializationMode", |u| {
            u.exit_initialization_mode()
        })?;

        // After initialization every instance is in event mode.
        let mut next_time_events = vec![None; components.unit_count()];
        let outcome = components.event_iteration(start, &mut next_time_events)?;
        let mut t = start;
        let mut x = vec![0.0; self.states];
        let mut nominals = vec![1.0; self.states];
        let mut z_before = vec![0.0; self.indicators];
        let mut z = vec![0.0; self.indicators];
        if outcome.terminate {
            components.record(&mut recorder, 0, t, max_rows)?;
            statistics.terminated_at = Some(t);
        } else {
            components.for_each(t, "fmi2EnterContinuousTimeMode", |u| {
                u.enter_continuous_time_mode()
            })?;
            components.states(t, &mut x)?;
            components.nominals(t, &mut nominals)?;
            // The BDF's problem and the context its closures share outlive its integrator. A
            // system without continuous states (only events) has nothing to integrate: the
            // explicit integrator's empty step serves.
            let bdf_context = match (self.settings.solver.solver, self.jacobian.take()) {
                (Solver::Bdf, Some(jacobian)) if self.states > 0 => {
                    Some(BdfContext::new(&components, jacobian))
                }
                _ => None,
            };
            let bdf_problem: Option<BdfProblem<'_>> = match &bdf_context {
                Some(context) => Some(bdf::problem(
                    context,
                    &self.settings.solver,
                    &nominals,
                    t,
                    &x,
                )?),
                None => None,
            };
            let mut integrator = match (&bdf_problem, &bdf_context) {
                (Some(problem), Some(context)) => Stepper::Bdf(Box::new(BdfIntegrator::new(
                    problem,
                    context,
                    &self.settings.solver,
                )?)),
                _ => {
                    let mut settings = self.settings.solver;
                    if settings.solver == Solver::Bdf {
                        settings.solver = Solver::DormandPrince;
                    }
                    Stepper::Explicit(Box::new(Integrator::new(settings, &nominals)?))
                }
            };
            components.indicators(t, &x, &mut z_before)?;
            components.record(&mut recorder, 0, t, max_rows)?;
            let adaptive = matches!(
                self.settings.solver.solver,
                Solver::DormandPrince | Solver::Bdf
            );
            let t_stop = self.grid.time(self.grid.steps());
            // Scratch for interpolated output points and the event search.
            let mut x_output = vec![0.0; self.states];
            let mut z_probe = vec![0.0; self.indicators];
            let mut events_without_progress = 0;
            let mut k = 1;
            while k <= self.grid.steps() {
                let t_output = self.grid.time(k);
                let time_event = next_time_events
                    .iter()
                    .flatten()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
                // The adaptive solvers step over output points (they are interpolated below);
                // the fixed-step solvers land on each.
                let t_target = if adaptive { t_stop } else { t_output }.min(time_event.max(t));
                let mut t_end;
                let mut state_event = false;
                if t_target > t {
                    events_without_progress = 0;
                    integrator.step(&components, t, &x, t_target)?;
                    t_end = integrator.t_new();
                    components.indicators(t_end, integrator.x_new(), &mut z)?;
                    if crossed(&z_before, &z) {
                        integrator.prepare_interpolation(&components)?;
                        t_end = locate_event(
                            &components,
                            &integrator,
                            &z_before,
                            (&mut z, &mut z_probe),
                            (&mut x, &mut x_output),
                        )?;
                        state_event = true;
                    } else {
                        x.copy_from_slice(integrator.x_new());
                    }
                    // Output points inside the step, from its continuous extension.
                    while k <= self.grid.steps() && self.grid.time(k) < t_end {
                        let t_k = self.grid.time(k);
                        integrator.prepare_interpolation(&components)?;
                        integrator.interpolate(t_k, &mut x_output)?;
                        components.set_point(t_k, &x_output)?;
                        components.record(&mut recorder, k, t_k, max_rows)?;
                        k += 1;
                    }
                    t = t_end;
                    components.set_point(t, &x)?;
                } else {
                    // A time event at (or, from a careless FMU, before) the current time. An FMU
                    // that keeps asking for one without time advancing would hang the run.
                    t_end = t;
                    events_without_progress += 1;
                    if events_without_progress > MAX_EVENT_ITERATIONS {
                        return Err(MasterError::InvalidSettings(format!(
                            "the components asked for {MAX_EVENT_ITERATIONS} time events at \
                             t = {t} without time advancing (nextEventTime not after the \
                             current time)"
                        )));
                    }
                }
                let (step_event, terminate) = components.completed_integrator_step(t)?;
                if terminate {
                    components.record(&mut recorder, k, t, max_rows)?;
                    statistics.terminated_at = Some(t);
                    break;
                }
                let is_time_event = time_event <= t_end;
                if state_event || is_time_event || step_event {
                    statistics.state_events += u64::from(state_event);
                    statistics.time_events += u64::from(is_time_event);
                    statistics.step_events += u64::from(step_event);
                    components.record(&mut recorder, k, t, max_rows)?;
                    components.for_each(t, "fmi2EnterEventMode", |u| u.enter_event_mode())?;
                    let outcome = components.event_iteration(t, &mut next_time_events)?;
                    if outcome.terminate {
                        // The row before the event is the last one, as FMPy and fmusim write.
                        statistics.terminated_at = Some(t);
                        break;
                    }
                    components.for_each(t, "fmi2EnterContinuousTimeMode", |u| {
                        u.enter_continuous_time_mode()
                    })?;
                    if outcome.states_changed {
                        components.states(t, &mut x)?;
                    }
                    if outcome.nominals_changed {
                        components.nominals(t, &mut nominals)?;
                        integrator.set_nominals(&nominals);
                    }
                    integrator.restart(t, &x)?;
                    components.indicators(t, &x, &mut z_before)?;
                    components.record(&mut recorder, k, t, max_rows)?;
                    if k <= self.grid.steps() && t == self.grid.time(k) {
                        k += 1;
                    }
                } else {
                    z_before.copy_from_slice(&z);
                    if k <= self.grid.steps() && t == self.grid.time(k) {
                        components.record(&mut recorder, k, t, max_rows)?;
                        k += 1;
                    }
                }
            }
            statistics.solver = integrator.statistics();
        }
        let rows = recorder.rows;
        drop(recorder);
        if let Some(writer) = stream {
            writer.flush().map_err(MasterError::Output)?;
        }
        let t_last = t;
        components.for_each(t_last, "fmi2Terminate", |u| u.terminate())?;
        for (alias, column) in &self.plan.aliases {
            results.add_alias(alias, column);
        }
        Ok(ModelExchangeRun {
            results,
            statistics,
            rows,
        })
    }
}

/// The co-simulation master's limits on a fixed-step solver's step ([`TimeGrid`]: a finite,
/// positive step), fewer than [`MAX_FIXED_STEPS`] steps, and a step that advances the time at
/// the run's largest time (else the run would never end).
fn fixed_step_limits(settings: &ModelExchangeSettings) -> Result<(), MasterError> {
    let name = match settings.solver.solver {
        Solver::Euler => "euler",
        Solver::Rk4 => "rk4",
        // The adaptive solvers choose their own steps.
        _ => return Ok(()),
    };
    let h = settings.solver.fixed_step;
    let refuse = |reason: String| {
        Err(MasterError::InvalidSettings(format!(
            "{name} with the fixed step {h:e}: {reason}"
        )))
    };
    if !(h.is_finite() && h > 0.0) {
        return refuse("the step must be finite and positive".to_owned());
    }
    // Fewer than MAX_FIXED_STEPS: each step is one to five right-hand-side evaluations.
    let steps = (settings.stop_time - settings.start_time) / h;
    if steps >= MAX_FIXED_STEPS {
        return refuse(format!(
            "{steps:e} steps from {} to {}: too many (fewer than {MAX_FIXED_STEPS:e}; a larger \
             --solver-step, or --solver dopri5)",
            settings.start_time, settings.stop_time
        ));
    }
    let largest = settings.start_time.abs().max(settings.stop_time.abs());
    if largest + h <= largest {
        return refuse(format!(
            "the step does not advance the time at t = {largest} (below its resolution there)"
        ));
    }
    // The rest of the co-simulation grid's checks (finite times, stop after start).
    match TimeGrid::new(settings.start_time, settings.stop_time, h) {
        Ok(_) => Ok(()),
        Err(MasterError::InvalidSettings(reason)) => refuse(reason),
        Err(other) => Err(other),
    }
}

/// Bisection on the continuous extension of the last step for the first instant at which an
/// indicator has left the domain it had at the step start. Returns that time (the right end of
/// the final bracket, so the FMU sees the indicator after the crossing) with the state there in
/// `x` and the indicators there in `z`.
/// `z_probe` and `x_probe` are scratch of the lengths of `z` and `x` (nothing is allocated).
fn locate_event(
    components: &Shared<'_>,
    integrator: &Stepper<'_, '_, '_, '_>,
    z_before: &[f64],
    (z, z_probe): (&mut [f64], &mut [f64]),
    (x, x_probe): (&mut [f64], &mut [f64]),
) -> Result<f64, MasterError> {
    let (mut low, mut high) = (integrator.t_old(), integrator.t_new());
    x.copy_from_slice(integrator.x_new());
    while high - low > EVENT_TIME_TOLERANCE * high.abs().max(1.0) {
        let middle = 0.5 * (low + high);
        if middle <= low || middle >= high {
            break;
        }
        integrator.interpolate(middle, x_probe)?;
        components.indicators(middle, x_probe, z_probe)?;
        if crossed(z_before, z_probe) {
            high = middle;
            x.copy_from_slice(x_probe);
            z.copy_from_slice(z_probe);
        } else {
            low = middle;
        }
    }
    Ok(high)
}

/// The system's parameter values, one `fmi2Set*` each (before initialization).
fn set_parameters(
    unit: &mut Instance,
    parameters: &[BoundParameter],
) -> Result<(), (&'static str, UnitError)> {
    for parameter in parameters {
        let vr = [parameter.value_reference];
        match &parameter.value {
            Value::Real(v) => {
                CoSimulationUnit::set_real(unit, &vr, &[*v]).map_err(|e| ("fmi2SetReal", e))?
            }
            Value::Integer(v) => CoSimulationUnit::set_integer(unit, &vr, &[*v])
                .map_err(|e| ("fmi2SetInteger", e))?,
            Value::Boolean(v) => CoSimulationUnit::set_boolean(unit, &vr, &[*v])
                .map_err(|e| ("fmi2SetBoolean", e))?,
            Value::String(v) => CoSimulationUnit::set_string(unit, &vr, &[v.as_str()])
                .map_err(|e| ("fmi2SetString", e))?,
        }
    }
    Ok(())
}
