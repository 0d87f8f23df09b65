//! The Model Exchange calls of an [`Instance`] (FMI 2.0.4, section 3.2; FMI 3.0, section 3): time, continuous states,
//! derivatives, event indicators, nominals, and the event and continuous-time modes.
//!
//! Our models have no discrete states and no time events (their laws are continuous in time), so
//! the event iteration ends at its first pass and `fmi2CompletedIntegratorStep` never asks for
//! one; a model with event indicators reports them, and the importer handles the state events.
//! As in Co-Simulation, a failed call changes nothing: a state vector is checked whole (length,
//! finiteness) before it is written, and derivatives are checked finite before they leave.

use super::*;

impl<M: Model> Instance<M> {
    /// The length a state-vector argument must have.
    fn check_state_count(&self, what: &str, n: usize) -> CallResult {
        let nx = self.states.len();
        if n == nx {
            return Ok(());
        }
        Err(CallError::error(format!(
            "{what} = {n}, but this FMU has {nx} continuous states"
        )))
    }

    /// `fmi2GetReal` of a `der(...)` variable (value references after the declared Reals).
    pub(super) fn derivative_variable(&mut self, vr: u32) -> CallResult<f64> {
        let unknown = || Self::unknown("Real", vr);
        let first = self.declaration.derivative_value_reference(0);
        let i = vr
            .checked_sub(first)
            .map(|i| i as usize)
            .filter(|&i| i < self.derivatives.len())
            .ok_or_else(unknown)?;
        let mut derivatives = std::mem::take(&mut self.derivatives);
        self.refresh_outputs();
        let result = self.model.derivatives(&mut derivatives);
        let value = derivatives[i];
        self.derivatives = derivatives;
        result.map_err(CallError::error)?;
        if !value.is_finite() {
            return Err(self.non_finite_derivative(i, value));
        }
        Ok(value)
    }

    #[cold]
    fn non_finite_derivative(&self, i: usize, value: f64) -> CallError {
        let name = self
            .declaration
            .model_exchange
            .as_ref()
            .and_then(|me| me.states.get(i))
            .map_or("?", |state| state.variable);
        CallError::error(format!(
            "\"der({name})\" is {value}: the model computes no finite rate from the current \
             state, inputs and parameters"
        ))
    }

    /// The model's derivatives, after the outputs (a law with feedthrough computes its output
    /// first), checked finite.
    fn compute_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        self.refresh_outputs();
        self.model.derivatives(dx).map_err(CallError::error)?;
        if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
            return Err(self.non_finite_derivative(i, dx[i]));
        }
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        self.state = MachineState::EventMode;
        Ok(())
    }

    /// One pass of the event iteration: no discrete state changes, no time event (the front
    /// reports that in its standard's form).
    pub fn new_discrete_states(&mut self) -> CallResult {
        self.refresh_outputs();
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.state = MachineState::ContinuousTimeMode;
        Ok(())
    }

    /// Returns (enterEventMode, terminateSimulation): never either.
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        Ok((false, false))
    }

    pub fn set_time(&mut self, time: f64) -> CallResult {
        if !time.is_finite() {
            return Err(CallError::error(format!("time must be finite, got {time}")));
        }
        self.time = time;
        self.outputs_dirty = true;
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        self.check_state_count("nx", x.len())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(CallError::error(format!(
                "x[{i}] = {}: states must be finite",
                x[i]
            )));
        }
        for (&(_, set), &value) in self.states.iter().zip(x) {
            set(&mut self.model, value);
        }
        self.outputs_dirty = true;
        Ok(())
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        self.check_state_count("nx", x.len())?;
        for (&(get, _), slot) in self.states.iter().zip(x.iter_mut()) {
            *slot = get(&self.model);
        }
        Ok(())
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        self.check_state_count("nx", dx.len())?;
        self.compute_derivatives(dx)
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
        let nz = self.declaration.event_indicator_count();
        if z.len() != nz {
            return Err(CallError::error(format!(
                "ni = {}, but this FMU has {nz} event indicators",
                z.len()
            )));
        }
        self.refresh_outputs();
        self.model.event_indicators(z).map_err(CallError::error)
    }

    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> CallResult {
        self.check_state_count("nx", nominals.len())?;
        if let Some(me) = &self.declaration.model_exchange {
            for (state, slot) in me.states.iter().zip(nominals.iter_mut()) {
                *slot = state.nominal;
            }
        }
        Ok(())
    }
}
