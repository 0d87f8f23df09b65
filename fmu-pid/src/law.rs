//! The decentralized PID law, per axis (no FMI here):
//!
//! ```text
//! e     = ref - angle                        (psi = x1 for u1, phi = x5 for u2)
//! u_raw = Kp (e + I/Ti) - Kp Td w            (w the measured rate: x2, x6)
//! u     = clip(u_raw, u_min, u_max)
//! I    += h e   once per communication step, inputs of t_k held,
//!               unless (u_raw > u_max and e > 0) or (u_raw < u_min and e < 0)
//! ```
//!
//! The derivative acts on the measured rate (no derivative kick on a reference step, no filter:
//! the rate is a measured state, not a differenced angle). `I(0) = 0`.
//!
//! The anti-windup rule stops the integral only while the output is saturated *and* the error
//! would drive it further into saturation; that presumes a direct-acting loop (a positive error
//! raises `u`), so the gains must be non-negative ([`PidConfig::validate`]).
//!
//! Parameter names in messages are the FMU's variable names, the contract for every user.

/// A reference signal with its time derivatives, as the FISC's inputs carry it. The PID reads
/// only the value: it has no reference feedforward and its derivative acts on the measurement.
use dual::Scalar;

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Reference {
    /// `r` (rad).
    pub value: f64,
    /// `dr/dt` (rad/s), not used by the law.
    pub rate: f64,
    /// `d2r/dt2` (rad/s2), not used by the law.
    pub acceleration: f64,
}

impl Reference {
    fn is_finite(&self) -> bool {
        self.value.is_finite() && self.rate.is_finite() && self.acceleration.is_finite()
    }
}

/// The controller's inputs at one communication point: the same as the FISC's.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidInputs {
    /// The measured plant state `x1..x9` (the law reads x1, x2, x5, x6).
    pub x: [f64; 9],
    /// Elevation reference `psi_ref` and its derivatives.
    pub psi: Reference,
    /// Azimuth reference `phi_ref` and its derivatives.
    pub phi: Reference,
}

impl PidInputs {
    /// True when every input is a finite number (the unused ones too: a NaN is bad input).
    pub fn all_finite(&self) -> bool {
        self.x.iter().all(|v| v.is_finite()) && self.psi.is_finite() && self.phi.is_finite()
    }
}

/// `value` limited to `[low, high]`; NaN stays NaN (unlike `f64::clamp`, this never panics).
/// Generic over the scalar (forward differentiation, [`dual`]): the branch taken decides the
/// derivative (0 at a limit, 1 inside and exactly at a limit, where `value` is passed on).
pub fn clip<S: Scalar>(value: S, low: f64, high: f64) -> S {
    if value.value() < low {
        S::constant(low)
    } else if value.value() > high {
        S::constant(high)
    } else {
        value
    }
}

/// The tuning and output limits of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisPid {
    /// Proportional gain `Kp` (MU/rad).
    pub kp: f64,
    /// Integral time `Ti` (s).
    pub ti: f64,
    /// Derivative time `Td` (s).
    pub td: f64,
    /// Lower output limit (MU).
    pub u_min: f64,
    /// Upper output limit (MU).
    pub u_max: f64,
}

/// What the law gives for one axis at one instant.
/// (`S`: `f64`, or a dual number for the directional derivatives.)
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AxisEvaluation<S = f64> {
    /// `e = ref - angle` (rad).
    pub error: S,
    /// `u_raw`, before the limits (MU).
    pub raw: S,
    /// `u = clip(u_raw, u_min, u_max)`, the output (MU).
    pub limited: S,
}

impl AxisPid {
    /// The law for a reference, the measured angle and rate, and the integral state `I`.
    /// Generic over the scalar: on `f64` the law (the same operations as ever: the gains
    /// multiply from the right, which is the same product), on [`dual::Dual`] its directional
    /// derivative.
    pub fn evaluate<S: Scalar>(
        &self,
        reference: S,
        angle: S,
        rate: S,
        integral: S,
    ) -> AxisEvaluation<S> {
        let error = reference - angle;
        let raw = (error + integral / self.ti) * self.kp - rate * (self.kp * self.td);
        AxisEvaluation {
            error,
            raw,
            limited: clip(raw, self.u_min, self.u_max),
        }
    }

