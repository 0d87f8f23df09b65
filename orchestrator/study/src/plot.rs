//! The figure of a CE150 run, like the paper's Figs. 4-9: the panels that the system's study
//! annotation lists (for the FISC: angles against their references, the errors, the two controls
//! with their limits, the disturbances when one acts, the sliding variables and every adapted
//! estimate with its Jacobian level), and the overlay of several runs on shared axes (the
//! paper's Figs. 6-7). PNG or SVG, by the file's extension.
//!
//! What the drawing guarantees, so a figure can be trusted to the eye:
//! - **min/max envelope per pixel column**: of the samples that fall into one pixel column the
//!   first, the smallest, the largest and the last are kept, in time order (the "M4"
//!   decimation). The polyline through them covers exactly the pixels the full polyline covers,
//!   so a law that chatters at 1 ms shows as its true band, never as aliased levels;
//! - every line is clipped to its panel's plot area (in data coordinates, before drawing), and
//!   a non-finite sample breaks the line instead of sending it off the panel;
//! - 1 px lines (no miter spikes); the Okabe-Ito palette (safe for colour-blind readers);
//!   references and levels dashed and drawn under the responses;
//! - tick labels with a precision from the tick spacing, never "-0.0".
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary (crate `dejavu`), so the
//! plot needs no system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::layout::{AxisLayout, Panel, SeriesRole};

/// A column of the results by name (`time`, `plant.x[1]`, ...).
pub type Columns<'a> = dyn Fn(&str) -> Option<&'a [f64]> + 'a;
/// The start value of a variable by name (`controller.u1_min`), for limit levels.
pub type StartValues<'a> = dyn Fn(&str) -> Option<f64> + 'a;

/// The Okabe-Ito palette (Okabe and Ito, "Color Universal Design", 2008), in the order lines
/// take it: blue, vermillion, bluish green, orange, reddish purple, sky blue, yellow. Black is
/// kept for references.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0xF0, 0xE4, 0x42),
];
/// References.
pub const REFERENCE: RGBColor = RGBColor(0, 0, 0);
/// Limits of the controls.
pub const LIMIT: RGBColor = RGBColor(0x55, 0x55, 0x55);

/// The width of a figure in pixels, and the height of one row of panels.
pub const WIDTH: u32 = 1600;
const ROW_HEIGHT: u32 = 330;
const TITLE_HEIGHT: u32 = 44;

pub(crate) fn register_embedded_font() -> Result<(), String> {
    static REGISTER: Once = Once::new();
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "the embedded DejaVu Sans font could not be loaded".to_string());
    });
    result
}

/// A figure drawn into memory: RGB pixels, row-major, its size and where its panels are.
pub struct RgbFigure {
    pub pixels: Vec<u8>,
    pub size: (u32, u32),
    pub panels: Vec<PanelGeometry>,
}

/// A run's columns by name, owned by an overlay.
pub type ColumnsFn<'a> = Box<dyn Fn(&str) -> Option<&'a [f64]> + 'a>;
/// A run's start values by name, owned by an overlay.
pub type StartValuesFn<'a> = Box<dyn Fn(&str) -> Option<f64> + 'a>;

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    Dashed,
}

/// What a line shows.
#[derive(Clone, Debug)]
pub enum LineData {
    /// Samples over time.
    Samples { time: Vec<f64>, values: Vec<f64> },
    /// A constant level over the whole panel.
    Level(f64),
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Line {
    /// The legend entry (`None`: no entry).
    pub label: Option<String>,
    pub color: RGBColor,
    pub stroke: Stroke,
    pub data: LineData,
}

/// One panel: its lines in drawing order (first drawn is under the others).
#[derive(Clone, Debug)]
pub struct PanelPlot {
    pub title: String,
    pub unit: String,
    pub lines: Vec<Line>,
}

/// A figure: panels two a row under a title.
#[derive(Clone, Debug)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<PanelPlot>,
}

/// Where a panel was drawn: its plot area in pixels (`x0..x1`, `y0..y1`, end exclusive) and the
/// data ranges mapped onto it.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelGeometry {
    pub title: String,
    pub plot_area: (i32, i32, i32, i32),
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
}

