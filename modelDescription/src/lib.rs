//! The FMI 2.0 model description (`modelDescription.xml`) as Rust types.
//!
//! - [`types`]: the data.
//! - writing: [`ModelDescription::to_xml`] (our FMUs' XML is generated from their Rust declarations).
//! - reading: [`ModelDescription::from_xml`] (lenient: unknown elements and attributes are ignored).
//! - checking: [`ModelDescription::check`] (the semantic rules of FMI 2.0 section 2.2).
pub mod types;

pub use types::*;
