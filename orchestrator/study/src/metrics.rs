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

use std::cmp::Ordering;
use std::collections::VecDeque;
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

/// What `Iterator::sum` starts an `f64` sum from. The sums below add the same terms in the same
/// order from the same start as the sums over whole columns did, so the online metrics have
/// the same bits.
fn sum_start() -> f64 {
    std::iter::empty::<f64>().sum()
}

/// RMS and max |e| of the errors pushed so far. A NaN error makes the max NaN (until a later
/// finite error: the max then restarts from it), an infinite one makes both infinite: a
/// diverged stretch is not hidden.
#[derive(Clone, Copy, Debug)]
struct RmsMax {
    sum: f64,
    max: f64,
    n: usize,
}

impl RmsMax {
    const EMPTY: Self = Self {
        sum: 0.0,
        max: 0.0,
        n: 0,
    };

    #[inline]
    fn push(&mut self, e: f64) {
        self.sum += e * e;
        self.max = if e.is_nan() {
            f64::NAN
        } else {
            self.max.max(e.abs())
        };
        self.n += 1;
    }

    /// `None` without errors.
    fn value(&self) -> Option<(f64, f64)> {
        (self.n > 0).then(|| ((self.sum / self.n as f64).sqrt(), self.max))
    }
}

/// Overshoot, rise and settling of the output towards `target`, from the first sample on.
#[derive(Clone, Debug)]
struct StepAccumulator {
    target: f64,
    /// The first output, and the step from it to the target.
    initial: f64,
    step: f64,
    band: f64,
    /// max of the progress `(y - initial) / step`.
    peak: f64,
    /// The first times the progress reaches 10 % and 90 %.
    at_10: Option<f64>,
    at_90: Option<f64>,
    /// The time of the sample after the last one outside the band (the first sample if none
    /// was outside); `None` while the latest sample is outside.
    settling: Option<f64>,
    outside: bool,
}

impl StepAccumulator {
    fn new(target: f64, t: f64, y: f64) -> Self {
        let step = target - y;
        Self {
            target,
            initial: y,
            step,
            band: SETTLING_BAND * step.abs(),
            peak: f64::NEG_INFINITY,
            at_10: None,
            at_90: None,
            settling: Some(t),
            outside: false,
        }
    }

    #[inline]
    fn push(&mut self, t: f64, y: f64) {
        let progress = (y - self.initial) / self.step;
        self.peak = f64::max(self.peak, progress);
        if self.at_10.is_none() && progress >= 0.1 {
            self.at_10 = Some(t);
        }
        if self.at_90.is_none() && progress >= 0.9 {
            self.at_90 = Some(t);
        }
        if (y - self.target).abs() > self.band {
            self.settling = None;
            self.outside = true;
        } else if self.outside {
            self.settling = Some(t);
            self.outside = false;
        }
    }

    /// `(overshoot %, rise, settling)`; `None` for a step of zero.
    fn finish(&self) -> Option<(f64, Option<f64>, Option<f64>)> {
        if self.target == self.initial {
            return None;
        }
        let rise = match (self.at_10, self.at_90) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        };
        Some((100.0 * (self.peak - 1.0).max(0.0), rise, self.settling))
    }
}

/// The disturbance metrics in `start..=until`, from the output just before `start`.
#[derive(Clone, Debug)]
struct DisturbanceAccumulator {
    start: f64,
    until: f64,
    band: f64,
    /// The output of the latest sample before `start`.
    before: Option<f64>,
    /// The time of the first sample in the window.
    first: Option<f64>,
    /// A sample after `until` was seen: the window is closed.
    closed: bool,
    max_deviation: f64,
    /// After 20 s: the time of the sample after the last one outside the band.
    recovery: Option<f64>,
    was_outside: bool,
    outside: bool,
}

impl DisturbanceAccumulator {
    fn new(start: f64, until: f64, band: f64) -> Self {
        Self {
            start,
            until,
            band,
            before: None,
            first: None,
            closed: false,
            max_deviation: 0.0,
            recovery: None,
            was_outside: false,
            outside: false,
        }
    }