impl PanelGeometry {
    /// The pixel row of the value `y` (top is the largest value).
    pub fn row_of(&self, y: f64) -> f64 {
        let (_, y0, _, y1) = self.plot_area;
        let (lo, hi) = self.y_range;
        f64::from(y0) + (hi - y) / (hi - lo) * f64::from(y1 - 1 - y0)
    }

    /// The pixel column of time `t`.
    pub fn column_of(&self, t: f64) -> f64 {
        let (x0, _, x1, _) = self.plot_area;
        let (lo, hi) = self.x_range;
        f64::from(x0) + (t - lo) / (hi - lo) * f64::from(x1 - 1 - x0)
    }
}

/// The pixel column (0-based, of `columns`) that time `t` falls on: plotters' own mapping,
/// `floor((columns - 1) (t - t0) / (t1 - t0))`.
pub fn pixel_column(t: f64, (t0, t1): (f64, f64), columns: usize) -> usize {
    let span = (t1 - t0).max(f64::MIN_POSITIVE);
    let last = columns.max(1) - 1;
    (((t - t0) / span * last as f64 + 1e-3).floor().max(0.0) as usize).min(last)
}

/// The polylines that draw `(time, values)` exactly on `columns` pixel columns over `x_range`:
/// per column the first, smallest, largest and last sample in time order. A non-finite sample
/// ends a polyline.
pub fn envelope(
    time: &[f64],
    values: &[f64],
    x_range: (f64, f64),
    columns: usize,
) -> Vec<Vec<(f64, f64)>> {
    let (t0, t1) = x_range;
    let column_of = |t: f64| pixel_column(t, x_range, columns);
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    // The indices of the current column's first, min, max and last sample.
    let mut bucket: Option<(usize, usize, usize, usize, usize)> = None;
    let flush = |bucket: (usize, usize, usize, usize, usize), current: &mut Vec<(f64, f64)>| {
        let (_, first, min, max, last) = bucket;
        let mut picks = [first, min, max, last];
        picks.sort_unstable();
        let mut previous = None;
        for i in picks {
            if previous != Some(i) {
                current.push((time[i], values[i]));
                previous = Some(i);
            }
        }
    };
    for (i, (&t, &v)) in time.iter().zip(values).enumerate() {
        if !(t.is_finite() && v.is_finite()) || t < t0 || t > t1 {
            if let Some(b) = bucket.take() {
                flush(b, &mut current);
            }
            if !current.is_empty() {
                lines.push(std::mem::take(&mut current));
            }
            continue;
        }
        let c = column_of(t);
        match &mut bucket {
            Some((column, _, min, max, last)) if *column == c => {
                if v < values[*min] {
                    *min = i;
                }
                if v > values[*max] {
                    *max = i;
                }
                *last = i;
            }
            _ => {
                if let Some(b) = bucket.take() {
                    flush(b, &mut current);
                }
                bucket = Some((c, i, i, i, i));
            }
        }
    }
    if let Some(b) = bucket {
        flush(b, &mut current);
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

/// The part of the segment `a`-`b` inside the rectangle (Liang-Barsky), if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut u0, mut u1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                u0 = u0.max(r);
            } else {
                u1 = u1.min(r);
            }
            if u0 > u1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + u0 * dx, a.1 + u0 * dy),
        (a.0 + u1 * dx, a.1 + u1 * dy),
    ))
}

