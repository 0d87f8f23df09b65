//! The FMI 3.0 importer: [`Fmu3`] (an FMI 3.0 FMU opened, checked, its libraries loaded),
//! [`Instance3`] (the safe typed API over one `fmi3Instance`), [`ScalarView`] and
//! [`ScalarInstance`] (the FMU and its instances as the masters see every model: one scalar per
//! array element, in the shape of FMI 2.0).
//!
//! Beside the FMI 2.0 importer at the crate root, sharing its archive extraction and limits,
//! its errors, its logger context and call traces. [`AnyFmu`](crate::AnyFmu) and
//! [`AnyInstance`](crate::AnyInstance) put the two standards behind one type.

mod fmu;
mod instance;
mod library;
mod logger;
mod scalar;
mod view;

pub use fmu::{Fmu3, PLATFORM3};
pub use instance::{DoStepResult, Instance3};
pub use library::{CoSimulationFunctions, Fmi3Functions, Interface, ModelExchangeFunctions};
pub use scalar::ScalarInstance;
pub use view::{Element, MAX_ELEMENTS, ScalarView, ViewVariable};
