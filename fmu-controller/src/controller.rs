//! The decentralized FISC controller of the CE150: the elevation subsystem HS (`N = 4`, input
//! `u1`, states `x1..x4`) and the azimuth subsystem VS (`N = 5`, input `u2`, states `x5..x9`),
//! each with its own sliding law and identifier; the coupling between them is treated as an
//! uncertainty (paper section 2).
//!
//! Parameter names in messages are the FMU's variable names (docs/model.md section 7), which are
//! the contract for every user of this controller.

use nalgebra::{SMatrix, SVector};

use crate::identifier::{Adaptation, Identifier};
use crate::nominal::NominalPlant;
use crate::sliding::{FiscLaw, LawEvaluation, Reference, SlidingSurface};
use crate::subsystem::{Subsystem, SubsystemState};
use crate::switching::{SwitchingLaw, SwitchingParameters};

/// Entries of `Ahat_h` that adapt by default (0-based; 1-based: a_h21, a_h22, a_h23).
pub const HS_ADAPTED_ENTRIES: [(usize, usize); 3] = [(1, 0), (1, 1), (1, 2)];
/// Entries of `Ahat_v` that adapt by default (0-based; 1-based: a_v22, a_v23, a_v25, a_v55).
pub const VS_ADAPTED_ENTRIES: [(usize, usize); 4] = [(1, 1), (1, 2), (1, 4), (4, 4)];

/// The tuning of one subsystem: its law and its identifier gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubsystemTuning<const N: usize> {
    /// Sliding surface, switching law and output limits.
    pub law: FiscLaw<N>,
    /// Adaptation gain `gamma`.
    pub gamma: f64,
    /// Identifier pole `lambda` (1/s).
    pub lambda: f64,
}

/// Everything the controller is configured with (the FMU's parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Elevation subsystem (HS).
    pub hs: SubsystemTuning<4>,
    /// Azimuth subsystem (VS).
    pub vs: SubsystemTuning<5>,
    /// The nominal plant: `B_h`, `B_v` and `Ahat(0)`.
    pub nominal: NominalPlant,
    /// Option `adapt`: false freezes both `Ahat` at the nominal Jacobians.
    pub adapt: bool,
    /// Option `adapt_full_matrix`: adapt every entry instead of the masked ones.
    pub adapt_full_matrix: bool,
    /// Option `velocity_reference`: track `r'` on the velocity state too.
    pub velocity_reference: bool,
}

impl Default for ControllerConfig {
    /// The paper preset: Section 5 and Table 1 of the paper, docs/model.md sections 4-5.
    fn default() -> Self {
        let switching = SwitchingParameters {
            law: SwitchingLaw::TakagiSugeno,
            w: 1.0,
            phi: 0.09,
        };
        Self {
            hs: SubsystemTuning {
                law: FiscLaw {
                    surface: SlidingSurface {
                        alpha1: SVector::<f64, 4>::new(0.7, 0.14, 1.0, 1.8),
                        alpha2: SVector::<f64, 4>::new(0.7, 0.1, 0.0, 0.0),
                    },
                    switching,
                    u_min: -1.0,
                    u_max: 1.0,
                },
                gamma: 20.0,
                lambda: 5.0,
            },
            vs: SubsystemTuning {
                law: FiscLaw {
                    surface: SlidingSurface {
                        alpha1: SVector::<f64, 5>::from([0.05, 0.4, 0.1, 0.8, 1.0]),
                        alpha2: SVector::<f64, 5>::from([0.85, 1.2, 0.0, 0.0, 0.0]),
                    },
                    switching,
                    u_min: -1.0,
                    u_max: 1.0,
                },
                gamma: 20.0,
                lambda: 5.0,
            },
            nominal: NominalPlant::default(),
            adapt: true,
            adapt_full_matrix: false,
            velocity_reference: false,
        }
    }
}

/// The controller's inputs at one communication point.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControllerInputs {
    /// The measured plant state `x1..x9`.
    pub x: [f64; 9],
    /// Elevation reference `psi_ref` and its derivatives.
    pub psi: Reference,
    /// Azimuth reference `phi_ref` and its derivatives.
    pub phi: Reference,
}

