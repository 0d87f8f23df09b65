//! Classic Ziegler-Nichols tuning of the two diagonal channels of the CE150, linearized at the
//! trim `psi = 0.5 rad` (no FMI here).
//!
//! **Trim.** Steady state at elevation `psi*` needs the main-rotor torque to balance gravity and,
//! on the azimuth axis, the tail-rotor torque to balance the main rotor's steady reaction torque
//! `k_r u1`:
//! ```text
//! u1* = the larger real root of a1 u^2 + b1 u - tau_g sin(psi*) = 0
//! u2* = the larger real root of a2 u^2 + b2 u - k_r u1*        = 0
//! ```
//! (the larger roots lie on the rising branches of the torque curves, where the rotors have
//! authority).
//!
//! **Channels.** Linearizing (4.1) about the trim and keeping the diagonal (`u1 -> psi`,
//! `u2 -> phi`; the coupling through `x9` and the gyroscopic term is left to the loops):
//! ```text
//! G_psi(s) = k1 / ((T1 s + 1)^2 (s^2 + (b_psi/I_psi) s + tau_g cos(psi*)/I_psi)),
//!            k1 = (2 a1 u1* + b1)/I_psi
//! G_phi(s) = k2 / ((T2 s + 1)^2 (s^2 + (b_phi/I_phi) s)),  k2 = (2 a2 u2* + b2)/I_phi
//! ```
//! Both have the form `k / ((T s + 1)^2 (s^2 + c s + d))` of [`Channel`].
//!
//! **Ultimate point.** The phase crossover `w_u` solves `arg G(j w) = -pi`; `Ku = 1/|G(j w_u)|`,
//! `Tu = 2 pi / w_u`. With `k, T, c > 0` and `d >= 0` the unwrapped phase
//! `-2 atan(T w) - atan2(c w, d - w^2)` is continuous and strictly decreasing on `w > 0`, from
//! `0` (or `-pi/2` when `d = 0`) to `-2 pi`, so the crossover exists and is unique; it is found by
//! bisection on that phase down to adjacent floating-point numbers. Outside those conditions the
//! tuning is refused with a [`TuningError`] rather than guessed.
//!
//! **Gains.** `Kp = 0.6 Ku`, `Ti = Tu/2`, `Td = Tu/8`. With Table 2: psi `Ku = 0.2538`,
//! `Tu = 1.764 s`; phi `Ku = 1.3995`, `Tu = 3.445 s` (the FMU's parameter defaults are computed
//! here, not copied from these rounded figures; the design's `Ku ~ 1.400` for phi agrees to the
//! three significant figures `1.40`).

use std::f64::consts::PI;
use std::fmt;

use crate::law::AxisPid;

/// The elevation angle the channels are linearized at (rad).
pub const TRIM_ELEVATION: f64 = 0.5;

/// The plant parameters the tuning uses: Table 2 of the paper (SI units, MU for the actuators).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalPlant {
    /// Gravity torque amplitude `tau_g` (N.m).
    pub tau_g: f64,
    /// Main-rotor torque curve, quadratic coefficient `a1` (N.m/MU^2).
    pub a1: f64,
    /// Main-rotor torque curve, linear coefficient `b1` (N.m/MU).
    pub b1: f64,
    /// Tail-rotor torque curve, quadratic coefficient `a2` (N.m/MU^2).
    pub a2: f64,
    /// Tail-rotor torque curve, linear coefficient `b2` (N.m/MU).
    pub b2: f64,
    /// Elevation friction `b_psi` (kg.m2/s).
    pub b_psi: f64,
    /// Elevation inertia `I_psi` (kg.m2).
    pub i_psi: f64,
    /// Azimuth friction `b_phi` (kg.m2/s).
    pub b_phi: f64,
    /// Azimuth inertia `I_phi` (kg.m2).
    pub i_phi: f64,
    /// Main-motor time constant `T1` (s).
    pub t1: f64,
    /// Tail-motor time constant `T2` (s).
    pub t2: f64,
    /// Static gain of the main rotor's reaction torque `k_r` (N.m/MU).
    pub k_r: f64,
}

impl Default for NominalPlant {
    /// Table 2 of the paper.
    fn default() -> Self {
        Self {
            tau_g: 0.0383,
            a1: 0.186,
            b1: -0.0445,
            a2: 0.033,
            b2: 0.0294,
            b_psi: 0.005,
            i_psi: 0.00437,
            b_phi: 0.00869,
            i_phi: 0.00414,
            t1: 0.1,
            t2: 0.25,
            k_r: -0.00891,
        }
    }
}

