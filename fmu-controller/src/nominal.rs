//! The controller's nominal plant: the CE150 parameters it is designed with (Table 2) and the
//! linear model (4.2) they give, corrected per docs/model.md section 3.
//!
//! The controller uses this model twice: its input vectors `B_h`, `B_v` (the motor time constants
//! are known, paper section 5) and the identifier's initial estimates `Ahat_h(0)`, `Ahat_v(0)`
//! (the Jacobian of (4.1) at the origin).

use nalgebra::{SMatrix, SVector};

/// Nominal CE150 parameters (SI units; MU for the actuator signals).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalPlant {
    /// Main-motor time constant `T1` (s).
    pub t1: f64,
    /// Tail-motor time constant `T2` (s).
    pub t2: f64,
    /// Gravity torque amplitude `tau_g` (N.m).
    pub tau_g: f64,
    /// Elevation inertia `I_psi` (kg.m2).
    pub i_psi: f64,
    /// Elevation friction `b_psi` (kg.m2/s).
    pub b_psi: f64,
    /// Linear coefficient of the main-rotor torque curve `b1` (N.m/MU).
    pub b1: f64,
    /// Azimuth friction `b_phi` (kg.m2/s).
    pub b_phi: f64,
    /// Azimuth inertia `I_phi` (kg.m2).
    pub i_phi: f64,
    /// Linear coefficient of the tail-rotor torque curve `b2` (N.m/MU).
    pub b2: f64,
    /// Time constant of the main rotor's reaction torque `t_pr` (s).
    pub t_pr: f64,
}

impl Default for NominalPlant {
    /// Table 2 of the paper.
    fn default() -> Self {
        Self {
            t1: 0.1,
            t2: 0.25,
            tau_g: 0.0383,
            i_psi: 0.00437,
            b_psi: 0.005,
            b1: -0.0445,
            b_phi: 0.00869,
            i_phi: 0.00414,
            b2: 0.0294,
            t_pr: 0.75,
        }
    }
}

impl NominalPlant {
    /// `A_h` of (4.2): the Jacobian of the elevation subsystem `[x1..x4]` at the origin.
    #[rustfmt::skip]
    pub fn elevation_jacobian(&self) -> SMatrix<f64, 4, 4> {
        let (i_psi, t1) = (self.i_psi, self.t1);
        SMatrix::<f64, 4, 4>::from_row_slice(&[
            0.0,                 1.0,                 0.0,               0.0,
            -self.tau_g / i_psi, -self.b_psi / i_psi, self.b1 / i_psi,   0.0,
            0.0,                 0.0,                 -1.0 / t1,         1.0 / t1,
            0.0,                 0.0,                 0.0,               -1.0 / t1,
        ])
    }

    /// `A_v` of (4.2) as corrected by docs/model.md: the Jacobian of the azimuth subsystem
    /// `[x5..x9]` at the origin, with `a_v55 = -1/t_pr` (the paper prints `-1/T2`).
    #[rustfmt::skip]
    pub fn azimuth_jacobian(&self) -> SMatrix<f64, 5, 5> {
        let (i_phi, t2) = (self.i_phi, self.t2);
        SMatrix::<f64, 5, 5>::from_row_slice(&[
            0.0, 1.0,                 0.0,             0.0,       0.0,
            0.0, -self.b_phi / i_phi, self.b2 / i_phi, 0.0,       -1.0 / i_phi,
            0.0, 0.0,                 -1.0 / t2,       1.0 / t2,  0.0,
            0.0, 0.0,                 0.0,             -1.0 / t2, 0.0,
            0.0, 0.0,                 0.0,             0.0,       -1.0 / self.t_pr,
        ])
    }

    /// `B_h = [0, 0, 0, 1/T1]`.
    pub fn elevation_input_vector(&self) -> SVector<f64, 4> {
        SVector::<f64, 4>::new(0.0, 0.0, 0.0, 1.0 / self.t1)
    }

    /// `B_v = [0, 0, 0, 1/T2, 0]`.
    pub fn azimuth_input_vector(&self) -> SVector<f64, 5> {
        SVector::<f64, 5>::from([0.0, 0.0, 0.0, 1.0 / self.t2, 0.0])
    }
}
