//! The master: initialization, the run, termination.

use ssp_system::{BoundParameter, ResolvedSystem, Value};

use super::algorithm::MasterAlgorithm;
use super::buffers::Buffers;
use super::error::MasterError;
use super::gauss_seidel::GaussSeidel;
use super::jacobi::{Jacobi, JacobiThreads};
use super::plan::Plan;
use super::recorder::{Progress, Recorder};
use super::results::Results;
use super::settings::{Algorithm, MasterSettings, RecordEvery, TimeGrid};
use super::signals::Signals;
use super::unit::CoSimulationUnit;

/// A fixed-step co-simulation master over a [`ResolvedSystem`] and one unit per component.
///
/// Units must be `Send` so that the threaded Jacobi algorithm can step each on its own thread
/// (an FMI 2.0 instance may be called from any thread, one call at a time).
///
/// Sequence: for every unit `setup_experiment(tolerance, start, stop)`, the parameter values of
/// the system (one `set_*` each), `enter_initialization_mode`; one exchange in the Gauss-Seidel
/// order with the signals at the start time (so that initial outputs that depend on inputs are
/// computed from the connected values, for either algorithm; for Jacobi on a system with an
/// algebraic loop, in document order, inputs fed by later components keeping their values);
/// `exit_initialization_mode`; the run (the chosen [`Algorithm`]); `terminate`.
pub struct Master<U = Box<dyn CoSimulationUnit + Send>> {
    units: Vec<U>,
    plan: Plan,
    algorithm: Box<dyn MasterAlgorithm<U>>,
    buffers: Buffers,
    parameters: Vec<Vec<BoundParameter>>,
    grid: TimeGrid,
    every: RecordEvery,
    settings: MasterSettings,
    finished: bool,
}

impl<U: CoSimulationUnit + Send> Master<U> {
    /// Plans a run: `units[i]` runs `system.components[i]`; `signals` feed system inputs (or
    /// unconnected inputs). Every name is resolved here: nothing is looked up during the run.
    pub fn new(
        system: &ResolvedSystem,
        units: Vec<U>,
        signals: Signals,
        settings: MasterSettings,
    ) -> Result<Self, MasterError> {
        if units.len() != system.components.len() {
            return Err(MasterError::UnitCount {
                components: system.components.len(),
                units: units.len(),
            });
        }
        if settings.algorithm == Algorithm::GaussSeidel {
            system.gauss_seidel_order().map_err(MasterError::System)?;
        }
        let grid = TimeGrid::new(settings.start_time, settings.stop_time, settings.step_size)?;
        let every = RecordEvery::new(&grid, settings.step_size, settings.output_interval)?;
        let plan = Plan::new(system, signals, &settings.recording)?;
        let algorithm: Box<dyn MasterAlgorithm<U>> = match settings.algorithm {
            Algorithm::GaussSeidel => Box::new(GaussSeidel::new(&plan)),
            Algorithm::Jacobi { threads: false } => Box::new(Jacobi::new(&plan)),
            Algorithm::Jacobi { threads: true } => Box::new(JacobiThreads),
        };
        Ok(Self {
            units,
            buffers: plan.buffers.clone(),
            plan,
            algorithm,
            parameters: system
                .components
                .iter()
                .map(|c| c.parameters.clone())
                .collect(),
            grid,
            every,
            settings,
            finished: false,
        })
    }

    /// What the user should know before running (e.g. system inputs without a signal).
    pub fn warnings(&self) -> &[String] {
        &self.plan.warnings
    }

    /// The communication points of the run.
    pub fn grid(&self) -> &TimeGrid {
        &self.grid
    }

    /// The names of the result columns (after `time`).
    pub fn column_names(&self) -> impl Iterator<Item = &str> {
        self.plan.columns.iter().map(|(name, _)| name.as_str())
    }

    /// The units (e.g. to inspect them after the run).
    pub fn units_mut(&mut self) -> &mut [U] {
        &mut self.units
    }

    /// Gives the units back (after a run, to reset and reuse them in the next master).
    pub fn into_units(self) -> Vec<U> {
        self.units
    }

    /// Initializes, runs to the stop time and terminates; a master runs once.
    pub fn run(&mut self) -> Result<Results, MasterError> {
        self.run_with_progress(|_| {})
    }

    /// [`Master::run`], calling `progress` about a hundred times along the way.
    pub fn run_with_progress(
        &mut self,
        mut progress: impl FnMut(Progress),
    ) -> Result<Results, MasterError> {
        if self.finished {
            return Err(MasterError::InvalidSettings(
                "this master has already run (build a new one with fresh units)".to_string(),
            ));
        }
        self.finished = true;
        self.initialize()?;

        let names = self.plan.columns.iter().map(|(n, _)| n.clone()).collect();
        let mut results = Results::with_capacity(names, self.every.count());
        let steps = self.grid.steps();
        let mut recorder = Recorder {
            results: &mut results,
            columns: &self.plan.columns,
            every: self.every,
            progress: &mut progress,
            progress_every: (steps / 100).max(1),
            steps,
        };
        self.algorithm.run(
            &mut self.units,
            &self.plan,
            &mut self.buffers,
            &self.grid,
            &mut recorder,
        )?;

        let stop = self.grid.time(steps);
        for (unit, io) in self.units.iter_mut().zip(&self.plan.units) {
            unit.terminate()
                .map_err(|e| MasterError::unit(&io.name, "fmi2Terminate", stop, e))?;
        }
        for (alias, column) in &self.plan.aliases {
            results.add_alias(alias, column);
        }
        Ok(results)
    }

    fn initialize(&mut self) -> Result<(), MasterError> {
        let start = self.grid.time(0);
        let stop = self.grid.time(self.grid.steps());
        let tolerance = self.settings.tolerance;
        for ((unit, io), parameters) in self
            .units
            .iter_mut()
            .zip(&self.plan.units)
            .zip(&self.parameters)
        {
            let fail = |call| move |e| MasterError::unit(&io.name, call, start, e);
            unit.setup_experiment(tolerance, start, Some(stop))
                .map_err(fail("fmi2SetupExperiment"))?;
            for parameter in parameters {
                let vr = [parameter.value_reference];
                match &parameter.value {
                    Value::Real(v) => unit.set_real(&vr, &[*v]).map_err(fail("fmi2SetReal"))?,
                    Value::Integer(v) => unit
                        .set_integer(&vr, &[*v])
                        .map_err(fail("fmi2SetInteger"))?,
                    Value::Boolean(v) => unit
                        .set_boolean(&vr, &[*v])
                        .map_err(fail("fmi2SetBoolean"))?,
                    Value::String(v) => unit
                        .set_string(&vr, &[v.as_str()])
                        .map_err(fail("fmi2SetString"))?,
                }
            }
            unit.enter_initialization_mode()
                .map_err(fail("fmi2EnterInitializationMode"))?;
        }
        self.plan.write_signals(start, &mut self.buffers);
        GaussSeidel::new(&self.plan).exchange(
            &mut self.units,
            &self.plan,
            &mut self.buffers,
            start,
        )?;
        for (unit, io) in self.units.iter_mut().zip(&self.plan.units) {
            unit.exit_initialization_mode()
                .map_err(|e| MasterError::unit(&io.name, "fmi2ExitInitializationMode", start, e))?;
        }
        Ok(())
    }
}
