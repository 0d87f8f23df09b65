//! The `orchestrator` command-line tool: a thin layer over the crates that do the work
//! (see ARCHITECTURE.md):
//! - [`fmi_import`]: open a `.fmu`, load its library, a safe typed API over an instance;
//! - [`ssp_system`]: SSP systems (components, connections, parameter values);
//! - [`cosim_master`]: the master algorithms over a flat buffer of values;
//! - [`ce150_study`]: the CE150 scenarios, metrics and figures;
//! - [`cli`]: the commands (`simulate`, `run`, `scenario`, `compare`, `info`).
#![forbid(unsafe_code)]
pub mod cli;
