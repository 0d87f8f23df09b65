//! One FMU instance in safe Rust: the model, the simulation time, the state machine's state and
//! the logger. Every FMI call is a method here taking Rust slices; [`crate::ffi`] only converts
//! pointers to slices and calls these through the guard.
//!
//! Failing calls return a [`CallError`] and leave the model's data as it was: setters check every
//! value reference and value of a batch before writing any; `do_step` relies on the model's
//! promise to stay unchanged on error; a rejected tunable-parameter change is rolled back; a
//! restored FMU state is checked as a whole before it replaces anything.
//!
//! No call returns a non-finite Real with `fmi2OK`: setters refuse NaN and infinities, and what
//! the model computes is checked where it leaves the FMU. Every Real output is checked once each
//! time the outputs are computed (a step with non-finite outputs is refused), and `fmi2GetReal`
//! checks each value it returns. Setters accept huge but finite values: whether a computation
//! overflows depends on the model, so it is the computed result that is checked.

use fmi2_abi::fmi2Status;
use model_description::BaseType;

use crate::declaration::{Causality, FmuDeclaration, Initial, Value, Variability, Variable};
use crate::logging::{Category, Logger};
use crate::model::Model;
use crate::snapshot::{STOP_TOLERANCE, Snapshot};
use crate::state_machine::MachineState;

mod model_exchange;

/// Why a call failed: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct CallError {
    pub status: fmi2Status,
    pub message: String,
}

impl CallError {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: fmi2Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            status: fmi2Status::Discard,
            message: message.into(),
        }
    }
}

pub type CallResult<T = ()> = Result<T, CallError>;

/// The variable's `initial`, or the standard's default for its causality/variability
/// (FMI 2.0.4, section 2.2.7).
pub fn effective_initial<M>(variable: &Variable<M>) -> Option<Initial> {
    variable
        .initial
        .or_else(|| model_description::default_initial(variable.causality, variable.variability))
}

/// Value reference -> index into the declaration's variables, one dense table per base type.
/// Built once at instantiation: lookups in the hot loop are an index, not a search.
struct ValueReferenceIndex {
    real: Vec<Option<u32>>,
    integer: Vec<Option<u32>>,
    boolean: Vec<Option<u32>>,
    /// How many variables each table holds: the largest batch a call of that type can name
    /// without repeating a value reference.
    real_count: usize,
    integer_count: usize,
    boolean_count: usize,
}

/// Dense tables are only built for value references up to this bound; a declaration with larger
/// ones is rejected by the declaration tests (our FMUs number their variables from 0).
const MAX_DENSE_VALUE_REFERENCE: u32 = 1 << 16;

impl ValueReferenceIndex {
    fn build<M>(variables: &[Variable<M>]) -> Self {
        let mut index = Self {
            real: Vec::new(),
            integer: Vec::new(),
            boolean: Vec::new(),
            real_count: 0,
            integer_count: 0,
            boolean_count: 0,
        };
        for (i, v) in variables.iter().enumerate() {
            if v.value_reference >= MAX_DENSE_VALUE_REFERENCE {
                continue;
            }
            let (table, count) = match v.value {
                Value::Real { .. } => (&mut index.real, &mut index.real_count),
                Value::Integer { .. } | Value::Enumeration { .. } => {
                    (&mut index.integer, &mut index.integer_count)
                }
                Value::Boolean { .. } => (&mut index.boolean, &mut index.boolean_count),
            };
            let vr = v.value_reference as usize;
            if table.len() <= vr {
                table.resize(vr + 1, None);
            }
            if table[vr].replace(i as u32).is_none() {
                *count += 1;
            }
        }
        index
    }

    fn count(&self, base_type: BaseType) -> usize {
        match base_type {
            BaseType::Real => self.real_count,
            BaseType::Integer => self.integer_count,
            BaseType::Boolean => self.boolean_count,
            // The declaration has no String variables (`Value` has no String kind).
            BaseType::String => 0,
        }
    }
}

/// A Real variable's getter.
type RealGetter<M> = fn(&M) -> f64;

/// The getter of every Real output, with the output's index in the declaration: what is checked
/// for finiteness each time the outputs are computed.
fn real_outputs<M>(variables: &[Variable<M>]) -> Vec<(RealGetter<M>, u32)> {
    variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .filter_map(|(i, v)| match v.value {
            Value::Real { get, .. } => Some((get, i as u32)),
            _ => None,
        })
        .collect()
}

