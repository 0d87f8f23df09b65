//! In-process units for the master tests: a first-order lag plant and a PI controller whose
//! closed-loop discrete solutions the tests compute by hand, plus discrete-valued units. Every
//! call is logged, so the tests can check the call sequence.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::panic_in_result_fn)] // tests: a panic is a failed test, slices index known ASCII

use std::sync::{Arc, Mutex};

use cosim_master::{CoSimulationUnit, UnitError};
use model_description::ModelDescription;

use crate::system_support::{VarExt, model, var};

/// A shared call log: "component.call" entries.
#[derive(Clone, Default)]
pub struct Log(pub Arc<Mutex<Vec<String>>>);

impl Log {
    pub fn push(&self, entry: String) {
        self.0.lock().unwrap().push(entry);
    }
    pub fn entries(&self) -> Vec<String> {
        self.0.lock().unwrap().clone()
    }
}

/// x_{k+1} = a x_k + (1 - a) gain u_k with a = exp(-h / T): the exact discretization of
/// T x' = -x + gain u with u held. vr 1 = u (input), 2 = y = x (output, no feedthrough),
/// 3 = gain (parameter), 4 = x0 (initial state, a parameter).
pub struct Lag {
    pub name: &'static str,
    pub time_constant: f64,
    pub gain: f64,
    pub x: f64,
    pub u: f64,
    pub log: Log,
    /// do_step fails from this time on.
    pub fail_from: Option<f64>,
    pub panic_from: Option<f64>,
}

impl Lag {
    pub fn new(name: &'static str, time_constant: f64, log: &Log) -> Self {
        Self {
            name,
            time_constant,
            gain: 1.0,
            x: 0.0,
            u: 0.0,
            log: log.clone(),
            fail_from: None,
            panic_from: None,
        }
    }

    pub fn model_description() -> ModelDescription {
        model(
            "Lag",
            vec![
                var("u", 1).input().real(0.0),
                var("y", 2).output().real(0.0),
                var("gain", 3).parameter().real(1.0),
                var("x0", 4).parameter().real(0.0),
            ],
            &[("y", Some(&[]))],
        )
    }
}

impl CoSimulationUnit for Lag {
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), UnitError> {
        self.log
            .push(format!("{}.setup_experiment({start}, {stop:?})", self.name));
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.log
            .push(format!("{}.enter_initialization_mode", self.name));
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.log
            .push(format!("{}.exit_initialization_mode", self.name));
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        self.log.push(format!("{}.set_real{vrs:?}", self.name));
        for (vr, v) in vrs.iter().zip(values) {
            match vr {
                1 => self.u = *v,
                3 => self.gain = *v,
                4 => self.x = *v,
                _ => return Err(UnitError::new(format!("no settable vr {vr}"))),
            }
        }
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), UnitError> {
        self.log.push(format!("{}.get_real{vrs:?}", self.name));
        for (vr, v) in vrs.iter().zip(values) {
            *v = match vr {
                1 => self.u,
                2 => self.x,
                _ => return Err(UnitError::new(format!("no vr {vr}"))),
            };
        }
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        self.log.push(format!("{}.do_step({t}, {h})", self.name));
        if self.fail_from.is_some_and(|f| t >= f) {
            return Err(UnitError::new("the plant refuses to step"));
        }
        if self.panic_from.is_some_and(|f| t >= f) {
            panic!("the plant panics");
        }
        let a = (-h / self.time_constant).exp();
        self.x = a * self.x + (1.0 - a) * (self.gain * self.u);
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), UnitError> {
        self.log.push(format!("{}.terminate", self.name));
        Ok(())
    }
}

/// u = K (r - y) + Ki z, z' = r - y (forward Euler over the step, inputs held).
/// vr 1 = y (input), 2 = r (input), 3 = u (output, feedthrough from y and r).
pub struct Pi {
    pub name: &'static str,
    pub k: f64,
    pub ki: f64,
    pub y: f64,
    pub r: f64,
    pub z: f64,
    pub log: Log,
}

impl Pi {
    pub fn new(name: &'static str, k: f64, ki: f64, log: &Log) -> Self {
        Self {
            name,
            k,
            ki,
            y: 0.0,
            r: 0.0,
            z: 0.0,
            log: log.clone(),
        }
    }

