//! Ziegler-Nichols' ultimate-gain method on a linear channel: the ultimate point (the lowest
//! frequency `w_u` where the phase, unwrapped continuously from low frequency, reaches
//! `-180 deg`; `Ku = 1 / |G(j w_u)|`, `Tu = 2 pi / w_u`) and the classic PID rule `Kp = 0.6 Ku`,
//! `Ti = Tu / 2`, `Td = Tu / 8`.
//!
//! The rule presumes a direct-acting channel whose phase starts above `-180 deg` (a positive
//! static gain, at most one integrator): a channel whose low-frequency phase is outside
//! `(-170, 10] deg` (a negative gain, or two integrators) is refused, as is one whose phase
//! never reaches `-180 deg` in the range (every proportional gain is stable: no ultimate point).

use std::f64::consts::PI;

use nalgebra::Complex;
use serde::Serialize;

use crate::LinearError;
use crate::frequency::{bisect, log_grid, unwrapped_phase_deg};

/// The ultimate point of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UltimatePoint {
    /// `w_u` (rad/s).
    pub frequency: f64,
    /// `Ku` (input units per output unit).
    pub gain: f64,
    /// `Tu` (s).
    pub period: f64,
}

/// The classic Ziegler-Nichols PID gains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PidGains {
    pub kp: f64,
    pub ti: f64,
    pub td: f64,
}

impl PidGains {
    /// `Kp = 0.6 Ku`, `Ti = Tu / 2`, `Td = Tu / 8`.
    pub fn classic(ultimate: &UltimatePoint) -> Self {
        Self {
            kp: 0.6 * ultimate.gain,
            ti: ultimate.period / 2.0,
            td: ultimate.period / 8.0,
        }
    }
}

