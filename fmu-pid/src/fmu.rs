//! The `PID` FMU: the decentralized Ziegler-Nichols PID behind the export layer's [`Model`]
//! trait, with the FISC's variable contract (inputs `x[1]`..`x[9]` and the six references,
//! outputs `u1`, `u2`), so it replaces the FISC in a system with no other change.
//!
//! Time stepping (as the FISC's, design section 6): the outputs at `t_k` are a pure function of
//! the inputs at `t_k` and the integral states `I_k` (direct feedthrough, declared in
//! ModelStructure); `doStep(t_k, h)` advances `I` by one forward-Euler step with those inputs
//! held, under the anti-windup rule of [`crate::law`]. Any positive step size works, and it may
//! change from step to step.
//!
//! Variability: the gains `Kp_*`, `Ti_*`, `Td_*` are **fixed**: they are the design (the
//! Ziegler-Nichols tuning of the nominal plant), and `Kp I/Ti` is what the integral state
//! contributes, so changing `Kp` or `Ti` mid-run would make the output jump (there is no
//! bumpless transfer in the law as specified). The output limits are **tunable**, as the FISC's.

use fmi_export::{
    Causality, DefaultExperimentDeclaration, FmuDeclaration, Model, StateReader, StateWriter,
    UnitDeclaration, Value, Variable, VariableValue,
};

use dual::{Dual, Scalar};

use crate::gains::{PHI_ULTIMATE, PSI_ULTIMATE};
use crate::law::{AxisEvaluation, PidConfig, PidInputs, PidOutputs, PidState};
use crate::presets::preset;

/// Version of the model's part of a serialized FMU state (what `save_internal_state` writes
/// after the variables); bump it when that changes.
const STATE_LAYOUT_VERSION: u32 = 2;

/// The PID controller as an FMU model.
#[derive(Clone, Debug)]
pub struct PidFmu {
    config: PidConfig,
    inputs: PidInputs,
    state: PidState,
    /// False until `initialize`.
    running: bool,
    outputs: PidOutputs,
}

impl PidFmu {
    /// The configuration (gains and limits).
    pub fn config(&self) -> &PidConfig {
        &self.config
    }

    /// The current inputs.
    pub fn inputs(&self) -> &PidInputs {
        &self.inputs
    }

    /// The integral states.
    pub fn state(&self) -> &PidState {
        &self.state
    }

    /// The law's outputs as of the last `compute_outputs` (a step does not refresh them).
    pub fn outputs(&self) -> &PidOutputs {
        &self.outputs
    }

    /// True once `initialize` has run.
    pub fn is_running(&self) -> bool {
        self.running
    }

    /// Sets the start values of the named preset (see [`crate::presets`]) through the
    /// declaration's setters, as a tool would; the caller validates afterwards.
    pub fn apply_preset(&mut self, name: &str) -> Result<(), String> {
        let values = preset(name).ok_or_else(|| format!("no preset named {name:?}"))?;
        for &(variable_name, value) in values {
            self.set_by_name(variable_name, value)?;
        }
        Ok(())
    }

    /// Sets one settable Real variable (a parameter or an input) by name (through the export
    /// layer's [`fmi_export::set_by_name`]).
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<(), String> {
        fmi_export::set_by_name(self, name, VariableValue::Real(value))
    }

    /// The name and value of the first input that is not finite, if any.
    fn first_non_finite_input(&self) -> Option<(&'static str, f64)> {
        DECLARATION
            .variables
            .iter()
            .filter(|variable| variable.causality == Causality::Input)
            .find_map(|variable| match variable.value {
                Value::Real { get, .. } if !get(self).is_finite() => {
                    Some((variable.name, get(self)))
                }
                _ => None,
            })
    }
}

/// The Ziegler-Nichols gains of the CE150 at `psi = 0.5 rad` (`crate::gains`) with limits
/// `[-1, 1]`.
fn default_config() -> PidConfig {
    PidConfig {
        psi: PSI_ULTIMATE.classic_pid(-1.0, 1.0),
        phi: PHI_ULTIMATE.classic_pid(-1.0, 1.0),
    }
}

