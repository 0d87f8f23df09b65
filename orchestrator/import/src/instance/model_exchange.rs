//! The Model Exchange calls of an [`Instance`] (FMI 2.0 section 3.2): instantiation as ME, the
//! event and continuous-time modes, time, continuous states, derivatives, event indicators.
//!
//! Same conventions as the Co-Simulation calls: `Result`-based status, the call trace, no
//! allocation (a solver calls `set_continuous_states` and `get_derivatives` for every
//! right-hand-side evaluation).

use fmi2_abi::*;

use super::super::me::{EventInfo, ModelExchangeFunctions, StepCompletion};
use super::super::me_calls::{self, CallSite, VectorCall};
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
        // SAFETY: the function is this instance's library's fmi2SetTime.
        unsafe { me_calls::set_time(self, F, function, time) }
    }

    /// `fmi2SetContinuousStates`: all `nx` states at once. No allocation.
    pub fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi2SetContinuousStates",
            values: "x",
            count: "nx",
        };
        let function = self.me_functions(CALL.function)?.fmi2SetContinuousStates;
        // SAFETY: the function is this instance's library's fmi2SetContinuousStates.
        unsafe { me_calls::set_vector(self, &CALL, function, states) }
    }

    /// `fmi2GetContinuousStates` into `states` (length `nx`). No allocation.
    pub fn get_continuous_states(&mut self, states: &mut [f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi2GetContinuousStates",
            values: "x",
            count: "nx",
        };
        let function = self.me_functions(CALL.function)?.fmi2GetContinuousStates;
        // SAFETY: the function is this instance's library's fmi2GetContinuousStates.
        unsafe { me_calls::get_vector(self, &CALL, function, states) }
    }

    /// `fmi2GetDerivatives` into `derivatives` (length `nx`). No allocation.
    pub fn get_derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi2GetDerivatives",
            values: "derivatives",
            count: "nx",
        };
        let function = self.me_functions(CALL.function)?.fmi2GetDerivatives;
        // SAFETY: the function is this instance's library's fmi2GetDerivatives.
        unsafe { me_calls::get_vector(self, &CALL, function, derivatives) }
    }

    /// `fmi2GetEventIndicators` into `indicators` (length `numberOfEventIndicators`). No
    /// allocation.
    pub fn get_event_indicators(&mut self, indicators: &mut [f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi2GetEventIndicators",
            values: "eventIndicators",
            count: "ni",
        };
        let function = self.me_functions(CALL.function)?.fmi2GetEventIndicators;
        // SAFETY: the function is this instance's library's fmi2GetEventIndicators.
        unsafe { me_calls::get_vector(self, &CALL, function, indicators) }
    }

    /// `fmi2GetNominalsOfContinuousStates` into `nominals` (length `nx`).
    pub fn get_nominals_of_continuous_states(
        &mut self,
        nominals: &mut [f64],
    ) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi2GetNominalsOfContinuousStates",
            values: "x_nominal",
            count: "nx",
        };
        let function = self
            .me_functions(CALL.function)?
            .fmi2GetNominalsOfContinuousStates;
        // SAFETY: the function is this instance's library's
        // fmi2GetNominalsOfContinuousStates.
        unsafe { me_calls::get_vector(self, &CALL, function, nominals) }
    }
}

impl CallSite for Instance {
    type Status = fmi2Status;

    fn begin(&mut self, function: &'static str) -> Result<u64, FmiError> {
        Instance::begin(self, function)
    }

    fn finish(
        &mut self,
        function: &'static str,
        status: fmi2Status,
        mark: u64,
    ) -> Result<(), FmiError> {
        Instance::finish(self, function, status, mark)
    }

    fn handle(&self) -> *mut std::ffi::c_void {
        self.c()
    }

    fn tracing(&self) -> (&str, Option<&crate::trace::CallTrace>) {
        (&self.name, self.trace.as_ref())
    }

    fn traced(status: fmi2Status) -> fmi2Status {
        status
    }
}
