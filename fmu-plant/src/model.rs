//! The CE150 physics: state equations (4.1) of the paper as fixed by docs/model.md
//! (`ce150-fisc.md`, sections 1 and 2), actuator clipping, and the fixed-step RK4 integrator.
//! Plain Rust: nothing here knows about FMI.
//!
//! # State vector (index = paper subscript - 1)
//!
//! | index | symbol | meaning                                                   | unit  |
//! |-------|--------|-----------------------------------------------------------|-------|
//! | 0     | x1     | psi, **elevation** (pitch) angle                          | rad   |
//! | 1     | x2     | dpsi/dt, elevation angular velocity                       | rad/s |
//! | 2     | x3     | main-rotor drive, second lag stage (produces the torque)  | MU    |
//! | 3     | x4     | main-rotor drive, first lag stage (follows u1)            | MU    |
//! | 4     | x5     | phi, **azimuth** angle                                    | rad   |
//! | 5     | x6     | dphi/dt, azimuth angular velocity                         | rad/s |
//! | 6     | x7     | tail-rotor drive, second lag stage (produces the torque)  | MU    |
//! | 7     | x8     | tail-rotor drive, first lag stage (follows u2)            | MU    |
//! | 8     | x9     | lagged part of the main rotor's reaction torque on phi    | N.m   |
//!
//! The paper's prose swaps "horizontal" and "vertical"; its equations do not, and we follow the
//! equations (docs/model.md section 1): `x1 = psi` carries gravity and is lifted by the main rotor
//! (`u1`), `x5 = phi` has no gravity, is turned by the tail rotor (`u2`) and pushed by the main
//! rotor's reaction torque.
//!
//! # Equations (4.1)
//!
//! With the clipped inputs `u1`, `u2` (see [`clip_actuator`]) and the disturbances `d_psi`,
//! `d_phi` (rad/s^2, added to the angular accelerations):
//!
//! ```text
//! dx1 = x2                                                                        [rad/s]
//! dx2 = ( -tau_g sin(x1) - b_psi x2 + a1 x3^2 + b1 x3 - k_gyro cos(x1) x6 u1 ) / I_psi + d_psi
//!                                                                                 [rad/s^2]
//! dx3 = (x4 - x3) / T1                                                            [MU/s]
//! dx4 = (u1 - x4) / T1                                                            [MU/s]
//! dx5 = x6                                                                        [rad/s]
//! dx6 = ( -b_phi x6 + a2 x7^2 + b2 x7 - x9 - (k_r t_or / t_pr) u1 ) / I_phi + d_phi
//!                                                                                 [rad/s^2]
//! dx7 = (x8 - x7) / T2                                                            [MU/s]
//! dx8 = (u2 - x8) / T2                                                            [MU/s]
//! dx9 = -x9 / t_pr + (k_r / t_pr - k_r t_or / t_pr^2) u1                          [N.m/s]
//! ```
//!
//! `x3^2` and `x7^2` are literal squares (not `x|x|`): the rotor torque curves `a u^2 + b u` are not
//! monotonic (the main torque falls with u1 below u1 = -b1/(2 a1) = 0.1196, the tail torque below
//! u2 = -b2/(2 a2) = -0.4455). That is the model, not a bug.
//!
//! The two reaction-torque terms of `dx6` together are the lead-lag
//! `x9 + (k_r t_or/t_pr) u1 = k_r (t_or s + 1)/(t_pr s + 1) u1` (Laplace domain): `t_or` is the
//! time constant of the zero, `t_pr` of the pole, and the static reaction torque is `k_r u1`.
//!
//! At rest with constant inputs the elevation settles where `sin x1 = (a1 u1^2 + b1 u1)/tau_g`
//! (provided the gyroscopic term vanishes, i.e. phi is at rest), so psi can only be held in about
//! `[-0.07, pi/2]` rad, and for `u1` above about 0.589 MU there is no equilibrium at all.

use dual::Scalar;

/// Number of states.
pub const STATE_DIM: usize = 9;

/// The state vector `[x1, ..., x9]` (index = paper subscript - 1; units in the module docs).
pub type State = [f64; STATE_DIM];

/// A single `integrate` call refuses to take more RK4 sub-steps than this. 10^8 sub-steps are
/// several seconds of CPU for one communication step: such a request is a mistake (a huge step or
/// a tiny `max_step`), and refusing it keeps a host from hanging.
pub const MAX_SUBSTEPS: u64 = 100_000_000;