impl Model for PidFmu {
    fn declaration() -> &'static FmuDeclaration<Self> {
        &DECLARATION
    }

    fn new() -> Self {
        let mut model = Self {
            config: default_config(),
            inputs: PidInputs::default(),
            state: PidState::default(),
            running: false,
            outputs: PidOutputs::default(),
        };
        model.compute_outputs();
        model
    }

    fn validate(&self) -> Result<(), String> {
        self.config
            .validate()
            .map_err(|problems| format!("invalid PID parameters: {problems}"))
    }

    /// `I(0) = 0` on both axes.
    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        self.state = PidState::default();
        self.running = true;
        self.compute_outputs();
        Ok(())
    }

    fn compute_outputs(&mut self) {
        self.outputs = self.config.outputs(&self.state, &self.inputs);
    }

    /// Forward-mode differentiation of the same law (Co-Simulation: the outputs with respect
    /// to the inputs, the integral states held): [`AxisPid::evaluate`] on dual numbers with
    /// `direction`'s inputs as their derivative parts. At a limit the limited output's
    /// derivative is 0 (the branch taken); the integral states `int_e_*` do not move with the
    /// inputs within a communication point (the anti-windup switch acts on the step, not here).
    fn directional_derivative(&self, direction: &mut Self, dx: &mut [f64]) -> Result<(), String> {
        let _ = dx;
        let (at, along) = (&self.inputs, &direction.inputs);
        let dual = |value: f64, derivative: f64| Dual::new(value, derivative);
        let tangent = |e: AxisEvaluation<Dual>| AxisEvaluation {
            error: e.error.derivative,
            raw: e.raw.derivative,
            limited: e.limited.derivative,
        };
        let psi = self.config.psi.evaluate(
            dual(at.psi.value, along.psi.value),
            dual(at.x[0], along.x[0]),
            dual(at.x[1], along.x[1]),
            Dual::constant(self.state.psi),
        );
        let phi = self.config.phi.evaluate(
            dual(at.phi.value, along.phi.value),
            dual(at.x[4], along.x[4]),
            dual(at.x[5], along.x[5]),
            Dual::constant(self.state.phi),
        );
        direction.outputs = PidOutputs {
            psi: tangent(psi),
            phi: tangent(phi),
        };
        direction.state = PidState::default();
        Ok(())
    }

    /// The law is time-invariant: `time` is not used. Steps with the outputs of the last
    /// `compute_outputs` (the export layer always calls it first; call it first when driving the
    /// model from Rust). Fails, leaving the model as it was, for a non-positive or non-finite
    /// step, a non-finite input, or an integral that would become non-finite.
    fn do_step(&mut self, _time: f64, step: f64) -> Result<(), String> {
        if !self.running {
            return Err("PID: do_step before initialization".to_string());
        }
        if !(step.is_finite() && step > 0.0) {
            return Err(format!(
                "PID: the communication step must be positive and finite, got {step}"
            ));
        }
        // The cheap check first: the named search runs only to word the error.
        if !self.inputs.all_finite()
            && let Some((name, value)) = self.first_non_finite_input()
        {
            return Err(format!("PID: input {name} is {value}, not a finite number"));
        }
        let mut state = self.state;
        self.config.advance_with(&mut state, &self.outputs, step);
        if !state.is_finite() {
            return Err(format!(
                "PID: the integral state would become non-finite with step {step}; the step is \
                 refused"
            ));
        }
        self.state = state;
        Ok(())
    }

    /// Layout (after the variables, which the export layer saves: parameters and inputs):
    /// layout version, the running flag and the two integral states.
    fn save_internal_state(&self, out: &mut StateWriter) {
        out.u32(STATE_LAYOUT_VERSION);
        out.bool(self.running);
        out.f64s(&self.state.to_array());
    }

    fn load_internal_state(&mut self, input: &mut StateReader<'_>) -> Result<(), String> {
        let version = input.u32()?;
        if version != STATE_LAYOUT_VERSION {
            return Err(format!(
                "PID state layout version {version} is not the supported {STATE_LAYOUT_VERSION}"
            ));
        }
        self.running = input.bool()?;
        let mut integrals = [0.0; PidState::LEN];
        input.f64s(&mut integrals)?;
        self.state = PidState::from_array(&integrals);
        self.compute_outputs();
        Ok(())
    }

    /// The integral states must be finite, as every step leaves them (`do_step` refuses a step
    /// that would not): a restored state is checked by the same rule.
    fn validate_internal_state(&self) -> Result<(), String> {
        if self.state.psi.is_finite() && self.state.phi.is_finite() {
            Ok(())
        } else {
            Err("the PID's integral states int_e_psi, int_e_phi must be finite".to_string())
        }
    }
}