    #[inline]
    fn push(&mut self, t: f64, y: f64) {
        if t < self.start {
            self.before = Some(y);
            return;
        }
        let Some(before) = self.before else {
            return;
        };
        if self.closed {
            return;
        }
        // Past `until` (or not comparable): the window is over.
        if !matches!(
            t.partial_cmp(&self.until),
            Some(Ordering::Less | Ordering::Equal)
        ) {
            self.closed = true;
            return;
        }
        if self.first.is_none() {
            self.first = Some(t);
        }
        let deviation = (y - before).abs();
        self.max_deviation = f64::max(self.max_deviation, deviation);
        if deviation > self.band {
            self.recovery = None;
            self.was_outside = true;
            self.outside = true;
        } else if self.outside {
            self.recovery = Some(t - self.start);
            self.outside = false;
        }
    }

    fn finish(&self) -> Option<DisturbanceMetrics> {
        let (before, first) = (self.before?, self.first?);
        Some(DisturbanceMetrics {
            before,
            max_deviation: self.max_deviation,
            recovery_time: if self.was_outside {
                self.recovery
            } else {
                Some(0.0)
            },
            band: self.band,
            window_s: [first.min(self.start), self.until],
        })
    }
}

/// RMS and max |e| from `from` on, and per segment `[lo, lo + length)` after it.
#[derive(Clone, Debug)]
struct TrackingAccumulator {
    from: f64,
    /// The segment length (positive), if the scenario has segments.
    length: Option<f64>,
    overall: RmsMax,
    /// The current segment's start, `from + length + ... + length` (added one at a time), and
    /// its errors.
    segment_start: f64,
    segment: RmsMax,
    /// Finished segments with errors: `(start, errors)`.
    segments: Vec<(f64, RmsMax)>,
    /// The latest sample `(t, e)`: it joins its segment only once a later one shows it is not
    /// the last (the last segment ends at the last sample, exclusive).
    pending: Option<(f64, f64)>,
}

impl TrackingAccumulator {
    fn new(from: f64, segment: Option<f64>) -> Self {
        Self {
            from,
            length: segment.filter(|l| *l > 0.0),
            overall: RmsMax::EMPTY,
            segment_start: from,
            segment: RmsMax::EMPTY,
            segments: Vec::new(),
            pending: None,
        }
    }

    #[inline]
    fn push(&mut self, t: f64, e: f64) {
        if (self.from..f64::INFINITY).contains(&t) {
            self.overall.push(e);
        }
        if let Some(length) = self.length {
            if let Some((t, e)) = self.pending.take() {
                self.push_segment(t, e, length);
            }
            self.pending = Some((t, e));
        }
    }

    fn push_segment(&mut self, t: f64, e: f64, length: f64) {
        if !(self.from..f64::INFINITY).contains(&t) {
            return;
        }
        while t.partial_cmp(&(self.segment_start + length)) != Some(Ordering::Less) {
            if self.segment.n > 0 {
                self.segments.push((self.segment_start, self.segment));
            }
            self.segment = RmsMax::EMPTY;
            let next = self.segment_start + length;
            if next == self.segment_start {
                // A length below the time's resolution: no later segment starts.
                break;
            }
            self.segment_start = next;
        }
        self.segment.push(e);
    }

    /// `end`: the time of the last sample (`None` without samples).
    fn finish(mut self, end: Option<f64>) -> TrackingMetrics {
        let (rms, max) = self.overall.value().unwrap_or((f64::NAN, f64::NAN));
        let end = end.unwrap_or(self.from);
        let mut segments = Vec::new();
        if let Some(length) = self.length {
            if self.segment.n > 0 {
                self.segments.push((self.segment_start, self.segment));
            }
            for (start, errors) in &self.segments {
                if let Some((rms, max)) = errors.value() {
                    segments.push(TrackingSegment {
                        start_s: *start,
                        end_s: (*start + length).min(end),
                        rms_error_rad: rms,
                        max_abs_error_rad: max,
                    });
                }
            }
        }
        TrackingMetrics {
            from_s: self.from,
            rms_error_rad: rms,
            max_abs_error_rad: max,
            segments,
        }
    }
}

/// What one axis is: its name, the step it is asked to make, its control limits and what the
/// scenario measures (the fields of [`AxisSamples`] besides the samples).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisSpec {
    pub axis: String,
    /// Target of a single step from the initial output, if the scenario is one.
    pub step_target: Option<f64>,
    /// The control's limits, if known.
    pub limits: Option<(f64, f64)>,
    /// What the scenario measures (`None`: the metrics of every run only).
    pub measures: Option<Measures>,
}

