//! The PID's default gains: the classic Ziegler-Nichols rule (`Kp = 0.6 Ku`, `Ti = Tu / 2`,
//! `Td = Tu / 8`) on the CE150's two decentralized channels linearized at the trim
//! `psi = 0.5 rad` (docs/model.md section 10.4).
//!
//! The ultimate points come from the plant FMU, not from a copy of its parameters:
//! `orchestrator tune --method ziegler-nichols --plant CE150.fmu --trim x[1]=0.5 --trim x[5]=0
//! --pairs u1:x[1],u2:x[5]` trims and linearizes CE150.fmu and applies the rule to each channel
//! (crate `linear-analysis`). They are kept here as exact numbers (the values this crate
//! computed before that path existed, printed round-trip) so that the FMU's start values stay
//! bit for bit what they were; `orchestrator/tests/linearize_cli.rs` checks them against the
//! FMU path to 1e-9 relative, so a change of the plant that moves them fails a test.

use crate::law::AxisPid;

/// A channel's ultimate gain and period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UltimatePoint {
    /// `Ku` (MU/rad).
    pub gain: f64,
    /// `Tu` (s).
    pub period: f64,
}

/// The elevation channel `u1 -> psi` on `x1`..`x4`: `Ku = 0.25383`, `Tu = 1.76405 s`.
pub const PSI_ULTIMATE: UltimatePoint = UltimatePoint {
    gain: 0.2538301242091163,
    period: 1.7640454227370224,
};

/// The azimuth channel `u2 -> phi` on `x5`..`x9`: `Ku = 1.39948`, `Tu = 3.44548 s`.
pub const PHI_ULTIMATE: UltimatePoint = UltimatePoint {
    gain: 1.3994750919551708,
    period: 3.4454826916428445,
};

impl UltimatePoint {
    /// The classic rule, with the output limits `[u_min, u_max]`.
    pub fn classic_pid(&self, u_min: f64, u_max: f64) -> AxisPid {
        AxisPid {
            kp: 0.6 * self.gain,
            ti: self.period / 2.0,
            td: self.period / 8.0,
            u_min,
            u_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gains_are_the_rule_on_the_ultimate_points() {
        let psi = PSI_ULTIMATE.classic_pid(-1.0, 1.0);
        // The start values the FMU has always had, bit for bit.
        assert_eq!(psi.kp, 0.15229807452546978);
        assert_eq!(psi.ti, 0.8820227113685112);
        assert_eq!(psi.td, 0.2205056778421278);
        let phi = PHI_ULTIMATE.classic_pid(-1.0, 1.0);
        assert_eq!(phi.kp, 0.8396850551731024);
        assert_eq!(phi.ti, 1.7227413458214222);
        assert_eq!(phi.td, 0.43068533645535556);
        assert_eq!((phi.u_min, phi.u_max), (-1.0, 1.0));
    }
}
