//! Frequency response: the Bode data of every input-output pair, the margins of a loop transfer
//! function, and the frequency range they are drawn over.
//!
//! Conventions: a loop transfer function `L(s)` is closed with negative feedback, the closed
//! loop `1 / (1 + L)`. A phase crossover is a frequency where `L(jw)` is real and negative
//! (`arg L = -180 deg`, modulo 360); the gain margin there is `1 / |L|` (and `20 log10` of it
//! in dB). A gain crossover is a frequency where `|L(jw)| = 1`; the phase margin there is
//! `180 deg + arg L`, wrapped into `(-180, 180]`. The margins reported are the smallest over
//! the crossovers found (MATLAB's `margin` reports the same pair); every crossover is listed.
//! Crossovers are found on a logarithmic grid and refined by bisection to adjacent
//! floating-point frequencies.

use nalgebra::Complex;
use serde::Serialize;

use crate::LinearError;
use crate::state_space::StateSpace;

/// Grid points per decade for the Bode data and the crossover search.
pub const POINTS_PER_DECADE: usize = 100;

/// A logarithmic grid from `low` to `high` (both included), `POINTS_PER_DECADE` per decade.
pub fn log_grid(low: f64, high: f64) -> Vec<f64> {
    let (l, h) = (low.log10(), high.log10());
    let n = (((h - l) * POINTS_PER_DECADE as f64).ceil() as usize).max(2);
    (0..=n)
        .map(|k| 10f64.powf(l + (h - l) * k as f64 / n as f64))
        .collect()
}

/// The range a Bode plot of `model` is drawn over: two decades below the slowest non-zero pole
/// and two above the fastest, at whole decades (0.01 to 100 rad/s without poles).
pub fn default_range(poles: &[Complex<f64>]) -> (f64, f64) {
    let magnitudes: Vec<f64> = poles
        .iter()
        .map(|p| p.norm())
        .filter(|m| *m > 1e-9 && m.is_finite())
        .collect();
    let low = magnitudes.iter().copied().fold(f64::INFINITY, f64::min);
    let high = magnitudes.iter().copied().fold(0.0, f64::max);
    if magnitudes.is_empty() {
        return (1e-2, 1e2);
    }
    let low = 10f64.powf((low.log10() - 2.0).floor());
    let high = 10f64.powf((high.log10() + 2.0).ceil());
    (low, high)
}

/// Magnitude and phase of one input-output pair over the grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodeCurve {
    pub input: String,
    pub output: String,
    pub magnitude_db: Vec<f64>,
    /// Unwrapped from the lowest frequency on (continuous along the grid).
    pub phase_deg: Vec<f64>,
}

/// The Bode data of a model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bode {
    /// rad/s.
    pub frequencies: Vec<f64>,
    pub curves: Vec<BodeCurve>,
}

/// `value` (deg) shifted by whole turns to lie within 180 deg of `previous`.
fn unwrap_near(value: f64, previous: f64) -> f64 {
    value - 360.0 * ((value - previous) / 360.0).round()
}

/// The phase (deg) of `values`, unwrapped along the sequence.
pub fn unwrapped_phase_deg(values: &[Complex<f64>]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(values.len());
    for v in values {
        let phase = v.arg().to_degrees();
        let phase = match out.last() {
            Some(&previous) => unwrap_near(phase, previous),
            None => phase,
        };
        out.push(phase);
    }
    out
}

/// The Bode data of every input-output pair of `model` over `frequencies`.
pub fn bode(model: &StateSpace, frequencies: &[f64]) -> Result<Bode, LinearError> {
    let responses = frequencies
        .iter()
        .map(|&w| model.frequency_response(w))
        .collect::<Result<Vec<_>, _>>()?;
    let mut curves = Vec::new();
    for (j, input) in model.inputs.iter().enumerate() {
        for (i, output) in model.outputs.iter().enumerate() {
            let values: Vec<Complex<f64>> = responses.iter().map(|g| g[(i, j)]).collect();
            curves.push(BodeCurve {
                input: input.clone(),
                output: output.clone(),
                magnitude_db: values.iter().map(|v| 20.0 * v.norm().log10()).collect(),
                phase_deg: unwrapped_phase_deg(&values),
            });
        }
    }
    Ok(Bode {
        frequencies: frequencies.to_vec(),
        curves,
    })
}