impl ControllerInputs {
    /// `X_h = [x1..x4]`.
    pub fn hs_state(&self) -> SVector<f64, 4> {
        SVector::<f64, 4>::from_column_slice(&self.x[..4])
    }

    /// `X_v = [x5..x9]`.
    pub fn vs_state(&self) -> SVector<f64, 5> {
        SVector::<f64, 5>::from_column_slice(&self.x[4..])
    }

    /// True when every input is a finite number.
    pub fn all_finite(&self) -> bool {
        let reference =
            |r: &Reference| r.value.is_finite() && r.rate.is_finite() && r.acceleration.is_finite();
        self.x.iter().all(|v| v.is_finite()) && reference(&self.psi) && reference(&self.phi)
    }
}

/// The internal state of the controller: 59 numbers (z 4+5, Xhat 4+5, Ahat 16+25) and whether
/// `Xhat` still waits for its first measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState {
    /// Elevation: `z_h`, `Xhat_h`, `Ahat_h` (4 + 4 + 16).
    pub hs: SubsystemState<4>,
    /// Azimuth: `z_v`, `Xhat_v`, `Ahat_v` (5 + 5 + 25).
    pub vs: SubsystemState<5>,
    /// True until the first step: that step sets `Xhat(0)` to the measured X (docs/model.md
    /// section 4) before integrating.
    pub awaiting_first_measurement: bool,
}

impl ControllerState {
    /// The number of continuous internal states.
    pub const LEN: usize = SubsystemState::<4>::LEN + SubsystemState::<5>::LEN;

    /// The 59 internal states: HS `z, Xhat, Ahat`, then VS `z, Xhat, Ahat` (matrices
    /// column-major).
    pub fn to_array(&self) -> [f64; Self::LEN] {
        let mut out = [0.0; Self::LEN];
        let rest = self.hs.write_into(&mut out);
        self.vs.write_into(rest);
        out
    }

    /// Sets the 59 internal states from [`Self::to_array`]'s layout.
    pub fn set_from_array(&mut self, values: &[f64; Self::LEN]) {
        let rest = self.hs.read_from(values);
        self.vs.read_from(rest);
    }

    /// True when every internal state is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

/// The outputs of both subsystems at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControllerOutputs {
    /// Elevation: `u1 = hs.limited`, `sigma_h`, `ufs_h`.
    pub hs: LawEvaluation,
    /// Azimuth: `u2 = vs.limited`, `sigma_v`, `ufs_v`.
    pub vs: LawEvaluation,
}

impl ControllerConfig {
    /// The adaptation mode the two options select.
    pub fn adaptation(&self) -> Adaptation {
        Adaptation::from_options(self.adapt, self.adapt_full_matrix)
    }

    /// The elevation subsystem as configured.
    pub fn hs_subsystem(&self) -> Subsystem<4> {
        Subsystem {
            law: self.hs.law,
            identifier: Identifier {
                gamma: self.hs.gamma,
                lambda: self.hs.lambda,
                mask: self.adaptation().mask(&HS_ADAPTED_ENTRIES),
                input_vector: self.nominal.elevation_input_vector(),
            },
            velocity_reference: self.velocity_reference,
        }
    }

    /// The azimuth subsystem as configured.
    pub fn vs_subsystem(&self) -> Subsystem<5> {
        Subsystem {
            law: self.vs.law,
            identifier: Identifier {
                gamma: self.vs.gamma,
                lambda: self.vs.lambda,
                mask: self.adaptation().mask(&VS_ADAPTED_ENTRIES),
                input_vector: self.nominal.azimuth_input_vector(),
            },
            velocity_reference: self.velocity_reference,
        }
    }

