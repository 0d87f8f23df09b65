//! Run settings and the communication-point grid.

use super::error::MasterError;
use super::results::Retain;

/// How a communication step is coordinated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// Gauss-Seidel at the communication point (the default; docs/model.md section 6). At t_k,
    /// components are evaluated in dependency order: each gets its inputs whose sources are
    /// already evaluated at t_k, then its outputs are read; the inputs fed by components later in
    /// the order are set after all have been evaluated; then every component steps from t_k to
    /// t_k + h. So a direct-feedthrough chain is evaluated within the communication point (the
    /// CE150 loop: plant outputs x_k -> controller inputs -> controller outputs u_k -> plant
    /// inputs -> both step), and every component steps from the same t_k. This is not the
    /// "sequential" Gauss-Seidel in which one component steps to t_{k+1} before the next reads
    /// its outputs; that variant is not implemented.
    #[default]
    GaussSeidel,
    /// Jacobi: at t_k every component's inputs are set from the outputs read right after the
    /// previous step (at t_k, before any input of t_k was set), then all step from t_k. No
    /// feedthrough is evaluated within the communication point: an output that depends directly
    /// on an input reflects that input one step late (the CE150 controller's u applied over
    /// [t_k, t_k+1] is computed from x_{k-1}). With `threads`, the components step in parallel
    /// (persistent worker threads, two spinning barriers per step), else one after the other; the
    /// values are identical. Threads pay off only when a component's step costs much more than
    /// the synchronization (several microseconds): for the CE150 system at h = 1 ms (about 1 us
    /// of work per step) the sequential run is faster.
    Jacobi { threads: bool },
}

/// Settings of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct MasterSettings {
    pub start_time: f64,
    pub stop_time: f64,
    /// The communication step h.
    pub step_size: f64,
    pub algorithm: Algorithm,
    /// Record every `output_interval` (a multiple of the step size) instead of every
    /// communication point; the stop time is always recorded.
    pub output_interval: Option<f64>,
    /// The relative tolerance given to every unit's `setupExperiment` with
    /// `toleranceDefined = true`. `None`: each unit gets its entry of `component_tolerances`.
    pub tolerance: Option<f64>,
    /// Per component (in system order), the tolerance used when `tolerance` is `None` (the
    /// session fills it from each FMU's DefaultExperiment). A missing or `None` entry: the
    /// tolerance is not defined (`toleranceDefined = false`), as FMPy does for an FMU whose
    /// DefaultExperiment has none.
    pub component_tolerances: Vec<Option<f64>>,
    /// The recorded columns: what the output stream gets.
    pub recording: Recording,
    /// What the returned results keep in memory.
    pub retain: Retain,
    /// Columns a [`RowObserver`](crate::RowObserver) reads ([`Master::run_observed`]): names as
    /// in [`Recording::Variables`]; one that is not recorded is added to the observed row only
    /// (not to the output stream, not to the results). [`Master::column_index`] gives each
    /// one's place in the row.
    ///
    /// [`Master::run_observed`]: crate::Master::run_observed
    /// [`Master::column_index`]: crate::Master::column_index
    pub observe: Vec<String>,
}

impl MasterSettings {
    /// Gauss-Seidel from `start_time` to `stop_time` with step `step_size`, recording every
    /// communication point.
    pub fn new(start_time: f64, stop_time: f64, step_size: f64) -> Self {
        Self {
            start_time,
            stop_time,
            step_size,
            algorithm: Algorithm::GaussSeidel,
            output_interval: None,
            tolerance: None,
            component_tolerances: Vec::new(),
            recording: Recording::Default,
            retain: Retain::All,
            observe: Vec::new(),
        }
    }

    /// The tolerance component `index` is set up with (see [`MasterSettings::tolerance`]).
    pub fn tolerance_of(&self, index: usize) -> Option<f64> {
        self.tolerance
            .or_else(|| self.component_tolerances.get(index).copied().flatten())
    }
}

