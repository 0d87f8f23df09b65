//! The per-axis metrics of docs/model.md section 9, over sampled trajectories.
//!
//! - overshoot: % of the step by which the response passes the target (0 if it never does);
//! - rise time: from the first 10 % crossing to the first 90 % crossing of the step;
//! - settling time: the last entry into the 2 % band around the target (`None` if the response
//!   ends outside it);
//! - steady-state error: mean |e| over the last 5 s;
//! - IAE: integral of |e| over the run (trapezoidal);
//! - chattering: total variation of the control per second, sum |u_{k+1} - u_k| / T.
//!
//! Step metrics need a single step: they are computed only when the scenario has one.

use std::fmt::Write;

/// Window of the steady-state error, in seconds before the end.
pub const STEADY_STATE_WINDOW: f64 = 5.0;
/// Half-width of the settling band, as a fraction of the step.
pub const SETTLING_BAND: f64 = 0.02;

/// The metrics of one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisMetrics {
    pub axis: String,
    pub overshoot_percent: Option<f64>,
    pub rise_time: Option<f64>,
    pub settling_time: Option<f64>,
    pub steady_state_error: f64,
    pub iae: f64,
    pub control_tv_per_second: f64,
}

/// One axis' samples: time, output, reference and control, all of equal length.
pub struct AxisSamples<'a> {
    pub axis: &'a str,
    pub time: &'a [f64],
    pub output: &'a [f64],
    pub reference: &'a [f64],
    pub control: &'a [f64],
    /// Target of a single step from the initial output, if the scenario is one.
    pub step_target: Option<f64>,
}

/// Computes the metrics of one axis.
pub fn axis_metrics(s: &AxisSamples<'_>) -> AxisMetrics {
    let n = s
        .time
        .len()
        .min(s.output.len())
        .min(s.reference.len())
        .min(s.control.len());
    let (time, output, reference, control) = (
        &s.time[..n],
        &s.output[..n],
        &s.reference[..n],
        &s.control[..n],
    );
    let error: Vec<f64> = output.iter().zip(reference).map(|(y, r)| y - r).collect();
    let (overshoot, rise, settling) = match (s.step_target, output.first()) {
        (Some(target), Some(&initial)) if target != initial => {
            let step = target - initial;
            // Progress along the step: 0 at the start, 1 at the target.
            let progress: Vec<f64> = output.iter().map(|y| (y - initial) / step).collect();
            let peak = progress.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let first_at = |level: f64| progress.iter().position(|&p| p >= level).map(|i| time[i]);
            let rise = match (first_at(0.1), first_at(0.9)) {
                (Some(a), Some(b)) => Some(b - a),
                _ => None,
            };
            let band = SETTLING_BAND * step.abs();
            let settling = match output.iter().rposition(|y| (y - target).abs() > band) {
                None => time.first().copied(),
                Some(i) if i + 1 < n => Some(time[i + 1]),
                Some(_) => None,
            };
            (Some(100.0 * (peak - 1.0).max(0.0)), rise, settling)
        }
        _ => (None, None, None),
    };
    let end = time.last().copied().unwrap_or(0.0);
    let start = time.first().copied().unwrap_or(0.0);
    let window: Vec<f64> = time
        .iter()
        .zip(&error)
        .filter(|(t, _)| **t >= end - STEADY_STATE_WINDOW)
        .map(|(_, e)| e.abs())
        .collect();
    let steady_state_error = if window.is_empty() {
        f64::NAN
    } else {
        window.iter().sum::<f64>() / window.len() as f64
    };
    let iae = time
        .windows(2)
        .zip(error.windows(2))
        .map(|(t, e)| 0.5 * (t[1] - t[0]) * (e[0].abs() + e[1].abs()))
        .sum();
    let variation: f64 = control.windows(2).map(|u| (u[1] - u[0]).abs()).sum();
    let duration = end - start;
    AxisMetrics {
        axis: s.axis.to_string(),
        overshoot_percent: overshoot,
        rise_time: rise,
        settling_time: settling,
        steady_state_error,
        iae,
        control_tv_per_second: if duration > 0.0 {
            variation / duration
        } else {
            0.0
        },
    }
}

fn cell(value: Option<f64>, unit: &str) -> String {
    value.map_or("-".to_string(), |v| format!("{v:.4}{unit}"))
}

/// The metrics as a table for stdout.
pub fn table(metrics: &[AxisMetrics]) -> String {
    let mut out = format!(
        "{:<10} {:>12} {:>11} {:>14} {:>15} {:>11} {:>12}\n",
        "axis", "overshoot", "rise time", "settling time", "steady-state e", "IAE", "TV(u)/s"
    );
    for m in metrics {
        let _ = writeln!(
            out,
            "{:<10} {:>12} {:>11} {:>14} {:>15} {:>11} {:>12}",
            m.axis,
            cell(m.overshoot_percent, " %"),
            cell(m.rise_time, " s"),
            cell(m.settling_time, " s"),
            format!("{:.3e} rad", m.steady_state_error),
            format!("{:.4}", m.iae),
            format!("{:.4}", m.control_tv_per_second),
        );
    }
    out
}

fn json_number(value: Option<f64>) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:?}"),
        _ => "null".to_string(),
    }
}

