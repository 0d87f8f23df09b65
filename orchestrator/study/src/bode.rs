//! The Bode figure of `orchestrator linearize --bode`: a row per group of curves, magnitude (dB)
//! on the left and phase (deg) on the right over a logarithmic frequency axis, in the
//! project's figure style (the Okabe-Ito palette of [`crate::plot`], 1 px lines clipped to the
//! panel, reference levels dashed and under the curves, the embedded DejaVu Sans font). A
//! group of loop transfer functions has the 0 dB and -180 deg levels and marks each loop's
//! gain and phase crossovers (a dashed vertical line in the loop's colour and a circle on the
//! curve); the legend gives the margins.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{LIMIT, PALETTE, WIDTH, clip, register_embedded_font, tick_label};

/// One curve: a transfer function over frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct BodeLine {
    pub label: String,
    /// rad/s, increasing.
    pub frequencies: Vec<f64>,
    pub magnitude_db: Vec<f64>,
    pub phase_deg: Vec<f64>,
    /// Frequencies to mark on this curve (its crossovers).
    pub marks: Vec<f64>,
}

/// One row of the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct BodeGroup {
    pub title: String,
    pub lines: Vec<BodeLine>,
    /// Draw the 0 dB and -180 deg levels (for loop transfer functions).
    pub loop_levels: bool,
}

/// The figure.
#[derive(Clone, Debug, PartialEq)]
pub struct BodeFigure {
    pub title: String,
    pub groups: Vec<BodeGroup>,
}

const ROW_HEIGHT: u32 = 380;
const TITLE_HEIGHT: u32 = 44;

/// The value of a curve at frequency `w` by linear interpolation in `log w`.
fn at(frequencies: &[f64], values: &[f64], w: f64) -> Option<f64> {
    let k = frequencies.partition_point(|&f| f < w);
    if k == 0 || k >= frequencies.len() {
        return frequencies
            .get(k.min(frequencies.len().saturating_sub(1)))
            .filter(|f| (**f - w).abs() <= 1e-12 * w)
            .and_then(|_| values.get(k.min(values.len().saturating_sub(1))).copied());
    }
    let (w0, w1) = (frequencies[k - 1].ln(), frequencies[k].ln());
    let t = (w.ln() - w0) / (w1 - w0);
    Some(values[k - 1] + t * (values[k] - values[k - 1]))
}

fn range(values: impl Iterator<Item = f64>, levels: &[f64]) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values
        .chain(levels.iter().copied())
        .filter(|v| v.is_finite())
    {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let pad = ((hi - lo) * 0.06).max(1.0);
    Some((lo - pad, hi + pad))
}

impl BodeFigure {
    pub fn size(&self) -> (u32, u32) {
        (
            WIDTH,
            TITLE_HEIGHT + self.groups.len().max(1) as u32 * ROW_HEIGHT,
        )
    }

    fn frequency_range(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for line in self.groups.iter().flat_map(|g| &g.lines) {
            if let (Some(a), Some(b)) = (line.frequencies.first(), line.frequencies.last()) {
                lo = lo.min(*a);
                hi = hi.max(*b);
            }
        }
        if !(lo.is_finite() && lo > 0.0 && hi > lo) {
            return (1e-2, 1e2);
        }
        (lo, hi)
    }

