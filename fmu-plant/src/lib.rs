//! The Humusoft CE150 two-DOF laboratory helicopter.
//!
//! - [`model`]: the physics in plain Rust, nothing of FMI: the parameters (Table 2 of the paper as
//!   defaults), the right-hand side of the state equations (4.1) with actuator clipping, and the
//!   RK4 integrator with `max_step` sub-stepping. Call it directly from tests, benchmarks or a
//!   monolithic simulation loop.
//! - [`fmu`]: [`Ce150Fmu`], the adapter that implements [`fmi_export::Model`], and
//!   [`CE150_DECLARATION`], the FMU's interface (variables, units, default experiment,
//!   documentation). The `fmi2*` C exports live in the separate `ce150-fmu` cdylib crate, so this
//!   library links into other binaries without symbol clashes.
//!
//! Axes (docs/model.md section 1): `x1 = psi` is the elevation (pitch) angle, `x5 = phi` the azimuth.
#![forbid(unsafe_code)]

pub mod fmu;
pub mod model;

pub use fmu::{CE150_DECLARATION, Ce150Fmu};
pub use model::{
    Ce150Inputs, Ce150Parameters, IntegrationError, STATE_DIM, State, derivatives, integrate,
    rk4_step, substep_count,
};