    pub fn model_description() -> ModelDescription {
        model(
            "Pi",
            vec![
                var("y", 1).input().real(0.0),
                var("r", 2).input().real(0.0),
                var("u", 3).output().real(0.0),
            ],
            &[("u", Some(&["y", "r"]))],
        )
    }

    pub fn output(&self) -> f64 {
        self.k * (self.r - self.y) + self.ki * self.z
    }
}

impl CoSimulationUnit for Pi {
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), UnitError> {
        self.log
            .push(format!("{}.setup_experiment({start}, {stop:?})", self.name));
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.log
            .push(format!("{}.enter_initialization_mode", self.name));
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.log
            .push(format!("{}.exit_initialization_mode", self.name));
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        self.log.push(format!("{}.set_real{vrs:?}", self.name));
        for (vr, v) in vrs.iter().zip(values) {
            match vr {
                1 => self.y = *v,
                2 => self.r = *v,
                _ => return Err(UnitError::new(format!("no settable vr {vr}"))),
            }
        }
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), UnitError> {
        self.log.push(format!("{}.get_real{vrs:?}", self.name));
        for (vr, v) in vrs.iter().zip(values) {
            *v = match vr {
                1 => self.y,
                2 => self.r,
                3 => self.output(),
                _ => return Err(UnitError::new(format!("no vr {vr}"))),
            };
        }
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        self.log.push(format!("{}.do_step({t}, {h})", self.name));
        self.z += h * (self.r - self.y);
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), UnitError> {
        self.log.push(format!("{}.terminate", self.name));
        Ok(())
    }
}

/// Integer and Boolean outputs: `count` (vr 1) = number of steps taken, `odd` (vr 2) = count is
/// odd. No inputs.
pub struct Counter {
    pub count: i32,
}

impl Counter {
    pub fn model_description() -> ModelDescription {
        model(
            "Counter",
            vec![
                var("count", 1).output().integer(0),
                var("odd", 2).output().boolean(false),
            ],
            &[],
        )
    }
}

impl CoSimulationUnit for Counter {
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        _: f64,
        _: Option<f64>,
    ) -> Result<(), UnitError> {
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
    fn set_real(&mut self, _: &[u32], _: &[f64]) -> Result<(), UnitError> {
        Err(UnitError::new("no Real inputs"))
    }
    fn get_real(&mut self, _: &[u32], _: &mut [f64]) -> Result<(), UnitError> {
        Err(UnitError::new("no Real outputs"))
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), UnitError> {
        assert_eq!(vrs, [1]);
        values[0] = self.count;
        Ok(())
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), UnitError> {
        assert_eq!(vrs, [2]);
        values[0] = self.count % 2 == 1;
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64) -> Result<(), UnitError> {
        self.count += 1;
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
}

/// Integer input `n` (vr 1), Boolean input `flag` (vr 2), Real output `y` = n + 0.5 flag (vr 3),
/// with direct feedthrough.
#[derive(Default)]
pub struct Mixer {
    pub n: i32,
    pub flag: bool,
}

impl Mixer {
    pub fn model_description() -> ModelDescription {
        model(
            "Mixer",
            vec![
                var("n", 1).input().integer(0),
                var("flag", 2).input().boolean(false),
                var("y", 3).output().real(0.0),
            ],
            &[("y", Some(&["n", "flag"]))],
        )
    }
}

impl CoSimulationUnit for Mixer {
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        _: f64,
        _: Option<f64>,
    ) -> Result<(), UnitError> {
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
    fn set_real(&mut self, _: &[u32], _: &[f64]) -> Result<(), UnitError> {
        Err(UnitError::new("no Real inputs"))
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), UnitError> {
        assert_eq!(vrs, [3]);
        values[0] = f64::from(self.n) + if self.flag { 0.5 } else { 0.0 };
        Ok(())
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), UnitError> {
        assert_eq!(vrs, [1]);
        self.n = values[0];
        Ok(())
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), UnitError> {
        assert_eq!(vrs, [2]);
        self.flag = values[0];
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64) -> Result<(), UnitError> {
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
}
