//! The one trait every master algorithm implements.
//!
//! An algorithm is handed the units, the [`Plan`] (the batches of every component and the
//! flat value buffers, built once before the run) and the time grid; it steps from t_0 to
//! t_n, calling the [`Recorder`] once per communication point. It owns its own scratch batch
//! layout (Gauss-Seidel splits each component's inputs into those set before and after its
//! evaluation, Jacobi sets all of them at once), built from the plan in its constructor, so
//! the loop allocates nothing.
//!
//! To add an algorithm: a module implementing [`MasterAlgorithm`], a variant of
//! [`Algorithm`](crate::Algorithm), and one arm in `Master::new` that builds it.

use super::buffers::Buffers;
use super::error::MasterError;
use super::plan::Plan;
use super::recorder::Recorder;
use super::settings::TimeGrid;
use super::unit::CoSimulationUnit;

/// A master algorithm: the run from t_0 to t_n, after the master's initialization.
pub(crate) trait MasterAlgorithm<U: CoSimulationUnit + Send> {
    fn run(
        &mut self,
        units: &mut [U],
        plan: &Plan,
        buffers: &mut Buffers,
        grid: &TimeGrid,
        recorder: &mut Recorder<'_>,
    ) -> Result<(), MasterError>;
}