/// A Real variable of this model on a field path (the export layer's `real_variable!`).
macro_rules! real {
    ($($arguments:tt)+) => {
        fmi_export::real_variable!(PidFmu; $($arguments)+)
    };
}

/// The inputs the elevation law reads at once.
const PSI_LAW_INPUTS: &[&str] = &["x[1]", "x[2]", "psi_ref"];
/// The inputs the elevation error reads.
const PSI_ERROR_INPUTS: &[&str] = &["x[1]", "psi_ref"];
/// The inputs the azimuth law reads at once.
const PHI_LAW_INPUTS: &[&str] = &["x[5]", "x[6]", "phi_ref"];
/// The inputs the azimuth error reads.
const PHI_ERROR_INPUTS: &[&str] = &["x[5]", "phi_ref"];

/// `min` of the parameters that may not be negative.
const NON_NEGATIVE: Option<f64> = Some(0.0);

static VARIABLES: &[Variable<PidFmu>] = &[
    // Inputs: the FISC's, with the same value references.
    real!(input "x[1]", 1, Some("rad"), "Measured elevation angle psi (x1)", inputs.x[0]),
    real!(input "x[2]", 2, Some("rad/s"), "Measured elevation rate dpsi/dt (x2): the D term",
          inputs.x[1]),
    real!(input "x[3]", 3, Some("MU"), "Main-motor state x3 (not used by the PID)", inputs.x[2]),
    real!(input "x[4]", 4, Some("MU"), "Main-motor state x4 (not used by the PID)", inputs.x[3]),
    real!(input "x[5]", 5, Some("rad"), "Measured azimuth angle phi (x5)", inputs.x[4]),
    real!(input "x[6]", 6, Some("rad/s"), "Measured azimuth rate dphi/dt (x6): the D term",
          inputs.x[5]),
    real!(input "x[7]", 7, Some("MU"), "Tail-motor state x7 (not used by the PID)", inputs.x[6]),
    real!(input "x[8]", 8, Some("MU"), "Tail-motor state x8 (not used by the PID)", inputs.x[7]),
    real!(input "x[9]", 9, Some("N.m"),
          "Main-rotor reaction torque on the azimuth axis x9 (not used by the PID)",
          inputs.x[8]),
    real!(input "psi_ref", 10, Some("rad"), "Elevation reference", inputs.psi.value),
    real!(input "dpsi_ref", 11, Some("rad/s"),
          "Time derivative of the elevation reference (not used: D acts on the measured rate)",
          inputs.psi.rate),
    real!(input "ddpsi_ref", 12, Some("rad/s2"),
          "Second time derivative of the elevation reference (not used by the PID)",
          inputs.psi.acceleration),
    real!(input "phi_ref", 13, Some("rad"), "Azimuth reference", inputs.phi.value),
    real!(input "dphi_ref", 14, Some("rad/s"),
          "Time derivative of the azimuth reference (not used: D acts on the measured rate)",
          inputs.phi.rate),
    real!(input "ddphi_ref", 15, Some("rad/s2"),
          "Second time derivative of the azimuth reference (not used by the PID)",
          inputs.phi.acceleration),
    // Outputs.
    real!(output "u1", 101, Some("MU"), PSI_LAW_INPUTS,
          "Main-rotor command: the elevation PID, limited to [u1_min, u1_max]",
          outputs.psi.limited),
    real!(output "u2", 102, Some("MU"), PHI_LAW_INPUTS,
          "Tail-rotor command: the azimuth PID, limited to [u2_min, u2_max]",
          outputs.phi.limited),
    real!(output "e_psi", 103, Some("rad"), PSI_ERROR_INPUTS,
          "Elevation error e_psi = psi_ref - x[1]", outputs.psi.error),
    real!(output "e_phi", 104, Some("rad"), PHI_ERROR_INPUTS,
          "Azimuth error e_phi = phi_ref - x[5]", outputs.phi.error),
    real!(output "u1_raw", 105, Some("MU"), PSI_LAW_INPUTS,
          "Elevation PID before the limits: Kp_psi (e_psi + int_e_psi/Ti_psi) - Kp_psi Td_psi x[2]",
          outputs.psi.raw),
    real!(output "u2_raw", 106, Some("MU"), PHI_LAW_INPUTS,
          "Azimuth PID before the limits: Kp_phi (e_phi + int_e_phi/Ti_phi) - Kp_phi Td_phi x[6]",
          outputs.phi.raw),
    real!(output "int_e_psi", 107, Some("rad.s"), &[],
          "Integral state I of the elevation PID (integral of e_psi with anti-windup)",
          state.psi),
    real!(output "int_e_phi", 108, Some("rad.s"), &[],
          "Integral state I of the azimuth PID (integral of e_phi with anti-windup)",
          state.phi),
    // Gains (fixed): defaults from the Ziegler-Nichols tuning of the plant FMU (crate::gains).
    real!(parameter Fixed "Kp_psi", 201, Some("MU/rad"), NON_NEGATIVE,
          "Elevation proportional gain (default 0.6 Ku of G_psi at psi = 0.5 rad)",
          config.psi.kp),
    real!(parameter Fixed "Ti_psi", 202, Some("s"), None,
          "Elevation integral time, must be positive (default Tu/2 of G_psi)", config.psi.ti),
    real!(parameter Fixed "Td_psi", 203, Some("s"), NON_NEGATIVE,
          "Elevation derivative time (default Tu/8 of G_psi)", config.psi.td),
    real!(parameter Fixed "Kp_phi", 204, Some("MU/rad"), NON_NEGATIVE,
          "Azimuth proportional gain (default 0.6 Ku of G_phi at psi = 0.5 rad)",
          config.phi.kp),
    real!(parameter Fixed "Ti_phi", 205, Some("s"), None,
          "Azimuth integral time, must be positive (default Tu/2 of G_phi)", config.phi.ti),
    real!(parameter Fixed "Td_phi", 206, Some("s"), NON_NEGATIVE,
          "Azimuth derivative time (default Tu/8 of G_phi)", config.phi.td),
    // Output limits (tunable).
    real!(parameter Tunable "u1_min", 207, Some("MU"), None, "Lower limit of u1",
          config.psi.u_min),
    real!(parameter Tunable "u1_max", 208, Some("MU"), None, "Upper limit of u1",
          config.psi.u_max),
    real!(parameter Tunable "u2_min", 209, Some("MU"), None,
          "Lower limit of u2 (robust preset: -0.4455, the tail torque curve's turning point)",
          config.phi.u_min),
    real!(parameter Tunable "u2_max", 210, Some("MU"), None, "Upper limit of u2",
          config.phi.u_max),
];