/// The ultimate point of the channel `g` searched over `[low, high]` rad/s.
pub fn ultimate_point(
    g: &mut dyn FnMut(f64) -> Result<Complex<f64>, LinearError>,
    low: f64,
    high: f64,
) -> Result<UltimatePoint, LinearError> {
    let grid = log_grid(low, high);
    let values = grid.iter().map(|&w| g(w)).collect::<Result<Vec<_>, _>>()?;
    let phase = unwrapped_phase_deg(&values);
    let start = phase.first().copied().unwrap_or(0.0);
    if !(start > -170.0 && start <= 10.0) {
        return Err(LinearError(format!(
            "the phase starts at {start:.1} deg at {low} rad/s: the classic rules need a \
             direct-acting channel whose phase starts above -180 deg (a positive static gain, at \
             most one integrator); a negative gain means a reverse-acting loop at this \
             operating point"
        )));
    }
    let k = (1..grid.len())
        .find(|&k| phase[k - 1] > -180.0 && phase[k] <= -180.0)
        .ok_or_else(|| {
            LinearError(format!(
                "the phase never reaches -180 deg up to {high} rad/s (it ends at {:.1} deg): no \
                 ultimate point, every proportional gain is stable",
                phase.last().copied().unwrap_or(start)
            ))
        })?;
    // Near the crossing G is close to the negative real axis: Im G changes sign there.
    let w = bisect(&mut |w| Ok(g(w)?.im), grid[k - 1], grid[k])?;
    let at = g(w)?;
    if at.re >= 0.0 {
        return Err(LinearError(format!(
            "the phase crossover near {w} rad/s is not on the negative real axis (G = {at})"
        )));
    }
    Ok(UltimatePoint {
        frequency: w,
        gain: 1.0 / at.norm(),
        period: 2.0 * PI / w,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `G(s) = k / ((T s + 1)^2 (s^2 + c s + d))`, the form of the CE150's channels.
    fn channel(
        k: f64,
        t: f64,
        c: f64,
        d: f64,
    ) -> impl FnMut(f64) -> Result<Complex<f64>, LinearError> {
        move |w| {
            let s = Complex::new(0.0, w);
            let lag = s * t + 1.0;
            Ok(Complex::new(k, 0.0) / (lag * lag * (s * s + s * c + d)))
        }
    }

    /// The analytic phase `-2 atan(T w) - atan2(c w, d - w^2)`, bisected independently.
    fn analytic(t: f64, c: f64, d: f64) -> f64 {
        let phase = |w: f64| -2.0 * (t * w).atan() - (c * w).atan2(d - w * w);
        let (mut low, mut high) = (1e-3, 1e3);
        for _ in 0..200 {
            let m = 0.5 * (low + high);
            if phase(m) > -PI {
                low = m;
            } else {
                high = m;
            }
        }
        low
    }

    #[test]
    fn the_ultimate_point_is_where_the_analytic_phase_crosses() {
        for (k, t, c, d) in [(28.6, 0.1, 1.144, 7.69), (4.376, 0.25, 2.099, 0.0)] {
            let u = ultimate_point(&mut channel(k, t, c, d), 1e-3, 1e3).unwrap();
            let w = analytic(t, c, d);
            assert!((u.frequency / w - 1.0).abs() < 1e-13, "{} {w}", u.frequency);
            let g = channel(k, t, c, d)(w).unwrap().norm();
            assert!((u.gain * g - 1.0).abs() < 1e-12);
            assert_eq!(u.period, 2.0 * PI / u.frequency);
            let gains = PidGains::classic(&u);
            assert_eq!(
                (gains.kp, gains.ti, gains.td),
                (0.6 * u.gain, u.period / 2.0, u.period / 8.0)
            );
        }
    }

    #[test]
    fn reverse_acting_and_crossover_free_channels_are_refused() {
        let e = ultimate_point(&mut channel(-28.6, 0.1, 1.144, 7.69), 1e-3, 1e3).unwrap_err();
        assert!(e.0.contains("reverse-acting"), "{}", e.0);
        let mut first_order = |w: f64| Ok(Complex::new(1.0, 0.0) / (Complex::new(0.0, w) + 1.0));
        let e = ultimate_point(&mut first_order, 1e-3, 1e3).unwrap_err();
        assert!(e.0.contains("never reaches -180"), "{}", e.0);
    }
}

/// One channel's Ziegler-Nichols design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelTuning {
    pub input: String,
    pub output: String,
    /// The states of the channel's subsystem (the others held at the operating point).
    pub states: Vec<String>,
    pub ultimate: UltimatePoint,
    pub gains: PidGains,
}

/// The decentralized Ziegler-Nichols design of `model` for `pairs` (input, output indices):
/// each channel on its subsystem, `partition[k]` the states of pair `k` (`None`: the
/// nearest-output rule of [`crate::partition`]), its ultimate point searched over two decades
/// around its poles.
pub fn decentralized(
    model: &crate::StateSpace,
    pairs: &[(usize, usize)],
    partition: Option<Vec<Vec<usize>>>,
) -> Result<Vec<ChannelTuning>, LinearError> {
    let partition = match partition {
        Some(p) => p,
        None => crate::partition::nearest_output(model, pairs)?,
    };
    pairs
        .iter()
        .zip(&partition)
        .map(|(&(input, output), states)| {
            let channel = crate::partition::channel(model, states, input, output);
            let label = format!("{} -> {}", model.inputs[input], model.outputs[output]);
            let (low, high) = crate::frequency::default_range(&channel.eigenvalues()?);
            let ultimate = ultimate_point(
                &mut |w| Ok(channel.frequency_response(w)?[(0, 0)]),
                low,
                high,
            )
            .map_err(|e| LinearError(format!("{label}: {e}")))?;
            Ok(ChannelTuning {
                input: model.inputs[input].clone(),
                output: model.outputs[output].clone(),
                states: channel.states.clone(),
                gains: PidGains::classic(&ultimate),
                ultimate,
            })
        })
        .collect()
}