/// Relative slack in `ceil(h / max_step)`: `h / max_step` that exceeds an integer by less than
/// this fraction (floating-point noise, e.g. `0.007 / 0.001 = 7.000000000000001`) counts as that
/// integer. The sub-steps are then larger than `max_step` by at most this fraction.
pub const SUBSTEP_RELATIVE_TOLERANCE: f64 = 1e-9;

/// Physical parameters (Table 2 of the paper, the defaults) plus the actuator range and the
/// integrator's largest internal step.
///
/// Field names are the symbols of docs/model.md in snake case (`i_psi` is `I_psi`, `t1` is `T1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ce150Parameters {
    /// Amplitude of the gravity torque on the elevation axis, `tau_g sin(x1)` \[N.m\].
    pub tau_g: f64,
    /// Main-rotor torque, quadratic coefficient: `a1 x3^2` \[N.m/MU^2\].
    pub a1: f64,
    /// Main-rotor torque, linear coefficient: `b1 x3` \[N.m/MU\].
    pub b1: f64,
    /// Tail-rotor torque, quadratic coefficient: `a2 x7^2` \[N.m/MU^2\].
    pub a2: f64,
    /// Tail-rotor torque, linear coefficient: `b2 x7` \[N.m/MU\].
    pub b2: f64,
    /// Viscous friction of the elevation axis \[kg.m^2/s\].
    pub b_psi: f64,
    /// Moment of inertia about the elevation axis \[kg.m^2\].
    pub i_psi: f64,
    /// Viscous friction of the azimuth axis \[kg.m^2/s\].
    pub b_phi: f64,
    /// Moment of inertia about the azimuth axis \[kg.m^2\].
    pub i_phi: f64,
    /// Time constant of each of the main motor's two lag stages \[s\].
    pub t1: f64,
    /// Time constant of each of the tail motor's two lag stages \[s\].
    pub t2: f64,
    /// Static gain of the main rotor's reaction torque on the azimuth axis \[N.m/MU\].
    pub k_r: f64,
    /// Time constant of the reaction torque's zero \[s\].
    pub t_or: f64,
    /// Time constant of the reaction torque's pole \[s\].
    pub t_pr: f64,
    /// Gyroscopic coupling: `k_gyro cos(x1) x6 u1` is a torque on the elevation axis, so the unit
    /// is N.m.s (per rad/s and MU). Table 2 prints "Nm/s", which does not balance the equation.
    pub k_gyro: f64,
    /// Lower end of the actuator range of `u1` and `u2` \[MU\].
    pub u_min: f64,
    /// Upper end of the actuator range of `u1` and `u2` \[MU\].
    pub u_max: f64,
    /// Largest internal RK4 step of [`integrate`] \[s\].
    pub max_step: f64,
}

impl Default for Ce150Parameters {
    /// Table 2 of the paper (Morbidi 2006/2007), actuator range \[-1, 1\] MU, `max_step` 1 ms.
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
            t_or: 2.7,
            t_pr: 0.75,
            k_gyro: 0.015,
            u_min: -1.0,
            u_max: 1.0,
            max_step: 1e-3,
        }
    }
}