/// Why a tuning could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub struct TuningError(pub String);

impl fmt::Display for TuningError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TuningError {}

/// The steady state the channels are linearized at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trim {
    /// Elevation `psi*` (rad).
    pub psi: f64,
    /// Main-rotor input `u1*` (MU).
    pub u1: f64,
    /// Tail-rotor input `u2*` (MU).
    pub u2: f64,
}

/// `G(s) = gain / ((lag s + 1)^2 (s^2 + damping s + stiffness))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    /// `k` (rad/(s2.MU)).
    pub gain: f64,
    /// `T` (s), the time constant of each of the motor's two lag stages.
    pub lag: f64,
    /// `c` (1/s).
    pub damping: f64,
    /// `d` (1/s2); zero for the azimuth (no restoring torque).
    pub stiffness: f64,
}

/// The Ziegler-Nichols ultimate point of a channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UltimatePoint {
    /// Phase crossover `w_u` (rad/s): `arg G(j w_u) = -pi`.
    pub frequency: f64,
    /// Ultimate gain `Ku = 1/|G(j w_u)|` (MU/rad).
    pub gain: f64,
    /// Ultimate period `Tu = 2 pi / w_u` (s).
    pub period: f64,
}

/// The classic Ziegler-Nichols PID gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    /// `Kp = 0.6 Ku` (MU/rad).
    pub kp: f64,
    /// `Ti = Tu/2` (s).
    pub ti: f64,
    /// `Td = Tu/8` (s).
    pub td: f64,
}

impl PidGains {
    /// The classic Ziegler-Nichols rule.
    pub fn ziegler_nichols(ultimate: &UltimatePoint) -> Self {
        Self {
            kp: 0.6 * ultimate.gain,
            ti: ultimate.period / 2.0,
            td: ultimate.period / 8.0,
        }
    }

    /// These gains with the output limits `[u_min, u_max]`.
    pub fn with_limits(&self, u_min: f64, u_max: f64) -> AxisPid {
        AxisPid {
            kp: self.kp,
            ti: self.ti,
            td: self.td,
            u_min,
            u_max,
        }
    }
}

/// One axis' channel, ultimate point and gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisTuning {
    pub channel: Channel,
    pub ultimate: UltimatePoint,
    pub gains: PidGains,
}

impl AxisTuning {
    fn of(channel: Channel, label: &str) -> Result<Self, TuningError> {
        let ultimate = channel
            .ultimate_point()
            .map_err(|e| TuningError(format!("{label}: {e}")))?;
        Ok(Self {
            channel,
            ultimate,
            gains: PidGains::ziegler_nichols(&ultimate),
        })
    }
}

/// The whole tuning: trim, then each axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tuning {
    pub trim: Trim,
    /// Elevation, `u1 -> psi`.
    pub psi: AxisTuning,
    /// Azimuth, `u2 -> phi`.
    pub phi: AxisTuning,
}

/// The Ziegler-Nichols tuning of `plant` linearized at elevation `psi_trim`.
pub fn tune(plant: &NominalPlant, psi_trim: f64) -> Result<Tuning, TuningError> {
    let trim = trim(plant, psi_trim)?;
    Ok(Tuning {
        trim,
        psi: AxisTuning::of(elevation_channel(plant, &trim), "elevation channel G_psi")?,
        phi: AxisTuning::of(azimuth_channel(plant, &trim), "azimuth channel G_phi")?,
    })
}

/// The tuning of Table 2 at `psi = 0.5 rad`: the FMU's default gains.
pub fn table2_tuning() -> Result<Tuning, TuningError> {
    tune(&NominalPlant::default(), TRIM_ELEVATION)
}

/// The trim inputs at elevation `psi`.
pub fn trim(plant: &NominalPlant, psi: f64) -> Result<Trim, TuningError> {
    let u1 = larger_real_root(plant.a1, plant.b1, -plant.tau_g * psi.sin())
        .ok_or_else(|| no_root("a1 u^2 + b1 u - tau_g sin(psi)", psi))?;
    let u2 = larger_real_root(plant.a2, plant.b2, -plant.k_r * u1)
        .ok_or_else(|| no_root("a2 u^2 + b2 u - k_r u1*", psi))?;
    Ok(Trim { psi, u1, u2 })
}

