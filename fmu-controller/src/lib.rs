//! The decentralized fuzzy-integral-sliding controller (FISC) of Zare and Koofigar with its
//! series-parallel identifier, for the Humusoft CE150 helicopter, as interpreted by the design
//! note `ce150-fisc.md` (sections 3-7).
//!
//! The control code knows nothing of FMI:
//! - [`switching`]: the switching laws `u_fs(sigma)` (Takagi-Sugeno, Mamdani, sign);
//! - [`identifier`]: the series-parallel identifier of `Ahat`;
//! - [`sliding`]: the PI sliding surface, the equivalent control and the law (3.10);
//! - [`subsystem`]: one subsystem (law + identifier + time stepping), generic over its dimension;
//! - [`nominal`]: the nominal plant (Table 2) and its linear model (4.2);
//! - [`controller`]: the two subsystems together.
//!
//! [`fmu`] adapts it to the export layer (`FISC` FMU); [`presets`] holds the named start-value
//! sets (paper, robust, tuned) also shipped as `.ssv` files in the FMU's `resources/`.
#![forbid(unsafe_code)]
pub mod controller;
pub mod fmu;
pub mod identifier;
pub mod nominal;
pub mod presets;
pub mod sliding;
pub mod subsystem;
pub mod switching;

pub use controller::{
    ControllerConfig, ControllerInputs, ControllerOutputs, ControllerState, DecentralizedController,
};
pub use fmu::FiscFmu;
