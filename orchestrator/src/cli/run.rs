//! `orchestrator run SYSTEM`: any SSP system, inputs from a CSV file.

use cosim_master::Signals;

use super::system_run::{add_input_file, open_system, run_master, settings};
use super::{CliResult, RunArgs, report};

/// `orchestrator run SYSTEM`.
pub fn run_command(args: &RunArgs, quiet: bool) -> CliResult {
    let a = &args.system_args;
    let mut open = open_system(&args.system, a, &[])?;
    open.apply_start_values(&a.start_values)?;
    let mut signals = Signals::new();
    add_input_file(&mut signals, a.input_file.as_deref())?;
    let settings = settings(&open.system, a, None)?;
    let run = run_master(&open, signals, settings, a.outputs.log_fmi_calls, quiet)?;
    report::write(
        &run,
        None,
        a,
        quiet,
        &[("system", args.system.display().to_string())],
    )
}
