//! The FMI 3.0 front: what is FMI 3.0's alone. Its call table ([`calls`]), its C ABI ([`ffi`],
//! emitted for a model by [`crate::export_fmi3!`]), its value references
//! ([`value_references`]: unique across types, plus `time`) and its `modelDescription.xml` and
//! instantiation token ([`describe`]). Everything else (declaration, instance, snapshots, the
//! guard's logic, the states, the handle checks) is the core's, shared with the FMI 2.0 front.

pub mod calls;
pub mod describe;
pub mod ffi;
pub mod value_references;