/// A Real variable's setter.
type RealSetter<M> = fn(&mut M, f64);

/// The getter and setter of one continuous state (Model Exchange).
pub type StateAccessors<M> = (fn(&M) -> f64, fn(&mut M, f64));

/// See `Instance::plain_real_inputs`.
fn plain_real_inputs<M>(variables: &[Variable<M>]) -> Vec<Option<RealSetter<M>>> {
    let mut table = Vec::new();
    for v in variables {
        let plain_input = v.causality == Causality::Input
            && v.variability != Variability::Constant
            && v.value_reference < MAX_DENSE_VALUE_REFERENCE;
        if let (
            true,
            Value::Real {
                set: Some(set),
                min: None,
                max: None,
                ..
            },
        ) = (plain_input, &v.value)
        {
            let vr = v.value_reference as usize;
            if table.len() <= vr {
                table.resize(vr + 1, None);
            }
            table[vr] = Some(*set);
        }
    }
    table
}

fn lookup(table: &[Option<u32>], vr: u32) -> Option<usize> {
    table
        .get(vr as usize)
        .copied()
        .flatten()
        .map(|i| i as usize)
}

/// Picks a variable's setter for base type `T` out of its [`Value`].
type SetterOf<M, T> = fn(&Value<M>) -> Option<fn(&mut M, T)>;

/// An instance of model `M`.
pub struct Instance<M: Model> {
    pub(crate) logger: Logger,
    pub(crate) state: MachineState,
    model: M,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Outputs must be recomputed before the next read (an input or parameter was written, or
    /// the model stepped).
    outputs_dirty: bool,
    /// The declaration index of the first Real output that was not finite when the outputs were
    /// last computed: a step is refused while one is (see `refresh_outputs`).
    non_finite_output: Option<u32>,
    /// See [`real_outputs`].
    real_outputs: Vec<(RealGetter<M>, u32)>,
    index: ValueReferenceIndex,
    /// The setter of each Real input without bounds, by value reference. Such an input may be
    /// set to any finite value in every state that allows `fmi2SetReal`, with nothing to validate
    /// or roll back: the hot path of a master gets by with one table lookup per value.
    plain_real_inputs: Vec<Option<RealSetter<M>>>,
    declaration: &'static FmuDeclaration<M>,
    /// Addresses of the FMU states this instance handed out and has not freed: a pointer the host
    /// passes back is checked against this list before it is dereferenced.
    pub(crate) fmu_states: Vec<usize>,
    /// Instantiated as Model Exchange (else Co-Simulation).
    model_exchange: bool,
    /// Model Exchange: the getter and setter of each declared continuous state, in order.
    states: Vec<(RealGetter<M>, RealSetter<M>)>,
    /// Model Exchange: room for the derivatives, for `fmi2GetReal` of a `der(...)` variable.
    derivatives: Vec<f64>,
}

impl<M: Model> Instance<M> {
    /// A Co-Simulation instance.
    pub fn new(logger: Logger) -> Self {
        Self::with_interface(logger, false, Vec::new())
    }

    /// A Model Exchange instance, with the state accessors of
    /// [`model_exchange_states`](Self::model_exchange_states).
    pub fn new_model_exchange(logger: Logger, states: Vec<StateAccessors<M>>) -> Self {
        Self::with_interface(logger, true, states)
    }

    /// The getter and setter of each declared continuous state; `Err` when the model declares
    /// no Model Exchange interface or a state that is not a Real variable with a setter (a
    /// declaration bug the FMUs' tests catch).
    pub fn model_exchange_states() -> Result<Vec<StateAccessors<M>>, String> {
        let declaration = M::declaration();
        let Some(me) = &declaration.model_exchange else {
            return Err(format!(
                "{} is a Co-Simulation FMU; it declares no Model Exchange interface",
                declaration.model_identifier
            ));
        };
        let mut states = Vec::with_capacity(me.states.len());
        for state in me.states {
            let accessors = declaration
                .variables
                .iter()
                .find(|v| v.name == state.variable)
                .and_then(|v| match v.value {
                    Value::Real {
                        get,
                        set: Some(set),
                        ..
                    } => Some((get, set)),
                    _ => None,
                })
                .ok_or_else(|| {
                    format!(
                        "the continuous state \"{}\" is not a Real variable with a setter",
                        state.variable
                    )
                })?;
            states.push(accessors);
        }
        Ok(states)
    }