/// The metrics as JSON: `{"scenario": ..., "axes": {"psi": {...}, "phi": {...}}}`.
pub fn json(scenario: &str, settings: &[(&str, String)], metrics: &[AxisMetrics]) -> String {
    let quote = |s: &str| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""));
    let mut out = format!("{{\n  \"scenario\": {},\n", quote(scenario));
    for (key, value) in settings {
        let _ = writeln!(out, "  {}: {},", quote(key), quote(value));
    }
    out.push_str("  \"axes\": {\n");
    for (i, m) in metrics.iter().enumerate() {
        let _ = write!(
            out,
            "    {}: {{\n      \"overshoot_percent\": {},\n      \"rise_time_s\": {},\n      \
             \"settling_time_s\": {},\n      \"steady_state_error_rad\": {},\n      \
             \"iae_rad_s\": {},\n      \"control_tv_per_s\": {}\n    }}{}\n",
            quote(&m.axis),
            json_number(m.overshoot_percent),
            json_number(m.rise_time),
            json_number(m.settling_time),
            json_number(Some(m.steady_state_error)),
            json_number(Some(m.iae)),
            json_number(Some(m.control_tv_per_second)),
            if i + 1 < metrics.len() { "," } else { "" }
        );
    }
    out.push_str("  }\n}\n");
    out
}

/// The metrics of several runs as one table: a row per run and axis.
pub fn comparison_table(runs: &[(&str, &[AxisMetrics])]) -> String {
    let width = runs
        .iter()
        .map(|(label, _)| label.len())
        .max()
        .unwrap_or(0)
        .max("controller".len());
    let mut out = String::new();
    for (i, line) in table(&[]).lines().enumerate() {
        if i == 0 {
            let _ = writeln!(out, "{:<width$} {line}", "controller");
        }
    }
    for (label, axes) in runs {
        for line in table(axes).lines().skip(1) {
            let _ = writeln!(out, "{label:<width$} {line}");
        }
    }
    out
}

/// The metrics of several runs as JSON: `{"scenario": ..., settings..., "runs": [{"controller":
/// ..., "axes": {...}}]}`.
pub fn comparison_json(
    scenario: &str,
    settings: &[(&str, String)],
    runs: &[(&str, &[AxisMetrics])],
) -> String {
    let quote = |s: &str| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""));
    let mut out = format!("{{\n  \"scenario\": {},\n", quote(scenario));
    for (key, value) in settings {
        let _ = writeln!(out, "  {}: {},", quote(key), quote(value));
    }
    out.push_str("  \"runs\": [\n");
    for (i, (label, axes)) in runs.iter().enumerate() {
        // One run's object is the single-run JSON with the controller as its "scenario" key
        // renamed, indented one level.
        let single = json(scenario, &[("controller", label.to_string())], axes);
        let body: Vec<String> = single
            .lines()
            .filter(|l| !l.trim_start().starts_with("\"scenario\""))
            .map(|l| format!("    {l}"))
            .collect();
        out.push_str(&body.join("\n"));
        out.push_str(if i + 1 < runs.len() { ",\n" } else { "\n" });
    }
    out.push_str("  ]\n}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A second-order step response with known overshoot: y = 1 - e^{-zeta w t}(cos wd t + ...).
    fn second_order(zeta: f64, wn: f64, dt: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let time: Vec<f64> = (0..=(t_end / dt) as usize).map(|k| k as f64 * dt).collect();
        let y = time
            .iter()
            .map(|&t| {
                1.0 - (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
            })
            .collect();
        (time, y)
    }

    #[test]
    fn second_order_step_matches_the_textbook() {
        let (zeta, wn) = (0.5, 2.0);
        let (time, y) = second_order(zeta, wn, 1e-4, 20.0);
        let r = vec![1.0; time.len()];
        let u = vec![0.0; time.len()];
        let m = axis_metrics(&AxisSamples {
            axis: "x",
            time: &time,
            output: &y,
            reference: &r,
            control: &u,
            step_target: Some(1.0),
        });
        let expected = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (m.overshoot_percent.unwrap() - expected).abs() < 1e-3,
            "{m:?}"
        );
        // 2 % settling of an underdamped second-order system: about 4/(zeta wn) = 4 s.
        let ts = m.settling_time.unwrap();
        assert!((3.0..4.5).contains(&ts), "{ts}");
        assert!(m.rise_time.unwrap() > 0.5 && m.rise_time.unwrap() < 1.5);
        assert!(m.steady_state_error < 1e-6);
        assert_eq!(m.control_tv_per_second, 0.0);
    }

    #[test]
    fn iae_and_total_variation() {
        let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
        let y = vec![0.0; time.len()];
        let r = vec![2.0; time.len()];
        let u: Vec<f64> = (0..time.len())
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let m = axis_metrics(&AxisSamples {
            axis: "x",
            time: &time,
            output: &y,
            reference: &r,
            control: &u,
            step_target: None,
        });
        assert!((m.iae - 2.0).abs() < 1e-12);
        assert!((m.control_tv_per_second - 200.0).abs() < 1e-9);
        assert_eq!(m.overshoot_percent, None);
        assert!((m.steady_state_error - 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_response_that_never_settles_has_no_settling_time() {
        let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        let y: Vec<f64> = time.iter().map(|t| 0.5 * t / 10.0).collect();
        let r = vec![1.0; time.len()];
        let m = axis_metrics(&AxisSamples {
            axis: "x",
            time: &time,
            output: &y,
            reference: &r,
            control: &r,
            step_target: Some(1.0),
        });
        assert_eq!(m.settling_time, None);
        assert_eq!(m.rise_time, None);
        let text = json("step", &[("preset", "paper".into())], &[m]);
        assert!(text.contains("\"settling_time_s\": null"));
        assert!(text.contains("\"preset\": \"paper\""));
    }
}