    /// The state at the start of a run: `z = 0`, `Ahat` = the nominal Jacobians, `Xhat` = `x`
    /// for now (replaced by the measurement at the first step).
    pub fn initial_state(&self, x: &[f64; 9]) -> ControllerState {
        let inputs = ControllerInputs {
            x: *x,
            ..ControllerInputs::default()
        };
        ControllerState {
            hs: SubsystemState::initial(inputs.hs_state(), self.nominal.elevation_jacobian()),
            vs: SubsystemState::initial(inputs.vs_state(), self.nominal.azimuth_jacobian()),
            awaiting_first_measurement: true,
        }
    }

    /// The outputs for `inputs` and `state` (pure; direct feedthrough of the inputs).
    pub fn outputs(&self, state: &ControllerState, inputs: &ControllerInputs) -> ControllerOutputs {
        ControllerOutputs {
            hs: self
                .hs_subsystem()
                .control(&state.hs, &inputs.hs_state(), &inputs.psi),
            vs: self
                .vs_subsystem()
                .control(&state.vs, &inputs.vs_state(), &inputs.phi),
        }
    }

    /// One controller step of length `h` (docs/model.md section 6): computes the outputs `u_k`
    /// for `inputs` and `state`, then advances `state` by forward Euler with the inputs and
    /// `u_k` (the limited outputs) held. Returns the `u_k` it used.
    pub fn advance(
        &self,
        state: &mut ControllerState,
        inputs: &ControllerInputs,
        h: f64,
    ) -> ControllerOutputs {
        let outputs = self.outputs(state, inputs);
        self.advance_with(state, inputs, &outputs, h);
        outputs
    }

    /// [`ControllerConfig::advance`] with the outputs already computed for these `inputs` and
    /// `state` (by [`ControllerConfig::outputs`]): the law is not evaluated a second time.
    pub fn advance_with(
        &self,
        state: &mut ControllerState,
        inputs: &ControllerInputs,
        outputs: &ControllerOutputs,
        h: f64,
    ) {
        let (x_h, x_v) = (inputs.hs_state(), inputs.vs_state());
        if state.awaiting_first_measurement {
            state.hs.estimate.state = x_h;
            state.vs.estimate.state = x_v;
            state.awaiting_first_measurement = false;
        }
        self.hs_subsystem()
            .advance(&mut state.hs, &x_h, &inputs.psi, outputs.hs.limited, h);
        self.vs_subsystem()
            .advance(&mut state.vs, &x_v, &inputs.phi, outputs.vs.limited, h);
    }

    /// The rates of the 59 internal states ([`ControllerState::to_array`]'s layout) for `inputs`,
    /// `state` and the outputs computed for them: the continuous-time law, whose forward-Euler
    /// step is [`ControllerConfig::advance_with`].
    pub fn rates(
        &self,
        state: &ControllerState,
        inputs: &ControllerInputs,
        outputs: &ControllerOutputs,
        out: &mut [f64; ControllerState::LEN],
    ) {
        let (x_h, x_v) = (inputs.hs_state(), inputs.vs_state());
        let hs = self
            .hs_subsystem()
            .rates(&state.hs, &x_h, &inputs.psi, outputs.hs.limited);
        let vs = self
            .vs_subsystem()
            .rates(&state.vs, &x_v, &inputs.phi, outputs.vs.limited);
        let rest = hs.write_into(out);
        vs.write_into(rest);
    }

    /// Checks the configuration as a whole; the error lists every problem found, each naming
    /// the FMU parameter (e.g. "Phi_h must be positive, got 0").
    /// The directional derivatives of [`ControllerConfig::outputs`] (`at`: their values at
    /// `state`, `inputs`) along `d_state` and `d_inputs`: exact, the branch evaluated at a
    /// limit or a rule breakpoint (docs/model.md section 6.6).
    pub fn outputs_tangent(
        &self,
        state: &ControllerState,
        inputs: &ControllerInputs,
        at: &ControllerOutputs,
        d_state: &ControllerState,
        d_inputs: &ControllerInputs,
    ) -> ControllerOutputs {
        ControllerOutputs {
            hs: self.hs_subsystem().control_tangent(
                &state.hs,
                &inputs.hs_state(),
                &inputs.psi,
                &at.hs,
                &d_state.hs,
                &d_inputs.hs_state(),
                &d_inputs.psi,
            ),
            vs: self.vs_subsystem().control_tangent(
                &state.vs,
                &inputs.vs_state(),
                &inputs.phi,
                &at.vs,
                &d_state.vs,
                &d_inputs.vs_state(),
                &d_inputs.phi,
            ),
        }
    }

