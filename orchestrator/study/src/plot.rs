//! The figure of a CE150 run, like the paper's Figs. 4-9: angles against their references, the
//! two controls, the sliding variables and the identifier's estimates, as one PNG.
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary (crate `dejavu`), so the
//! plot needs no system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

/// A column of the results by name (`time`, `plant.x[1]`, ...).
pub type Columns<'a> = dyn Fn(&str) -> Option<&'a [f64]> + 'a;

struct Panel {
    title: &'static str,
    unit: &'static str,
    /// `(column, legend)`.
    series: &'static [(&'static str, &'static str)],
}

const PANELS: [Panel; 6] = [
    Panel {
        title: "(a) elevation psi",
        unit: "rad",
        series: &[("plant.x[1]", "psi"), ("controller.psi_ref", "psi_ref")],
    },
    Panel {
        title: "(b) azimuth phi",
        unit: "rad",
        series: &[("plant.x[5]", "phi"), ("controller.phi_ref", "phi_ref")],
    },
    Panel {
        title: "(c) control u1",
        unit: "MU",
        series: &[("controller.u1", "u1")],
    },
    Panel {
        title: "(d) control u2",
        unit: "MU",
        series: &[("controller.u2", "u2")],
    },
    Panel {
        title: "(e) sliding variables",
        unit: "",
        series: &[
            ("controller.sigma_h", "sigma_h"),
            ("controller.sigma_v", "sigma_v"),
        ],
    },
    Panel {
        title: "(f) identifier estimates",
        unit: "",
        series: &[
            ("controller.a_h21", "a_h21"),
            ("controller.a_h22", "a_h22"),
            ("controller.a_h23", "a_h23"),
            ("controller.a_v22", "a_v22"),
            ("controller.a_v23", "a_v23"),
            ("controller.a_v55", "a_v55"),
        ],
    },
];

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

/// Writes the figure to `path` (PNG). Panels whose columns are missing are left out.
pub fn write_png(path: &Path, title: &str, columns: &Columns<'_>) -> Result<(), String> {
    register_embedded_font()?;
    let time = columns("time").ok_or("the results have no time column")?;
    let err = |e: &dyn std::fmt::Display| format!("plotting {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1600, 1200)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((3, 2));
    let stride = time.len().div_ceil(MAX_POINTS).max(1);
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0),
    );
    for (panel, area) in PANELS.iter().zip(areas.iter()) {
        let series: Vec<(&str, &[f64])> = panel
            .series
            .iter()
            .filter_map(|(column, legend)| columns(column).map(|v| (*legend, v)))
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
            .caption(panel.title, ("sans-serif", 20))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-9), (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(panel.unit)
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
