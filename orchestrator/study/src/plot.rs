//! The figure of a CE150 run, like the paper's Figs. 4-9: the panels that the system's study
//! annotation lists (for the FISC: angles against their references, the two controls, the
//! sliding variables and the identifier's estimates), as one PNG; and the overlay of several
//! runs on shared axes (the paper's Figs. 6-7).
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary (crate `dejavu`), so the
//! plot needs no system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::layout::{AxisLayout, Panel};

/// A column of the results by name (`time`, `plant.x[1]`, ...).
pub type Columns<'a> = dyn Fn(&str) -> Option<&'a [f64]> + 'a;

fn register_embedded_font() -> Result<(), String> {
    static REGISTER: Once = Once::new();
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "the embedded DejaVu Sans font could not be loaded".to_string());
    });
    result
}

/// At most this many points per series: a 50 s run at 1 ms has 50,001 samples, far more than a
/// 1600-pixel-wide plot shows.
const MAX_POINTS: usize = 4000;

/// Writes the figure of `panels` to `path` (PNG), two panels a row. Panels whose columns are
/// missing are left out.
pub fn write_png(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: &Columns<'_>,
) -> Result<(), String> {
    register_embedded_font()?;
    let time = columns("time").ok_or("the results have no time column")?;
    let err = |e: &dyn std::fmt::Display| format!("plotting {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1600, 1200)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((panels.len().div_ceil(2).max(1), 2));
    let stride = time.len().div_ceil(MAX_POINTS).max(1);
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0),
    );
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let series: Vec<(&str, &[f64])> = panel
            .series
            .iter()
            .filter_map(|s| columns(&s.column).map(|v| (s.label.as_str(), v)))
            .collect();
        if series.is_empty() {
            continue;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (_, values) in &series {
            for v in values.iter().filter(|v| v.is_finite()) {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let pad = ((hi - lo) * 0.08).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 20))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-9), (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(&panel.unit)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, (legend, values)) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let points = time
                .iter()
                .zip(values.iter())
                .step_by(stride)
                .map(|(t, v)| (*t, *v));
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(*legend)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// A run's columns by name.
pub type ColumnLookup<'a> = Box<dyn Fn(&str) -> Option<&'a [f64]> + 'a>;

/// One run of an overlay: its legend label, its axes and its columns.
pub struct OverlayRun<'a> {
    pub label: &'a str,
    pub axes: &'a [AxisLayout],
    pub columns: ColumnLookup<'a>,
}

/// Writes the overlay of `runs` to `path` (PNG): per axis of the first run, a panel of every
/// run's output with the reference (of the first run, dashed) and a panel of every run's
/// control; runs are matched by axis name.
pub fn write_overlay_png(path: &Path, title: &str, runs: &[OverlayRun<'_>]) -> Result<(), String> {
    register_embedded_font()?;
    let first = runs.first().ok_or("nothing to compare")?;
    let time = (first.columns)("time").ok_or("the results have no time column")?;
    let err = |e: &dyn std::fmt::Display| format!("plotting {}: {e}", path.display());
    let root =
        BitMapBackend::new(path, (1600, 400 * first.axes.len().max(1) as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((first.axes.len().max(1), 2));
    let stride = time.len().div_ceil(MAX_POINTS).max(1);
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0),
    );
    for (i, axis) in first.axes.iter().enumerate() {
        for (j, what) in ["output", "control"].iter().enumerate() {
            let Some(area) = areas.get(2 * i + j) else {
                continue;
            };
            // (legend, values, the run's index for its colour; None for the dashed reference)
            let mut series: Vec<(String, &[f64], Option<usize>)> = Vec::new();
            if *what == "output"
                && let Some(values) = (first.columns)(&axis.reference)
            {
                series.push((format!("{} reference", axis.name), values, None));
            }
            for (r, run) in runs.iter().enumerate() {
                let Some(own) = run.axes.iter().find(|a| a.name == axis.name) else {
                    continue;
                };
                let column = if *what == "output" {
                    &own.output
                } else {
                    &own.control
                };
                if let Some(values) = (run.columns)(column) {
                    series.push((run.label.to_string(), values, Some(r)));
                }
            }
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for (_, values, _) in &series {
                for v in values.iter().filter(|v| v.is_finite()) {
                    lo = lo.min(*v);
                    hi = hi.max(*v);
                }
            }
            if !(lo.is_finite() && hi.is_finite()) {
                continue;
            }
            let pad = ((hi - lo) * 0.08).max(1e-3);
            let caption = if *what == "output" {
                format!("{} and its reference", axis.name)
            } else {
                format!("control of {}", axis.name)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 20))
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(60)
                .build_cartesian_2d(t0..t1.max(t0 + 1e-9), (lo - pad)..(hi + pad))
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| err(&e))?;
            for (legend, values, run) in &series {
                let color = run.map_or(BLACK.to_rgba(), |r| Palette99::pick(r).to_rgba());
                let points: Vec<(f64, f64)> = time
                    .iter()
                    .zip(values.iter())
                    .step_by(stride)
                    .map(|(t, v)| (*t, *v))
                    .collect();
                let style = color.stroke_width(2);
                let drawn = if run.is_none() {
                    chart
                        .draw_series(DashedLineSeries::new(points, 8, 6, style))
                        .map_err(|e| err(&e))?
                } else {
                    chart
                        .draw_series(LineSeries::new(points, style))
                        .map_err(|e| err(&e))?
                };
                drawn.label(legend.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
