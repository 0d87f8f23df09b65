//! A small model for the export layer's own tests: a first-order lag `dy/dt = (k u - y)/tau`,
//! integrated exactly over each step, with a tunable gain, a fixed time constant, an enumeration
//! and a boolean. It exercises every kind of variable the declaration supports.
#![allow(dead_code)]
#![allow(clippy::panic_in_result_fn)] // tests: a panic is a failed test, slices index known ASCII

use fmi_export::*;

#[derive(Clone, Debug, PartialEq)]
pub struct Lag {
    pub k: f64,
    pub tau: f64,
    pub u: f64,
    pub y: f64,
    pub mode: i32,
    pub frozen: bool,
    pub steps: i32,
}

pub const VR_K: u32 = 0;
pub const VR_TAU: u32 = 1;
pub const VR_U: u32 = 2;
pub const VR_Y: u32 = 3;
pub const VR_Y2: u32 = 4;
pub const VR_MODE: u32 = 0;
pub const VR_STEPS: u32 = 1;
pub const VR_FROZEN: u32 = 0;

static VARIABLES: [Variable<Lag>; 8] = [
    Variable {
        name: "k",
        value_reference: VR_K,
        description: "gain",
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: None,
        value: Value::Real {
            unit: None,
            min: Some(-10.0),
            max: Some(10.0),
            get: |m| m.k,
            set: Some(|m, v| m.k = v),
        },
        depends_on: &[],
    },
    Variable {
        name: "tau",
        value_reference: VR_TAU,
        description: "time constant",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: None,
        value: Value::Real {
            unit: Some("s"),
            min: None,
            max: None,
            get: |m| m.tau,
            set: Some(|m, v| m.tau = v),
        },
        depends_on: &[],
    },
    Variable {
        name: "u",
        value_reference: VR_U,
        description: "input",
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        value: Value::Real {
            unit: None,
            min: None,
            max: None,
            get: |m| m.u,
            set: Some(|m, v| m.u = v),
        },
        depends_on: &[],
    },
    Variable {
        name: "y",
        value_reference: VR_Y,
        description: "state, its start value is the initial state",
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Exact),
        value: Value::Real {
            unit: None,
            min: None,
            max: None,
            get: |m| m.y,
            set: Some(|m, v| m.y = v),
        },
        depends_on: &[],
    },
    Variable {
        name: "y_plus_u",
        value_reference: VR_Y2,
        description: "direct feedthrough",
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: None,
        value: Value::Real {
            unit: None,
            min: None,
            max: None,
            get: |m| m.y + m.u,
            set: None,
        },
        depends_on: &["u"],
    },
    Variable {
        name: "mode",
        value_reference: VR_MODE,
        description: "an enumeration",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: None,
        value: Value::Enumeration {
            type_name: "Mode",
            get: |m| m.mode,
            set: Some(|m, v| m.mode = v),
        },
        depends_on: &[],
    },
    Variable {
        name: "steps",
        value_reference: VR_STEPS,
        description: "steps taken",
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: None,
        value: Value::Integer {
            min: None,
            max: None,
            get: |m| m.steps,
            set: None,
        },
        depends_on: &[],
    },
    Variable {
        name: "frozen",
        value_reference: VR_FROZEN,
        description: "hold y",
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: None,
        value: Value::Boolean {
            get: |m| m.frozen,
            set: Some(|m, v| m.frozen = v),
        },
        depends_on: &[],
    },
];

static DECLARATION: FmuDeclaration<Lag> = FmuDeclaration {
    model_name: "Lag",
    model_identifier: "Lag",
    description: "first-order lag",
    author: "tests",
    version: "1",
    license: "MIT",
    variables: &VARIABLES,
    units: &[UnitDeclaration {
        name: "s",
        base: [0, 0, 1, 0, 0, 0, 0, 0],
        factor: 1.0,
    }],
    enumerations: &[EnumerationDeclaration {
        name: "Mode",
        description: "a mode",
        items: &[("a", 1, "first"), ("b", 2, "second")],
    }],
    default_experiment: DefaultExperimentDeclaration {
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.1,
        tolerance: None,
    },
    documentation_html: "<p>lag</p>",
    model_exchange: None,
    provides_directional_derivative: false,
};

impl Model for Lag {
    fn declaration() -> &'static FmuDeclaration<Self> {
        &DECLARATION
    }
    fn new() -> Self {
        Lag {
            k: 2.0,
            tau: 0.5,
            u: 0.0,
            y: 0.0,
            mode: 1,
            frozen: false,
            steps: 0,
        }
    }
    fn validate(&self) -> Result<(), String> {
        if self.tau.is_nan() || self.tau <= 0.0 {
            return Err(format!("tau must be positive, got {}", self.tau));
        }
        if self.k == 0.0 {
            return Err("k must not be zero".to_string());
        }
        Ok(())
    }
    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _time: f64, step: f64) -> Result<(), String> {
        if self.u == 666.0 {
            panic!("the test model panics on u = 666");
        }
        if !self.frozen {
            let target = self.k * self.u;
            self.y = target + (self.y - target) * (-step / self.tau).exp();
        }
        self.steps += 1;
        Ok(())
    }
    /// What no variable with a setter holds: the output and the step counter.
    fn save_internal_state(&self, out: &mut StateWriter) {
        out.f64(self.y);
        out.i32(self.steps);
    }
    fn load_internal_state(&mut self, input: &mut StateReader<'_>) -> Result<(), String> {
        self.y = input.f64()?;
        self.steps = input.i32()?;
        Ok(())
    }
}
