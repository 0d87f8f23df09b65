//! The master: fixed-step co-simulation of a [`ResolvedSystem`](ssp_system::ResolvedSystem).
//!
//! - [`CoSimulationUnit`]: what is driven: an FMU instance (the importer's
//!   [`Instance`](fmi_import::Instance) implements it) or any in-process model;
//! - [`Master`]: initialization, the run ([`Algorithm::GaussSeidel`], the default, or
//!   [`Algorithm::Jacobi`]), termination; [`TimeGrid`]: the communication points, landing exactly
//!   on the stop time;
//! - [`Signals`]: scenario functions and input files ([`CsvInput`]) feeding system inputs;
//! - [`Results`]: the recorded table, written as CSV;
//! - [`ModelExchangeMaster`] ([`me`]): the components as FMI 2.0 Model Exchange instances under
//!   one integrator (Euler, RK4, Dormand-Prince 5(4)) with time, state and step events.
//!
//! The hot loop is flat: names are resolved to value references and buffer slots when the master
//! is built; per component and step there is one batched set and one batched get per type, into
//! preallocated arrays; results go into preallocated columns.
#![forbid(unsafe_code)]
mod algorithm;
mod buffers;
pub mod csv_input;
pub mod error;
mod fmu_unit;
mod gauss_seidel;
mod jacobi;
pub mod me;
pub mod pattern;
mod plan;
mod recorder;
pub mod results;
mod run;
pub mod session;
pub mod settings;
pub mod signals;
pub mod unit;

pub use csv_input::{CsvError, CsvInput};
pub use error::MasterError;
pub use me::{
    ContinuousSystem, ModelExchangeMaster, ModelExchangeRun, ModelExchangeSettings,
    ModelExchangeStatistics, OpenInput, Solver,
};
pub use recorder::{Progress, RowColumns, RowObserver};
pub use results::{MAX_RETAINED_VALUES, Results, Retain};
pub use run::{EarlyEnd, Master};
pub use session::{OpenSystem, RunObserver, RunOptions, SessionError, Silent, SystemRun};
pub use settings::{Algorithm, MasterSettings, Recording, STEP_COUNT_TOLERANCE, TimeGrid};
pub use signals::{Signal, Signals, TableSignal};
pub use unit::{CoSimulationUnit, UnitError};