fn no_root(equation: &str, psi: f64) -> TuningError {
    TuningError(format!(
        "no trim at psi = {psi} rad: {equation} = 0 has no real root"
    ))
}

/// The larger real root of `a u^2 + b u + c = 0` (`a != 0`), `None` when there is none. The
/// roots are formed without cancellation (`q = -(b + sgn(b) sqrt(b^2 - 4ac))/2`, roots `q/a`
/// and `c/q`).
pub fn larger_real_root(a: f64, b: f64, c: f64) -> Option<f64> {
    let discriminant = b * b - 4.0 * a * c;
    if a == 0.0 || !a.is_finite() || !discriminant.is_finite() || discriminant < 0.0 {
        return None;
    }
    let q = -0.5 * (b + b.signum() * discriminant.sqrt());
    let first = q / a;
    // q = 0 only when b = 0 and c = 0: the double root 0.
    let second = if q == 0.0 { 0.0 } else { c / q };
    Some(first.max(second))
}

/// `G_psi` at the trim.
pub fn elevation_channel(plant: &NominalPlant, trim: &Trim) -> Channel {
    Channel {
        gain: (2.0 * plant.a1 * trim.u1 + plant.b1) / plant.i_psi,
        lag: plant.t1,
        damping: plant.b_psi / plant.i_psi,
        stiffness: plant.tau_g * trim.psi.cos() / plant.i_psi,
    }
}

/// `G_phi` at the trim.
pub fn azimuth_channel(plant: &NominalPlant, trim: &Trim) -> Channel {
    Channel {
        gain: (2.0 * plant.a2 * trim.u2 + plant.b2) / plant.i_phi,
        lag: plant.t2,
        damping: plant.b_phi / plant.i_phi,
        stiffness: 0.0,
    }
}

impl Channel {
    /// The unwrapped phase of `G(j w)` (rad), for `w > 0` (continuous when `damping > 0`).
    pub fn phase(&self, w: f64) -> f64 {
        -2.0 * (self.lag * w).atan() - (self.damping * w).atan2(self.stiffness - w * w)
    }

    /// `|G(j w)|`.
    pub fn magnitude(&self, w: f64) -> f64 {
        let lags = 1.0 + (self.lag * w) * (self.lag * w);
        let oscillator = (self.stiffness - w * w).hypot(self.damping * w);
        self.gain.abs() / (lags * oscillator)
    }

    /// The conditions under which the phase is strictly decreasing from above `-pi` to `-2 pi`
    /// with a positive gain (see the module documentation).
    fn check(&self) -> Result<(), TuningError> {
        let Channel {
            gain,
            lag,
            damping,
            stiffness,
        } = *self;
        let conditions = [
            (
                gain.is_finite() && gain > 0.0,
                "the gain k must be positive",
            ),
            (lag.is_finite() && lag > 0.0, "the lag T must be positive"),
            (
                damping.is_finite() && damping > 0.0,
                "the damping c must be positive",
            ),
            (
                stiffness.is_finite() && stiffness >= 0.0,
                "the stiffness d must be non-negative",
            ),
        ];
        match conditions.iter().find(|(holds, _)| !holds) {
            None => Ok(()),
            Some((_, what)) => Err(TuningError(format!(
                "{what} for a Ziegler-Nichols crossover (k = {gain}, T = {lag}, c = {damping}, \
                 d = {stiffness})"
            ))),
        }
    }