    /// The directional derivatives of [`ControllerConfig::rates`] along `d_state`, `d_inputs`
    /// and `d_outputs` (the outputs' own directional derivatives, of which the rates see the
    /// limited `u`), in the same layout.
    pub fn rates_tangent(
        &self,
        state: &ControllerState,
        inputs: &ControllerInputs,
        d_state: &ControllerState,
        d_inputs: &ControllerInputs,
        d_outputs: &ControllerOutputs,
        out: &mut [f64; ControllerState::LEN],
    ) {
        let hs = self.hs_subsystem().rates_tangent(
            &state.hs,
            &inputs.hs_state(),
            &d_state.hs,
            &d_inputs.hs_state(),
            &d_inputs.psi,
            d_outputs.hs.limited,
        );
        let vs = self.vs_subsystem().rates_tangent(
            &state.vs,
            &inputs.vs_state(),
            &d_state.vs,
            &d_inputs.vs_state(),
            &d_inputs.phi,
            d_outputs.vs.limited,
        );
        let rest = hs.write_into(out);
        vs.write_into(rest);
    }

    pub fn validate(&self) -> Result<(), String> {
        let mut problems = Vec::new();
        check_subsystem(
            &mut problems,
            &self.hs,
            &SubsystemNames::HS,
            self.hs_subsystem().identifier.input_vector,
        );
        check_subsystem(
            &mut problems,
            &self.vs,
            &SubsystemNames::VS,
            self.vs_subsystem().identifier.input_vector,
        );
        check_nominal_plant(&mut problems, &self.nominal);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }
}

/// A controller: its configuration and its internal state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecentralizedController {
    /// What the controller is configured with.
    pub config: ControllerConfig,
    /// What it integrates.
    pub state: ControllerState,
}

impl DecentralizedController {
    /// A controller at the start of a run, with `Xhat` to be taken from the first measurement.
    pub fn new(config: ControllerConfig) -> Self {
        Self {
            state: config.initial_state(&[0.0; 9]),
            config,
        }
    }

    /// Restarts the run: `z = 0`, `Ahat` = the nominal Jacobians of the current configuration,
    /// `Xhat` from the next measurement.
    pub fn reset(&mut self, x: &[f64; 9]) {
        self.state = self.config.initial_state(x);
    }

    /// The outputs for `inputs` (pure).
    pub fn outputs(&self, inputs: &ControllerInputs) -> ControllerOutputs {
        self.config.outputs(&self.state, inputs)
    }

    /// One step of length `h` with `inputs` held; returns the outputs applied over the step.
    pub fn step(&mut self, inputs: &ControllerInputs, h: f64) -> ControllerOutputs {
        self.config.advance(&mut self.state, inputs, h)
    }

    /// The current `Ahat_h`.
    pub fn hs_system_matrix(&self) -> SMatrix<f64, 4, 4> {
        self.state.hs.estimate.system_matrix
    }

    /// The current `Ahat_v`.
    pub fn vs_system_matrix(&self) -> SMatrix<f64, 5, 5> {
        self.state.vs.estimate.system_matrix
    }
}

/// The FMU names of one subsystem's parameters, for messages.
struct SubsystemNames {
    label: &'static str,
    input: &'static str,
    alpha1: &'static str,
    last_alpha1: &'static str,
    time_constant: &'static str,
    w: &'static str,
    phi: &'static str,
    gamma: &'static str,
    lambda: &'static str,
    u_min: &'static str,
    u_max: &'static str,
}

