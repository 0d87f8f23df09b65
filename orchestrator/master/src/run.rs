//! The master: initialization, the run, termination.

use std::io::Write;

use ssp_system::{BoundParameter, ResolvedSystem, Value};

use super::algorithm::MasterAlgorithm;
use super::buffers::Buffers;
use super::error::MasterError;
use super::gauss_seidel::GaussSeidel;
use super::jacobi::{Jacobi, JacobiThreads};
use super::plan::Plan;
use super::recorder::{Progress, Recorder, RowColumns, RowObserver};
use super::results::{MAX_RETAINED_VALUES, Results};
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
    rows: usize,
    ended_early: Option<EarlyEnd>,
}

/// A run that a component ended before the stop time, as FMI 2.0 lets it: `fmi2DoStep` returned
/// `fmi2Discard` and `fmi2GetBooleanStatus(fmi2Terminated)` said true. The results end at `time`:
/// the communication point the refused step started from, or, for a one-FMU run whose FMU says
/// it got further (`fmi2LastSuccessfulTime`), that time, with a last row of the outputs there
/// (as FMPy and fmusim record it).
#[derive(Clone, Debug, PartialEq)]
pub struct EarlyEnd {
    pub component: String,
    pub time: f64,
    /// What the component's FMU said (the importer's message, with what it logged).
    pub message: String,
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
        let plan = Plan::observed(
            system,
            signals,
            &settings.recording,
            &settings.retain,
            &settings.observe,
        )?;
        if plan.keep_rows {
            let columns = plan.kept.len() + 1;
            let rows = every.count();
            if rows.saturating_mul(columns) > MAX_RETAINED_VALUES {
                return Err(MasterError::TooManyValues { rows, columns });
            }
        }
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
            rows: 0,
            ended_early: None,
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

    /// The names of the recorded columns (after `time`), as the output stream gets them.
    pub fn column_names(&self) -> impl Iterator<Item = &str> {
        self.plan.columns[..self.plan.streamed]
            .iter()
            .map(|(name, _)| name.as_str())
    }

    /// The index of column `name` in the rows a [`RowObserver`] sees: a recorded column, a
    /// system output (the column of what feeds it), or a name of [`MasterSettings::observe`].
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.plan.column_index(name)
    }

    /// Renames the recorded columns (before the run; e.g. to drop the `component.` prefix of a
    /// one-FMU run): the output stream's header and the results use the new names.
    pub fn rename_columns(&mut self, mut rename: impl FnMut(&str) -> String) {
        self.plan.rename_columns(&mut rename);
    }

    /// The number of rows recorded by the run (streamed or kept).
    pub fn rows_recorded(&self) -> usize {
        self.rows
    }

    /// Set when a component ended the run before the stop time ([`EarlyEnd`]).
    pub fn ended_early(&self) -> Option<&EarlyEnd> {
        self.ended_early.as_ref()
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
        progress: impl FnMut(Progress),
    ) -> Result<Results, MasterError> {
        self.run_streaming(None, progress)
    }

    /// Runs, writing every recorded row to `stream` as CSV as it is recorded (the header first,
    /// then one row per recorded point, in the bytes of [`Results::write_csv`]), and returns the
    /// columns that [`MasterSettings::retain`] keeps. The stream is flushed at the end.
    pub fn run_streaming(
        &mut self,
        stream: Option<&mut dyn Write>,
        progress: impl FnMut(Progress),
    ) -> Result<Results, MasterError> {
        self.run_observed(stream, None, progress)
    }

    /// [`Master::run_streaming`], showing every recorded row to `observer` as it is recorded
    /// (see [`RowObserver`]; its columns are the recorded ones, then those only kept or
    /// [`MasterSettings::observe`]d, [`Master::column_index`]). With no stream, nothing
    /// [`MasterSettings::retain`]ed and an observer, a run keeps nothing but what the observer
    /// keeps.
    pub fn run_observed(
        &mut self,
        mut stream: Option<&mut dyn Write>,
        observer: Option<&mut dyn RowObserver>,
        mut progress: impl FnMut(Progress),
    ) -> Result<Results, MasterError> {
        if self.finished {
            return Err(MasterError::InvalidSettings(
                "this master has already run (build a new one with fresh units)".to_string(),
            ));
        }
        self.finished = true;
        let mut observer = observer;
        if let Some(observer) = observer.as_deref_mut() {
            observer
                .start(&RowColumns { plan: &self.plan })
                .map_err(MasterError::InvalidSettings)?;
        }
        self.initialize()?;

        let streamed = self.plan.streamed;
        if let Some(writer) = stream.as_deref_mut() {
            self.plan.write_header(writer)?;
        }
        let kept_names = self.plan.result_names();
        let capacity = if self.plan.keep_rows {
            self.every.count()
        } else {
            0
        };
        let mut results = Results::with_capacity(kept_names, capacity);
        let steps = self.grid.steps();
        let mut recorder = Recorder::new(
            &self.plan.columns,
            match stream.as_mut() {
                Some(writer) => Some((&mut **writer as &mut dyn Write, streamed)),
                None => None,
            },
            &mut results,
            &self.plan.kept,
            self.plan.keep_rows,
            self.every,
            &mut progress,
            steps,
            match observer {
                Some(observer) => Some(&mut *observer as &mut dyn RowObserver),
                None => None,
            },
        );
        let mut outcome = self.algorithm.run(
            &mut self.units,
            &self.plan,
            &mut self.buffers,
            &self.grid,
            &mut recorder,
        );
        // A one-FMU run that its FMU ended inside a step: the row where the FMU stopped.
        let mut ended_at = None;
        if let Err(MasterError::Unit { time, source, .. }) = &outcome
            && source.is_termination()
            && let ([unit], [io]) = (self.units.as_mut_slice(), self.plan.units.as_slice())
            && let Some(t_end) = unit.last_successful_time().filter(|t_end| t_end > time)
        {
            let row = io
                .outputs
                .get(unit, &mut self.buffers)
                .map_err(|(call, e)| MasterError::unit(&io.name, call, t_end, e))
                .and_then(|()| recorder.record(steps, t_end, &self.buffers));
            match row {
                Ok(()) => ended_at = Some(t_end),
                Err(error) => outcome = Err(error),
            }
        }
        self.rows = recorder.rows;
        let mut stop = self.grid.time(steps);
        match outcome {
            Ok(()) => {}
            Err(MasterError::Unit {
                component,
                time,
                source,
                ..
            }) if source.is_termination() => {
                stop = ended_at.unwrap_or(time);
                self.ended_early = Some(EarlyEnd {
                    component,
                    time: stop,
                    message: source.message().to_string(),
                });
            }
            Err(error) => return Err(error),
        }
        if let Some(writer) = stream {
            writer.flush().map_err(MasterError::Output)?;
        }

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
        for (index, ((unit, io), parameters)) in self
            .units
            .iter_mut()
            .zip(&self.plan.units)
            .zip(&self.parameters)
            .enumerate()
        {
            let fail = |call| move |e| MasterError::unit(&io.name, call, start, e);
            let tolerance = self.settings.tolerance_of(index);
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
