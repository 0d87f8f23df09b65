//! `orchestrator simulate FMU`: one FMU, like fmusim (and FMPy's `simulate_fmu`).
//!
//! The communication step is the output interval, as in both tools; its default is the
//! DefaultExperiment's stepSize, else (stop - start) / 500. Inputs come from a CSV file in FMPy's
//! convention. The results have `time` and one column per output (and per input fed from the
//! file), named as in the FMU. `--interface-type me` integrates the FMU's states with the
//! orchestrator's solver instead (results at the output interval and at events, before and after
//! each, as fmusim writes them).

use std::io::{BufWriter, Write};

use ce150_study::output::OutputFile;
use cosim_master::session::{self, OpenSystem, RunOptions, split_assignment};
use cosim_master::{MasterSettings, Recording, Retain, Signals};
use fmi_import::{Fmu, FmuOptions};

use super::system_run::{Console, report_end};
use super::{CliError, CliResult, InterfaceTypeArg, SimulateArgs, model_exchange};

pub fn simulate(args: &SimulateArgs, quiet: bool) -> CliResult {
    let options = FmuOptions {
        check_model_description: !args.outputs.no_check,
    };
    // An extracted FMU (a directory) is used in place, like FMPy's simulate_fmu does; anything
    // else must be a regular file (the archive reader refuses FIFOs and devices).
    let fmu = if fmi_import::archive::is_directory(&args.fmu) {
        Fmu::open_dir_with(&args.fmu, options)?
    } else {
        Fmu::open_with(&args.fmu, options)?
    };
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
    if args.interface.interface_type == InterfaceTypeArg::Me {
        let settings = model_exchange::settings(
            &args.interface,
            args.outputs.relative_tolerance,
            start,
            stop,
            interval,
        )?;
        let mut console = Console::new(quiet);
        let run =
            open.run_model_exchange(signals, settings, args.outputs.log_fmi_calls, &mut console)?;
        console.finish();
        model_exchange::report(&run, quiet);
        let mut results = run.results;
        let prefix = format!("{name}.");
        results.rename_columns(|column| column.strip_prefix(&prefix).unwrap_or(column).to_string());
        return match &args.outputs.output_file {
            Some(path) => Ok(results.write_csv(path)?),
            None => results
                .write_csv_to(&mut std::io::stdout().lock())
                .map_err(|e| CliError(format!("writing the results: {e}"))),
        };
    }
    let mut settings = MasterSettings::new(start, stop, interval);
    settings.component_tolerances = open.default_tolerances();
    settings.tolerance = args.outputs.relative_tolerance;
    if !args.outputs.output_variables.is_empty() {
        // The user names the FMU's variables; the columns are `component.variable`.
        let patterns = args
            .outputs
            .output_variables
            .iter()
            .map(|p| format!("{name}.{p}"))
            .collect();
        settings.recording = Recording::Patterns(patterns);
    }
    // Streamed to the file or stdout as the run goes: nothing is kept in memory.
    settings.retain = Retain::Nothing;
    // The file is created by the first row (a refused run leaves none) and removed if the run
    // fails.
    let mut file = args.outputs.output_file.as_deref().map(OutputFile::new);
    let stdout = std::io::stdout();
    let mut stream: Box<dyn Write + '_> = match file.as_mut() {
        Some(file) => Box::new(file),
        None => Box::new(BufWriter::with_capacity(1 << 16, stdout.lock())),
    };
    let mut console = Console::new(quiet);
    let options = RunOptions {
        log_fmi_calls: args.outputs.log_fmi_calls,
        bare_column_names: true,
        stream: Some(&mut *stream),
    };
    let run = open.run_with(signals, settings, options, &mut console);
    console.finish();
    let run = run?;
    drop(stream);
    if let Some(file) = file {
        file.finish().map_err(|e| CliError(e.to_string()))?;
    }
    report_end(&run, quiet, true);
    Ok(())
}
