//! `orchestrator run SYSTEM`: any SSP system, inputs from a CSV file. `--plot` and `--metrics`
//! need the study annotation in the system file (which columns are the axes, what to plot).

use ce150_study::layout::StudyLayout;
use ce150_study::run::axis_metrics;
use cosim_master::Signals;
use cosim_master::session::{self, OpenSystem};

use super::system_run::{Console, algorithm, locator};
use super::{CliError, CliResult, InterfaceTypeArg, RunArgs, model_exchange, report};

pub fn run_command(args: &RunArgs, quiet: bool) -> CliResult {
    let a = &args.system_args;
    let mut open = OpenSystem::open(&args.system, &locator(a, &[])?)?;
    open.apply_start_values(&a.start_values, "--start-value")?;
    let mut signals = Signals::new();
    session::add_input_file(&mut signals, a.input_file.as_deref())?;
    let mut settings = open.settings(a.stop_time, a.step_size, None)?;
    settings.algorithm = algorithm(a.algorithm);
    // Read before the run, so that a missing annotation fails fast.
    let layout = match (&a.plot, &a.metrics, &open.loaded) {
        (None, None, _) => None,
        (_, _, Some(loaded)) => Some(StudyLayout::from_description(&loaded.description)?),
        (_, _, None) => return Err(CliError("--plot and --metrics need a system file".into())),
    };
    let mut console = Console::new(quiet);
    if args.interface.interface_type == InterfaceTypeArg::Me {
        if layout.is_some() {
            return Err(CliError(
                "--plot and --metrics are for Co-Simulation runs; give --output-file".into(),
            ));
        }
        let settings = model_exchange::settings(
            &args.interface,
            settings.start_time,
            settings.stop_time,
            settings.step_size,
        )?;
        let run =
            open.run_model_exchange(signals, settings, a.outputs.log_fmi_calls, &mut console)?;
        console.finish();
        model_exchange::report(&run, quiet);
        return report::write_results(&run.results, a);
    }
    let run = open.run(signals, settings, a.outputs.log_fmi_calls, &mut console)?;
    console.finish();
    report::write_results(&run.results, a)?;
    if let Some(layout) = layout {
        let axes = axis_metrics(&run.results, &layout, None)?;
        report::write_study(
            &run,
            &layout,
            &axes,
            "custom",
            a,
            quiet,
            a.metrics.is_some(),
            &[("system", args.system.display().to_string())],
        )?;
    }
    Ok(())
}