    pub fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        register_embedded_font()?;
        let err = |e: &dyn std::fmt::Display| format!("plotting {}: {e}", self.title);
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (title_area, body) = root.split_vertically(TITLE_HEIGHT);
        title_area
            .titled(&self.title, ("sans-serif", 24))
            .map_err(|e| err(&e))?;
        let areas = body.split_evenly((self.groups.len().max(1), 2));
        let x_range = self.frequency_range();
        for (g, group) in self.groups.iter().enumerate() {
            for (side, area) in areas.iter().skip(2 * g).take(2).enumerate() {
                let magnitude = side == 0;
                let values = |l: &BodeLine| -> Vec<f64> {
                    if magnitude {
                        l.magnitude_db.clone()
                    } else {
                        l.phase_deg.clone()
                    }
                };
                let levels: Vec<f64> = match (group.loop_levels, magnitude) {
                    (false, _) => Vec::new(),
                    (true, true) => vec![0.0],
                    (true, false) => vec![-180.0],
                };
                let Some(y_range) = range(group.lines.iter().flat_map(values), &levels) else {
                    continue;
                };
                let caption = format!(
                    "{}: {}",
                    group.title,
                    if magnitude { "magnitude" } else { "phase" }
                );
                let mut chart = ChartBuilder::on(area)
                    .caption(&caption, ("sans-serif", 18))
                    .margin(8)
                    .margin_right(16)
                    .x_label_area_size(36)
                    .y_label_area_size(70)
                    .build_cartesian_2d((x_range.0..x_range.1).log_scale(), y_range.0..y_range.1)
                    .map_err(|e| err(&e))?;
                let y_span = y_range.1 - y_range.0;
                chart
                    .configure_mesh()
                    .x_desc("w [rad/s]")
                    .y_desc(if magnitude { "dB" } else { "deg" })
                    .x_label_formatter(&|v| format!("{v:.0e}"))
                    .y_label_formatter(&|v| tick_label(*v, y_span))
                    .label_style(("sans-serif", 13))
                    .axis_desc_style(("sans-serif", 14))
                    .light_line_style(TRANSPARENT)
                    .bold_line_style(RGBColor(0xDD, 0xDD, 0xDD))
                    .draw()
                    .map_err(|e| err(&e))?;
                for level in &levels {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(x_range.0, *level), (x_range.1, *level)],
                            7,
                            5,
                            LIMIT.stroke_width(1),
                        ))
                        .map_err(|e| err(&e))?;
                }
                // Clipping in (log w, value) so that a segment is cut where it leaves the panel.
                let log_range = (x_range.0.ln(), x_range.1.ln());
                for (k, line) in group.lines.iter().enumerate() {
                    let color = PALETTE[k % PALETTE.len()];
                    let style = color.stroke_width(1);
                    for &w in &line.marks {
                        chart
                            .draw_series(DashedLineSeries::new(
                                [(w, y_range.0), (w, y_range.1)],
                                4,
                                4,
                                color.mix(0.6).stroke_width(1),
                            ))
                            .map_err(|e| err(&e))?;
                    }
                    let points: Vec<(f64, f64)> = line
                        .frequencies
                        .iter()
                        .zip(values(line))
                        .filter(|(w, v)| **w > 0.0 && v.is_finite())
                        .map(|(w, v)| (w.ln(), v))
                        .collect();
                    let mut first = true;
                    for piece in clip(&points, log_range, y_range) {
                        let piece: Vec<(f64, f64)> =
                            piece.into_iter().map(|(x, v)| (x.exp(), v)).collect();
                        let drawn = chart
                            .draw_series(LineSeries::new(piece, style))
                            .map_err(|e| err(&e))?;
                        if first {
                            first = false;
                            drawn.label(line.label.clone()).legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(1))
                            });
                        }
                    }
                    for &w in &line.marks {
                        if let Some(v) = at(&line.frequencies, &values(line), w)
                            .filter(|v| (y_range.0..=y_range.1).contains(v))
                        {
                            chart
                                .draw_series(std::iter::once(Circle::new((w, v), 4, style)))
                                .map_err(|e| err(&e))?;
                        }
                    }
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerLeft)
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(0xAA, 0xAA, 0xAA))
                    .label_font(("sans-serif", 13))
                    .draw()
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }

    /// Writes the figure: SVG for `.svg`, else PNG.
    pub fn write(&self, path: &Path) -> Result<(), String> {
        let size = self.size();
        let is_svg = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
        let written = if is_svg {
            let root = SVGBackend::new(path, size).into_drawing_area();
            self.draw(&root)
        } else {
            let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
            let drawn = {
                let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
                self.draw(&root)
            };
            drawn.and_then(|()| {
                image::save_buffer(path, &pixels, size.0, size.1, image::ColorType::Rgb8)
                    .map_err(|e| e.to_string())
            })
        };
        written.map_err(|e| format!("writing {}: {e}", path.display()))
    }
}

