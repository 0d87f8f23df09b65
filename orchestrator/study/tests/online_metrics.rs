//! The online metrics (`AxisAccumulator`, which `axis_metrics` feeds sample by sample) against
//! the offline implementation they replaced (issue 16), kept here verbatim as the reference:
//! every metric must have the same bits on the same samples (the sweep tables, scenario CSVs and
//! metrics JSON files are compared byte for byte with those of before, so the same floating-point
//! operations in the same order), over synthetic runs of every scenario kind, with and without
//! limits, step targets, non-finite values, runs shorter than the steady-state window, empty and
//! one-sample runs.

use ce150_study::metrics::{
    AxisAccumulator, AxisMetrics, AxisSamples, AxisSpec, DIVERGENCE_BOUND, DisturbanceMetrics,
    SETTLING_BAND, STEADY_STATE_WINDOW, TrackingMetrics, TrackingSegment, axis_metrics,
};
use ce150_study::scenarios::Measures;

// ---- The offline implementation before issue 16, verbatim. ----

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
fn reference_axis_metrics(s: &AxisSamples<'_>) -> AxisMetrics {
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

// ---- The comparison. ----

/// Every number of `m` as bits (and every text), in a fixed order.
fn fingerprint(m: &AxisMetrics) -> Vec<String> {
    let bits = |v: f64| format!("{:016x}", v.to_bits());
    let option = |v: Option<f64>| v.map_or("none".to_string(), bits);
    let mut out = vec![
        m.axis.clone(),
        option(m.overshoot_percent),
        option(m.rise_time_s),
        option(m.settling_time_s),
        option(m.steady_state_error_rad),
        bits(m.iae_rad_s),
        bits(m.control_tv_per_s),
        option(m.at_lower_limit_fraction),
        option(m.at_upper_limit_fraction),
        option(m.at_limit_fraction),
        bits(m.max_abs_error_rad),
        m.diverged.to_string(),
        format!("{:?}", m.divergence),
    ];
    match &m.disturbance {
        Some(d) => out.extend([
            bits(d.before),
            bits(d.max_deviation),
            option(d.recovery_time),
            bits(d.band),
            bits(d.window_s[0]),
            bits(d.window_s[1]),
        ]),
        None => out.push("no disturbance".into()),
    }
    match &m.tracking {
        Some(t) => {
            out.extend([
                bits(t.from_s),
                bits(t.rms_error_rad),
                bits(t.max_abs_error_rad),
            ]);
            for s in &t.segments {
                out.extend([
                    bits(s.start_s),
                    bits(s.end_s),
                    bits(s.rms_error_rad),
                    bits(s.max_abs_error_rad),
                ]);
            }
        }
        None => out.push("no tracking".into()),
    }
    out
}

/// A small deterministic generator (xorshift64*), so that the runs need no dependency.
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A synthetic run: a damped response towards `target` with a pulse at 20 s, noise, a square
/// control that hits its limits, on `t_k = start + k h`.
struct Run {
    time: Vec<f64>,
    output: Vec<f64>,
    reference: Vec<f64>,
    control: Vec<f64>,
}

fn synthetic(seed: u64, start: f64, h: f64, steps: usize, y0: f64, target: f64) -> Run {
    let mut noise = Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let (zeta, wn) = (0.2 + 0.6 * noise.next(), 0.5 + 2.0 * noise.next());
    let mut run = Run {
        time: Vec::new(),
        output: Vec::new(),
        reference: Vec::new(),
        control: Vec::new(),
    };
    for k in 0..=steps {
        let t = start + k as f64 * h;
        let s = t - start;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let response = 1.0
            - (-zeta * wn * s).exp()
                * ((wd * s).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * s).sin());
        let pulse = if t > 20.0 {
            0.05 * (t - 20.0) * (1.0 - (t - 20.0)).exp()
        } else {
            0.0
        };
        run.time.push(t);
        run.output
            .push(y0 + (target - y0) * response + pulse + 1e-4 * (noise.next() - 0.5));
        let square = if (t / 10.0).floor() as i64 % 2 == 0 {
            target
        } else {
            -target
        };
        run.reference.push(if seed.is_multiple_of(3) {
            square
        } else {
            target
        });
        let u = 1.5 * (noise.next() - 0.5) + 0.3 * (t * 0.7).sin();
        run.control.push(u.clamp(-0.5, 0.5));
    }
    run
}