    fn with_interface(
        logger: Logger,
        model_exchange: bool,
        states: Vec<(RealGetter<M>, RealSetter<M>)>,
    ) -> Self {
        let declaration = M::declaration();
        Self {
            logger,
            state: MachineState::Instantiated,
            model: M::new(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            outputs_dirty: true,
            non_finite_output: None,
            real_outputs: real_outputs(declaration.variables),
            index: ValueReferenceIndex::build(declaration.variables),
            plain_real_inputs: plain_real_inputs(declaration.variables),
            declaration,
            fmu_states: Vec::new(),
            // Also for Co-Simulation: the `der(...)` variables are readable in either interface.
            derivatives: vec![0.0; declaration.state_count()],
            model_exchange,
            states,
        }
    }

    /// Instantiated as Model Exchange.
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    pub fn state(&self) -> MachineState {
        self.state
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn log_event(&self, message: &str) {
        self.logger.log(fmi2Status::OK, Category::Events, message);
    }

    // ---- life cycle ------------------------------------------------------------------------

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(CallError::error(format!(
                "startTime must be finite, got {start}"
            )));
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return Err(CallError::error(format!(
                "stopTime ({stop}) must be finite and not before startTime ({start})"
            )));
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.state = MachineState::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.model.validate().map_err(CallError::error)?;
        let mut initialized = self.model.clone();
        initialized
            .initialize(self.start_time)
            .map_err(CallError::error)?;
        if self.model_exchange {
            initialized
                .check_model_exchange()
                .map_err(CallError::error)?;
        }
        self.model = initialized;
        self.outputs_dirty = true;
        // Model Exchange leaves initialization for the event mode (FMI 2.0.4, section 3.2.3).
        self.state = if self.model_exchange {
            MachineState::EventMode
        } else {
            MachineState::StepComplete
        };
        self.log_event(&format!("initialized at t = {}", self.start_time));
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.state = MachineState::Terminated;
        Ok(())
    }

    /// Back to `instantiated` with every variable at its start value; logger settings and the
    /// handed-out FMU states survive.
    pub fn reset(&mut self) -> CallResult {
        self.model = M::new();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.outputs_dirty = true;
        self.state = MachineState::Instantiated;
        self.log_event("reset");
        Ok(())
    }

    // ---- getters ---------------------------------------------------------------------------

    /// Computes the outputs if an input, parameter or the state changed since they were last
    /// computed, and notes the first Real output that is not finite: one pass over a short
    /// table of getters, no allocation.
    fn refresh_outputs(&mut self) {
        if self.outputs_dirty {
            self.model.compute_outputs();
            self.outputs_dirty = false;
            let model = &self.model;
            self.non_finite_output = self
                .real_outputs
                .iter()
                .find(|(get, _)| !get(model).is_finite())
                .map(|&(_, i)| i);
        }
    }

    /// The error for the Real variable `i` of the declaration, whose value is not finite.
    #[cold]
    fn non_finite(&self, i: usize) -> CallError {
        let variable = &self.declaration.variables[i];
        let value = match variable.value {
            Value::Real { get, .. } => get(&self.model),
            _ => f64::NAN,
        };
        CallError::error(format!(
            "\"{}\" (value reference {}) is {value}: the model computes no finite value from the \
             current inputs, parameters and state",
            variable.name, variable.value_reference
        ))
    }

    fn unknown(kind: &str, vr: u32) -> CallError {
        CallError::error(format!("unknown {kind} value reference {vr}"))
    }

    /// Refuses a batch of `n` value references of `base_type` that names more values than the
    /// FMU has variables of that type: checked before the host's arrays are touched, so that a
    /// huge `nvr` costs nothing.
    pub fn check_batch_size(&self, base_type: BaseType, n: usize) -> CallResult {
        let mut count = self.index.count(base_type);
        if base_type == BaseType::Real {
            // The derived `der(...)` variables.
            count += self.declaration.state_count();
        }
        if n <= count {
            return Ok(());
        }
        Err(CallError::error(format!(
            "nvr = {n}, but this FMU has {count} {} variables (a batch names each at most once)",
            base_type.as_str()
        )))
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.refresh_outputs();
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let Some(i) = lookup(&self.index.real, *vr) else {
                *slot = self.derivative_variable(*vr)?;
                continue;
            };
            if let Value::Real { get, .. } = self.declaration.variables[i].value {
                let value = get(&self.model);
                if !value.is_finite() {
                    return Err(self.non_finite(i));
                }
                *slot = value;
            }
        }
        Ok(())
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.refresh_outputs();
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let i =
                lookup(&self.index.integer, *vr).ok_or_else(|| Self::unknown("Integer", *vr))?;
            match self.declaration.variables[i].value {
                Value::Integer { get, .. } | Value::Enumeration { get, .. } => {
                    *slot = get(&self.model)
                }
                _ => {}
            }
        }
        Ok(())
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.refresh_outputs();
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let i =
                lookup(&self.index.boolean, *vr).ok_or_else(|| Self::unknown("Boolean", *vr))?;
            if let Value::Boolean { get, .. } = self.declaration.variables[i].value {
                *slot = get(&self.model);
            }
        }
        Ok(())
    }

    /// Our FMUs declare no String variables: any value reference is unknown.
    pub fn string_variable(&self, vr: u32) -> CallError {
        Self::unknown("String", vr)
    }

    // ---- setters ---------------------------------------------------------------------------

    /// May `variable` be set in the current state? (FMI 2.0.4, section 4.2.4, "fmi2SetXXX").
    fn check_settable(&self, variable: &Variable<M>) -> CallResult {
        let reason = match (self.state, variable.causality) {
            _ if variable.variability == Variability::Constant => Some("it is a constant"),
            (_, Causality::Independent) => Some("it is the independent variable"),
            (_, Causality::Input) => None,
            (MachineState::Instantiated | MachineState::InitializationMode, _) => {
                match effective_initial(variable) {
                    Some(Initial::Exact | Initial::Approx) => None,
                    _ => Some("it is calculated by the FMU"),
                }
            }
            (MachineState::StepComplete | MachineState::EventMode, Causality::Parameter)
                if variable.variability == Variability::Tunable =>
            {
                None
            }
            (MachineState::ContinuousTimeMode, Causality::Parameter)
                if variable.variability == Variability::Tunable =>
            {
                Some("tunable parameters change in event mode only")
            }
            (
                MachineState::StepComplete
                | MachineState::EventMode
                | MachineState::ContinuousTimeMode,
                Causality::Parameter,
            ) => Some("it is a fixed parameter and initialization has ended"),
            _ => Some("only inputs and tunable parameters can be set after initialization"),
        };
        match reason {
            None => Ok(()),
            Some(reason) => Err(CallError::error(format!(
                "cannot set variable \"{}\" (value reference {}) in state {}: {reason}",
                variable.name, variable.value_reference, self.state
            ))),
        }
    }

    /// The variable behind a value reference of a setter, checked for settability.
    fn settable(&self, table: &[Option<u32>], kind: &str, vr: u32) -> CallResult<usize> {
        let i = lookup(table, vr).ok_or_else(|| Self::unknown(kind, vr))?;
        let variable = &self.declaration.variables[i];
        self.check_settable(variable)?;
        let has_setter = match variable.value {
            Value::Real { set, .. } => set.is_some(),
            Value::Integer { set, .. } | Value::Enumeration { set, .. } => set.is_some(),
            Value::Boolean { set, .. } => set.is_some(),
        };
        if !has_setter {
            return Err(CallError::error(format!(
                "variable \"{}\" has no setter: a bug of this FMU's declaration",
                variable.name
            )));
        }
        Ok(i)
    }

    /// Writes a batch whose every value reference and value has been checked. In `stepComplete`,
    /// a batch that touches a tunable parameter is validated as a whole and rolled back on
    /// failure; inputs need no validation, so the hot path (inputs only) copies nothing.
    fn commit<T: Copy>(
        &mut self,
        touches_parameter: bool,
        table: fn(&ValueReferenceIndex) -> &[Option<u32>],
        vrs: &[u32],
        values: &[T],
        setter: SetterOf<M, T>,
    ) -> CallResult {
        let rollback = (touches_parameter
            && matches!(
                self.state,
                MachineState::StepComplete | MachineState::EventMode
            ))
        .then(|| self.model.clone());
        let table = table(&self.index);
        for (&vr, &value) in vrs.iter().zip(values) {
            if let Some(set) =
                lookup(table, vr).and_then(|i| setter(&self.declaration.variables[i].value))
            {
                set(&mut self.model, value);
            }
        }
        self.outputs_dirty = true;
        if let Some(before) = rollback {
            // Under Model Exchange a tunable change must keep the model integrable too.
            let checked = self.model.validate().and_then(|()| {
                if self.model_exchange {
                    self.model.check_model_exchange()
                } else {
                    Ok(())
                }
            });
            if let Err(message) = checked {
                self.model = before;
                return Err(CallError::error(format!(
                    "rejected parameter change: {message}"
                )));
            }
            self.log_event(&format!("tunable parameter changed at t = {}", self.time));
        }
        Ok(())
    }

    /// Writes the batch if every entry is a plain Real input with a finite value (see
    /// `plain_real_inputs`); returns false, having written nothing, otherwise.
    fn set_plain_real_inputs(&mut self, vrs: &[u32], values: &[f64]) -> bool {
        let setter = |vr: u32| self.plain_real_inputs.get(vr as usize).copied().flatten();
        let plain = vrs
            .iter()
            .zip(values)
            .all(|(&vr, v)| v.is_finite() && setter(vr).is_some());
        if !plain {
            return false;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            if let Some(set) = self.plain_real_inputs.get(vr as usize).copied().flatten() {
                set(&mut self.model, value);
            }
        }
        self.outputs_dirty = true;
        true
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        if self.set_plain_real_inputs(vrs, values) {
            return Ok(());
        }
        let mut touches_parameter = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let i = self.settable(&self.index.real, "Real", vr)?;
            let variable = &self.declaration.variables[i];
            check_real_value(variable, value)?;
            touches_parameter |= variable.causality == Causality::Parameter;
        }
        self.commit(
            touches_parameter,
            |ix| &ix.real,
            vrs,
            values,
            |v| match v {
                Value::Real { set, .. } => *set,
                _ => None,
            },
        )
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        let mut touches_parameter = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let i = self.settable(&self.index.integer, "Integer", vr)?;
            let variable = &self.declaration.variables[i];
            check_integer_value(self.declaration, variable, value)?;
            touches_parameter |= variable.causality == Causality::Parameter;
        }
        self.commit(
            touches_parameter,
            |ix| &ix.integer,
            vrs,
            values,
            |v| match v {
                Value::Integer { set, .. } | Value::Enumeration { set, .. } => *set,
                _ => None,
            },
        )
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        let mut touches_parameter = false;
        for &vr in vrs {
            let i = self.settable(&self.index.boolean, "Boolean", vr)?;
            touches_parameter |= self.declaration.variables[i].causality == Causality::Parameter;
        }
        self.commit(
            touches_parameter,
            |ix| &ix.boolean,
            vrs,
            values,
            |v| match v {
                Value::Boolean { set, .. } => *set,
                _ => None,
            },
        )
    }

    // ---- stepping --------------------------------------------------------------------------

    /// `fmi2DoStep`: `current` must be the instance's time, `step` positive, and the step must
    /// not pass a defined stop time.
    pub fn do_step(&mut self, current: f64, step: f64) -> CallResult {
        if !current.is_finite() || !step.is_finite() {
            return Err(CallError::error(format!(
                "currentCommunicationPoint ({current}) and communicationStepSize ({step}) must be finite"
            )));
        }
        if step <= 0.0 {
            return Err(CallError::error(format!(
                "communicationStepSize must be positive, got {step}"
            )));
        }
        // Hosts compute communication points as t0 + k h or by accumulating h: both agree with
        // our time to rounding, never to a fraction of a step.
        let tolerance = (1e-9 * self.time.abs().max(1.0)).min(1e-3 * step);
        if (current - self.time).abs() > tolerance {
            return Err(CallError::error(format!(
                "currentCommunicationPoint ({current}) is not the FMU's time ({}): \
                 this FMU does not support rolling back or skipping time",
                self.time
            )));
        }
        let end = current + step;
        if let Some(stop) = self.stop_time
            && end > stop + STOP_TOLERANCE * stop.abs().max(1.0)
        {
            return Err(CallError::error(format!(
                "step from {current} by {step} ends at {end}, past the stop time {stop}"
            )));
        }
        // Outputs of this communication point (direct feedthrough) are part of the step: a model
        // must not step on outputs it could not compute.
        self.refresh_outputs();
        if let Some(i) = self.non_finite_output {
            let error = self.non_finite(i as usize);
            return Err(CallError::error(format!(
                "the step from t = {current} is refused: {}",
                error.message
            )));
        }
        self.model
            .do_step(current, step)
            .map_err(|m| CallError::error(format!("step from t = {current} failed: {m}")))?;
        self.time = end;
        self.outputs_dirty = true;
        Ok(())
    }

    // ---- FMU state -------------------------------------------------------------------------

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            machine_state: self.state,
        }
    }

    /// Makes `snapshot` the instance's state, after checking it as a whole with
    /// [`Snapshot::validate`] (the rules of the setters and of initialization). On `Err` nothing
    /// changed.
    pub fn restore(&mut self, snapshot: &Snapshot<M>) -> CallResult {
        snapshot
            .validate()
            .map_err(|message| CallError::error(format!("the FMU state is refused: {message}")))?;
        let model_exchange_state = matches!(
            snapshot.machine_state,
            MachineState::EventMode | MachineState::ContinuousTimeMode
        );
        let co_simulation_state = matches!(
            snapshot.machine_state,
            MachineState::StepComplete | MachineState::StepFailed | MachineState::StepCanceled
        );
        if (self.model_exchange && co_simulation_state)
            || (!self.model_exchange && model_exchange_state)
        {
            return Err(CallError::error(format!(
                "the FMU state is refused: it was taken in state {} of the other interface",
                snapshot.machine_state
            )));
        }
        self.model = snapshot.model.clone();
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.state = snapshot.machine_state;
        self.outputs_dirty = true;
        Ok(())
    }
}

