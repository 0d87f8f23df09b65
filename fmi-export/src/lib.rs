//! The FMI 2.0 Co-Simulation export layer (work in progress: see ARCHITECTURE.md).
pub mod declaration;
pub mod model;
pub mod snapshot;

pub use declaration::*;
pub use model::Model;
pub use snapshot::{StateReader, StateWriter};
