//! The importer: opens any FMI 2.0 Co-Simulation FMU and gives a safe, typed API over its
//! instances. All of the orchestrator's `unsafe` code (the FFI layer) lives here.
//!
//! - [`Fmu::open`] / [`Fmu::open_dir`]: the archive (extracted into a private temporary
//!   directory, refusing entries that would escape it), the model description (read with the
//!   `model_description` crate), the binary `binaries/<platform>/<modelIdentifier>.<ext>`
//!   (platforms linux64, win64, darwin64), loaded with every function resolved into
//!   [`Fmi2Functions`].
//! - [`Instance`]: one `fmi2Component`, Result-based status handling, no allocation on the hot
//!   path (real/integer get/set, do_step), FMU states ([`FmuState`]).
//! - Logging: the FMU's variadic logger is a C shim (`csrc/fmi2_logger.c`) that formats the
//!   message and hands it to Rust; messages go to the `log` crate with target
//!   `fmu::<instance name>` and the last ones are kept to explain failed calls ([`FmiError`]).
//! - Model Exchange ([`Instance::instantiate_model_exchange`], `instance/model_exchange.rs`):
//!   for FMUs that declare `<ModelExchange>` beside `<CoSimulation>` under one model identifier
//!   (as the Reference FMUs do); the ten ME functions are resolved into [`ModelExchangeFunctions`].
//! - [`jacobian`]: an instance's Jacobian (state derivatives and outputs with respect to states
//!   and inputs) from `fmi2GetDirectionalDerivative`, or by finite differences with steps from
//!   the nominals, with column grouping from the declared dependencies.
//! - [`CallTrace`]: the optional FMI call trace, in the format of fmusim or FMPy.
//! - [`preload_global_library`]: for FMUs that need their host to provide a runtime (pythonfmu's
//!   binaries need libpython).
//!
//! ```no_run
//! use fmi_import::{Fmu, Instance};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let fmu = Fmu::open(std::path::Path::new("target/fmu/CE150.fmu"))?;
//! let mut plant = Instance::instantiate(&fmu, "plant", false, false)?;
//! plant.setup_experiment(None, 0.0, Some(10.0))?;
//! plant.enter_initialization_mode()?;
//! plant.exit_initialization_mode()?;
//! let (vrs, mut y) = ([0u32, 1], [0.0; 2]);
//! let h = 1e-3;
//! for step in 0..10_000 {
//!     plant.do_step(step as f64 * h, h, true)?;
//!     plant.get_real(&vrs, &mut y)?;
//! }
//! plant.terminate()?;
//! # Ok(()) }
//! ```
mod any;
pub mod archive;
mod callbacks;
mod error;
pub mod fmi3;
mod fmu;
mod instance;
pub mod jacobian;
mod library;
mod me;
mod me_calls;
mod trace;

pub use any::{AnyFmu, AnyFmuInfo, AnyInstance, StepEnd, inspect_any};
pub use error::{FmiError, FmiErrorKind, ImportError};
pub use fmu::{Fmu, FmuInfo, FmuOptions, Interface, PLATFORM, inspect};
pub use instance::{FmuState, Instance, InstantiateOptions};
pub use jacobian::{JacobianAssembler, JacobianLayout, JacobianMethod};
pub use library::{Fmi2Functions, preload_global_library};
pub use me::{EventInfo, ModelExchangeFunctions, StepCompletion};
pub use trace::{CallTrace, CallTraceSink, CallTraceStyle};
