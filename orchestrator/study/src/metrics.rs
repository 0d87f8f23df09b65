//! The per-axis metrics of docs/model.md section 9, over sampled trajectories.
//!
//! Every run, per axis:
//! - IAE: integral of |e| over the run (trapezoidal);
//! - chattering: total variation of the control per second, sum |u_{k+1} - u_k| / T;
//! - the fraction of time the control sits at its lower or upper limit (zero-order hold: `u_k`
//!   acts over `[t_k, t_{k+1}]`);
//! - `diverged`: a non-finite output, reference or control, or |e| beyond
//!   [`DIVERGENCE_BOUND`].
//!
//! By scenario ([`Measures`]):
//! - step: overshoot (% of the step), rise time (10 % to 90 %), settling time (the last entry
//!   into the 2 % band; `None` if the response ends outside it), steady-state error (mean |e|
//!   over the last 5 s);
//! - disturbance: the largest deviation from the value just before the pulse, and the time the
//!   output needs to get back inside 2 % of the step around that value for good;
//! - tracking: RMS and max |e| from a given time on, and per segment (a square wave's half
//!   periods).
//!
//! The JSON field names are a contract (README, section "Metrics").

use std::fmt::Write;

use serde::Serialize;

use crate::scenarios::Measures;

/// Window of the steady-state error, in seconds before the end.
pub const STEADY_STATE_WINDOW: f64 = 5.0;
/// Half-width of the settling band, as a fraction of the step.
pub const SETTLING_BAND: f64 = 0.02;
/// An error beyond this (rad) means the loop has lost the helicopter: a full turn, where no
/// scenario asks for more than 1 rad of travel.
pub const DIVERGENCE_BOUND: f64 = 2.0 * std::f64::consts::PI;

/// The step metrics of one axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepMetrics {
    pub overshoot_percent: f64,
    pub rise_time_s: Option<f64>,
    pub settling_time_s: Option<f64>,
    pub steady_state_error_rad: f64,
}

/// The disturbance metrics of one axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DisturbanceMetrics {
    /// The output just before the pulse, the value deviations are measured from (rad).
    pub before: f64,
    /// max |y - before| within the window (rad).
    pub max_deviation: f64,
    /// From the pulse's start until the output is back inside the band for good (s); `None`
    /// if it is outside at the window's end.
    pub recovery_time: Option<f64>,
    /// The band's half-width: 2 % of the step (rad).
    pub band: f64,
    pub window_s: [f64; 2],
}

/// RMS and max |e| over one stretch of time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackingSegment {
    pub start_s: f64,
    pub end_s: f64,
    pub rms_error_rad: f64,
    pub max_abs_error_rad: f64,
}

/// The tracking metrics of one axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackingMetrics {
    /// RMS and max |e| over the samples with `t >= from_s` (to the end, inclusive).
    pub from_s: f64,
    pub rms_error_rad: f64,
    pub max_abs_error_rad: f64,
    /// Per segment `[start_s, end_s)` (e.g. a square wave's half periods), after `from_s`; empty when the
    /// scenario has no segments.
    pub segments: Vec<TrackingSegment>,
}

/// The metrics of one axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisMetrics {
    #[serde(skip)]
    pub axis: String,
    /// Step scenarios only (flat, as before, for the existing readers).
    pub overshoot_percent: Option<f64>,
    pub rise_time_s: Option<f64>,
    pub settling_time_s: Option<f64>,
    pub steady_state_error_rad: Option<f64>,
    pub iae_rad_s: f64,
    pub control_tv_per_s: f64,
    /// Fraction of the run's time the control sits at its lower / upper limit (`None` when
    /// the study data names no limits).
    pub at_lower_limit_fraction: Option<f64>,
    pub at_upper_limit_fraction: Option<f64>,
    pub at_limit_fraction: Option<f64>,
    pub max_abs_error_rad: f64,
    pub diverged: bool,
    /// Why the run counts as diverged.
    pub divergence: Option<String>,
    pub disturbance: Option<DisturbanceMetrics>,
    pub tracking: Option<TrackingMetrics>,
}

impl AxisMetrics {
    pub fn step(&self) -> Option<StepMetrics> {
        Some(StepMetrics {
            overshoot_percent: self.overshoot_percent?,
            rise_time_s: self.rise_time_s,
            settling_time_s: self.settling_time_s,
            steady_state_error_rad: self.steady_state_error_rad?,
        })
    }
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
    /// The control's limits, if known.
    pub limits: Option<(f64, f64)>,
    /// What the scenario measures (`None`: the metrics of every run only).
    pub measures: Option<Measures>,
}