/// A crossover of a loop transfer function.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Crossover {
    /// rad/s.
    pub frequency: f64,
    /// The gain margin (a factor) at a phase crossover, the phase margin (deg) at a gain
    /// crossover.
    pub margin: f64,
}

/// The stability margins of a loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// The smallest gain margin (factor) over the phase crossovers; `None`: no phase crossover
    /// in the range (an infinite gain margin).
    pub gain_margin: Option<f64>,
    pub gain_margin_db: Option<f64>,
    /// Where the gain margin is (rad/s).
    pub phase_crossover: Option<f64>,
    /// The smallest phase margin (deg) over the gain crossovers; `None`: `|L|` never crosses 1
    /// in the range.
    pub phase_margin_deg: Option<f64>,
    /// Where the phase margin is (rad/s).
    pub gain_crossover: Option<f64>,
    pub phase_crossovers: Vec<Crossover>,
    pub gain_crossovers: Vec<Crossover>,
}

/// Bisection of `f` (a continuous function with `f(low)` and `f(high)` of opposite signs)
/// down to adjacent floating-point numbers; returns the end where `|f|` is smaller.
pub fn bisect(
    f: &mut dyn FnMut(f64) -> Result<f64, LinearError>,
    mut low: f64,
    mut high: f64,
) -> Result<f64, LinearError> {
    let mut f_low = f(low)?;
    let mut f_high = f(high)?;
    for _ in 0..2200 {
        let middle = 0.5 * (low + high);
        if middle <= low || middle >= high {
            break;
        }
        let f_middle = f(middle)?;
        if f_middle == 0.0 {
            return Ok(middle);
        }
        if (f_middle < 0.0) == (f_low < 0.0) {
            low = middle;
            f_low = f_middle;
        } else {
            high = middle;
            f_high = f_middle;
        }
    }
    Ok(if f_low.abs() <= f_high.abs() {
        low
    } else {
        high
    })
}

/// The phase crossovers of `l` on `grid`: frequencies where `L(jw)` is real and negative,
/// each refined by bisection on `Im L`. Returns the frequencies, lowest first.
pub fn phase_crossovers(
    l: &mut dyn FnMut(f64) -> Result<Complex<f64>, LinearError>,
    grid: &[f64],
) -> Result<Vec<f64>, LinearError> {
    let values = grid.iter().map(|&w| l(w)).collect::<Result<Vec<_>, _>>()?;
    let mut found = Vec::new();
    for k in 1..grid.len() {
        let (a, b) = (values[k - 1], values[k]);
        // Im L changes sign (zero counts as positive, so an exact zero on the grid is met once)
        // near the negative real axis, not the positive one.
        if (a.im < 0.0) != (b.im < 0.0) && (a.re < 0.0 || b.re < 0.0) {
            let w = bisect(&mut |w| Ok(l(w)?.im), grid[k - 1], grid[k])?;
            if l(w)?.re < 0.0 {
                found.push(w);
            }
        }
    }
    Ok(found)
}