/// `polyline` clipped to the rectangle: the pieces inside it.
pub fn clip(
    polyline: &[(f64, f64)],
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| {
        (x_range.0..=x_range.1).contains(&p.0) && (y_range.0..=y_range.1).contains(&p.1)
    };
    if let [only] = polyline {
        if inside(*only) {
            pieces.push(vec![*only]);
        }
        return pieces;
    }
    for pair in polyline.windows(2) {
        match clip_segment(pair[0], pair[1], x_range, y_range) {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    if !current.is_empty() {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if !current.is_empty() {
                    pieces.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if !current.is_empty() {
        pieces.push(current);
    }
    pieces
}

/// A tick label: as many decimals as the tick spacing needs, and never a negative zero.
pub fn tick_label(value: f64, span: f64) -> String {
    let step = span.abs() / 10.0;
    let text = if step > 0.0 && step < 1e-4 || value.abs() >= 1e6 {
        format!("{value:.2e}")
    } else {
        let decimals = if step > 0.0 {
            (-step.log10().floor()).clamp(0.0, 6.0) as usize
        } else {
            2
        };
        format!("{value:.decimals$}")
    };
    // "-0.00" and the like are zero.
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

impl PanelPlot {
    /// The data range of the panel's lines: finite values only, levels included.
    fn y_range(&self) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for line in &self.lines {
            let values: &[f64] = match &line.data {
                LineData::Samples { values, .. } => values,
                LineData::Level(v) => std::slice::from_ref(v),
            };
            for v in values.iter().filter(|v| v.is_finite()) {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(lo.abs()).max(1.0));
        Some((lo - pad, hi + pad))
    }
}

impl Figure {
    /// The figure's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(2).max(1) as u32;
        (WIDTH, TITLE_HEIGHT + rows * ROW_HEIGHT)
    }

    /// Draws the figure on `root`; returns where each panel's plot area is.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<PanelGeometry>, String> {
        register_embedded_font()?;
        let err = |e: &dyn std::fmt::Display| format!("plotting {}: {e}", self.title);
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (title_area, body) = root.split_vertically(TITLE_HEIGHT);
        title_area
            .titled(&self.title, ("sans-serif", 24))
            .map_err(|e| err(&e))?;
        let areas = body.split_evenly((self.panels.len().div_ceil(2).max(1), 2));
        let mut geometry = Vec::with_capacity(self.panels.len());
        let x_range = self.x_range();
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            let Some(y_range) = panel.y_range() else {
                continue;
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 18))
                .margin(8)
                .margin_right(16)
                .x_label_area_size(36)
                .y_label_area_size(70)
                .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
                .map_err(|e| err(&e))?;
            let (y_span, x_span) = (y_range.1 - y_range.0, x_range.1 - x_range.0);
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc(&panel.unit)
                .x_label_formatter(&|v| tick_label(*v, x_span))
                .y_label_formatter(&|v| tick_label(*v, y_span))
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 14))
                .light_line_style(TRANSPARENT)
                .bold_line_style(RGBColor(0xDD, 0xDD, 0xDD))
                .draw()
                .map_err(|e| err(&e))?;
            let (xs, ys) = chart.plotting_area().get_pixel_range();
            let columns = (xs.end - xs.start).max(1) as usize;
            let mut has_legend = false;
            for line in &panel.lines {
                let style = line.color.stroke_width(1);
                let polylines: Vec<Vec<(f64, f64)>> = match &line.data {
                    LineData::Samples { time, values } => envelope(time, values, x_range, columns)
                        .iter()
                        .flat_map(|p| clip(p, x_range, y_range))
                        .collect(),
                    LineData::Level(v) => {
                        clip(&[(x_range.0, *v), (x_range.1, *v)], x_range, y_range)
                    }
                };
                for (k, points) in polylines.into_iter().enumerate() {
                    let drawn = match line.stroke {
                        Stroke::Solid => chart
                            .draw_series(LineSeries::new(points, style))
                            .map_err(|e| err(&e))?,
                        Stroke::Dashed => chart
                            .draw_series(DashedLineSeries::new(points, 7, 5, style))
                            .map_err(|e| err(&e))?,
                    };
                    if let (0, Some(label)) = (k, &line.label) {
                        has_legend = true;
                        let color = line.color;
                        let dashed = line.stroke == Stroke::Dashed;
                        drawn.label(label.clone()).legend(move |(x, y)| {
                            let style = color.stroke_width(1);
                            if dashed {
                                PathElement::new(vec![(x, y), (x + 6, y)], style)
                            } else {
                                PathElement::new(vec![(x, y), (x + 18, y)], style)
                            }
                        });
                    }
                }
            }
            if has_legend {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(0xAA, 0xAA, 0xAA))
                    .label_font(("sans-serif", 13))
                    .draw()
                    .map_err(|e| err(&e))?;
            }
            geometry.push(PanelGeometry {
                title: panel.title.clone(),
                plot_area: (xs.start, ys.start, xs.end, ys.end),
                x_range,
                y_range,
            });
        }
        root.present().map_err(|e| err(&e))?;
        Ok(geometry)
    }

    /// The time range: over every line's samples.
    fn x_range(&self) -> (f64, f64) {
        let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
        for line in self.panels.iter().flat_map(|p| &p.lines) {
            if let LineData::Samples { time, .. } = &line.data
                && let (Some(a), Some(b)) = (time.first(), time.last())
            {
                t0 = t0.min(*a);
                t1 = t1.max(*b);
            }
        }
        if !(t0.is_finite() && t1.is_finite()) {
            return (0.0, 1.0);
        }
        (t0, t1.max(t0 + 1e-9))
    }

    /// Writes the figure to `path`: SVG for `.svg`, else PNG.
    pub fn write(&self, path: &Path) -> Result<Vec<PanelGeometry>, String> {
        let size = self.size();
        let is_svg = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
        let written = if is_svg {
            let root = SVGBackend::new(path, size).into_drawing_area();
            self.draw(&root)
        } else {
            self.png().and_then(|(bytes, geometry)| {
                std::fs::write(path, bytes).map_err(|e| e.to_string())?;
                Ok(geometry)
            })
        };
        written.map_err(|e| format!("writing {}: {e}", path.display()))
    }

    /// The figure as an SVG document.
    pub fn svg(&self) -> Result<String, String> {
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, self.size()).into_drawing_area();
            self.draw(&root)?;
        }
        Ok(text)
    }

    /// The figure as a PNG file's bytes (adaptive filters: a third of the size of the
    /// default encoding, as fast), with the panels' geometry.
    pub fn png(&self) -> Result<(Vec<u8>, Vec<PanelGeometry>), String> {
        use image::ImageEncoder;
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        let rgb = self.rgb()?;
        let mut bytes = Vec::new();
        PngEncoder::new_with_quality(&mut bytes, CompressionType::Default, FilterType::Adaptive)
            .write_image(&rgb.pixels, rgb.size.0, rgb.size.1, image::ColorType::Rgb8)
            .map_err(|e| format!("encoding the PNG of {}: {e}", self.title))?;
        Ok((bytes, rgb.panels))
    }

    /// The figure as RGB pixels, row-major, with the panels' geometry.
    pub fn rgb(&self) -> Result<RgbFigure, String> {
        let size = self.size();
        let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
        let panels = {
            let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            self.draw(&root)?
        };
        Ok(RgbFigure {
            pixels,
            size,
            panels,
        })
    }
}