/// The step metrics (overshoot, rise, settling) of `output` towards `target`.
fn step_response(
    time: &[f64],
    output: &[f64],
    target: f64,
) -> Option<(f64, Option<f64>, Option<f64>)> {
    let initial = *output.first()?;
    if target == initial {
        return None;
    }
    let n = output.len();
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
    Some((100.0 * (peak - 1.0).max(0.0), rise, settling))
}

/// The disturbance metrics in `start..=until`, measured from the output just before `start`.
fn disturbance(
    time: &[f64],
    output: &[f64],
    band: f64,
    start: f64,
    until: f64,
) -> Option<DisturbanceMetrics> {
    let before_index = time.iter().rposition(|&t| t < start)?;
    let before = output[before_index];
    let window: Vec<usize> = (before_index + 1..time.len())
        .take_while(|&i| time[i] <= until)
        .collect();
    let (&first, &last) = (window.first()?, window.last()?);
    let max_deviation = window
        .iter()
        .map(|&i| (output[i] - before).abs())
        .fold(0.0, f64::max);
    let outside = window
        .iter()
        .rposition(|&i| (output[i] - before).abs() > band);
    let recovery_time = match outside {
        None => Some(0.0),
        Some(k) if window[k] < last => Some(time[window[k] + 1] - start),
        Some(_) => None,
    };
    Some(DisturbanceMetrics {
        before,
        max_deviation,
        recovery_time,
        band,
        window_s: [time[first].min(start), until],
    })
}

/// RMS and max |e| of `errors`; `None` if there are none. A non-finite error makes both
/// non-finite (a diverged stretch is not hidden).
fn rms_and_max(errors: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut sum, mut max, mut n) = (0.0, 0.0_f64, 0usize);
    for e in errors {
        sum += e * e;
        max = if e.is_nan() {
            f64::NAN
        } else {
            max.max(e.abs())
        };
        n += 1;
    }
    (n > 0).then(|| ((sum / n as f64).sqrt(), max))
}

