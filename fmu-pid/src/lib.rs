//! The paper's comparison controller for the Humusoft CE150: a decentralized PID tuned by the
//! classic Ziegler-Nichols rule, as the project's design fixes it (`docs/model.md`, the section
//! on the comparison controller). It is the `PID` FMU, with the FISC's variable contract, so it
//! replaces the FISC in a system with no other change.
//!
//! The control code knows nothing of FMI:
//! - [`law`]: the PID of each axis, the output limits, the conditional anti-windup;
//! - [`gains`]: the default gains, the classic rule on the ultimate points of the plant FMU's
//!   decentralized channels (computed from CE150.fmu by `orchestrator tune --method
//!   ziegler-nichols`, kept as exact numbers and checked against that path).
//!
//! [`fmu`] adapts it to the export layer (`PID` FMU); [`presets`] holds the named start-value
//! sets (paper, robust) also shipped as `.ssv` files in the FMU's `resources/`.
//!
//! # Choices the design leaves open, and what this crate does
//!
//! - **Gains from the plant FMU.** The defaults of `Kp_*`, `Ti_*`, `Td_*` are the classic rule
//!   on the ultimate points of [`gains`], which the plant FMU's linearization gives (the
//!   nominal plant is not copied here); the modelDescription's start values are those numbers
//!   in full round-trip precision. To use other gains, set the gains.
//! - **Gains are fixed parameters, the limits tunable.** `Kp I/Ti` is what the integral state
//!   contributes, so a change of `Kp` or `Ti` mid-run would make `u` jump; the limits only
//!   move the clip (and the anti-windup thresholds with it), as the FISC's tunable limits do.
//! - **Validation.** Every parameter must be finite; `Ti > 0`; `Kp >= 0` and `Td >= 0` (the
//!   anti-windup rule presumes a direct-acting loop: a positive error raises `u`, true of both
//!   channels, whose gains `k1`, `k2` are positive at the trim); `u_min <= u_max`. Equal limits
//!   and zero gains are allowed. Invalid values are refused at `fmi2ExitInitializationMode` (or
//!   when a tunable change is made), with every offending name in the message.
//! - **Saturation boundary.** `u_raw == u_max` is not saturated: the integral advances.
//! - **The integral in the error units.** `I` is the integral of `e` (rad.s), as the law
//!   writes it (not of `Kp e / Ti`); it is the output `int_e_psi` / `int_e_phi` (named so, and
//!   not `I_psi`, to keep clear of the plant's inertia parameter `I_psi`).
//! - **Extra outputs.** `e_psi`, `e_phi` (the errors), `u1_raw`, `u2_raw` (before the limits),
//!   `int_e_psi`, `int_e_phi` (the integral states, no direct feedthrough).
//! - **Inputs the law does not read** (`x[3]`, `x[4]`, `x[7]`..`x[9]`, the reference
//!   derivatives) are declared, take values and travel in the FMU state, and a non-finite value
//!   in any input refuses the step like any other bad input; the outputs do not depend on them
//!   (ModelStructure says so).
//! - **Non-finite integral.** A step whose integral would not be finite is refused, leaving the
//!   model as it was.
#![forbid(unsafe_code)]
pub mod fmu;
pub mod gains;
pub mod law;
pub mod presets;

pub use fmu::PidFmu;
pub use law::{AxisEvaluation, AxisPid, PidConfig, PidInputs, PidOutputs, PidState, Reference};