/// The margins of the loop transfer function `l` over `grid`.
pub fn margins(
    l: &mut dyn FnMut(f64) -> Result<Complex<f64>, LinearError>,
    grid: &[f64],
) -> Result<Margins, LinearError> {
    let mut phase_crossovers_found = Vec::new();
    for w in phase_crossovers(l, grid)? {
        phase_crossovers_found.push(Crossover {
            frequency: w,
            margin: 1.0 / l(w)?.norm(),
        });
    }
    let magnitudes = grid
        .iter()
        .map(|&w| Ok(l(w)?.norm().ln()))
        .collect::<Result<Vec<f64>, LinearError>>()?;
    let mut gain_crossovers = Vec::new();
    for k in 1..grid.len() {
        if (magnitudes[k - 1] < 0.0) != (magnitudes[k] < 0.0) {
            let w = bisect(&mut |w| Ok(l(w)?.norm().ln()), grid[k - 1], grid[k])?;
            let phase = l(w)?.arg().to_degrees();
            let mut margin = 180.0 + phase;
            if margin > 180.0 {
                margin -= 360.0;
            }
            gain_crossovers.push(Crossover {
                frequency: w,
                margin,
            });
        }
    }
    let smallest = |list: &[Crossover]| {
        list.iter()
            .min_by(|a, b| a.margin.total_cmp(&b.margin))
            .copied()
    };
    let gm = smallest(&phase_crossovers_found);
    let pm = smallest(&gain_crossovers);
    Ok(Margins {
        gain_margin: gm.map(|c| c.margin),
        gain_margin_db: gm.map(|c| 20.0 * c.margin.log10()),
        phase_crossover: gm.map(|c| c.frequency),
        phase_margin_deg: pm.map(|c| c.margin),
        gain_crossover: pm.map(|c| c.frequency),
        phase_crossovers: phase_crossovers_found,
        gain_crossovers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `L(s) = k / (s (s + 1)^2)`: phase crossover at w = 1 (arg = -90 - 2 x 45), |L(j1)| = k/2,
    /// so the gain margin is 2/k.
    fn loop_k(k: f64) -> impl FnMut(f64) -> Result<Complex<f64>, LinearError> {
        move |w| {
            let s = Complex::new(0.0, w);
            Ok(Complex::new(k, 0.0) / (s * (s + 1.0) * (s + 1.0)))
        }
    }

    #[test]
    fn margins_of_a_type_one_third_order_loop_are_the_analytic_ones() {
        let grid = log_grid(1e-2, 1e2);
        let m = margins(&mut loop_k(0.5), &grid).unwrap();
        assert!((m.phase_crossover.unwrap() - 1.0).abs() < 1e-14);
        assert!((m.gain_margin.unwrap() - 4.0).abs() < 1e-13);
        assert!((m.gain_margin_db.unwrap() - 20.0 * 4f64.log10()).abs() < 1e-12);
        // Gain crossover: 0.5 = w (1 + w^2); phase margin 90 - 2 atan(w).
        let wc = m.gain_crossover.unwrap();
        assert!((wc * (1.0 + wc * wc) - 0.5).abs() < 1e-14);
        let pm = 90.0 - 2.0 * wc.atan().to_degrees();
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-10);
        assert_eq!(m.phase_crossovers.len(), 1);
        // Past the ultimate gain (k = 2) the margins turn negative.
        let m = margins(&mut loop_k(4.0), &grid).unwrap();
        assert!(m.gain_margin_db.unwrap() < 0.0 && m.phase_margin_deg.unwrap() < 0.0);
    }

    #[test]
    fn a_first_order_loop_has_no_phase_crossover() {
        let grid = log_grid(1e-2, 1e2);
        let mut l = |w: f64| Ok(Complex::new(10.0, 0.0) / (Complex::new(0.0, w) + 1.0));
        let m = margins(&mut l, &grid).unwrap();
        assert_eq!(m.gain_margin, None);
        let pm = m.phase_margin_deg.unwrap();
        let wc = m.gain_crossover.unwrap();
        assert!((wc - 99f64.sqrt()).abs() < 1e-12);
        assert!((pm - (180.0 - wc.atan().to_degrees())).abs() < 1e-10);
    }

    #[test]
    fn the_phase_unwraps_continuously() {
        let values: Vec<Complex<f64>> = (0..8)
            .map(|k| Complex::from_polar(1.0, -(k as f64) * 1.0))
            .collect();
        let phase = unwrapped_phase_deg(&values);
        for (k, p) in phase.iter().enumerate() {
            assert!((p + (k as f64).to_degrees()).abs() < 1e-9, "{k}: {p}");
        }
    }

    #[test]
    fn the_default_range_spans_the_poles_at_whole_decades() {
        let poles = [
            Complex::new(-0.5, 0.0),
            Complex::new(-3.0, 4.0),
            Complex::new(0.0, 0.0),
        ];
        assert_eq!(default_range(&poles), (1e-3, 1e3));
        assert_eq!(default_range(&[]), (1e-2, 1e2));
        let grid = log_grid(1e-1, 1e1);
        assert_eq!(grid.len(), 2 * POINTS_PER_DECADE + 1);
        assert!((grid[0] - 0.1).abs() < 1e-15 && (grid[grid.len() - 1] - 10.0).abs() < 1e-12);
    }
}
