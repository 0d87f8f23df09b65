//! Errors of the master.

use std::fmt;
use std::path::PathBuf;

use ssp_system::SystemError;

use super::csv_input::CsvError;
use super::unit::UnitError;

/// An error of the master: invalid settings or signals before the run, a unit's failure during it.
#[derive(Debug)]
pub enum MasterError {
    /// Step size, times or output interval that do not make a run.
    InvalidSettings(String),
    /// A signal or recording name that matches nothing, a signal for a connected input, ...
    InvalidSignal(String),
    /// The number of units does not match the number of components.
    UnitCount { components: usize, units: usize },
    /// A unit failed: which component, which FMI call, at which time.
    Unit {
        component: String,
        call: &'static str,
        time: f64,
        source: UnitError,
    },
    /// A CSV input file.
    Csv(CsvError),
    /// Writing results.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Writing the results stream (the output file or stdout).
    Output(std::io::Error),
    /// The run would keep more values in memory than [`MAX_RETAINED_VALUES`] allows.
    ///
    /// [`MAX_RETAINED_VALUES`]: crate::results::MAX_RETAINED_VALUES
    TooManyValues { rows: usize, columns: usize },
    /// The system cannot run under the chosen algorithm (an algebraic loop under Gauss-Seidel).
    System(SystemError),
    /// A worker thread of the threaded Jacobi master panicked.
    WorkerPanicked { component: String },
    /// A fixed-step Model Exchange solver made a state NaN or infinite: the step from `time`
    /// with `step`; `state` is its index in the system's state vector, `name` the state
    /// (`component.variable`, filled in by the master).
    NonFiniteState {
        solver: &'static str,
        time: f64,
        step: f64,
        state: usize,
        name: String,
        value: f64,
    },
}

impl MasterError {
    /// A unit failure (kept out of line: it is built on the error path only).
    #[cold]
    pub(crate) fn unit(component: &str, call: &'static str, time: f64, source: UnitError) -> Self {
        Self::Unit {
            component: component.to_string(),
            call,
            time,
            source,
        }
    }
}

impl fmt::Display for MasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidSettings(message) => write!(f, "invalid settings: {message}"),
            Self::InvalidSignal(message) => write!(f, "{message}"),
            Self::UnitCount { components, units } => write!(
                f,
                "the system has {components} components but {units} units were given"
            ),
            Self::Unit {
                component,
                call,
                time,
                source,
            } => write!(f, "{component}: {call} failed at t = {time}: {source}"),
            Self::Csv(e) => write!(f, "{e}"),
            Self::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Self::Output(e) => write!(f, "writing the results: {e}"),
            Self::TooManyValues { rows, columns } => write!(
                f,
                "the run would keep {rows} rows of {columns} columns in memory (for its metrics, \
                 figure or returned results), more than the limit of {} values ({} MB): record \
                 fewer points (--output-interval, a larger --step-size) or shorten the run; a \
                 run that only writes its results to --output-file or stdout streams them with \
                 no limit",
                crate::results::MAX_RETAINED_VALUES,
                crate::results::MAX_RETAINED_VALUES * 8 / 1_000_000
            ),
            Self::System(e) => write!(f, "{e}"),
            Self::WorkerPanicked { component } => {
                write!(f, "the worker thread of '{component}' panicked")
            }
            Self::NonFiniteState {
                solver,
                time,
                step,
                state,
                name,
                value,
            } => {
                let name = if name.is_empty() {
                    format!("number {}", state + 1)
                } else {
                    name.clone()
                };
                write!(
                    f,
                    "{solver}: the state {name} became {value} at t = {} (the step from t = \
                     {time} with h = {step:e}): the fixed step is too large for this model, or \
                     the model diverges (try a smaller --solver-step, or --solver dopri5)",
                    time + step
                )
            }
        }
    }
}

impl std::error::Error for MasterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Unit { source, .. } => Some(source),
            Self::Csv(e) => Some(e),
            Self::System(e) => Some(e),
            Self::Io { source, .. } => Some(source),
            Self::Output(source) => Some(source),
            _ => None,
        }
    }
}

impl From<CsvError> for MasterError {
    fn from(e: CsvError) -> Self {
        Self::Csv(e)
    }
}
