//! `orchestrator simulate FMU`: one FMU, like fmusim (and FMPy's `simulate_fmu`).
//!
//! The communication step is the output interval, as in both tools; its default is the
//! DefaultExperiment's stepSize, else (stop - start) / 500. Inputs come from a CSV file in FMPy's
//! convention. The results have `time` and one column per output (and per input fed from the
//! file), named as in the FMU. `--interface-type me` integrates the FMU's states with the
//! orchestrator's solver instead (results at the output interval and at events, before and after
//! each, as fmusim writes them).

use cosim_master::session::{self, OpenSystem, split_assignment};
use cosim_master::{MasterSettings, Signals};
use fmi_import::Fmu;

use super::system_run::Console;
use super::{CliError, CliResult, InterfaceTypeArg, SimulateArgs, model_exchange};

pub fn simulate(args: &SimulateArgs, quiet: bool) -> CliResult {
    let fmu = Fmu::open(&args.fmu)?;
    let md = fmu.model_description();
    let name = fmu.model_identifier().to_string();
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let start = args.start_time.or(experiment.start_time).unwrap_or(0.0);
    let stop = args
        .stop_time
        .or(experiment.stop_time)
        .unwrap_or(start + 1.0);
    if stop.partial_cmp(&start) != Some(std::cmp::Ordering::Greater) {
        return Err(CliError(format!(
            "the stop time {stop} is not after the start time {start}"
        )));
    }
    let interval = args
        .output_interval
        .or(experiment.step_size)
        .unwrap_or((stop - start) / 500.0);
    let mut open = OpenSystem::single_fmu(fmu)?;
    for text in &args.start_values {
        let (variable, value) = split_assignment(text)?;
        open.set_start_value(0, variable, value, "--start-value")?;
    }
    let mut signals = Signals::new();
    session::add_input_file(&mut signals, args.input_file.as_deref())?;
    let mut console = Console::new(quiet);
    let mut results = match args.interface.interface_type {
        InterfaceTypeArg::Cs => {
            let settings = MasterSettings::new(start, stop, interval);
            open.run(signals, settings, args.outputs.log_fmi_calls, &mut console)?
                .results
        }
        InterfaceTypeArg::Me => {
            let settings = model_exchange::settings(&args.interface, start, stop, interval)?;
            let run = open.run_model_exchange(
                signals,
                settings,
                args.outputs.log_fmi_calls,
                &mut console,
            )?;
            model_exchange::report(&run, quiet);
            run.results
        }
    };
    console.finish();
    let prefix = format!("{name}.");
    results.rename_columns(|column| column.strip_prefix(&prefix).unwrap_or(column).to_string());
    match &args.outputs.output_file {
        Some(path) => results.write_csv(path)?,
        None => results
            .write_csv_to(&mut std::io::stdout().lock())
            .map_err(|e| CliError(format!("writing the results: {e}")))?,
    }
    Ok(())
}