    /// False while the output is saturated and the error pushes it further (conditional
    /// integration); the boundary itself (`u_raw == u_max`) is not saturated.
    pub fn integrates(&self, evaluation: &AxisEvaluation) -> bool {
        let pushes_above = evaluation.raw > self.u_max && evaluation.error > 0.0;
        let pushes_below = evaluation.raw < self.u_min && evaluation.error < 0.0;
        !(pushes_above || pushes_below)
    }

    /// `I` after one forward-Euler step of length `h` with the error of `evaluation` held.
    pub fn advanced_integral(&self, integral: f64, evaluation: &AxisEvaluation, h: f64) -> f64 {
        if self.integrates(evaluation) {
            integral + h * evaluation.error
        } else {
            integral
        }
    }
}

/// Both axes' tuning (the FMU's parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidConfig {
    /// Elevation: `psi = x1 <- u1`.
    pub psi: AxisPid,
    /// Azimuth: `phi = x5 <- u2`.
    pub phi: AxisPid,
}

/// The integral states `I` of both axes (rad.s).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidState {
    /// Integral of `e_psi`.
    pub psi: f64,
    /// Integral of `e_phi`.
    pub phi: f64,
}

impl PidState {
    /// The number of internal states.
    pub const LEN: usize = 2;

    /// `[I_psi, I_phi]`.
    pub fn to_array(&self) -> [f64; Self::LEN] {
        [self.psi, self.phi]
    }

    /// From [`Self::to_array`]'s layout.
    pub fn from_array(values: &[f64; Self::LEN]) -> Self {
        Self {
            psi: values[0],
            phi: values[1],
        }
    }

    /// True when both integrals are finite.
    pub fn is_finite(&self) -> bool {
        self.psi.is_finite() && self.phi.is_finite()
    }
}

/// The law's outputs of both axes at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidOutputs {
    /// Elevation: `u1 = psi.limited`.
    pub psi: AxisEvaluation,
    /// Azimuth: `u2 = phi.limited`.
    pub phi: AxisEvaluation,
}

/// The FMU names of one axis' parameters, for messages.
struct AxisNames {
    kp: &'static str,
    ti: &'static str,
    td: &'static str,
    u_min: &'static str,
    u_max: &'static str,
}

const PSI_NAMES: AxisNames = AxisNames {
    kp: "Kp_psi",
    ti: "Ti_psi",
    td: "Td_psi",
    u_min: "u1_min",
    u_max: "u1_max",
};

const PHI_NAMES: AxisNames = AxisNames {
    kp: "Kp_phi",
    ti: "Ti_phi",
    td: "Td_phi",
    u_min: "u2_min",
    u_max: "u2_max",
};

impl PidConfig {
    /// The outputs for `inputs` and the integral states `state` (pure; direct feedthrough of
    /// x1, x2, x5, x6, `psi_ref`, `phi_ref`).
    pub fn outputs(&self, state: &PidState, inputs: &PidInputs) -> PidOutputs {
        let x = &inputs.x;
        PidOutputs {
            psi: self.psi.evaluate(inputs.psi.value, x[0], x[1], state.psi),
            phi: self.phi.evaluate(inputs.phi.value, x[4], x[5], state.phi),
        }
    }

    /// One controller step of length `h` (forward Euler, the inputs of `t_k` held) with the
    /// `outputs` already computed for this state and those inputs.
    pub fn advance_with(&self, state: &mut PidState, outputs: &PidOutputs, h: f64) {
        state.psi = self.psi.advanced_integral(state.psi, &outputs.psi, h);
        state.phi = self.phi.advanced_integral(state.phi, &outputs.phi, h);
    }

    /// Checks the configuration; the error lists every problem, each naming the FMU parameter
    /// (e.g. "Ti_psi must be positive and finite, got 0"). NaN fails every check.
    pub fn validate(&self) -> Result<(), String> {
        let mut problems = Vec::new();
        check_axis(&mut problems, &self.psi, &PSI_NAMES);
        check_axis(&mut problems, &self.phi, &PHI_NAMES);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }
}

