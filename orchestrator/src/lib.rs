//! The orchestrator: a generic FMI 2.0 Co-Simulation master.
//!
//! A pipeline, one module per stage (see ARCHITECTURE.md):
//! - [`importer`]: open a `.fmu`, load its library, a safe typed API over an instance;
//! - [`system`]: the SSP system description (components, connections, parameter values);
//! - [`master`]: the master algorithms (Gauss-Seidel, Jacobi) over a flat buffer of values;
//! - [`experiments`]: the CE150 scenarios, metrics and plots;
//! - [`cli`]: the command-line tool (`simulate`, `run`, `scenario`, `info`).
pub mod cli;
pub mod experiments;
pub mod importer;
pub mod master;
pub mod system;
