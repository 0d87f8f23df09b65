//! Linear models of FMUs and systems, and what a control engineer does with them, on any model
//! that can be evaluated and differentiated ([`operating::Plant`]); nothing here knows a
//! particular model.
//!
//! - [`trim`]: Newton's method (damped, with a clear error when singular or not converging);
//! - [`operating`]: steady states (`dx = 0` with outputs or states held) and the linear model
//!   there, and the JSON of `orchestrator linearize`;
//! - [`state_space`]: named state-space models: eigenvalues, frequency response, sub-models,
//!   feedback;
//! - [`frequency`]: Bode data, loop margins and crossovers;
//! - [`interconnection`]: connected components' models, closed and with one loop broken;
//! - [`partition`]: decentralized design: a state partition per input-output pair (given, or
//!   by the nearest-output rule) and the channels with the cross-couplings dropped;
//! - [`system`]: any ME FMU or system of them as a plant (the master's continuous system and
//!   its Jacobian), linearized at a trim or its start, with loops broken at control inputs;
//! - [`ziegler_nichols`]: the ultimate point of a channel and the classic PID rule.
#![forbid(unsafe_code)]

use std::fmt;

pub mod frequency;
pub mod interconnection;
pub mod operating;
pub mod partition;
pub mod state_space;
pub mod system;
pub mod trim;
pub mod ziegler_nichols;

pub use operating::{Linearization, OperatingPoint, Plant, TrimRequest, Variable};
pub use state_space::StateSpace;

/// Why a linear analysis could not be made: one message for the user.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearError(pub String);

impl fmt::Display for LinearError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LinearError {}
