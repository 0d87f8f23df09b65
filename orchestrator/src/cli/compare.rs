//! `orchestrator compare SCENARIO --controller fisc:takagi-sugeno --controller pid ...`: every
//! controller flies the same scenario; one metrics table with a row per controller and axis, one
//! CSV whose columns are prefixed per run, one overlay figure on shared axes (the paper's
//! Figs. 6-7), one JSON with every run's metrics.

use ce150_study::compare;
use ce150_study::metrics;
use ce150_study::plot;
use ce150_study::run::StudyRun;

use super::report::{ensure_parent, title};
use super::scenario::{find_scenario, request};
use super::system_run::{Console, report_end, tolerance_text};
use super::{CliError, CliResult, CompareArgs, Outcome};

pub fn compare(args: &CompareArgs, quiet: bool) -> CliResult<Outcome> {
    let scenario = find_scenario(&args.name)?;
    let a = &args.system_args;
    let choices = compare::choices(&args.controllers)?;
    let mut base = request(scenario, &args.study, a);
    // The comparison CSV is written from memory (side by side): keep what is recorded; the
    // overlay needs the study's columns; the metrics need nothing kept.
    base.keep_recorded = a.outputs.output_file.is_some();
    base.keep_columns = a.plot.is_some();
    let mut runs: Vec<StudyRun> = Vec::with_capacity(choices.len());
    for choice in &choices {
        let mut console = Console::new(quiet);
        let study = compare::fly(&base, choice, &mut console)?;
        console.finish();
        report_end(&study.run, quiet, false);
        runs.push(study);
    }
    let labels: Vec<String> = choices.iter().map(ToString::to_string).collect();
    let settings = [
        ("scenario", scenario.name.to_string()),
        ("preset", args.study.preset.clone()),
    ];

    if let Some(path) = &a.outputs.output_file {
        ensure_parent(path)?;
        let tables: Vec<(&str, &cosim_master::Results)> = labels
            .iter()
            .zip(&runs)
            .map(|(label, run)| (label.as_str(), &run.run.results))
            .collect();
        cosim_master::Results::side_by_side(&tables)?.write_csv(path)?;
    }
    if let Some(path) = &a.plot {
        ensure_parent(path)?;
        let overlay: Vec<plot::OverlayRun<'_>> = labels
            .iter()
            .zip(&runs)
            .map(|(label, run)| plot::OverlayRun {
                label,
                axes: &run.layout.axes,
                columns: Box::new(|name| run.run.results.column(name)),
                start_values: Box::new(|name| run.start_value(name)),
            })
            .collect();
        plot::write_overlay(path, &title(&settings), &overlay)?;
    }
    let rows: Vec<(&str, &[metrics::AxisMetrics])> = labels
        .iter()
        .zip(&runs)
        .map(|(label, run)| (label.as_str(), run.metrics.as_slice()))
        .collect();
    if !quiet {
        super::print(&metrics::comparison_table(&rows));
    }
    if let Some(path) = &a.metrics {
        ensure_parent(path)?;
        let step = runs
            .first()
            .map_or(String::new(), |r| r.run.settings.step_size.to_string());
        let tolerance = runs
            .first()
            .map_or(String::new(), |r| tolerance_text(&r.run));
        std::fs::write(
            path,
            metrics::comparison_json(
                scenario.name,
                &[
                    ("preset", args.study.preset.clone()),
                    ("step_size", step),
                    ("relative_tolerance", tolerance),
                ],
                &rows,
            ),
        )
        .map_err(|e| CliError(format!("writing {}: {e}", path.display())))?;
    }
    let mut outcome = Outcome::Success;
    for (label, run) in labels.iter().zip(&runs) {
        if let Some(why) = metrics::divergence(&run.metrics) {
            super::warn_diverged(&format!("{label} on {}", scenario.name), &why);
            outcome = Outcome::Diverged;
        }
    }
    Ok(outcome)
}