impl SubsystemNames {
    const HS: SubsystemNames = SubsystemNames {
        label: "elevation subsystem (HS)",
        input: "u1",
        alpha1: "alpha1_h",
        last_alpha1: "alpha1_h[4]",
        time_constant: "T1",
        w: "W_h",
        phi: "Phi_h",
        gamma: "gamma_h",
        lambda: "lambda_h",
        u_min: "u1_min",
        u_max: "u1_max",
    };
    const VS: SubsystemNames = SubsystemNames {
        label: "azimuth subsystem (VS)",
        input: "u2",
        alpha1: "alpha1_v",
        last_alpha1: "alpha1_v[4]",
        time_constant: "T2",
        w: "W_v",
        phi: "Phi_v",
        gamma: "gamma_v",
        lambda: "lambda_v",
        u_min: "u2_min",
        u_max: "u2_max",
    };
}

/// Appends the problems of one subsystem's tuning (NaN fails every check).
fn check_subsystem<const N: usize>(
    problems: &mut Vec<String>,
    tuning: &SubsystemTuning<N>,
    names: &SubsystemNames,
    input_vector: SVector<f64, N>,
) {
    let law = &tuning.law;
    if !is_positive_and_finite(law.switching.phi) {
        problems.push(format!(
            "{} must be positive and finite, got {}",
            names.phi, law.switching.phi
        ));
    }
    if !is_non_negative_and_finite(law.switching.w) {
        problems.push(format!(
            "{} must be non-negative and finite, got {}",
            names.w, law.switching.w
        ));
    }
    if !is_non_negative_and_finite(tuning.gamma) {
        problems.push(format!(
            "{} must be non-negative and finite, got {}",
            names.gamma, tuning.gamma
        ));
    }
    if !is_positive_and_finite(tuning.lambda) {
        problems.push(format!(
            "{} must be positive and finite (A_m = -lambda I must be stable), got {}",
            names.lambda, tuning.lambda
        ));
    }
    if law.u_min > law.u_max || law.u_min.is_nan() || law.u_max.is_nan() {
        problems.push(format!(
            "{} = {} must not exceed {} = {}",
            names.u_min, law.u_min, names.u_max, law.u_max
        ));
    }
    let input_gain = law.surface.input_gain(&input_vector);
    if input_gain == 0.0 || !input_gain.is_finite() {
        problems.push(format!(
            "{}: alpha1 . B = {} / {} = {}: the sliding surface does not see {}, so (3.10) \
             cannot be solved for it; make {} non-zero and finite",
            names.label,
            names.last_alpha1,
            names.time_constant,
            input_gain,
            names.input,
            names.last_alpha1
        ));
    }
    let surface = &law.surface;
    if !surface
        .alpha1
        .iter()
        .chain(surface.alpha2.iter())
        .all(|a| a.is_finite())
    {
        problems.push(format!(
            "{}: the sliding-surface coefficients {} and alpha2 must be finite",
            names.label, names.alpha1
        ));
    }
}

/// Appends the problems of the nominal plant parameters.
fn check_nominal_plant(problems: &mut Vec<String>, nominal: &NominalPlant) {
    let must_be_positive = [
        ("T1", nominal.t1),
        ("T2", nominal.t2),
        ("I_psi", nominal.i_psi),
        ("I_phi", nominal.i_phi),
        ("t_pr", nominal.t_pr),
    ];
    for (name, value) in must_be_positive {
        if !is_positive_and_finite(value) {
            problems.push(format!("{name} must be positive and finite, got {value}"));
        }
    }
    let must_be_finite = [
        ("tau_g", nominal.tau_g),
        ("b_psi", nominal.b_psi),
        ("b1", nominal.b1),
        ("b_phi", nominal.b_phi),
        ("b2", nominal.b2),
    ];
    for (name, value) in must_be_finite {
        if !value.is_finite() {
            problems.push(format!("{name} must be finite, got {value}"));
        }
    }
}

fn is_positive_and_finite(value: f64) -> bool {
    value.is_finite() && value > 0.0
}

fn is_non_negative_and_finite(value: f64) -> bool {
    value.is_finite() && value >= 0.0
}