/// Exponents of kg, m, s, A, K, mol, cd, rad.
const fn unit(name: &'static str, base: [i32; 8]) -> UnitDeclaration {
    UnitDeclaration {
        name,
        base,
        factor: 1.0,
    }
}

static UNITS: &[UnitDeclaration] = &[
    unit("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
    unit("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
    unit("rad/s2", [0, 0, -2, 0, 0, 0, 0, 1]),
    unit("rad.s", [0, 0, 1, 0, 0, 0, 0, 1]),
    // Machine unit: the normalised actuator signal, dimensionless.
    unit("MU", [0, 0, 0, 0, 0, 0, 0, 0]),
    unit("MU/rad", [0, 0, 0, 0, 0, 0, 0, -1]),
    unit("N.m", [1, 2, -2, 0, 0, 0, 0, 0]),
    unit("s", [0, 0, 1, 0, 0, 0, 0, 0]),
];

static DECLARATION: FmuDeclaration<PidFmu> = FmuDeclaration {
    model_name: "PID",
    model_identifier: "PID",
    description: "Decentralized Ziegler-Nichols PID for the CE150 helicopter (elevation u1, \
                  azimuth u2): the paper's comparison controller",
    author: "CE150-FISC developers",
    version: "0.1.0",
    license: "MIT OR Apache-2.0",
    variables: VARIABLES,
    units: UNITS,
    enumerations: &[],
    default_experiment: DefaultExperimentDeclaration {
        start_time: 0.0,
        stop_time: 50.0,
        step_size: 1e-3,
        tolerance: None,
    },
    documentation_html: DOCUMENTATION_HTML,
    model_exchange: None,
    // Forward-mode differentiation of the same law: `Model::directional_derivative` above.
    provides_directional_derivative: true,
};

/// The model-specific part of `documentation/index.html`.
const DOCUMENTATION_HTML: &str = r#"<h2>PID: decentralized Ziegler-Nichols controller</h2>
<p>The comparison controller of the FISC paper, built as the project's design fixes it: one PID
per axis, elevation <code>psi = x[1]</code> driven by <code>u1</code>, azimuth
<code>phi = x[5]</code> driven by <code>u2</code>. It has the FISC's inputs and main outputs, so
it replaces the FISC in a system with no other change; the inputs it does not read (the motor
states, <code>x[9]</code>, the reference derivatives) are still declared.</p>

<h3>Law, per axis</h3>
<pre>
e     = ref - angle
u_raw = Kp (e + I/Ti) - Kp Td w          w = the measured rate (x[2], x[6])
u     = clip(u_raw, u_min, u_max)
I    += h e     once per communication step, inputs of t_k held, except when
                (u_raw &gt; u_max and e &gt; 0) or (u_raw &lt; u_min and e &lt; 0)
I(0)  = 0
</pre>
<p>The derivative acts on the measured rate (no kick on a reference step, no filter). The
outputs at t<sub>k</sub> follow at once from the inputs at t<sub>k</sub> (direct feedthrough,
declared in ModelStructure) and the two integral states; <code>fmi2DoStep(t, h)</code> advances
those by one forward-Euler step, any positive <code>h</code>, variable from step to step.</p>

<h3>Gains: classic Ziegler-Nichols</h3>
<p><code>Kp = 0.6 Ku</code>, <code>Ti = Tu/2</code>, <code>Td = Tu/8</code>, from the ultimate
gain and period of the two diagonal channels of the Table 2 plant linearized at the trim
psi = 0.5 rad:</p>
<pre>
u1* = larger real root of a1 u^2 + b1 u - tau_g sin(0.5) = 0
u2* = larger real root of a2 u^2 + b2 u - k_r u1*        = 0
G_psi(s) = k1 / ((T1 s + 1)^2 (s^2 + (b_psi/I_psi) s + tau_g cos(0.5)/I_psi)),  k1 = (2 a1 u1* + b1)/I_psi
G_phi(s) = k2 / ((T2 s + 1)^2 (s^2 + (b_phi/I_phi) s)),                         k2 = (2 a2 u2* + b2)/I_phi
arg G(j w_u) = -pi,   Ku = 1/|G(j w_u)|,   Tu = 2 pi / w_u
</pre>
<p>Computed when the FMU is instantiated (bisection on the unwrapped phase), not copied:
psi Ku = 0.2538, Tu = 1.764 s; phi Ku = 1.3995, Tu = 3.445 s. The gains are fixed parameters
(the start values below are those computed gains); the output limits are tunable.</p>

<h3>Presets</h3>
<p>Start-value files in <code>resources/</code> (SSP 1.0 <code>.ssv</code>):</p>
<ul>
<li><b>paper</b> (<code>paper.ssv</code>, the defaults): u1 and u2 limited to [-1, 1].</li>
<li><b>robust</b> (<code>robust.ssv</code>): u2_min = -0.4455, the turning point
-b2/(2 a2) of the tail torque curve, below which the tail rotor loses authority.</li>
</ul>
<p>What to expect on a 0.5 rad step on both axes: it settles, with far more azimuth overshoot
than the FISC (around 100 %); that is the paper's point.</p>
"#;
