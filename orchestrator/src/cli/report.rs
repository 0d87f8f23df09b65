//! The outputs of a run: the results CSV, the figure, the metrics (table on stdout and JSON).

use std::path::Path;

use ce150_study::layout::StudyLayout;
use ce150_study::metrics::{self, AxisMetrics};
use ce150_study::plot;
use ce150_study::run::StudyRun;
use cosim_master::{Results, SystemRun};

use super::{CliError, CliResult, SystemArgs};

pub fn ensure_parent(path: &Path) -> CliResult {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| CliError(format!("creating {}: {e}", parent.display())))?;
    }
    Ok(())
}

/// `--output-file`.
pub fn write_results(results: &Results, args: &SystemArgs) -> CliResult {
    if let Some(path) = &args.outputs.output_file {
        ensure_parent(path)?;
        results.write_csv(path)?;
    }
    Ok(())
}

/// The line under the metrics table.
pub fn print_timing(run: &SystemRun) {
    super::print(&format!(
        "simulated {} s in {:.1} ms ({} communication steps of {} s)\n",
        run.settings.stop_time - run.settings.start_time,
        run.elapsed.as_secs_f64() * 1e3,
        run.results.len().saturating_sub(1),
        run.settings.step_size
    ));
}

/// The title of a figure: `key value, key value`.
pub fn title(settings: &[(&str, String)]) -> String {
    settings
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `--plot` and `--metrics` of one run of a system with the study annotation, and the metrics
/// table on stdout unless quiet (or, with `print_table` false, never).
#[allow(clippy::too_many_arguments)] // each is one of the command's independent outputs
pub fn write_study(
    run: &SystemRun,
    layout: &StudyLayout,
    axes: &[AxisMetrics],
    scenario_name: &str,
    args: &SystemArgs,
    quiet: bool,
    print_table: bool,
    settings: &[(&str, String)],
) -> CliResult {
    if let Some(path) = &args.plot {
        ensure_parent(path)?;
        plot::write_png(path, &title(settings), &layout.panels, &|name| {
            run.results.column(name)
        })?;
    }
    if print_table && !quiet {
        super::print(&metrics::table(axes));
        print_timing(run);
    }
    if let Some(path) = &args.metrics {
        ensure_parent(path)?;
        let mut all: Vec<(&str, String)> = settings
            .iter()
            .filter(|(k, _)| *k != "scenario")
            .cloned()
            .collect();
        all.push(("step_size", run.settings.step_size.to_string()));
        all.push((
            "wall_time_ms",
            format!("{:.3}", run.elapsed.as_secs_f64() * 1e3),
        ));
        std::fs::write(path, metrics::json(scenario_name, &all, axes))
            .map_err(|e| CliError(format!("writing {}: {e}", path.display())))?;
    }
    Ok(())
}

/// Everything `scenario` writes for one study run.
pub fn write_study_run(
    study: &StudyRun,
    args: &SystemArgs,
    quiet: bool,
    settings: &[(&str, String)],
) -> CliResult {
    write_results(&study.run.results, args)?;
    write_study(
        &study.run,
        &study.layout,
        &study.metrics,
        settings
            .iter()
            .find(|(k, _)| *k == "scenario")
            .map_or("custom", |(_, v)| v.as_str()),
        args,
        quiet,
        true,
        settings,
    )
}
