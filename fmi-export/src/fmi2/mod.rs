//! The FMI 2.0 front: what is FMI 2.0's alone. Its call table ([`calls`]), its C ABI ([`ffi`],
//! emitted for a model by [`crate::export_fmi2!`]) and its `modelDescription.xml`, GUID and
//! documentation writer ([`describe`]). Everything else (declaration, instance, snapshots, the
//! guard's logic, the states) is the core's, shared with the FMI 3.0 front.

pub mod calls;
pub mod describe;
pub mod ffi;

pub use ffi::logger;
