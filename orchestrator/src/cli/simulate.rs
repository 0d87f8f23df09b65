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
use fmi_import::{AnyFmu, FmuOptions};

use super::system_run::{Console, report_end};
use super::{CliError, CliResult, SimulateArgs, model_exchange, report};

pub fn simulate(args: &SimulateArgs, quiet: bool) -> CliResult {
    let options = FmuOptions {
        check_model_description: !args.outputs.no_check,
    };
    // An extracted FMU (a directory) is used in place, like FMPy's simulate_fmu does; anything
    // else must be a regular file (the archive reader refuses FIFOs and devices). FMI 2.0 or
    // 3.0, by the model description's fmiVersion.
    let fmu = AnyFmu::open_path(&args.fmu, options)?;
    let md = fmu.model_description();
    let name = fmu.model_identifier().to_string();
    let model_exchange = args
        .interface
        .is_model_exchange(fmu.co_simulation().is_some());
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
    // FMI 3.0: an FMU's fixedInternalStepSize before the fallback, as fmusim takes it.
    let fixed_internal_step = fmu
        .as_fmi3()
        .and_then(|fmu| fmu.model_description().co_simulation.as_ref())
        .and_then(|cs| cs.fixed_internal_step_size);
    let interval = args
        .output_interval
        .or(experiment.step_size)
        .or(fixed_internal_step)
        .unwrap_or((stop - start) / 500.0);
    let mut open = OpenSystem::single_fmu(fmu)?;
    for text in &args.start_values {
        let (variable, value) = split_assignment(text)?;
        open.set_start_value(0, variable, value, "--start-value")?;
    }
    let mut signals = Signals::new();
    session::add_input_file(&mut signals, args.input_file.as_deref())?;
    // The user names the FMU's variables; the columns are `component.variable`.
    let recording = if args.outputs.output_variables.is_empty() {
        Recording::Default
    } else {
        Recording::Patterns(
            args.outputs
                .output_variables
                .iter()
                .map(|p| format!("{name}.{p}"))
                .collect(),
        )
    };
    let me_settings = if model_exchange {
        let mut settings = model_exchange::settings(
            &args.interface,
            args.outputs.relative_tolerance,
            start,
            stop,
            interval,
        )?;
        settings.recording = recording.clone();
        // Streamed to the file or stdout as the run goes, as Co-Simulation: nothing is kept.
        settings.retain = Retain::Nothing;
        settings.check().map_err(|e| CliError(e.to_string()))?;
        Some(settings)
    } else {
        None
    };
    // The file is created by the first row (a refused run leaves none); a run that fails
    // after it keeps the rows it wrote.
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
        ..RunOptions::default()
    };
    if let Some(settings) = me_settings {
        let run = open.run_model_exchange_with(signals, settings, options, &mut console);
        console.finish();
        let run = run?;
        drop(stream);
        report::finish(file)?;
        model_exchange::report(&run, quiet);
        return Ok(());
    }
    let mut settings = MasterSettings::new(start, stop, interval);
    settings.component_tolerances = open.default_tolerances();
    settings.tolerance = args.outputs.relative_tolerance;
    settings.recording = recording;
    // Streamed to the file or stdout as the run goes: nothing is kept in memory.
    settings.retain = Retain::Nothing;
    let run = open.run_with(signals, settings, options, &mut console);
    console.finish();
    let run = run?;
    drop(stream);
    report::finish(file)?;
    report_end(&run, quiet, true);
    Ok(())
}
