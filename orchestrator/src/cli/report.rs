//! The outputs of a run: the results CSV, the figure, the metrics (table on stdout and JSON).

use std::path::Path;

use ce150_study::metrics::{self, AxisMetrics, AxisSamples};
use ce150_study::plot;
use ce150_study::scenarios::Scenario;
use cosim_master::Results;

use super::system_run::SystemRun;
use super::{CliError, CliResult, SystemArgs};

/// The columns of one CE150 axis: output, reference, control.
const AXES: [(&str, &str, &str, &str); 2] = [
    ("psi", "plant.x[1]", "controller.psi_ref", "controller.u1"),
    ("phi", "plant.x[5]", "controller.phi_ref", "controller.u2"),
];

fn column<'a>(results: &'a Results, name: &str) -> CliResult<&'a [f64]> {
    results.column(name).ok_or_else(|| {
        CliError(format!(
            "the results have no column {name} (metrics need a CE150 + FISC run)"
        ))
    })
}

/// The metrics of both axes of a CE150 run.
pub fn axis_metrics(results: &Results, scenario: Option<&Scenario>) -> CliResult<Vec<AxisMetrics>> {
    let targets = scenario.and_then(|s| s.step_targets);
    AXES.iter()
        .enumerate()
        .map(|(i, (axis, output, reference, control))| {
            Ok(metrics::axis_metrics(&AxisSamples {
                axis,
                time: results.time(),
                output: column(results, output)?,
                reference: column(results, reference)?,
                control: column(results, control)?,
                step_target: targets.map(|(psi, phi)| if i == 0 { psi } else { phi }),
            }))
        })
        .collect()
}

fn ensure_parent(path: &Path) -> CliResult {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| CliError(format!("creating {}: {e}", parent.display())))?;
    }
    Ok(())
}

/// Writes what the options ask for; prints the metrics table unless quiet.
pub fn write(
    run: &SystemRun,
    scenario: Option<&Scenario>,
    args: &SystemArgs,
    quiet: bool,
    settings: &[(&str, String)],
) -> CliResult {
    if let Some(path) = &args.outputs.output_file {
        ensure_parent(path)?;
        run.results.write_csv(path)?;
    }
    if let Some(path) = &args.plot {
        ensure_parent(path)?;
        let title = settings
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ");
        plot::write_png(path, &title, &|name| run.results.column(name))?;
    }
    let wants_metrics = args.metrics.is_some() || (scenario.is_some() && !quiet);
    if wants_metrics {
        let axes = axis_metrics(&run.results, scenario)?;
        if !quiet {
            super::print(&metrics::table(&axes));
            super::print(&format!(
                "simulated {} s in {:.1} ms ({} communication steps of {} s)\n",
                run.settings.stop_time - run.settings.start_time,
                run.elapsed.as_secs_f64() * 1e3,
                run.results.len().saturating_sub(1),
                run.settings.step_size
            ));
        }
        if let Some(path) = &args.metrics {
            ensure_parent(path)?;
            let name = scenario.map_or("custom", |s| s.name);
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
            std::fs::write(path, metrics::json(name, &all, &axes))
                .map_err(|e| CliError(format!("writing {}: {e}", path.display())))?;
        }
    }
    Ok(())
}