    /// The phase crossover `arg G(j w_u) = -pi` by bisection, and `Ku`, `Tu` there.
    pub fn ultimate_point(&self) -> Result<UltimatePoint, TuningError> {
        self.check()?;
        let above = |w: f64| self.phase(w) > -PI;
        // Bracket: halve `low` until the phase is above -pi, double `high` until below. The
        // limits only guard against the impossible (the conditions guarantee a crossover).
        let mut low = 1.0;
        let mut halvings = 0;
        while !above(low) {
            low *= 0.5;
            halvings += 1;
            if halvings > 1100 || low == 0.0 {
                return Err(TuningError("no phase above -pi at low frequency".into()));
            }
        }
        let mut high = 1.0;
        let mut doublings = 0;
        while above(high) {
            high *= 2.0;
            doublings += 1;
            if doublings > 1100 || !high.is_finite() {
                return Err(TuningError("the phase never reaches -pi".into()));
            }
        }
        // Bisection until low and high are adjacent floating-point numbers.
        for _ in 0..2200 {
            let middle = 0.5 * (low + high);
            if middle <= low || middle >= high {
                break;
            }
            if above(middle) {
                low = middle;
            } else {
                high = middle;
            }
        }
        let frequency = if (self.phase(low) + PI).abs() <= (self.phase(high) + PI).abs() {
            low
        } else {
            high
        };
        Ok(UltimatePoint {
            frequency,
            gain: 1.0 / self.magnitude(frequency),
            period: 2.0 * PI / frequency,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A complex number, only for evaluating the transfer functions' polynomials directly.
    #[derive(Clone, Copy)]
    struct Complex(f64, f64);

    impl Complex {
        fn mul(self, o: Complex) -> Complex {
            Complex(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
        fn abs(self) -> f64 {
            self.0.hypot(self.1)
        }
    }

    /// `G(j w)` from the factored polynomials, without the phase formula the bisection uses.
    fn frequency_response(channel: &Channel, w: f64) -> Complex {
        let s = Complex(0.0, w);
        let lag = Complex(channel.lag * s.0 + 1.0, channel.lag * s.1);
        let s2 = s.mul(s);
        let oscillator = Complex(
            s2.0 + channel.damping * s.0 + channel.stiffness,
            s2.1 + channel.damping * s.1,
        );
        let denominator = lag.mul(lag).mul(oscillator);
        let d2 = denominator.0 * denominator.0 + denominator.1 * denominator.1;
        Complex(
            channel.gain * denominator.0 / d2,
            -channel.gain * denominator.1 / d2,
        )
    }

    fn assert_rounds_to(value: f64, printed: f64, decimals: i32) {
        let scale = 10f64.powi(decimals);
        assert_eq!(
            (value * scale).round() / scale,
            printed,
            "{value} does not round to {printed} at {decimals} decimals"
        );
    }

    #[test]
    fn table2_ultimate_points_match_the_design_figures() {
        let tuning = table2_tuning().unwrap();
        // The design's figures: psi Ku ~ 0.254, Tu ~ 1.764 s; phi Ku ~ 1.400, Tu ~ 3.445 s.
        assert_rounds_to(tuning.psi.ultimate.gain, 0.254, 3);
        assert_rounds_to(tuning.psi.ultimate.period, 1.764, 3);
        assert_rounds_to(tuning.phi.ultimate.period, 3.445, 3);
        // phi Ku is 1.39948: 1.40 to three significant figures, as printed, but 1.399 at three
        // decimals (0.00052 below the printed 1.400; rounded intermediates such as
        // u1* = 0.456 give 1.39992, which would explain the printed figure).
        assert_rounds_to(tuning.phi.ultimate.gain, 1.40, 2);
        assert!((tuning.phi.ultimate.gain - 1.3995).abs() < 5e-5);
    }

    #[test]
    fn the_crossover_is_where_g_is_real_negative_and_ku_inverts_its_magnitude() {
        let tuning = table2_tuning().unwrap();
        for axis in [tuning.psi, tuning.phi] {
            let g = frequency_response(&axis.channel, axis.ultimate.frequency);
            // arg G = -pi (= +pi on the principal branch): real negative, no imaginary part.
            assert!(g.0 < 0.0, "G(j w_u) = {} + {}j", g.0, g.1);
            let arg = g.1.atan2(g.0);
            assert!(
                (arg.abs() - PI).abs() < 1e-12,
                "arg G(j w_u) = {arg}, not -pi"
            );
            assert!(
                (g.abs() * axis.ultimate.gain - 1.0).abs() < 1e-12,
                "|G(j w_u)| Ku = {}",
                g.abs() * axis.ultimate.gain
            );
            // The analytic magnitude the tuning uses agrees with the polynomial evaluation.
            let w = axis.ultimate.frequency;
            assert!((axis.channel.magnitude(w) / g.abs() - 1.0).abs() < 1e-13);
            assert_eq!(axis.ultimate.period, 2.0 * PI / w);
            // Unique crossover: the phase on a fine grid crosses -pi exactly once, near w_u.
            let crossings: Vec<f64> = (1..20_000)
                .map(|i| i as f64 * 1e-3)
                .collect::<Vec<_>>()
                .windows(2)
                .filter(|p| {
                    (axis.channel.phase(p[0]) + PI) * (axis.channel.phase(p[1]) + PI) <= 0.0
                })
                .map(|p| p[0])
                .collect();
            assert_eq!(crossings.len(), 1, "{crossings:?}");
            assert!((crossings[0] - w).abs() < 1e-3);
        }
    }

    #[test]
    fn gains_are_the_classic_ziegler_nichols_rule() {
        let ultimate = UltimatePoint {
            frequency: 2.0 * PI / 1.6,
            gain: 0.25,
            period: 1.6,
        };
        let gains = PidGains::ziegler_nichols(&ultimate);
        assert_eq!(gains.kp, 0.6 * 0.25);
        assert_eq!((gains.ti, gains.td), (0.8, 0.2));
        let tuning = table2_tuning().unwrap();
        for axis in [tuning.psi, tuning.phi] {
            assert_eq!(axis.gains.kp, 0.6 * axis.ultimate.gain);
            assert_eq!(axis.gains.ti, axis.ultimate.period / 2.0);
            assert_eq!(axis.gains.td, axis.ultimate.period / 8.0);
        }
        // From the printed figures: Kp_psi ~ 0.152, Ti_psi ~ 0.882 s, Td_psi ~ 0.2205 s;
        // Kp_phi ~ 0.840, Ti_phi ~ 1.723 s, Td_phi ~ 0.431 s.
        assert_rounds_to(tuning.psi.gains.kp, 0.152, 3);
        assert_rounds_to(tuning.psi.gains.ti, 0.882, 3);
        assert_rounds_to(tuning.psi.gains.td, 0.221, 3);
        assert_rounds_to(tuning.phi.gains.kp, 0.840, 3);
        assert_rounds_to(tuning.phi.gains.ti, 1.723, 3);
        assert_rounds_to(tuning.phi.gains.td, 0.431, 3);
    }

    #[test]
    fn the_trim_balances_the_torques_on_the_rising_branches() {
        let plant = NominalPlant::default();
        let trim = trim(&plant, TRIM_ELEVATION).unwrap();
        let main = plant.a1 * trim.u1 * trim.u1 + plant.b1 * trim.u1;
        assert!((main - plant.tau_g * 0.5f64.sin()).abs() < 1e-16);
        let tail = plant.a2 * trim.u2 * trim.u2 + plant.b2 * trim.u2;
        assert!((tail - plant.k_r * trim.u1).abs() < 1e-16);
        // The larger roots: above the turning points -b/(2a) of the torque curves.
        assert!(trim.u1 > -plant.b1 / (2.0 * plant.a1));
        assert!(trim.u2 > -plant.b2 / (2.0 * plant.a2));
        assert!((trim.u1 - 0.45582).abs() < 1e-5 && (trim.u2 + 0.17094).abs() < 1e-5);
        // Both channel gains are positive there (direct-acting loops).
        assert!(elevation_channel(&plant, &trim).gain > 0.0);
        assert!(azimuth_channel(&plant, &trim).gain > 0.0);
    }

    #[test]
    fn larger_real_root_is_exact_on_known_quadratics() {
        assert_eq!(larger_real_root(1.0, -3.0, 2.0), Some(2.0));
        assert_eq!(larger_real_root(1.0, 3.0, 2.0), Some(-1.0));
        assert_eq!(larger_real_root(-1.0, 0.0, 4.0), Some(2.0));
        assert_eq!(larger_real_root(2.0, 0.0, 0.0), Some(0.0));
        assert_eq!(larger_real_root(1.0, 0.0, 1.0), None);
        assert_eq!(larger_real_root(0.0, 1.0, 1.0), None);
        assert_eq!(larger_real_root(f64::NAN, 1.0, 1.0), None);
        // No cancellation for a tiny root next to a large one.
        let tiny = larger_real_root(1.0, 1e8, -1.0).unwrap();
        assert!((tiny - 1e-8).abs() < 1e-22, "{tiny}");
    }

    #[test]
    fn unreachable_trims_and_degenerate_channels_are_refused() {
        let plant = NominalPlant::default();
        // No real u1 can hold a psi the rotor cannot lift (sin psi < -b1^2/(4 a1 tau_g)).
        let message = trim(&plant, -0.5).unwrap_err().to_string();
        assert!(message.contains("no real root"), "{message}");
        let frictionless = NominalPlant {
            b_phi: 0.0,
            ..plant
        };
        let message = tune(&frictionless, TRIM_ELEVATION).unwrap_err().to_string();
        assert!(
            message.contains("azimuth channel") && message.contains("damping"),
            "{message}"
        );
        // Past psi = pi/2 the trim is unstable (d < 0): no classic crossover, refused.
        let message = tune(&plant, 1.7).unwrap_err().to_string();
        assert!(message.contains("stiffness"), "{message}");
    }
}
