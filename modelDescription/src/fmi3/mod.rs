//! FMI 3.0: the model description as Rust types, its deterministic writer, its lenient reader
//! and its semantic check, beside (and sharing the element tree, the writer primitives and the
//! unchanged types with) the FMI 2.0 ones at the crate root.
//!
//! ```
//! use model_description::fmi3::{Causality, ModelDescription, Severity};
//!
//! let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
//! <fmiModelDescription fmiVersion="3.0" modelName="Gain" instantiationToken="{0}">
//!   <CoSimulation modelIdentifier="Gain"/>
//!   <ModelVariables>
//!     <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
//!     <Float64 name="u" valueReference="1" causality="input" start="0 0"><Dimension start="2"/></Float64>
//!     <Float64 name="y" valueReference="2" causality="output"><Dimension start="2"/></Float64>
//!   </ModelVariables>
//!   <ModelStructure>
//!     <Output valueReference="2" dependencies="1"/>
//!     <InitialUnknown valueReference="2" dependencies="1"/>
//!   </ModelStructure>
//! </fmiModelDescription>"#;
//! let md = ModelDescription::from_xml(xml)?;
//! assert!(md.check().iter().all(|problem| problem.severity != Severity::Error));
//! assert_eq!(md.inputs().next().map(|v| v.causality), Some(Causality::Input));
//! assert_eq!(ModelDescription::from_xml(&md.to_xml())?, md);
//! # Ok::<(), model_description::ReadError>(())
//! ```

mod check;
mod number;
mod read;
mod types;
mod variables;
mod write;

pub use check::{MAX_ARRAY_ELEMENTS, Problem, Rule, Severity};
pub use number::{XmlNumber, parse_hex};
pub use types::*;
pub use variables::{
    DimensionError, allowed_initials, default_initial, default_variability, element_names,
    format_float32, hex, is_legal_combination,
};
