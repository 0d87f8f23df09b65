//! The Model Exchange calls of an [`Instance`] (FMI 2.0 section 3.2): instantiation as ME, the
//! event and continuous-time modes, time, continuous states, derivatives, event indicators.
//!
//! Same conventions as the Co-Simulation calls: `Result`-based status, the call trace, no
//! allocation (a solver calls `set_continuous_states` and `get_derivatives` for every
//! right-hand-side evaluation).

use fmi2_abi::*;

use super::super::me::{EventInfo, ModelExchangeFunctions, StepCompletion};
use super::super::trace::fmi2_boolean;
use super::*;

impl Instance {
    /// Instantiates `fmu` for Model Exchange (`fmi2ModelExchange`), from the library of its
    /// `<ModelExchange>` model identifier (the Co-Simulation one when the two are the same, as
    /// the Reference FMUs and ours are built; its own binary otherwise). Without
    /// `<ModelExchange>`, or when that binary could not be loaded, nothing is called and the
    /// error says why.
    pub fn instantiate_model_exchange(
        fmu: &Fmu,
        instance_name: &str,
        options: InstantiateOptions,
    ) -> Result<Instance, FmiError> {
        if let Some(reason) = fmu.model_exchange_unavailable() {
            return Err(FmiError {
                instance_name: instance_name.to_owned(),
                model_identifier: fmu.model_identifier().to_owned(),
                function: "fmi2Instantiate",
                kind: FmiErrorKind::ModelExchangeUnavailable(reason),
                logged_message: None,
            });
        }
        Self::instantiate_as(fmu, instance_name, options, fmi2Type::ModelExchange)
    }

    /// The Model Exchange functions, or an error naming `function` when the FMU has none.
    #[inline]
    fn me_functions(&self, function: &'static str) -> Result<ModelExchangeFunctions, FmiError> {
        match self.library.model_exchange {
            Some(functions) => Ok(functions),
            None => Err(self.error(
                function,
                FmiErrorKind::NotModelExchange("the FMU does not declare <ModelExchange>"),
                None,
            )),
        }
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<(), FmiError> {
        let function = self.me_functions("fmi2EnterEventMode")?.fmi2EnterEventMode;
        self.simple_call("fmi2EnterEventMode", function)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmiError> {
        let function = self
            .me_functions("fmi2EnterContinuousTimeMode")?
            .fmi2EnterContinuousTimeMode;
        self.simple_call("fmi2EnterContinuousTimeMode", function)
    }

    /// `fmi2NewDiscreteStates`: one pass of the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, FmiError> {
        const F: &str = "fmi2NewDiscreteStates";
        let function = self.me_functions(F)?.fmi2NewDiscreteStates;
        let mark = self.begin(F)?;
        let mut info = fmi2EventInfo::default();
        // SAFETY: `info` is a live fmi2EventInfo the FMU fills; the component is live.
        let status = unsafe { function(self.c(), &mut info) };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.flag("newDiscreteStatesNeeded", info.newDiscreteStatesNeeded != 0)
                .flag("terminateSimulation", info.terminateSimulation != 0)
                .flag(
                    "nominalsOfContinuousStatesChanged",
                    info.nominalsOfContinuousStatesChanged != 0,
                )
                .flag(
                    "valuesOfContinuousStatesChanged",
                    info.valuesOfContinuousStatesChanged != 0,
                )
                .flag("nextEventTimeDefined", info.nextEventTimeDefined != 0)
                .real("nextEventTime", info.nextEventTime);
            trace.emit(&self.name, line.status(status));
        }
        self.finish(F, status, mark)?;
        Ok(EventInfo::from(info))
    }