/// The metrics of one axis computed online: [`AxisAccumulator::push`] one sample per
/// communication point as the run goes, then [`AxisAccumulator::finish`]. Memory does not grow
/// with the run (the steady-state window keeps its last 5 s of |e|; a square wave's tracking
/// keeps one entry per segment). The result has the same bits as [`axis_metrics`] over the whole
/// columns: each metric is the same floating-point operations in the same order (which is how
/// `axis_metrics` computes it: it pushes every sample). Times must increase.
#[derive(Clone, Debug)]
pub struct AxisAccumulator {
    spec: AxisSpec,
    /// `1e-9` of the limits' span (at least 1e-9): a control within it sits at the limit.
    limit_tolerance: f64,
    samples: usize,
    first_time: f64,
    /// The latest sample: time, |e| and the control.
    last: (f64, f64, f64),
    iae: f64,
    variation: f64,
    at_lower: f64,
    at_upper: f64,
    max_abs_error: f64,
    /// The first times the output, the reference and the control were not finite.
    non_finite: [Option<f64>; 3],
    /// The first `(|e|, t)` beyond [`DIVERGENCE_BOUND`].
    beyond: Option<(f64, f64)>,
    /// `(t, |e|)` of the samples within [`STEADY_STATE_WINDOW`] of the latest one, oldest first
    /// (when the metric applies).
    window: Option<VecDeque<(f64, f64)>>,
    step: Option<StepAccumulator>,
    disturbance: Option<DisturbanceAccumulator>,
    tracking: Option<TrackingAccumulator>,
}

impl AxisAccumulator {
    /// An accumulator without samples. `step_size`, if known, sizes the steady-state window
    /// once (else it grows as the first seconds go by).
    pub fn new(spec: AxisSpec, step_size: Option<f64>) -> Self {
        let limit_tolerance = spec
            .limits
            .map_or(0.0, |(lower, upper)| 1e-9 * (upper - lower).abs().max(1.0));
        let is_step = matches!(spec.measures, Some(Measures::Step));
        let window = (is_step || spec.measures.is_none()).then(|| {
            let samples = step_size
                .filter(|h| *h > 0.0)
                .map_or(0.0, |h| (STEADY_STATE_WINDOW / h).ceil() + 2.0);
            // A hint only: never more than a million entries up front.
            VecDeque::with_capacity(samples.min(1e6) as usize)
        });
        let tracking = match spec.measures {
            Some(Measures::Tracking { from, segment }) => {
                Some(TrackingAccumulator::new(from, segment))
            }
            _ => None,
        };
        Self {
            spec,
            limit_tolerance,
            samples: 0,
            first_time: 0.0,
            last: (0.0, 0.0, 0.0),
            iae: sum_start(),
            variation: sum_start(),
            at_lower: 0.0,
            at_upper: 0.0,
            max_abs_error: 0.0,
            non_finite: [None; 3],
            beyond: None,
            window,
            step: None,
            disturbance: None,
            tracking,
        }
    }

    /// The sample of time `t`: output `y`, reference `r`, control `u`.
    #[inline]
    pub fn push(&mut self, t: f64, y: f64, r: f64, u: f64) {
        let e = y - r;
        let abs_e = e.abs();
        if self.samples == 0 {
            self.first_time = t;
            let band = self
                .spec
                .step_target
                .map(|target| SETTLING_BAND * (target - y).abs());
            if let (Some(target), Some(Measures::Step)) =
                (self.spec.step_target, self.spec.measures)
            {
                self.step = Some(StepAccumulator::new(target, t, y));
            }
            if let (Some(Measures::Disturbance { start, until }), Some(band)) =
                (self.spec.measures, band)
            {
                self.disturbance = Some(DisturbanceAccumulator::new(start, until, band));
            }
        } else {
            let (t0, abs_e0, u0) = self.last;
            let dt = t - t0;
            self.iae += 0.5 * dt * (abs_e0 + abs_e);
            self.variation += (u - u0).abs();
            // Zero-order hold: u_k acts over [t_k, t_{k+1}].
            if let Some((lower, upper)) = self.spec.limits {
                if u0 <= lower + self.limit_tolerance {
                    self.at_lower += dt;
                } else if u0 >= upper - self.limit_tolerance {
                    self.at_upper += dt;
                }
            }
        }
        self.samples += 1;
        self.last = (t, abs_e, u);
        self.max_abs_error = f64::max(self.max_abs_error, abs_e);
        if !(y.is_finite() && r.is_finite() && u.is_finite()) {
            self.note_non_finite(t, [y, r, u]);
        }
        if abs_e > DIVERGENCE_BOUND && self.beyond.is_none() {
            self.beyond = Some((abs_e, t));
        }
        if let Some(window) = &mut self.window {
            while window
                .front()
                .is_some_and(|&(s, _)| s < t - STEADY_STATE_WINDOW)
            {
                window.pop_front();
            }
            window.push_back((t, abs_e));
        }
        if let Some(step) = &mut self.step {
            step.push(t, y);
        }
        if let Some(disturbance) = &mut self.disturbance {
            disturbance.push(t, y);
        }
        if let Some(tracking) = &mut self.tracking {
            tracking.push(t, e);
        }
    }