/// The figure of one run from the panels of the study annotation. Panels whose columns are
/// missing are left out, and so are `when="nonzero"` panels whose series are all zero.
pub fn run_figure(
    title: &str,
    panels: &[Panel],
    columns: &Columns<'_>,
    start_values: &StartValues<'_>,
) -> Result<Figure, String> {
    let time = columns("time").ok_or("the results have no time column")?;
    let mut figure = Figure {
        title: title.to_string(),
        panels: Vec::new(),
    };
    for panel in panels {
        // Levels and references first (under), then responses in palette order.
        let mut under: Vec<Line> = Vec::new();
        let mut over: Vec<Line> = Vec::new();
        let (mut jacobian_labelled, mut limit_labelled) = (false, false);
        for series in &panel.series {
            if series.role == SeriesRole::Limit {
                if let Some(v) = start_values(&series.column) {
                    // One legend entry for a panel's limits: the first one's label.
                    under.push(Line {
                        label: (!std::mem::replace(&mut limit_labelled, true))
                            .then(|| series.label.clone()),
                        color: LIMIT,
                        stroke: Stroke::Dashed,
                        data: LineData::Level(v),
                    });
                }
                continue;
            }
            let Some(values) = columns(&series.column) else {
                continue;
            };
            let values: Vec<f64> = match series.minus.as_deref().map(columns) {
                None => values.to_vec(),
                Some(Some(minus)) => values.iter().zip(minus).map(|(a, b)| a - b).collect(),
                Some(None) => continue,
            };
            let samples = LineData::Samples {
                time: time.to_vec(),
                values,
            };
            match series.role {
                SeriesRole::Reference => under.push(Line {
                    label: Some(series.label.clone()),
                    color: REFERENCE,
                    stroke: Stroke::Dashed,
                    data: samples,
                }),
                SeriesRole::Response | SeriesRole::Estimate | SeriesRole::Limit => {
                    let color = PALETTE[over.len() % PALETTE.len()];
                    if series.role == SeriesRole::Estimate
                        && let LineData::Samples { values, .. } = &samples
                        && let Some(first) = values.first()
                    {
                        under.push(Line {
                            label: (!jacobian_labelled)
                                .then(|| "dashed: Jacobian, Ahat(0)".to_string()),
                            color,
                            stroke: Stroke::Dashed,
                            data: LineData::Level(*first),
                        });
                        jacobian_labelled = true;
                    }
                    over.push(Line {
                        label: Some(series.label.clone()),
                        color,
                        stroke: Stroke::Solid,
                        data: samples,
                    });
                }
            }
        }
        let all_zero = over.iter().chain(&under).all(|l| match &l.data {
            LineData::Samples { values, .. } => values.iter().all(|v| *v == 0.0),
            LineData::Level(v) => *v == 0.0,
        });
        if over.is_empty() && under.is_empty() || panel.only_when_nonzero && all_zero {
            continue;
        }
        under.extend(over);
        figure.panels.push(PanelPlot {
            title: panel.title.clone(),
            unit: panel.unit.clone(),
            lines: under,
        });
    }
    Ok(figure)
}

