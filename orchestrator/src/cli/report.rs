//! The outputs of a run: the results CSV, the figure, the metrics (table on stdout and JSON).

use std::path::Path;

use ce150_study::layout::StudyLayout;
use ce150_study::metrics::{self, AxisMetrics};
use ce150_study::output::OutputFile;
use ce150_study::plot;
use ce150_study::run::StudyRun;

use cosim_master::SystemRun;

use super::{CliError, CliResult, SystemArgs};

pub fn ensure_parent(path: &Path) -> CliResult {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| CliError(format!("creating {}: {e}", parent.display())))?;
    }
    Ok(())
}

/// The `--output-file` stream: a buffered file, created (with its folder) by the run's first
/// row, so a refused run leaves none; dropped without [`finish`] (the run failed), it is removed.
pub fn output_stream(args: &SystemArgs) -> Option<OutputFile> {
    args.outputs.output_file.as_deref().map(OutputFile::new)
}

/// Keeps the `--output-file` of a run that succeeded.
pub fn finish(stream: Option<OutputFile>) -> CliResult {
    match stream {
        Some(file) => file.finish().map_err(|e| CliError(e.to_string())),
        None => Ok(()),
    }
}

/// The line under the metrics table.
pub fn print_timing(run: &SystemRun) {
    super::print(&format!(
        "simulated {} s in {:.1} ms ({} communication steps of {} s; {})\n",
        run.settings.stop_time - run.settings.start_time,
        run.elapsed.as_secs_f64() * 1e3,
        run.rows.saturating_sub(1),
        run.settings.step_size,
        super::system_run::tolerance_text(run)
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

/// One finished run of a system with the study annotation, and what the study knows about
/// it besides its results.
#[derive(Clone, Copy)]
pub struct StudyData<'a> {
    pub run: &'a SystemRun,
    pub layout: &'a StudyLayout,
    pub axes: &'a [AxisMetrics],
    /// The start values of the variables the layout names (the control limits).
    pub start_values: &'a [(String, f64)],
    /// The scenario's name (`custom` for a plain `run`).
    pub scenario: &'a str,
}

/// `--plot` and `--metrics` of `study`, and the metrics table on stdout unless quiet (or, with
/// `print_table` false, never).
pub fn write_study(
    study: &StudyData<'_>,
    args: &SystemArgs,
    quiet: bool,
    print_table: bool,
    settings: &[(&str, String)],
) -> CliResult {
    let StudyData {
        run,
        layout,
        axes,
        start_values,
        scenario: scenario_name,
    } = *study;
    if let Some(path) = &args.plot {
        ensure_parent(path)?;
        plot::write_figure(
            path,
            &title(settings),
            &layout.panels,
            &|name| run.results.column(name),
            &|name| {
                start_values
                    .iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, v)| *v)
            },
        )?;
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
        all.push(("relative_tolerance", super::system_run::tolerance_text(run)));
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
    let data = StudyData {
        run: &study.run,
        layout: &study.layout,
        axes: &study.metrics,
        start_values: &study.start_values,
        scenario: settings
            .iter()
            .find(|(k, _)| *k == "scenario")
            .map_or("custom", |(_, v)| v.as_str()),
    };
    write_study(&data, args, quiet, true, settings)
}
