//! The system: which FMUs, how they are connected, with which parameter values.
//!
//! A pipeline of its own:
//! 1. [`load_system`] reads an SSP 1.0 `.ssd` file or `.ssp` archive into a
//!    [`SystemDescription`] (structure only: [`ssd`], parameter sets: [`ssv`]); errors carry the
//!    file, the line and the element;
//! 2. [`FmuLocator`] finds each component's FMU (the source relative to the SSD, overrides, a
//!    search path);
//! 3. [`resolve()`] checks the description against each component's model description and
//!    resolves names to value references once, with the Gauss-Seidel order ([`graph`]): a
//!    [`ResolvedSystem`], what the master runs.
#![forbid(unsafe_code)]
pub mod error;
pub mod graph;
pub mod load;
pub mod parameters;
pub mod resolve;
pub mod resolved;
pub mod ssd;
pub mod ssv;
pub mod value;
mod xml;
pub use xml::MAX_DEPTH;

pub use error::{Location, SystemError, SystemErrorKind, SystemWarning};
pub use load::{FmuLocator, LoadedSystem, SSP_DEFAULT_SSD, load_system};
pub use parameters::{bind_text_value, bind_value};
pub use resolve::resolve;
pub use resolved::{
    BoundParameter, InputPort, OrderProblem, OutputPort, ResolvedComponent, ResolvedConnection,
    ResolvedSystem, Source, SystemInput, SystemOutput,
};
pub use ssd::{
    Annotation, Component, Connection, Connector, ConnectorKind, ConnectorType, Endpoint,
    Experiment, ParameterBinding, ParameterSource, SystemDescription, XmlElement, parse_ssd,
    read_ssd,
};
pub use ssv::{Parameter, ParameterSet, ParameterValue, parse_ssv, read_ssv};
pub use value::{Value, variable_base_type, variable_start};
