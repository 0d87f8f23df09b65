//! The figures of a sweep: a heat map of one metric over a 2-D grid (the mean over the Monte
//! Carlo samples of each cell), histograms of metrics over a Monte Carlo, and the min/max
//! envelope of each axis' output over every `ok` run.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::Sweep;
use super::table::SweepSummary;
use crate::plot::register_embedded_font;

/// Histogram bins.
const BINS: usize = 30;

fn plot_error(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> String + '_ {
    move |e| format!("plotting {}: {e}", path.display())
}

/// A colour from blue (0) through green to yellow (1), viridis-like.
fn colour(fraction: f64) -> RGBColor {
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = fraction.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let mix = |a: f64, b: f64| (a + f * (b - a)).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The heat map of `metric` over the two grid axes (first axis down, second across).
pub fn write_heatmap(
    sweep: &Sweep,
    summary: &SweepSummary,
    metric: &str,
    path: &Path,
) -> Result<(), String> {
    register_embedded_font()?;
    let err = plot_error(path);
    let [rows_axis, cols_axis] = sweep.spec.grid.as_slice() else {
        return Err("a heat map needs exactly two grid axes".to_string());
    };
    let m = summary
        .metric_columns
        .iter()
        .position(|c| c == metric)
        .ok_or_else(|| format!("no metric {metric}"))?;
    let (rows, cols) = (rows_axis.values.len(), cols_axis.values.len());
    let mut sum = vec![0.0; rows * cols];
    let mut count = vec![0usize; rows * cols];
    for (point, metrics) in &summary.grid_cells {
        if let Some(Some(v)) = metrics.get(m).filter(|v| v.is_some_and(f64::is_finite)) {
            sum[*point] += v;
            count[*point] += 1;
        }
    }
    let cells: Vec<Option<f64>> = sum
        .iter()
        .zip(&count)
        .map(|(s, &n)| (n > 0).then(|| s / n as f64))
        .collect();
    let (lo, hi) = cells
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let root = BitMapBackend::new(path, (1200, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let title = if sweep.spec.samples() > 1 {
        format!(
            "{metric} (mean of {} samples per cell)",
            sweep.spec.samples()
        )
    } else {
        metric.to_string()
    };
    // Segmented coordinates: one segment per grid value, labelled at its centre.
    let mut chart = ChartBuilder::on(&root)
        .caption(&title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(60)
        .y_label_area_size(100)
        // A segmented 0..n has n + 1 segments (the end included).
        .build_cartesian_2d(
            (0..cols.saturating_sub(1)).into_segmented(),
            (0..rows.saturating_sub(1)).into_segmented(),
        )
        .map_err(|e| err(&e))?;
    let label = |values: &[f64], v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) => values.get(*i).map_or(String::new(), |x| format!("{x}")),
        _ => String::new(),
    };
    let col_values = cols_axis.values.clone();
    let row_values = rows_axis.values.clone();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&cols_axis.name)
        .y_desc(&rows_axis.name)
        .x_labels(cols.min(20))
        .y_labels(rows.min(20))
        .x_label_formatter(&|v| label(&col_values, v))
        .y_label_formatter(&|v| label(&row_values, v))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let cell_indices = || (0..rows).flat_map(|r| (0..cols).map(move |c| (r, c)));
    chart
        .draw_series(cell_indices().map(|(r, c)| {
            let fill = match cells[r * cols + c] {
                Some(v) => colour((v - lo) / span).filled(),
                None => RGBColor(200, 200, 200).filled(),
            };
            Rectangle::new(
                [
                    (SegmentValue::Exact(c), SegmentValue::Exact(r)),
                    (SegmentValue::Exact(c + 1), SegmentValue::Exact(r + 1)),
                ],
                fill,
            )
        }))
        .map_err(|e| err(&e))?;
    if rows * cols <= 400 {
        chart
            .draw_series(cell_indices().map(|(r, c)| {
                let text = cells[r * cols + c].map_or("failed".to_string(), |v| format!("{v:.4}"));
                let style = ("sans-serif", 16).into_font().color(&WHITE);
                Text::new(
                    text,
                    (SegmentValue::CenterOf(c), SegmentValue::CenterOf(r)),
                    style,
                )
            }))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Histograms of `metrics`, one panel each.
pub fn write_histograms(
    summary: &SweepSummary,
    metrics: &[String],
    path: &Path,
) -> Result<(), String> {
    register_embedded_font()?;
    let err = plot_error(path);
    let root = BitMapBackend::new(path, (1600, 500 * metrics.len().div_ceil(2).max(1) as u32))
        .into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let areas = root.split_evenly((metrics.len().div_ceil(2).max(1), 2));
    for (metric, area) in metrics.iter().zip(areas.iter()) {
        let Some(m) = summary.metric_columns.iter().position(|c| c == metric) else {
            continue;
        };
        let values = &summary.metric_values[m];
        if values.is_empty() {
            continue;
        }
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        let width = ((hi - lo) / BINS as f64).max(1e-12);
        let mut counts = [0usize; BINS];
        for v in values {
            counts[(((v - lo) / width) as usize).min(BINS - 1)] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(1);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{metric} ({} runs)", values.len()),
                ("sans-serif", 20),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..(lo + width * BINS as f64), 0..top + 1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .y_desc("runs")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(counts.iter().enumerate().map(|(i, &n)| {
                let x0 = lo + i as f64 * width;
                Rectangle::new([(x0, 0), (x0 + width, n)], BLUE.mix(0.6).filled())
            }))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The min/max envelope of each axis' output over the `ok` runs.
pub fn write_envelope(summary: &SweepSummary, path: &Path) -> Result<(), String> {
    register_embedded_font()?;
    let err = plot_error(path);
    let root = BitMapBackend::new(path, (1600, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let areas = root.split_evenly((1, summary.envelope.len().max(1)));
    let times = &summary.envelope_times;
    let (t0, t1) = (
        times.first().copied().unwrap_or(0.0),
        times.last().copied().unwrap_or(1.0),
    );
    for ((axis, low, high), area) in summary.envelope.iter().zip(areas.iter()) {
        let finite = low.iter().chain(high).filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
        if !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let pad = ((hi - lo) * 0.08).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{axis}: min/max over {} runs", summary.ok),
                ("sans-serif", 20),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-9), (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("rad")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        let band: Vec<(f64, f64)> = times
            .iter()
            .zip(high)
            .map(|(t, v)| (*t, *v))
            .chain(times.iter().zip(low).rev().map(|(t, v)| (*t, *v)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, BLUE.mix(0.25).filled())))
            .map_err(|e| err(&e))?;
        for line in [low, high] {
            chart
                .draw_series(LineSeries::new(
                    times.iter().zip(line.iter()).map(|(t, v)| (*t, *v)),
                    BLUE.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Writes the figures that fit the sweep next to `table` (`<stem>.heatmap.png` for a 2-D grid,
/// `<stem>.histograms.png` and `<stem>.envelope.png` for a Monte Carlo); returns their paths.
pub fn write_all(
    sweep: &Sweep,
    summary: &SweepSummary,
    table: &Path,
) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    if !sweep.spec.output.figures || summary.ok == 0 {
        return Ok(written);
    }
    let stem = table.with_extension("");
    let beside = |suffix: &str| PathBuf::from(format!("{}.{suffix}", stem.display()));
    let first_iae = || {
        sweep
            .layout
            .axes
            .iter()
            .map(|a| format!("{}.iae", a.name))
            .collect::<Vec<_>>()
    };
    if sweep.spec.grid.len() == 2 {
        let metric = sweep
            .spec
            .output
            .heatmap
            .clone()
            .or_else(|| first_iae().into_iter().next());
        if let Some(metric) = metric {
            let path = beside("heatmap.png");
            write_heatmap(sweep, summary, &metric, &path)?;
            written.push(path);
        }
    }
    if sweep.spec.monte_carlo.is_some() {
        let metrics = sweep
            .spec
            .output
            .histograms
            .clone()
            .unwrap_or_else(first_iae);
        let path = beside("histograms.png");
        write_histograms(summary, &metrics, &path)?;
        written.push(path);
        let path = beside("envelope.png");
        write_envelope(summary, &path)?;
        written.push(path);
    }
    Ok(written)
}