/// Which values become result columns (after `time`).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Recording {
    /// For each component in order, in model-variable order: every output (Real, Integer,
    /// Boolean), and every input fed by a system input or a signal (the references and
    /// disturbances). Inputs fed by another component are not repeated: they equal that output.
    #[default]
    Default,
    /// These names: `component.variable` (an output or an input: an input records the value it is
    /// given), a system input or a system output connector.
    Variables(Vec<String>),
    /// Names and glob patterns ([`crate::pattern`]) in order: a pattern selects the matching
    /// columns of [`Recording::Default`] in their order, a plain name is taken as in
    /// [`Recording::Variables`]; a column selected twice is recorded once, and a pattern that
    /// matches nothing is an error. `["*"]` is the same as `Default`.
    Patterns(Vec<String>),
}

/// Relative tolerance for "the stop time is a whole number of steps".
pub const STEP_COUNT_TOLERANCE: f64 = 1e-9;

/// The communication points t_0 = start, ..., t_n = stop.
///
/// t_k = start + k h, by multiplication (no accumulated rounding). When (stop - start)/h is
/// within 1e-9 (relative) of an integer n, there are n steps of h and t_n is exactly the stop
/// time; otherwise there are floor((stop - start)/h) full steps and a last, shorter step that
/// lands exactly on the stop time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    start: f64,
    stop: f64,
    step: f64,
    steps: usize,
    /// The last step is shorter than h.
    shortened: bool,
}

impl TimeGrid {
    pub fn new(start: f64, stop: f64, step: f64) -> Result<Self, MasterError> {
        let invalid = |m: String| Err(MasterError::InvalidSettings(m));
        if !start.is_finite() || !stop.is_finite() {
            return invalid(format!(
                "start time {start} and stop time {stop} must be finite"
            ));
        }
        if !(step > 0.0 && step.is_finite()) {
            return invalid(format!("the step size must be positive, not {step}"));
        }
        if stop < start {
            return invalid(format!(
                "the stop time {stop} is before the start time {start}"
            ));
        }
        let ratio = (stop - start) / step;
        if ratio > 1e12 {
            return invalid(format!(
                "{ratio:e} steps from {start:?} to {stop:?} with h = {step:?}: too many (at \
                 most 1e12)"
            ));
        }
        let nearest = ratio.round();
        let (steps, shortened) =
            if (ratio - nearest).abs() <= STEP_COUNT_TOLERANCE * nearest.max(1.0) {
                (nearest as usize, false)
            } else {
                (ratio.floor() as usize + 1, true)
            };
        Ok(Self {
            start,
            stop,
            step,
            steps,
            shortened,
        })
    }

    /// The number of steps n (there are n + 1 communication points).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// t_k (t_n is exactly the stop time).
    pub fn time(&self, k: usize) -> f64 {
        if k >= self.steps {
            self.stop
        } else {
            self.start + k as f64 * self.step
        }
    }

    /// The size of step k (from t_k): h, except a shortened last step, stop - t_{n-1}.
    pub fn step_size(&self, k: usize) -> f64 {
        if self.shortened && k + 1 == self.steps {
            self.stop - self.time(k)
        } else {
            self.step
        }
    }

    /// Whether the last step is shorter than h.
    pub fn last_step_shortened(&self) -> bool {
        self.shortened
    }
}

/// Which communication points are recorded: every `every`-th, and the last.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct RecordEvery {
    pub every: usize,
    pub steps: usize,
}

impl RecordEvery {
    pub fn new(
        grid: &TimeGrid,
        step: f64,
        output_interval: Option<f64>,
    ) -> Result<Self, MasterError> {
        let every = match output_interval {
            None => 1,
            Some(interval) => {
                let ratio = interval / step;
                let nearest = ratio.round();
                if interval.is_nan()
                    || interval <= 0.0
                    || nearest < 1.0
                    || (ratio - nearest).abs() > STEP_COUNT_TOLERANCE * nearest
                {
                    return Err(MasterError::InvalidSettings(format!(
                        "the output interval {interval} must be a positive multiple of the step \
                         size {step}"
                    )));
                }
                nearest as usize
            }
        };
        Ok(Self {
            every,
            steps: grid.steps(),
        })
    }

    #[inline]
    pub fn records(&self, k: usize) -> bool {
        // Every point (the usual case) without a division per step.
        self.every == 1 || k.is_multiple_of(self.every) || k == self.steps
    }

    /// The number of recorded points.
    pub fn count(&self) -> usize {
        self.steps / self.every + 1 + usize::from(!self.steps.is_multiple_of(self.every))
    }
}