/// The figure of `orchestrator linearize --bode` for `result`: every pair and every broken
/// loop over the linearization's frequency range, titled with the model's file name.
pub fn linearization_figure(
    model_name: &str,
    result: &linear_analysis::system::LinearizeResult,
) -> Result<BodeFigure, linear_analysis::LinearError> {
    use linear_analysis::frequency::{bode, log_grid};
    let grid = log_grid(result.frequency_range.0, result.frequency_range.1);
    let model_bode = bode(&result.model, &grid)?;
    let loop_bodes = result
        .loops
        .iter()
        .map(|l| bode(&l.transfer, &grid))
        .collect::<Result<Vec<_>, _>>()?;
    let pairs: Vec<_> = result.loops.iter().zip(&loop_bodes).collect();
    let title = format!(
        "{model_name}: linearized at the {}",
        result.json.operating_point.kind
    );
    Ok(figure(&title, &model_bode, &pairs))
}

/// The figure of a linearization: the open-loop pairs of `model` and, when given, the loops
/// broken at the control inputs with their crossovers marked and margins in the legend.
pub fn figure(
    title: &str,
    model: &linear_analysis::frequency::Bode,
    loops: &[(
        &linear_analysis::interconnection::BrokenLoop,
        &linear_analysis::frequency::Bode,
    )],
) -> BodeFigure {
    let mut groups = vec![BodeGroup {
        title: "G(jw), every input to every output".to_string(),
        lines: model
            .curves
            .iter()
            .map(|c| BodeLine {
                label: format!("{} -> {}", c.input, c.output),
                frequencies: model.frequencies.clone(),
                magnitude_db: c.magnitude_db.clone(),
                phase_deg: c.phase_deg.clone(),
                marks: Vec::new(),
            })
            .collect(),
        loop_levels: false,
    }];
    if !loops.is_empty() {
        let lines = loops
            .iter()
            .filter_map(|(l, bode)| {
                let curve = bode.curves.first()?;
                let m = &l.margins;
                let gm = match (m.gain_margin_db, m.phase_crossover) {
                    (Some(db), Some(w)) => format!("GM {db:.2} dB at {w:.3} rad/s"),
                    _ => "GM inf".to_string(),
                };
                let pm = match (m.phase_margin_deg, m.gain_crossover) {
                    (Some(deg), Some(w)) => format!("PM {deg:.1} deg at {w:.3} rad/s"),
                    _ => "PM inf".to_string(),
                };
                Some(BodeLine {
                    label: format!("L at {}: {gm}, {pm}", l.input),
                    frequencies: bode.frequencies.clone(),
                    magnitude_db: curve.magnitude_db.clone(),
                    phase_deg: curve.phase_deg.clone(),
                    marks: m
                        .phase_crossover
                        .into_iter()
                        .chain(m.gain_crossover)
                        .collect(),
                })
            })
            .collect();
        groups.push(BodeGroup {
            title: "loop broken at each control input".to_string(),
            lines,
            loop_levels: true,
        });
    }
    BodeFigure {
        title: title.to_string(),
        groups,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_in_log_frequency() {
        let f = [1.0, 10.0, 100.0];
        let v = [0.0, -20.0, -40.0];
        assert_eq!(at(&f, &v, 10.0), Some(-20.0));
        assert!((at(&f, &v, 10f64.sqrt()).unwrap() + 10.0).abs() < 1e-12);
        assert_eq!(at(&f, &v, 1000.0), None);
        assert_eq!(at(&f, &v, 1.0), Some(0.0));
    }
}