fn compare(run: &Run, spec: &AxisSpec, what: &str) {
    let samples = AxisSamples {
        axis: &spec.axis,
        time: &run.time,
        output: &run.output,
        reference: &run.reference,
        control: &run.control,
        step_target: spec.step_target,
        limits: spec.limits,
        measures: spec.measures,
    };
    let reference = reference_axis_metrics(&samples);
    let offline = axis_metrics(&samples);
    assert_eq!(fingerprint(&offline), fingerprint(&reference), "{what}");
    // Online with a sized window, as a run feeds it.
    let h = run.time.get(1).zip(run.time.first()).map(|(b, a)| b - a);
    let mut online = AxisAccumulator::new(spec.clone(), h);
    for k in 0..run.time.len() {
        online.push(run.time[k], run.output[k], run.reference[k], run.control[k]);
    }
    assert_eq!(
        fingerprint(&online.finish()),
        fingerprint(&reference),
        "{what} (online)"
    );
}

fn all_measures() -> Vec<Option<Measures>> {
    vec![
        None,
        Some(Measures::Step),
        Some(Measures::Disturbance {
            start: 20.0,
            until: 40.0,
        }),
        Some(Measures::Tracking {
            from: 10.0,
            segment: None,
        }),
        Some(Measures::Tracking {
            from: 10.0,
            segment: Some(10.0),
        }),
        Some(Measures::Tracking {
            from: 3.3,
            segment: Some(7.0),
        }),
    ]
}

#[test]
fn online_metrics_equal_the_offline_ones_bit_for_bit() {
    let grids: [(f64, f64, usize); 6] = [
        (0.0, 1e-3, 50_000),
        (0.0, 0.01, 5_000),
        (0.0, 0.002, 1_000),
        (0.25, 0.003, 11_000),
        (0.0, 0.1, 30),
        (0.0, 1e-3, 4_999),
    ];
    let mut cases = 0;
    for (g, &(start, h, steps)) in grids.iter().enumerate() {
        for seed in 0..3u64 {
            let run = synthetic(
                seed + 10 * g as u64,
                start,
                h,
                steps,
                0.02 * seed as f64,
                0.5,
            );
            for measures in all_measures() {
                for step_target in [None, Some(0.5), Some(0.02 * seed as f64)] {
                    for limits in [None, Some((-0.5, 0.5)), Some((-0.4455, 1.0))] {
                        let spec = AxisSpec {
                            axis: "psi".into(),
                            step_target,
                            limits,
                            measures,
                        };
                        compare(&run, &spec, &format!("grid {g} seed {seed} {spec:?}"));
                        cases += 1;
                    }
                }
            }
        }
    }
    assert_eq!(cases, 6 * 3 * 6 * 3 * 3);
}

#[test]
fn online_metrics_equal_the_offline_ones_with_non_finite_values() {
    for (case, (index, value)) in [
        (100usize, f64::NAN),
        (25_000, f64::INFINITY),
        (49_999, f64::NEG_INFINITY),
        (0, f64::NAN),
        (50_000, f64::NAN),
    ]
    .into_iter()
    .enumerate()
    {
        for column in 0..3 {
            let mut run = synthetic(7 + case as u64, 0.0, 1e-3, 50_000, 0.0, 0.5);
            match column {
                0 => run.output[index] = value,
                1 => run.reference[index] = value,
                _ => run.control[index] = value,
            }
            // A stretch beyond the divergence bound too.
            if case == 1 {
                for y in &mut run.output[30_000..30_010] {
                    *y = 2.0 * DIVERGENCE_BOUND;
                }
            }
            for measures in all_measures() {
                let spec = AxisSpec {
                    axis: "phi".into(),
                    step_target: Some(0.5),
                    limits: Some((-0.5, 0.5)),
                    measures,
                };
                compare(
                    &run,
                    &spec,
                    &format!("case {case} column {column} {measures:?}"),
                );
            }
        }
    }
}

#[test]
fn online_metrics_equal_the_offline_ones_on_tiny_runs() {
    for steps in [0usize, 1, 2, 3] {
        let mut run = synthetic(3, 19.99, 0.01, steps, 0.0, 0.5);
        for measures in all_measures() {
            let spec = AxisSpec {
                axis: "psi".into(),
                step_target: Some(0.5),
                limits: Some((-1.0, 1.0)),
                measures,
            };
            compare(&run, &spec, &format!("{steps} steps {measures:?}"));
        }
        run.time.clear();
        run.output.clear();
        run.reference.clear();
        run.control.clear();
        for measures in all_measures() {
            let spec = AxisSpec {
                axis: "psi".into(),
                step_target: Some(0.5),
                limits: Some((-1.0, 1.0)),
                measures,
            };
            compare(&run, &spec, &format!("empty {measures:?}"));
        }
    }
}