    /// `fmi2CompletedIntegratorStep`: after every accepted integrator step.
    /// `no_set_fmu_state_prior_to_current_point` as in [`do_step`](Instance::do_step).
    pub fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<StepCompletion, FmiError> {
        const F: &str = "fmi2CompletedIntegratorStep";
        let function = self.me_functions(F)?.fmi2CompletedIntegratorStep;
        let mark = self.begin(F)?;
        let flag = fmi2_boolean(no_set_fmu_state_prior_to_current_point);
        let (mut enter_event_mode, mut terminate) = (fmi2False, fmi2False);
        // SAFETY: both out-pointers point at live locals; the component is live.
        let status = unsafe { function(self.c(), flag, &mut enter_event_mode, &mut terminate) };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.integer("noSetFMUStatePriorToCurrentPoint", flag)
                .flag("enterEventMode", enter_event_mode != fmi2False)
                .flag("terminateSimulation", terminate != fmi2False);
            trace.emit(&self.name, line.status(status));
        }
        self.finish(F, status, mark)?;
        Ok(StepCompletion {
            enter_event_mode: enter_event_mode != fmi2False,
            terminate_simulation: terminate != fmi2False,
        })
    }

    /// `fmi2SetTime`. No allocation.
    pub fn set_time(&mut self, time: f64) -> Result<(), FmiError> {
        const F: &str = "fmi2SetTime";
        let function = self.me_functions(F)?.fmi2SetTime;
        let mark = self.begin(F)?;
        // SAFETY: a scalar argument; the component is live.
        let status = unsafe { function(self.c(), time) };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.real("time", time);
            trace.emit(&self.name, line.status(status));
        }
        self.finish(F, status, mark)
    }

    /// `fmi2SetContinuousStates`: all `nx` states at once. No allocation.
    pub fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetContinuousStates";
        let function = self.me_functions(F)?.fmi2SetContinuousStates;
        let mark = self.begin(F)?;
        // SAFETY: `states` has `states.len()` elements and outlives the call.
        let status = unsafe { function(self.c(), states.as_ptr(), states.len()) };
        self.trace_reals(F, "x", states, "nx", status);
        self.finish(F, status, mark)
    }

    /// `fmi2GetContinuousStates` into `states` (length `nx`). No allocation.
    pub fn get_continuous_states(&mut self, states: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetContinuousStates";
        let function = self.me_functions(F)?.fmi2GetContinuousStates;
        self.get_vector(F, function, "x", "nx", states)
    }

    /// `fmi2GetDerivatives` into `derivatives` (length `nx`). No allocation.
    pub fn get_derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetDerivatives";
        let function = self.me_functions(F)?.fmi2GetDerivatives;
        self.get_vector(F, function, "derivatives", "nx", derivatives)
    }

    /// `fmi2GetEventIndicators` into `indicators` (length `numberOfEventIndicators`). No
    /// allocation.
    pub fn get_event_indicators(&mut self, indicators: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetEventIndicators";
        let function = self.me_functions(F)?.fmi2GetEventIndicators;
        self.get_vector(F, function, "eventIndicators", "ni", indicators)
    }

    /// `fmi2GetNominalsOfContinuousStates` into `nominals` (length `nx`).
    pub fn get_nominals_of_continuous_states(
        &mut self,
        nominals: &mut [f64],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        let function = self.me_functions(F)?.fmi2GetNominalsOfContinuousStates;
        self.get_vector(F, function, "x_nominal", "nx", nominals)
    }

    /// One of the four "fill this vector" calls.
    #[inline]
    fn get_vector(
        &mut self,
        function: &'static str,
        pointer: unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status,
        values_name: &str,
        count_name: &str,
        values: &mut [f64],
    ) -> Result<(), FmiError> {
        let mark = self.begin(function)?;
        // SAFETY: `values` has `values.len()` writable elements and outlives the call; the
        // function belongs to this component's library.
        let status = unsafe { pointer(self.c(), values.as_mut_ptr(), values.len()) };
        self.trace_reals(function, values_name, values, count_name, status);
        self.finish(function, status, mark)
    }

    #[inline]
    fn trace_reals(
        &self,
        function: &'static str,
        values_name: &str,
        values: &[f64],
        count_name: &str,
        status: fmi2Status,
    ) {
        if let Some(trace) = &self.trace {
            let mut line = trace.line(function, Some(self.c()));
            line.reals(values_name, values)
                .integer(count_name, values.len());
            trace.emit(&self.name, line.status(status));
        }
    }
}
