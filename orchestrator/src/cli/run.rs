//! `orchestrator run SYSTEM`: any SSP system, inputs from a CSV file. `--plot` and `--metrics`
//! need the study annotation in the system file (which columns are the axes, what to plot).

use ce150_study::layout::StudyLayout;
use ce150_study::run::{axis_metrics, layout_start_values};
use cosim_master::session::{self, OpenSystem, RunOptions};
use cosim_master::{Recording, Retain, Signals};
use fmi_import::FmuOptions;

use super::system_run::{Console, algorithm, locator, report_end};
use super::{CliError, CliResult, RunArgs, model_exchange, report};

pub fn run_command(args: &RunArgs, quiet: bool) -> CliResult {
    let a = &args.system_args;
    let options = FmuOptions {
        check_model_description: !a.outputs.no_check,
    };
    let mut open = OpenSystem::open_with(&args.system, &locator(a, &[])?, options)?;
    open.apply_start_values(&a.start_values, "--start-value")?;
    let mut signals = Signals::new();
    session::add_input_file(&mut signals, a.input_file.as_deref())?;
    let mut settings = open.settings(a.stop_time, a.step_size, None)?;
    settings.algorithm = algorithm(a.algorithm);
    settings.tolerance = a.outputs.relative_tolerance;
    if !a.outputs.output_variables.is_empty() {
        settings.recording = Recording::Patterns(a.outputs.output_variables.clone());
    }
    // Read before the run, so that a missing annotation fails fast.
    let layout = match (&a.plot, &a.metrics, &open.loaded) {
        (None, None, _) => None,
        (_, _, Some(loaded)) => Some(StudyLayout::from_description(&loaded.description)?),
        (_, _, None) => return Err(CliError("--plot and --metrics need a system file".into())),
    };
    let start_values = layout
        .as_ref()
        .map(|l| layout_start_values(&open, l))
        .unwrap_or_default();
    // Only what the figure and the metrics read stays in memory; the rest is streamed.
    settings.retain = match &layout {
        Some(layout) => Retain::Columns(layout.columns()),
        None => Retain::Nothing,
    };
    let me_settings = if args.interface.is_model_exchange(true) {
        if layout.is_some() {
            return Err(CliError(
                "--plot and --metrics are for Co-Simulation runs; give --output-file".into(),
            ));
        }
        let mut me = model_exchange::settings(
            &args.interface,
            a.outputs.relative_tolerance,
            settings.start_time,
            settings.stop_time,
            settings.step_size,
        )?;
        // The same output selection as Co-Simulation, streamed: nothing is kept in memory.
        me.recording = settings.recording.clone();
        me.retain = Retain::Nothing;
        me.check().map_err(|e| CliError(e.to_string()))?;
        Some(me)
    } else {
        None
    };
    let mut stream = report::output_stream(a);
    let mut console = Console::new(quiet);
    if let Some(me) = me_settings {
        let options = RunOptions {
            log_fmi_calls: a.outputs.log_fmi_calls,
            stream: stream.as_mut().map(|s| s as &mut dyn std::io::Write),
            ..RunOptions::default()
        };
        let run = open.run_model_exchange_with(signals, me, options, &mut console);
        console.finish();
        let run = run?;
        report::finish(stream)?;
        model_exchange::report(&run, quiet);
        return Ok(());
    }
    let options = RunOptions {
        log_fmi_calls: a.outputs.log_fmi_calls,
        stream: stream.as_mut().map(|s| s as &mut dyn std::io::Write),
        ..RunOptions::default()
    };
    let run = open.run_with(signals, settings, options, &mut console);
    console.finish();
    let run = run?;
    report::finish(stream)?;
    report_end(&run, quiet, layout.is_none());
    if let Some(layout) = layout {
        let axes = axis_metrics(&run.results, &layout, None, &start_values)?;
        let data = report::StudyData {
            run: &run,
            layout: &layout,
            axes: &axes,
            start_values: &start_values,
            scenario: "custom",
        };
        report::write_study(
            &data,
            a,
            quiet,
            a.metrics.is_some(),
            &[("system", args.system.display().to_string())],
        )?;
    }
    Ok(())
}