/// Writes the figure of `panels` to `path` (PNG, or SVG for `.svg`).
pub fn write_figure(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: &Columns<'_>,
    start_values: &StartValues<'_>,
) -> Result<Vec<PanelGeometry>, String> {
    run_figure(title, panels, columns, start_values)?.write(path)
}

/// One run of an overlay: its legend label, its axes, its columns and its start values.
pub struct OverlayRun<'a> {
    pub label: &'a str,
    pub axes: &'a [AxisLayout],
    pub columns: ColumnsFn<'a>,
    pub start_values: StartValuesFn<'a>,
}

/// The overlay of `runs`, a row per kind and a column per axis: per axis of the first run, a
/// panel of every run's output with the
/// reference (of the first run, dashed, under), one of every run's error and one of every
/// run's control with the first run's limits; runs are matched by axis name, keep one colour
/// throughout and are drawn last first (the first run on top).
pub fn overlay_figure(title: &str, runs: &[OverlayRun<'_>]) -> Result<Figure, String> {
    let first = runs.first().ok_or("nothing to compare")?;
    let mut figure = Figure {
        title: title.to_string(),
        panels: Vec::new(),
    };
    let mut by_axis: Vec<[PanelPlot; 3]> = Vec::new();
    for axis in first.axes {
        let mut output = PanelPlot {
            title: format!("{} and its reference", axis.name),
            unit: String::new(),
            lines: Vec::new(),
        };
        let mut error = PanelPlot {
            title: format!("error e = {} - reference", axis.name),
            unit: String::new(),
            lines: Vec::new(),
        };
        let mut control = PanelPlot {
            title: format!("control of {} ({})", axis.name, axis.control),
            unit: String::new(),
            lines: Vec::new(),
        };
        if let (Some(time), Some(reference)) =
            ((first.columns)("time"), (first.columns)(&axis.reference))
        {
            output.lines.push(Line {
                label: Some(format!("{} reference", axis.name)),
                color: REFERENCE,
                stroke: Stroke::Dashed,
                data: LineData::Samples {
                    time: time.to_vec(),
                    values: reference.to_vec(),
                },
            });
        }
        let limits = [&axis.lower, &axis.upper];
        for (k, limit) in limits.iter().enumerate() {
            if let Some(v) = limit.as_deref().and_then(|n| (first.start_values)(n)) {
                control.lines.push(Line {
                    label: (k == 0).then(|| format!("limits ({})", first.label)),
                    color: LIMIT,
                    stroke: Stroke::Dashed,
                    data: LineData::Level(v),
                });
            }
        }
        // The last run first, so the first run's lines are on top (a chattering band of a later
        // run does not hide them); each run keeps its colour.
        for (r, run) in runs.iter().enumerate().rev() {
            let Some(own) = run.axes.iter().find(|a| a.name == axis.name) else {
                continue;
            };
            let Some(time) = (run.columns)("time") else {
                continue;
            };
            let color = PALETTE[r % PALETTE.len()];
            let line = |values: Vec<f64>| Line {
                label: Some(run.label.to_string()),
                color,
                stroke: Stroke::Solid,
                data: LineData::Samples {
                    time: time.to_vec(),
                    values,
                },
            };
            let (y, reference, u) = (
                (run.columns)(&own.output),
                (run.columns)(&own.reference),
                (run.columns)(&own.control),
            );
            if let Some(y) = y {
                output.lines.push(line(y.to_vec()));
                if let Some(reference) = reference {
                    error
                        .lines
                        .push(line(y.iter().zip(reference).map(|(a, b)| a - b).collect()));
                }
            }
            if let Some(u) = u {
                control.lines.push(line(u.to_vec()));
            }
        }
        by_axis.push([output, error, control]);
    }
    // A row per kind (outputs, errors, controls), a column per axis.
    for kind in 0..3 {
        for panels in &mut by_axis {
            let panel = std::mem::replace(
                &mut panels[kind],
                PanelPlot {
                    title: String::new(),
                    unit: String::new(),
                    lines: Vec::new(),
                },
            );
            if !panel.lines.is_empty() {
                figure.panels.push(panel);
            }
        }
    }
    Ok(figure)
}

/// Writes the overlay of `runs` to `path` (PNG, or SVG for `.svg`).
pub fn write_overlay(path: &Path, title: &str, runs: &[OverlayRun<'_>]) -> Result<(), String> {
    overlay_figure(title, runs)?.write(path).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_never_read_minus_zero() {
        assert_eq!(tick_label(-0.0, 1.0), "0.0");
        assert_eq!(tick_label(-1e-17, 1.0), "0.0");
        assert_eq!(tick_label(-0.25, 1.0), "-0.2");
        assert_eq!(tick_label(0.5, 0.1), "0.50");
        assert_eq!(tick_label(-0.0001, 0.05), "0.000");
        assert_eq!(tick_label(20.0, 50.0), "20");
    }

    #[test]
    fn the_envelope_keeps_every_column_extreme() {
        // 1 ms chattering between -1 and 1 on top of a slow ramp, 50 s on 500 columns: every
        // column holds 100 samples, and its envelope must span the column's true min and max.
        let time: Vec<f64> = (0..=50_000).map(|k| k as f64 * 1e-3).collect();
        let values: Vec<f64> = time
            .iter()
            .enumerate()
            .map(|(k, t)| 0.01 * t + if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let lines = envelope(&time, &values, (0.0, 50.0), 500);
        assert_eq!(lines.len(), 1);
        let points = &lines[0];
        assert!(points.len() <= 4 * 500, "{}", points.len());
        for c in 0..500 {
            let in_column = |t: f64| pixel_column(t, (0.0, 50.0), 500) == c;
            let data = time.iter().zip(&values).filter(|(t, _)| in_column(**t));
            let (lo, hi) = data.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
                (lo.min(*v), hi.max(*v))
            });
            let kept = points.iter().filter(|(t, _)| in_column(*t));
            let (klo, khi) = kept.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
                (lo.min(*v), hi.max(*v))
            });
            assert_eq!((klo, khi), (lo, hi), "column {c}");
        }
        // Time order is kept.
        assert!(points.windows(2).all(|p| p[0].0 <= p[1].0));
    }

    #[test]
    fn a_non_finite_sample_breaks_the_line() {
        let time = [0.0, 1.0, 2.0, 3.0, 4.0];
        let values = [0.0, 1.0, f64::NAN, 1.0, f64::INFINITY];
        let lines = envelope(&time, &values, (0.0, 4.0), 100);
        assert_eq!(lines, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(3.0, 1.0)]]);
    }

    #[test]
    fn clipping_keeps_the_inside() {
        let pieces = clip(
            &[(0.0, 0.0), (2.0, 2.0), (4.0, 0.0)],
            (0.0, 4.0),
            (0.0, 1.0),
        );
        assert_eq!(
            pieces,
            vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(3.0, 1.0), (4.0, 0.0)]]
        );
        assert!(clip(&[(0.0, 5.0), (4.0, 5.0)], (0.0, 4.0), (0.0, 1.0)).is_empty());
    }

    /// Pixels that carry colour (not white, grey or black text and grid).
    fn coloured(pixel: &[u8]) -> bool {
        let (max, min) = (
            pixel.iter().copied().max().unwrap_or(0),
            pixel.iter().copied().min().unwrap_or(0),
        );
        max - min > 40
    }

    /// A sign-law figure: u chatters between its limits at 1 ms (with stretches of a calmer
    /// band), psi follows its reference. Nothing coloured lies outside the plot areas, and in
    /// every pixel column of the u panel the blue band spans the rows of the column's min and
    /// max of the data.
    #[test]
    fn a_sign_law_figure_shows_the_true_band_and_stays_in_its_panels() {
        let time: Vec<f64> = (0..=50_000).map(|k| k as f64 * 1e-3).collect();
        let u: Vec<f64> = time
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let amplitude = if *t < 20.0 { 1.0 } else { 0.3 };
                0.1 + amplitude * if k % 2 == 0 { 0.9 } else { -0.9 } * (1.0 - 0.005 * t)
            })
            .collect();
        let psi: Vec<f64> = time.iter().map(|t| 0.5 * (1.0 - (-t).exp())).collect();
        let reference = vec![0.5; time.len()];
        let figure = Figure {
            title: "sign law".into(),
            panels: vec![
                PanelPlot {
                    title: "psi".into(),
                    unit: "rad".into(),
                    lines: vec![
                        Line {
                            label: Some("psi_ref".into()),
                            color: REFERENCE,
                            stroke: Stroke::Dashed,
                            data: LineData::Samples {
                                time: time.clone(),
                                values: reference,
                            },
                        },
                        Line {
                            label: Some("psi".into()),
                            color: PALETTE[0],
                            stroke: Stroke::Solid,
                            data: LineData::Samples {
                                time: time.clone(),
                                values: psi,
                            },
                        },
                    ],
                },
                PanelPlot {
                    title: "u1".into(),
                    unit: "MU".into(),
                    lines: vec![Line {
                        label: None,
                        color: PALETTE[0],
                        stroke: Stroke::Solid,
                        data: LineData::Samples {
                            time: time.clone(),
                            values: u.clone(),
                        },
                    }],
                },
            ],
        };
        let RgbFigure {
            pixels,
            size: (width, height),
            panels: geometry,
        } = figure.rgb().unwrap();
        assert_eq!(geometry.len(), 2);
        let pixel = |x: i32, y: i32| {
            let i = (y as usize * width as usize + x as usize) * 3;
            &pixels[i..i + 3]
        };
        let inside = |x: i32, y: i32| {
            geometry.iter().any(|g| {
                let (x0, y0, x1, y1) = g.plot_area;
                (x0..x1).contains(&x) && (y0..y1).contains(&y)
            })
        };
        let mut outside = 0;
        for y in 0..height as i32 {
            for x in 0..width as i32 {
                if coloured(pixel(x, y)) && !inside(x, y) {
                    outside += 1;
                }
            }
        }
        assert_eq!(outside, 0, "coloured pixels outside the plot areas");
        let g = &geometry[1];
        let (x0, y0, x1, y1) = g.plot_area;
        let columns = (x1 - x0) as usize;
        let mut checked = 0;
        for c in 2..columns - 2 {
            let x = x0 + c as i32;
            // The samples of this pixel column, and with them the last one before and the
            // first one after it: the lines to those cross into this column too.
            let in_column: Vec<usize> = (0..time.len())
                .filter(|&i| x0 + pixel_column(time[i], g.x_range, columns) as i32 == x)
                .collect();
            let (Some(&first), Some(&last)) = (in_column.first(), in_column.last()) else {
                continue;
            };
            let extremes = |range: std::ops::RangeInclusive<usize>| {
                u[range]
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(*v), hi.max(*v))
                    })
            };
            let (lo, hi) = extremes(first..=last);
            let (outer_lo, outer_hi) = extremes(first - 1..=last + 1);
            let rows: Vec<i32> = (y0..y1).filter(|&y| coloured(pixel(x, y))).collect();
            let (top, bottom) = (rows[0], rows[rows.len() - 1]);
            let (top, bottom) = (f64::from(top), f64::from(bottom));
            assert!(
                top <= g.row_of(hi) + 1.5 && bottom >= g.row_of(lo) - 1.5,
                "column {c}: band {top}..{bottom} does not cover the data, rows {:.1}..{:.1}",
                g.row_of(hi),
                g.row_of(lo)
            );
            assert!(
                top >= g.row_of(outer_hi) - 1.5 && bottom <= g.row_of(outer_lo) + 1.5,
                "column {c}: band {top}..{bottom} is wider than the data, rows {:.1}..{:.1}",
                g.row_of(outer_hi),
                g.row_of(outer_lo)
            );
            checked += 1;
        }
        assert!(
            checked > columns / 2,
            "{checked} of {columns} columns checked"
        );
    }
}