impl Ce150Parameters {
    /// Every parameter with its design-note symbol, in Table 2 order, then `u_min`, `u_max`,
    /// `max_step`.
    pub fn named_values(&self) -> [(&'static str, f64); 18] {
        [
            ("tau_g", self.tau_g),
            ("a1", self.a1),
            ("b1", self.b1),
            ("a2", self.a2),
            ("b2", self.b2),
            ("b_psi", self.b_psi),
            ("I_psi", self.i_psi),
            ("b_phi", self.b_phi),
            ("I_phi", self.i_phi),
            ("T1", self.t1),
            ("T2", self.t2),
            ("k_r", self.k_r),
            ("t_or", self.t_or),
            ("t_pr", self.t_pr),
            ("k_gyro", self.k_gyro),
            ("u_min", self.u_min),
            ("u_max", self.u_max),
            ("max_step", self.max_step),
        ]
    }

    /// Checks that the equations are well defined with these values: every parameter finite;
    /// `T1`, `T2`, `t_pr`, `I_psi`, `I_phi` (divisors) and `max_step` positive;
    /// `u_min <= u_max`. Friction and torque coefficients may have any sign (the model does not
    /// forbid, say, negative damping in a study). On failure the message lists every problem,
    /// naming the parameters by their design-note symbols, separated by "; ".
    pub fn validate(&self) -> Result<(), String> {
        let mut problems: Vec<String> = Vec::new();
        for (name, value) in self.named_values() {
            if !value.is_finite() {
                problems.push(format!("{name} must be finite, got {value}"));
            }
        }
        let positive = [
            ("T1", self.t1, "main-motor time constant"),
            ("T2", self.t2, "tail-motor time constant"),
            ("t_pr", self.t_pr, "reaction-torque pole time constant"),
            ("I_psi", self.i_psi, "elevation-axis inertia"),
            ("I_phi", self.i_phi, "azimuth-axis inertia"),
            ("max_step", self.max_step, "largest RK4 sub-step"),
        ];
        for (name, value, what) in positive {
            // NaN was reported above; `!(value > 0)` would report it twice.
            if value.is_finite() && value <= 0.0 {
                problems.push(format!("{name} ({what}) must be positive, got {value}"));
            }
        }
        if self.u_min > self.u_max {
            problems.push(format!(
                "u_min must not exceed u_max (actuator range), got u_min = {} > u_max = {}",
                self.u_min, self.u_max
            ));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }
}

/// The inputs held over one integration call: the commands `u1`, `u2` \[MU\] (before clipping) and
/// the disturbances `d_psi`, `d_phi` \[rad/s^2\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ce150Inputs {
    /// Main-rotor command \[MU\].
    pub u1: f64,
    /// Tail-rotor command \[MU\].
    pub u2: f64,
    /// Disturbance added to the elevation acceleration `dx2` \[rad/s^2\].
    pub d_psi: f64,
    /// Disturbance added to the azimuth acceleration `dx6` \[rad/s^2\].
    pub d_phi: f64,
}

/// The actuator saturation: `u` limited to `[u_min, u_max]`.
///
/// Written with comparisons rather than `f64::clamp` so that it cannot panic (clamp asserts
/// `min <= max`) and so that a NaN command stays NaN: it then poisons the state and the step
/// reports it, instead of being silently clipped to a bound. Generic over the scalar (forward
/// differentiation, [`dual`]): at a bound the command's derivative is 0, inside it is 1, and
/// exactly at a bound (where the model passes `u` on) it is 1: the branch evaluated.
pub fn clip_actuator<S: Scalar>(u: S, u_min: f64, u_max: f64) -> S {
    if u.value() < u_min {
        S::constant(u_min)
    } else if u.value() > u_max {
        S::constant(u_max)
    } else {
        u
    }
}

/// The right-hand side of (4.1): `dx/dt` at state `x` for the commands `u1`, `u2` \[MU\] and the
/// disturbances `d_psi`, `d_phi` \[rad/s^2\].
///
/// `u1` and `u2` are clipped to `[u_min, u_max]` first; every use of `u1` (motor lag, gyroscopic
/// term, reaction torque) sees the clipped value.
///
/// Generic over the scalar: on `f64` it is the model (the same operations in the same order as
/// ever; constants multiply from the right, which is the same product), on [`dual::Dual`] it
/// gives the directional derivative of the right-hand side with respect to the states and
/// inputs (the parameters are constants).
pub fn derivatives<S: Scalar>(
    params: &Ce150Parameters,
    x: &[S; STATE_DIM],
    u1: S,
    u2: S,
    d_psi: S,
    d_phi: S,
) -> [S; STATE_DIM] {
    let p = params;
    let u1 = clip_actuator(u1, p.u_min, p.u_max);
    let u2 = clip_actuator(u2, p.u_min, p.u_max);
    let [x1, x2, x3, x4, _x5, x6, x7, x8, x9] = *x;

    // Elevation axis (HS): torques in N.m, divided by I_psi to rad/s^2.
    let gravity_torque = x1.sin() * p.tau_g;
    let friction_torque_psi = x2 * p.b_psi;
    let main_rotor_torque = x3 * p.a1 * x3 + x3 * p.b1;
    let gyroscopic_torque = x1.cos() * p.k_gyro * x6 * u1;
    let dx2 = (-gravity_torque - friction_torque_psi + main_rotor_torque - gyroscopic_torque)
        / p.i_psi
        + d_psi;

    // Azimuth axis (VS): torques in N.m, divided by I_phi to rad/s^2.
    let friction_torque_phi = x6 * p.b_phi;
    let tail_rotor_torque = x7 * p.a2 * x7 + x7 * p.b2;
    let direct_reaction_torque = u1 * (p.k_r * p.t_or / p.t_pr);
    let dx6 =
        (-friction_torque_phi + tail_rotor_torque - x9 - direct_reaction_torque) / p.i_phi + d_phi;

    // Lagged reaction torque (N.m/s).
    let dx9 = -x9 / p.t_pr + u1 * (p.k_r / p.t_pr - p.k_r * p.t_or / (p.t_pr * p.t_pr));

    [
        x2,
        dx2,
        (x4 - x3) / p.t1,
        (u1 - x4) / p.t1,
        x6,
        dx6,
        (x8 - x7) / p.t2,
        (u2 - x8) / p.t2,
        dx9,
    ]
}

/// `x + a * k`, element-wise.
fn offset(x: &State, a: f64, k: &State) -> State {
    let mut out = *x;
    for (o, &ki) in out.iter_mut().zip(k) {
        *o += a * ki;
    }
    out
}

/// One classical (fourth-order Runge-Kutta) step of length `dt` \[s\] with the inputs held.
pub fn rk4_step(params: &Ce150Parameters, x: &State, inputs: &Ce150Inputs, dt: f64) -> State {
    let f = |s: &State| derivatives(params, s, inputs.u1, inputs.u2, inputs.d_psi, inputs.d_phi);
    let k1 = f(x);
    let k2 = f(&offset(x, 0.5 * dt, &k1));
    let k3 = f(&offset(x, 0.5 * dt, &k2));
    let k4 = f(&offset(x, dt, &k3));
    let mut out = *x;
    for i in 0..STATE_DIM {
        out[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Why [`integrate`] refused a step. It refuses before touching the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegrationError {
    /// The step `h` is negative, NaN or infinite.
    InvalidStep { h: f64 },
    /// `max_step` is not a positive finite number.
    InvalidMaxStep { max_step: f64 },
    /// `h / max_step` sub-steps exceed [`MAX_SUBSTEPS`].
    TooManySubsteps { h: f64, max_step: f64 },
}

impl std::fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::InvalidStep { h } => {
                write!(
                    f,
                    "the step size must be a finite non-negative number, got {h} s"
                )
            }
            Self::InvalidMaxStep { max_step } => {
                write!(
                    f,
                    "max_step must be a positive finite number, got {max_step} s"
                )
            }
            Self::TooManySubsteps { h, max_step } => write!(
                f,
                "a step of {h} s with max_step = {max_step} s needs more than {MAX_SUBSTEPS} RK4 \
                 sub-steps; use a shorter communication step or a larger max_step"
            ),
        }
    }
}

impl std::error::Error for IntegrationError {}

/// The number of equal sub-steps for a step `h` with sub-steps of at most `max_step`:
/// `ceil(h / max_step)`, where a ratio within [`SUBSTEP_RELATIVE_TOLERANCE`] above an integer counts
/// as that integer (so `h = 0.003`, `max_step = 0.001` gives 3, not 4), and at least 1 for
/// `h > 0`. `h = 0` gives 0.
pub fn substep_count(h: f64, max_step: f64) -> Result<u64, IntegrationError> {
    if !(max_step.is_finite() && max_step > 0.0) {
        return Err(IntegrationError::InvalidMaxStep { max_step });
    }
    if !(h.is_finite() && h >= 0.0) {
        return Err(IntegrationError::InvalidStep { h });
    }
    if h == 0.0 {
        return Ok(0);
    }
    let ratio = h / max_step;
    let n = (ratio * (1.0 - SUBSTEP_RELATIVE_TOLERANCE)).ceil().max(1.0);
    // `n` is not NaN (h and max_step are finite, max_step > 0); an infinite ratio fails here.
    // MAX_SUBSTEPS is exactly representable in f64.
    if n > MAX_SUBSTEPS as f64 {
        return Err(IntegrationError::TooManySubsteps { h, max_step });
    }
    // In range 1..=MAX_SUBSTEPS and integral, so the conversion is exact.
    Ok(n as u64)
}

/// Advances `x` by `h` \[s\] with the inputs held (zero-order hold over the communication step):
/// classical RK4 with n = [`substep_count`]`(h, max_step)` equal sub-steps of `h / n`. Returns n.
///
/// On `Err` (invalid `h` or `max_step`, or too many sub-steps) `x` is untouched. Non-finite values
/// arising in the state are not checked here; the caller decides what they mean.
/// Allocation-free.
pub fn integrate(
    params: &Ce150Parameters,
    x: &mut State,
    inputs: &Ce150Inputs,
    h: f64,
) -> Result<u64, IntegrationError> {
    let n = substep_count(h, params.max_step)?;
    if n == 0 {
        return Ok(0);
    }
    let dt = h / n as f64;
    for _ in 0..n {
        *x = rk4_step(params, x, inputs, dt);
    }
    Ok(n)
}