/// What `fmi2SetReal` demands of a value for `variable` in any state: finite, within its
/// `min`/`max`.
pub(crate) fn check_real_value<M>(variable: &Variable<M>, value: f64) -> CallResult {
    if !value.is_finite() {
        return Err(CallError::error(format!(
            "cannot set \"{}\" to {value}: values must be finite",
            variable.name
        )));
    }
    if let Value::Real { min, max, .. } = variable.value {
        check_range(variable.name, value, min, max)?;
    }
    Ok(())
}

/// What `fmi2SetInteger` demands of a value for `variable`: within its `min`/`max`, or an item
/// of its enumeration.
pub(crate) fn check_integer_value<M>(
    declaration: &FmuDeclaration<M>,
    variable: &Variable<M>,
    value: i32,
) -> CallResult {
    match variable.value {
        Value::Integer { min, max, .. } => {
            check_range(variable.name, value, min.map(f64::from), max.map(f64::from))
        }
        Value::Enumeration { type_name, .. } => {
            check_enumeration(declaration, variable.name, type_name, value)
        }
        _ => Ok(()),
    }
}

fn check_range(
    name: &str,
    value: impl Into<f64> + Copy,
    min: Option<f64>,
    max: Option<f64>,
) -> CallResult {
    let v: f64 = value.into();
    if min.is_some_and(|min| v < min) || max.is_some_and(|max| v > max) {
        return Err(CallError::error(format!(
            "cannot set \"{name}\" to {v}: outside its range [{}, {}]",
            min.map_or("-inf".to_string(), |m| m.to_string()),
            max.map_or("inf".to_string(), |m| m.to_string()),
        )));
    }
    Ok(())
}

fn check_enumeration<M>(
    declaration: &FmuDeclaration<M>,
    name: &str,
    type_name: &str,
    value: i32,
) -> CallResult {
    let items = declaration
        .enumerations
        .iter()
        .find(|e| e.name == type_name)
        .map(|e| e.items)
        .unwrap_or(&[]);
    if items.iter().any(|(_, v, _)| *v == value) {
        return Ok(());
    }
    let allowed: Vec<String> = items.iter().map(|(n, v, _)| format!("{v} ({n})")).collect();
    Err(CallError::error(format!(
        "cannot set \"{name}\" to {value}: not an item of {type_name}; allowed: {}",
        allowed.join(", ")
    )))
}