fn tracking(time: &[f64], error: &[f64], from: f64, segment: Option<f64>) -> TrackingMetrics {
    let within = |lo: f64, hi: f64| {
        time.iter()
            .zip(error)
            .filter(move |(t, _)| **t >= lo && **t < hi)
            .map(|(_, e)| *e)
    };
    let end = time.last().copied().unwrap_or(from);
    let (rms, max) = rms_and_max(within(from, f64::INFINITY)).unwrap_or((f64::NAN, f64::NAN));
    let mut segments = Vec::new();
    if let Some(length) = segment.filter(|l| *l > 0.0) {
        let mut lo = from;
        while lo < end {
            let hi = (lo + length).min(end);
            // Segments without samples (a recording coarser than the segment) are left out.
            if let Some((rms, max)) = rms_and_max(within(lo, hi)) {
                segments.push(TrackingSegment {
                    start_s: lo,
                    end_s: hi,
                    rms_error_rad: rms,
                    max_abs_error_rad: max,
                });
            }
            lo += length;
        }
    }
    TrackingMetrics {
        from_s: from,
        rms_error_rad: rms,
        max_abs_error_rad: max,
        segments,
    }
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
    let is_step = matches!(s.measures, Some(Measures::Step));
    let step = match s.step_target {
        Some(target) if is_step => step_response(time, output, target),
        _ => None,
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
    let per_duration = |x: f64| if duration > 0.0 { x / duration } else { 0.0 };
    // Zero-order hold: u_k acts over [t_k, t_{k+1}].
    let limit_fractions = s.limits.map(|(lower, upper)| {
        let tolerance = 1e-9 * (upper - lower).abs().max(1.0);
        let (mut at_lower, mut at_upper) = (0.0, 0.0);
        for (t, u) in time.windows(2).zip(control) {
            let dt = t[1] - t[0];
            if *u <= lower + tolerance {
                at_lower += dt;
            } else if *u >= upper - tolerance {
                at_upper += dt;
            }
        }
        (per_duration(at_lower), per_duration(at_upper))
    });
    let max_abs_error = error.iter().map(|e| e.abs()).fold(0.0, f64::max);
    let non_finite = [
        ("output", output),
        ("reference", reference),
        ("control", control),
    ]
    .iter()
    .find_map(|(what, values)| {
        values
            .iter()
            .position(|v| !v.is_finite())
            .map(|i| format!("the {what} is not finite from t = {} s", time[i]))
    });
    let divergence = non_finite.or_else(|| {
        error
            .iter()
            .position(|e| e.abs() > DIVERGENCE_BOUND)
            .map(|i| {
                format!(
                    "|e| = {:.3} rad > {DIVERGENCE_BOUND:.3} rad at t = {} s",
                    error[i].abs(),
                    time[i]
                )
            })
    });
    let band = s
        .step_target
        .zip(output.first())
        .map(|(target, y0)| SETTLING_BAND * (target - y0).abs());
    let disturbance = match (s.measures, band) {
        (Some(Measures::Disturbance { start, until }), Some(band)) => {
            disturbance(time, output, band, start, until)
        }
        _ => None,
    };
    let tracking = match s.measures {
        Some(Measures::Tracking { from, segment }) => Some(tracking(time, &error, from, segment)),
        _ => None,
    };
    AxisMetrics {
        axis: s.axis.to_string(),
        overshoot_percent: step.map(|(o, _, _)| o),
        rise_time_s: step.and_then(|(_, r, _)| r),
        settling_time_s: step.and_then(|(_, _, t)| t),
        steady_state_error_rad: if is_step || s.measures.is_none() {
            Some(steady_state_error)
        } else {
            None
        },
        iae_rad_s: iae,
        control_tv_per_s: per_duration(variation),
        at_lower_limit_fraction: limit_fractions.map(|(l, _)| l),
        at_upper_limit_fraction: limit_fractions.map(|(_, u)| u),
        at_limit_fraction: limit_fractions.map(|(l, u)| l + u),
        max_abs_error_rad: max_abs_error,
        diverged: divergence.is_some(),
        divergence,
        disturbance,
        tracking,
    }
}

/// The first divergence among `metrics`, as `axis: why`.
pub fn divergence(metrics: &[AxisMetrics]) -> Option<String> {
    metrics.iter().find_map(|m| {
        m.divergence
            .as_ref()
            .map(|why| format!("{}: {why}", m.axis))
    })
}

fn cell(value: Option<f64>, unit: &str) -> String {
    value.map_or("-".to_string(), |v| format!("{v:.4}{unit}"))
}

fn percent(value: Option<f64>) -> String {
    value.map_or("-".to_string(), |v| format!("{:.1} %", 100.0 * v))
}

/// The metrics as a table for stdout: the metrics of every run, then the scenario's own.
pub fn table(metrics: &[AxisMetrics]) -> String {
    let mut out = format!(
        "{:<6} {:>11} {:>12} {:>9} {:>11} {:>9}  {}\n",
        "axis", "IAE", "TV(u)/s", "at limit", "max |e|", "diverged", "scenario metrics"
    );
    for m in metrics {
        let mut own: Vec<String> = Vec::new();
        if let Some(o) = m.overshoot_percent {
            own.push(format!("overshoot {}", cell(Some(o), " %")));
            own.push(format!("rise {}", cell(m.rise_time_s, " s")));
            own.push(format!("settling {}", cell(m.settling_time_s, " s")));
        }
        if let Some(e) = m.steady_state_error_rad {
            own.push(format!("steady-state e {e:.3e} rad"));
        }
        if let Some(d) = &m.disturbance {
            own.push(format!(
                "disturbance: max deviation {:.4} rad, recovery {}",
                d.max_deviation,
                cell(d.recovery_time, " s")
            ));
        }
        if let Some(t) = &m.tracking {
            own.push(format!(
                "after {} s: RMS e {:.3e} rad, max |e| {:.3e} rad",
                t.from_s, t.rms_error_rad, t.max_abs_error_rad
            ));
        }
        let _ = writeln!(
            out,
            "{:<6} {:>11.4} {:>12.4} {:>9} {:>11.4} {:>9}  {}",
            m.axis,
            m.iae_rad_s,
            m.control_tv_per_s,
            percent(m.at_limit_fraction),
            m.max_abs_error_rad,
            if m.diverged { "YES" } else { "no" },
            own.join(", "),
        );
    }
    out
}

/// The metrics of one run as a JSON value: `{"psi": {...}, "phi": {...}}`.
pub fn axes_value(metrics: &[AxisMetrics]) -> serde_json::Value {
    let mut axes = serde_json::Map::new();
    for m in metrics {
        axes.insert(
            m.axis.clone(),
            serde_json::to_value(m).unwrap_or(serde_json::Value::Null),
        );
    }
    serde_json::Value::Object(axes)
}

/// The metrics as JSON: `{"scenario": ..., settings..., "diverged": ..., "axes": {"psi": {...},
/// "phi": {...}}}`. Non-finite numbers are written as `null`.
pub fn json(scenario: &str, settings: &[(&str, String)], metrics: &[AxisMetrics]) -> String {
    let mut object = serde_json::Map::new();
    object.insert("scenario".into(), scenario.into());
    for (key, value) in settings {
        object.insert((*key).to_string(), value.clone().into());
    }
    object.insert("diverged".into(), metrics.iter().any(|m| m.diverged).into());
    object.insert("axes".into(), axes_value(metrics));
    pretty(&serde_json::Value::Object(object))
}

fn pretty(value: &serde_json::Value) -> String {
    let mut text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.push('\n');
    text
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
    if let Some(header) = table(&[]).lines().next() {
        let _ = writeln!(out, "{:<width$} {header}", "controller");
    }
    for (label, axes) in runs {
        for line in table(axes).lines().skip(1) {
            let _ = writeln!(out, "{label:<width$} {line}");
        }
    }
    out
}

/// The metrics of several runs as JSON: `{"scenario": ..., settings..., "diverged": ...,
/// "runs": [{"controller": ..., "diverged": ..., "axes": {...}}]}`.
pub fn comparison_json(
    scenario: &str,
    settings: &[(&str, String)],
    runs: &[(&str, &[AxisMetrics])],
) -> String {
    let mut object = serde_json::Map::new();
    object.insert("scenario".into(), scenario.into());
    for (key, value) in settings {
        object.insert((*key).to_string(), value.clone().into());
    }
    object.insert(
        "diverged".into(),
        runs.iter()
            .flat_map(|(_, m)| m.iter())
            .any(|m| m.diverged)
            .into(),
    );
    let list: Vec<serde_json::Value> = runs
        .iter()
        .map(|(label, axes)| {
            serde_json::json!({
                "controller": label,
                "diverged": axes.iter().any(|m| m.diverged),
                "axes": axes_value(axes),
            })
        })
        .collect();
    object.insert("runs".into(), list.into());
    pretty(&serde_json::Value::Object(object))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(dt: f64, t_end: f64) -> Vec<f64> {
        (0..=(t_end / dt).round() as usize)
            .map(|k| k as f64 * dt)
            .collect()
    }

    fn samples<'a>(
        time: &'a [f64],
        output: &'a [f64],
        reference: &'a [f64],
        control: &'a [f64],
        step_target: Option<f64>,
        measures: Option<Measures>,
    ) -> AxisSamples<'a> {
        AxisSamples {
            axis: "x",
            time,
            output,
            reference,
            control,
            step_target,
            limits: Some((-1.0, 1.0)),
            measures,
        }
    }

    /// A second-order step response with known overshoot: y = 1 - e^{-zeta w t}(cos wd t + ...).
    fn second_order(zeta: f64, wn: f64, time: &[f64]) -> Vec<f64> {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        time.iter()
            .map(|&t| {
                1.0 - (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
            })
            .collect()
    }

    #[test]
    fn second_order_step_matches_the_textbook() {
        let (zeta, wn) = (0.5, 2.0);
        let time = grid(1e-4, 20.0);
        let y = second_order(zeta, wn, &time);
        let r = vec![1.0; time.len()];
        let u = vec![0.0; time.len()];
        let m = axis_metrics(&samples(&time, &y, &r, &u, Some(1.0), Some(Measures::Step)));
        let expected = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (m.overshoot_percent.unwrap() - expected).abs() < 1e-3,
            "{m:?}"
        );
        // 2 % settling of an underdamped second-order system: about 4/(zeta wn) = 4 s.
        let ts = m.settling_time_s.unwrap();
        assert!((3.0..4.5).contains(&ts), "{ts}");
        assert!(m.rise_time_s.unwrap() > 0.5 && m.rise_time_s.unwrap() < 1.5);
        assert!(m.steady_state_error_rad.unwrap() < 1e-6);
        assert_eq!(m.control_tv_per_s, 0.0);
        assert!(!m.diverged);
    }

    /// y = 1 - e^{-t/T}: no overshoot, rise time T ln 9, 2 % settling at T ln 50.
    #[test]
    fn first_order_step_has_the_textbook_rise_and_settling() {
        let tau = 0.8;
        let dt = 1e-4;
        let time = grid(dt, 20.0);
        let y: Vec<f64> = time.iter().map(|t| 1.0 - (-t / tau).exp()).collect();
        let r = vec![1.0; time.len()];
        let m = axis_metrics(&samples(&time, &y, &r, &r, Some(1.0), Some(Measures::Step)));
        assert_eq!(m.overshoot_percent, Some(0.0));
        assert!(
            (m.rise_time_s.unwrap() - tau * 9f64.ln()).abs() < 2.0 * dt,
            "{m:?}"
        );
        assert!(
            (m.settling_time_s.unwrap() - tau * 50f64.ln()).abs() < 2.0 * dt,
            "{m:?}"
        );
        // IAE of e^{-t/T} from 0 to 20 s: T (1 - e^{-20/T}).
        assert!((m.iae_rad_s - tau * (1.0 - (-20.0 / tau).exp())).abs() < 1e-6);
        // The control sits at the upper limit 1 the whole run.
        assert_eq!(m.at_upper_limit_fraction, Some(1.0));
        assert_eq!(m.at_lower_limit_fraction, Some(0.0));
        assert!(m.disturbance.is_none() && m.tracking.is_none());
    }

    /// A ramp y = t/10 against a constant reference 1: it never settles, never overshoots;
    /// as tracking of r = t/10 + 0.01 t, e = -0.01 t, RMS and max over [10, 50) s are known.
    #[test]
    fn ramp() {
        let dt = 1e-3;
        let time = grid(dt, 50.0);
        let y: Vec<f64> = time.iter().map(|t| 0.5 * t / 50.0).collect();
        let r = vec![1.0; time.len()];
        let m = axis_metrics(&samples(&time, &y, &r, &r, Some(1.0), Some(Measures::Step)));
        assert_eq!(m.settling_time_s, None);
        assert_eq!(m.rise_time_s, None);
        assert_eq!(m.overshoot_percent, Some(0.0));
        let text = json("step", &[("preset", "paper".into())], &[m]);
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            value["axes"]["x"]["settling_time_s"],
            serde_json::Value::Null
        );
        assert_eq!(value["preset"], "paper");
        assert_eq!(value["diverged"], false);

        let r: Vec<f64> = time.iter().map(|t| 0.5 * t / 50.0 + 0.01 * t).collect();
        let u = vec![0.0; time.len()];
        let m = axis_metrics(&samples(
            &time,
            &y,
            &r,
            &u,
            None,
            Some(Measures::Tracking {
                from: 10.0,
                segment: Some(20.0),
            }),
        ));
        let t = m.tracking.unwrap();
        // RMS of 0.01 t over [10, 50): 0.01 sqrt((50^3 - 10^3) / (3 * 40)).
        let rms = 0.01 * ((50f64.powi(3) - 10f64.powi(3)) / 120.0).sqrt();
        assert!((t.rms_error_rad - rms).abs() < 1e-4, "{t:?}");
        // The whole stretch includes the last sample, t = 50 s.
        assert!((t.max_abs_error_rad - 0.5).abs() < 1e-12, "{t:?}");
        assert_eq!(t.segments.len(), 2);
        assert_eq!((t.segments[0].start_s, t.segments[0].end_s), (10.0, 30.0));
        assert!((t.segments[0].max_abs_error_rad - 0.01 * (30.0 - dt)).abs() < 1e-12);
        assert!((t.segments[1].max_abs_error_rad - 0.01 * (50.0 - dt)).abs() < 1e-12);
        assert_eq!(m.overshoot_percent, None);
        assert_eq!(m.steady_state_error_rad, None);
        assert!(!m.diverged);
    }

    /// A settled step hit by a pulse: y = 0.5 + 0.1 (t - 20) e^{1 - (t - 20)} after t = 20, a
    /// peak of 0.1 at 21 s; back within 0.01 (2 % of 0.5) when 0.1 s e^{1-s} = 0.01.
    #[test]
    fn pulse_disturbance() {
        let dt = 1e-3;
        let time = grid(dt, 50.0);
        let deviation = |t: f64| {
            let s = t - 20.0;
            if s > 0.0 {
                0.1 * s * (1.0 - s).exp()
            } else {
                0.0
            }
        };
        let y: Vec<f64> = time.iter().map(|&t| 0.5 + deviation(t)).collect();
        // The step happened long ago: the initial output is 0, the target 0.5.
        let mut y0 = y.clone();
        y0[0] = 0.0;
        let r = vec![0.5; time.len()];
        let u = vec![0.2; time.len()];
        let m = axis_metrics(&samples(
            &time,
            &y0,
            &r,
            &u,
            Some(0.5),
            Some(Measures::Disturbance {
                start: 20.0,
                until: 40.0,
            }),
        ));
        let d = m.disturbance.unwrap();
        assert_eq!(d.before, 0.5);
        assert!((d.max_deviation - 0.1).abs() < 1e-6, "{d:?}");
        assert!((d.band - 0.01).abs() < 1e-15);
        // Solve 0.1 s e^{1 - s} = 0.01 for s > 1 by bisection.
        let (mut lo, mut hi) = (1.0, 10.0);
        for _ in 0..100 {
            let mid: f64 = 0.5 * (lo + hi);
            if 0.1 * mid * (1.0_f64 - mid).exp() > 0.01 {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!(
            (d.recovery_time.unwrap() - lo).abs() < 2.0 * dt,
            "{d:?} vs {lo}"
        );
        assert_eq!(m.overshoot_percent, None);
        assert_eq!(m.at_limit_fraction, Some(0.0));
    }

    /// e^{t/2} - 1 passes the bound 2 pi at t = 2 ln(1 + 2 pi); one NaN is divergence too.
    #[test]
    fn diverging_exponential() {
        let dt = 1e-3;
        let time = grid(dt, 10.0);
        let y: Vec<f64> = time.iter().map(|t| (t / 2.0).exp() - 1.0).collect();
        let r = vec![0.0; time.len()];
        let m = axis_metrics(&samples(&time, &y, &r, &r, None, None));
        assert!(m.diverged, "{m:?}");
        let why = m.divergence.clone().unwrap();
        let crossing = 2.0 * (1.0 + DIVERGENCE_BOUND).ln();
        let reported: f64 = why
            .rsplit("t = ")
            .next()
            .and_then(|s| s.trim_end_matches(" s").parse().ok())
            .unwrap();
        assert!((reported - crossing).abs() < 2.0 * dt, "{why}");
        assert!(divergence(&[m]).unwrap().starts_with("x: |e|"));

        let mut y: Vec<f64> = vec![0.1; time.len()];
        let m = axis_metrics(&samples(&time, &y, &r, &r, None, None));
        assert!(!m.diverged);
        y[5000] = f64::NAN;
        let m = axis_metrics(&samples(&time, &y, &r, &r, None, None));
        assert!(m.diverged);
        assert!(m.divergence.unwrap().contains("not finite from t = 5 s"));
    }

    /// A square-wave run that blows up in its third segment: the first two keep their
    /// numbers, the third and later are non-finite (written as null), none is left out.
    #[test]
    fn a_diverged_segment_is_not_hidden() {
        let time = grid(1e-2, 50.0);
        let y: Vec<f64> = time
            .iter()
            .map(|&t| if t < 30.0 { 0.01 } else { f64::INFINITY })
            .collect();
        let r = vec![0.0; time.len()];
        let m = axis_metrics(&samples(
            &time,
            &y,
            &r,
            &r,
            None,
            Some(Measures::Tracking {
                from: 10.0,
                segment: Some(10.0),
            }),
        ));
        let t = m.tracking.clone().unwrap();
        assert_eq!(t.segments.len(), 4);
        assert!((t.segments[0].rms_error_rad - 0.01).abs() < 1e-15);
        assert!((t.segments[1].max_abs_error_rad - 0.01).abs() < 1e-15);
        assert!(t.segments[2].max_abs_error_rad.is_infinite());
        assert!(t.rms_error_rad.is_infinite());
        assert!(m.diverged);
        let text = json("track-square", &[], &[m]);
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            value["axes"]["x"]["tracking"]["segments"][2]["max_abs_error_rad"],
            serde_json::Value::Null
        );
    }

    #[test]
    fn iae_total_variation_and_limits() {
        let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
        let y = vec![0.0; time.len()];
        let r = vec![2.0; time.len()];
        let u: Vec<f64> = (0..time.len())
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let m = axis_metrics(&samples(&time, &y, &r, &u, None, None));
        assert!((m.iae_rad_s - 2.0).abs() < 1e-12);
        assert!((m.control_tv_per_s - 200.0).abs() < 1e-9);
        assert_eq!(m.overshoot_percent, None);
        assert!((m.steady_state_error_rad.unwrap() - 2.0).abs() < 1e-12);
        // Half of the intervals start at +1, half at -1.
        assert!((m.at_upper_limit_fraction.unwrap() - 0.5).abs() < 1e-12);
        assert!((m.at_limit_fraction.unwrap() - 1.0).abs() < 1e-12);
    }
}