fn check_axis(problems: &mut Vec<String>, axis: &AxisPid, names: &AxisNames) {
    if !(axis.kp.is_finite() && axis.kp >= 0.0) {
        problems.push(format!(
            "{} must be non-negative and finite (the anti-windup rule assumes that a positive \
             error raises the output), got {}",
            names.kp, axis.kp
        ));
    }
    if !(axis.ti.is_finite() && axis.ti > 0.0) {
        problems.push(format!(
            "{} must be positive and finite, got {}",
            names.ti, axis.ti
        ));
    }
    if !(axis.td.is_finite() && axis.td >= 0.0) {
        problems.push(format!(
            "{} must be non-negative and finite, got {}",
            names.td, axis.td
        ));
    }
    for (name, value) in [(names.u_min, axis.u_min), (names.u_max, axis.u_max)] {
        if !value.is_finite() {
            problems.push(format!("{name} must be finite, got {value}"));
        }
    }
    if axis.u_min > axis.u_max {
        problems.push(format!(
            "{} = {} must not exceed {} = {}",
            names.u_min, axis.u_min, names.u_max, axis.u_max
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AXIS: AxisPid = AxisPid {
        kp: 0.8,
        ti: 2.0,
        td: 0.5,
        u_min: -1.0,
        u_max: 1.0,
    };

    #[test]
    fn clip_limits_and_passes_values_inside() {
        assert_eq!(clip(1.5, -1.0, 1.0), 1.0);
        assert_eq!(clip(-3.0, -1.0, 1.0), -1.0);
        assert_eq!(clip(0.25, -1.0, 1.0), 0.25);
        assert_eq!(clip(1.0, -1.0, 1.0), 1.0);
        assert_eq!(clip(-0.3, -0.4455, 1.0), -0.3);
        assert_eq!(clip(-0.5, -0.4455, 1.0), -0.4455);
        assert!(clip(f64::NAN, -1.0, 1.0).is_nan());
        // Equal limits pin the output.
        assert_eq!(clip(7.0, 0.2, 0.2), 0.2);
    }

    #[test]
    fn the_law_is_kp_times_error_plus_integral_over_ti_minus_kp_td_rate() {
        let e = AXIS.evaluate(0.5, 0.2, 0.1, 0.3);
        assert_eq!(e.error, 0.5 - 0.2);
        let expected = 0.8 * ((0.5 - 0.2) + 0.3 / 2.0) - 0.8 * 0.5 * 0.1;
        assert_eq!(e.raw, expected);
        assert!((e.raw - 0.32).abs() < 1e-15);
        assert_eq!(e.limited, e.raw);
        // A large error saturates the output, not the raw value.
        let big = AXIS.evaluate(3.0, 0.0, 0.0, 0.0);
        assert_eq!((big.raw, big.limited), (0.8 * 3.0, 1.0));
        let low = AXIS.evaluate(-3.0, 0.0, 0.0, 0.0);
        assert_eq!((low.raw, low.limited), (0.8 * -3.0, -1.0));
        // The derivative acts on the measured rate only: a rising angle lowers u.
        let rising = AXIS.evaluate(0.0, 0.0, 2.0, 0.0);
        assert_eq!(rising.raw, -0.8 * 0.5 * 2.0);
    }

    #[test]
    fn the_integral_advances_by_h_times_the_error_when_not_saturated() {
        let evaluation = AXIS.evaluate(0.5, 0.2, 0.0, 0.0);
        assert!(AXIS.integrates(&evaluation));
        assert_eq!(
            AXIS.advanced_integral(0.1, &evaluation, 1e-3),
            0.1 + 1e-3 * 0.3
        );
        // Negative errors integrate down.
        let evaluation = AXIS.evaluate(0.0, 0.25, 0.0, 0.0);
        assert_eq!(AXIS.advanced_integral(0.0, &evaluation, 0.01), -0.0025);
        // A zero error leaves it.
        let evaluation = AXIS.evaluate(0.4, 0.4, 0.0, 0.0);
        assert_eq!(AXIS.advanced_integral(0.7, &evaluation, 0.01), 0.7);
    }

    #[test]
    fn anti_windup_stops_the_integral_only_when_saturated_and_pushed_further() {
        let integral = 0.2;
        // (u_raw > u_max, e > 0): frozen.
        let above_pushing = AXIS.evaluate(3.0, 0.0, 0.0, integral);
        assert!(above_pushing.raw > 1.0 && above_pushing.error > 0.0);
        assert!(!AXIS.integrates(&above_pushing));
        assert_eq!(
            AXIS.advanced_integral(integral, &above_pushing, 0.01),
            integral
        );
        // (u_raw < u_min, e < 0): frozen.
        let below_pushing = AXIS.evaluate(-3.0, 0.0, 0.0, -integral);
        assert!(below_pushing.raw < -1.0 && below_pushing.error < 0.0);
        assert_eq!(
            AXIS.advanced_integral(-integral, &below_pushing, 0.01),
            -integral
        );
        // Saturated above by the derivative term with a negative error: the error unwinds it.
        let above_unwinding = AXIS.evaluate(0.0, 0.1, -10.0, 0.0);
        assert!(above_unwinding.raw > 1.0 && above_unwinding.error < 0.0);
        assert!(AXIS.integrates(&above_unwinding));
        assert_eq!(
            AXIS.advanced_integral(0.0, &above_unwinding, 0.01),
            0.01 * -0.1
        );
        // Saturated below with a positive error (a wound-up negative integral): it unwinds.
        let below_unwinding = AXIS.evaluate(0.1, 0.0, 0.0, -10.0);
        assert!(below_unwinding.raw < -1.0 && below_unwinding.error > 0.0);
        assert_eq!(
            AXIS.advanced_integral(-10.0, &below_unwinding, 0.01),
            -10.0 + 0.01 * 0.1
        );
        // Exactly at the limit is not saturated.
        let at_limit = AxisEvaluation {
            error: 0.1,
            raw: 1.0,
            limited: 1.0,
        };
        assert!(AXIS.integrates(&at_limit));
        // The rule uses each axis' own limits (the robust preset's u2_min).
        let tail = AxisPid {
            u_min: -0.4455,
            ..AXIS
        };
        let evaluation = tail.evaluate(-0.6, 0.0, 0.0, 0.0);
        assert!(evaluation.raw < -0.4455 && evaluation.raw > -1.0);
        assert!(!tail.integrates(&evaluation));
        assert!(AXIS.integrates(&AXIS.evaluate(-0.6, 0.0, 0.0, 0.0)));
    }

    #[test]
    fn the_axes_are_decentralized() {
        let config = PidConfig {
            psi: AXIS,
            phi: AxisPid { kp: 0.3, ..AXIS },
        };
        let mut inputs = PidInputs {
            x: [0.1, 0.2, 9.0, 9.0, -0.3, 0.4, 9.0, 9.0, 9.0],
            ..PidInputs::default()
        };
        inputs.psi.value = 0.5;
        inputs.phi.value = 0.25;
        let state = PidState {
            psi: 0.1,
            phi: -0.2,
        };
        let outputs = config.outputs(&state, &inputs);
        assert_eq!(outputs.psi, AXIS.evaluate(0.5, 0.1, 0.2, 0.1));
        assert_eq!(outputs.phi, config.phi.evaluate(0.25, -0.3, 0.4, -0.2));
        // The motor states, x9 and the reference derivatives do not enter.
        let mut other = inputs;
        other.x[2] = -4.0;
        other.x[8] = 1.0;
        other.psi.rate = 3.0;
        other.phi.acceleration = -2.0;
        assert_eq!(config.outputs(&state, &other), outputs);
        let mut stepped = state;
        config.advance_with(&mut stepped, &outputs, 0.01);
        assert_eq!(stepped.psi, 0.1 + 0.01 * 0.4);
        assert_eq!(stepped.phi, -0.2 + 0.01 * 0.55);
    }

    #[test]
    fn validate_names_every_bad_parameter() {
        let good = PidConfig {
            psi: AXIS,
            phi: AXIS,
        };
        good.validate().unwrap();
        let mut bad = good;
        bad.psi.ti = 0.0;
        bad.phi.td = -1.0;
        bad.phi.kp = f64::NAN;
        bad.psi.u_min = 2.0;
        let message = bad.validate().unwrap_err();
        for needle in [
            "Ti_psi must be positive and finite, got 0",
            "Td_phi must be non-negative",
            "Kp_phi must be non-negative and finite",
            "u1_min = 2 must not exceed u1_max = 1",
        ] {
            assert!(message.contains(needle), "{needle:?} not in {message:?}");
        }
        let mut infinite = good;
        infinite.phi.u_max = f64::INFINITY;
        assert!(
            infinite
                .validate()
                .unwrap_err()
                .contains("u2_max must be finite")
        );
        // Zero gains (the loop off) and equal limits are legitimate.
        let mut off = good;
        off.psi.kp = 0.0;
        off.psi.td = 0.0;
        off.phi.u_min = 0.3;
        off.phi.u_max = 0.3;
        off.validate().unwrap();
    }
}