    #[cold]
    fn note_non_finite(&mut self, t: f64, values: [f64; 3]) {
        for (first, value) in self.non_finite.iter_mut().zip(values) {
            if first.is_none() && !value.is_finite() {
                *first = Some(t);
            }
        }
    }

    /// The metrics of the samples pushed.
    pub fn finish(self) -> AxisMetrics {
        let has_samples = self.samples > 0;
        let (end, start) = if has_samples {
            (self.last.0, self.first_time)
        } else {
            (0.0, 0.0)
        };
        let duration = end - start;
        let per_duration = |x: f64| if duration > 0.0 { x / duration } else { 0.0 };
        let steady_state_error = self.window.as_ref().map(|window| {
            let (mut sum, mut count) = (sum_start(), 0usize);
            for &(_, abs_e) in window
                .iter()
                .filter(|(t, _)| *t >= end - STEADY_STATE_WINDOW)
            {
                sum += abs_e;
                count += 1;
            }
            if count == 0 {
                f64::NAN
            } else {
                sum / count as f64
            }
        });
        let limit_fractions = self
            .spec
            .limits
            .map(|_| (per_duration(self.at_lower), per_duration(self.at_upper)));
        let non_finite = ["output", "reference", "control"]
            .iter()
            .zip(self.non_finite)
            .find_map(|(what, first)| {
                first.map(|t| format!("the {what} is not finite from t = {t} s"))
            });
        let divergence = non_finite.or_else(|| {
            self.beyond.map(|(abs_e, t)| {
                format!("|e| = {abs_e:.3} rad > {DIVERGENCE_BOUND:.3} rad at t = {t} s")
            })
        });
        let step = self.step.as_ref().and_then(StepAccumulator::finish);
        AxisMetrics {
            axis: self.spec.axis,
            overshoot_percent: step.map(|(o, _, _)| o),
            rise_time_s: step.and_then(|(_, r, _)| r),
            settling_time_s: step.and_then(|(_, _, t)| t),
            steady_state_error_rad: steady_state_error,
            iae_rad_s: self.iae,
            control_tv_per_s: per_duration(self.variation),
            at_lower_limit_fraction: limit_fractions.map(|(l, _)| l),
            at_upper_limit_fraction: limit_fractions.map(|(_, u)| u),
            at_limit_fraction: limit_fractions.map(|(l, u)| l + u),
            max_abs_error_rad: self.max_abs_error,
            diverged: divergence.is_some(),
            divergence,
            disturbance: self
                .disturbance
                .as_ref()
                .and_then(DisturbanceAccumulator::finish),
            tracking: self
                .tracking
                .map(|tracking| tracking.finish(has_samples.then_some(end))),
        }
    }
}

/// Computes the metrics of one axis over whole columns: an [`AxisAccumulator`] fed every
/// sample (the columns are cut to the shortest).
pub fn axis_metrics(s: &AxisSamples<'_>) -> AxisMetrics {
    let mut accumulator = AxisAccumulator::new(
        AxisSpec {
            axis: s.axis.to_string(),
            step_target: s.step_target,
            limits: s.limits,
            measures: s.measures,
        },
        None,
    );
    for (((&t, &y), &r), &u) in s.time.iter().zip(s.output).zip(s.reference).zip(s.control) {
        accumulator.push(t, y, r, u);
    }
    accumulator.finish()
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
