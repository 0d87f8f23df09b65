//! [`Instance3`]: a safe, typed API over one FMI 3.0 instance (`fmi3Instance`), Co-Simulation
//! or Model Exchange.
//!
//! The conventions of the FMI 2.0 [`Instance`](crate::Instance): every method is one FMI call
//! (named in errors and traces), `fmi3OK` is `Ok`, `fmi3Warning` is `Ok` and logged,
//! `fmi3Discard`/`fmi3Error`/`fmi3Fatal` are an [`FmiError`] with the FMU's last message; after
//! `fmi3Fatal` nothing is called any more (not even `fmi3FreeInstance`). Before a get or set
//! the value references are checked against the model description (each must be a variable of
//! the call's type) and the values' length against their element counts: an FMU writes as many
//! values as its arrays have, so a shorter buffer is refused before the call, never overrun.

use std::collections::HashMap;
use std::ffi::{CStr, CString, c_void};
use std::ptr::NonNull;
use std::sync::Arc;
use std::sync::atomic::Ordering;

use fmi2_abi::fmi2Status;
use fmi3_abi::*;
use model_description::fmi3::BaseType as Base3;

use super::fmu::Fmu3;
use super::library::{Interface, LoadedLibrary3};
use super::logger::{Environment3, log_message};
use crate::callbacks::LoggerContext;
use crate::error::{FmiError, FmiErrorKind};
use crate::fmu::UnpackDir;
use crate::instance::InstantiateOptions;
use crate::me::{EventInfo, StepCompletion};
use crate::me_calls::{self, CallSite, VectorCall};
use crate::trace::CallTrace;

/// What `fmi3DoStep` reported besides its status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DoStepResult {
    /// The FMU has an event to handle (only meaningful with event mode).
    pub event_handling_needed: bool,
    /// The FMU asks to end the simulation.
    pub terminate_simulation: bool,
    /// The FMU returned before the end of the step.
    pub early_return: bool,
    /// Where the FMU got to.
    pub last_successful_time: f64,
}

fn boolean(value: bool) -> fmi3Boolean {
    if value { fmi3True } else { fmi3False }
}

/// The FMI 2.0 status of the same value, for the call trace (the names are the same).
fn as_fmi2(status: fmi3Status) -> fmi2Status {
    fmi2Status(status.0)
}

/// One instance of an FMI 3.0 FMU. `Send`, not `Sync`: one thread at a time (`&mut self`).
/// Dropping it calls `fmi3FreeInstance`, then frees the logger's environment.
pub struct Instance3 {
    instance: NonNull<c_void>,
    environment: NonNull<Environment3>,
    /// Declared before `_dir`: the library is unloaded before its directory can be removed.
    library: Arc<LoadedLibrary3>,
    _dir: Arc<UnpackDir>,
    _strings: [CString; 3],
    interface: Interface,
    name: String,
    model_identifier: String,
    /// FMI 3.0 value reference -> (type, element count), from the model description.
    variables: Arc<HashMap<u32, (Base3, usize)>>,
    /// Set by `setup_experiment`, passed by `enter_initialization_mode` (FMI 3.0 has no
    /// separate setup call).
    experiment: (Option<f64>, f64, Option<f64>),
    fatal: bool,
    trace: Option<CallTrace>,
    booleans: Vec<fmi3Boolean>,
    pointers: Vec<*const u8>,
    sizes: Vec<usize>,
}

// SAFETY: FMI 3.0 lets an instance be called from any thread as long as calls are not
// concurrent; every call takes `&mut self` (or is `Drop`). The logger environment is Sync; the
// raw pointers (instance, scratch of pointers the FMU returned) are owned by this value alone.
unsafe impl Send for Instance3 {}

impl std::fmt::Debug for Instance3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance3")
            .field("name", &self.name)
            .field("model_identifier", &self.model_identifier)
            .field("interface", &self.interface)
            .field("fatal", &self.fatal)
            .finish_non_exhaustive()
    }
}

/// The typed getters and setters: one pair per FMI 3.0 type with its own C type.
macro_rules! typed_access {
    ($($get:ident, $set:ident, $value:ty, $base:path, $c_get:ident, $c_set:ident, $trace:ident;)*) => {
        $(
            #[doc = concat!("`", stringify!($c_get), "`: the values of `vrs` (every element of an array, row-major) into `values`. No allocation.")]
            pub fn $get(&mut self, vrs: &[u32], values: &mut [$value]) -> Result<(), FmiError> {
                const F: &str = stringify!($c_get);
                self.check_values(F, $base, vrs, values.len())?;
                let mark = self.begin(F)?;
                // SAFETY: `vrs` and `values` are live for the call; `values` has as many
                // elements as the variables of `vrs` have (checked above), which is what the
                // FMU writes.
                let status = unsafe {
                    (self.library.functions.$c_get)(
                        self.c(),
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_mut_ptr(),
                        values.len(),
                    )
                };
                if let Some(trace) = &self.trace {
                    let mut line = trace.line(F, Some(self.c()));
                    line.value_references("valueReferences", vrs)
                        .integer("nValueReferences", vrs.len())
                        .$trace("values", values)
                        .integer("nValues", values.len());
                    trace.emit(&self.name, line.status(as_fmi2(status)));
                }
                self.finish(F, status, mark)
            }

            #[doc = concat!("`", stringify!($c_set), "`: sets the variables of `vrs` to `values` (every element of an array, row-major). No allocation.")]
            pub fn $set(&mut self, vrs: &[u32], values: &[$value]) -> Result<(), FmiError> {
                const F: &str = stringify!($c_set);
                self.check_values(F, $base, vrs, values.len())?;
                let mark = self.begin(F)?;
                // SAFETY: both slices are live for the call and agree with the model
                // description (checked above).
                let status = unsafe {
                    (self.library.functions.$c_set)(
                        self.c(),
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_ptr(),
                        values.len(),
                    )
                };
                if let Some(trace) = &self.trace {
                    let mut line = trace.line(F, Some(self.c()));
                    line.value_references("valueReferences", vrs)
                        .integer("nValueReferences", vrs.len())
                        .$trace("values", values)
                        .integer("nValues", values.len());
                    trace.emit(&self.name, line.status(as_fmi2(status)));
                }
                self.finish(F, status, mark)
            }
        )*
    };
}

impl Instance3 {
    /// Instantiates `fmu` for Co-Simulation (`fmi3InstantiateCoSimulation`), without event mode
    /// and without early return (the master steps over communication points and lets the FMU
    /// handle its events inside `fmi3DoStep`).
    pub fn instantiate_co_simulation(
        fmu: &Fmu3,
        instance_name: &str,
        options: InstantiateOptions,
    ) -> Result<Instance3, FmiError> {
        Self::instantiate(fmu, instance_name, options, Interface::CoSimulation)
    }

    /// Instantiates `fmu` for Model Exchange (`fmi3InstantiateModelExchange`).
    pub fn instantiate_model_exchange(
        fmu: &Fmu3,
        instance_name: &str,
        options: InstantiateOptions,
    ) -> Result<Instance3, FmiError> {
        Self::instantiate(fmu, instance_name, options, Interface::ModelExchange)
    }

    fn instantiate(
        fmu: &Fmu3,
        instance_name: &str,
        options: InstantiateOptions,
        interface: Interface,
    ) -> Result<Instance3, FmiError> {
        let md = fmu.model_description();
        let (function, attributes, library) = match interface {
            Interface::CoSimulation => (
                "fmi3InstantiateCoSimulation",
                md.co_simulation.as_ref().map(|cs| &cs.interface),
                fmu.co_simulation_library.as_ref(),
            ),
            Interface::ModelExchange => (
                "fmi3InstantiateModelExchange",
                md.model_exchange.as_ref().map(|me| &me.interface),
                fmu.model_exchange_library.as_ref(),
            ),
        };
        let model_identifier = attributes.map_or_else(
            || fmu.model_identifier().to_owned(),
            |attributes| attributes.model_identifier.clone(),
        );
        let error = |kind, logged_message| FmiError {
            instance_name: instance_name.to_owned(),
            model_identifier: model_identifier.clone(),
            function,
            kind,
            logged_message,
        };
        let (Some(attributes), Some(library)) = (attributes, library) else {
            return Err(error(
                FmiErrorKind::NotModelExchange(match interface {
                    Interface::CoSimulation => "the FMU does not declare <CoSimulation>",
                    Interface::ModelExchange => "the FMU does not declare <ModelExchange>",
                }),
                None,
            ));
        };
        let c_string =
            |text: &str| CString::new(text).map_err(|_| error(FmiErrorKind::InteriorNul, None));
        let strings = [
            c_string(instance_name)?,
            c_string(&md.instantiation_token)?,
            c_string(fmu.resource_path())?,
        ];
        let library = Arc::clone(library);
        if attributes.can_be_instantiated_only_once_per_process {
            if library
                .live_instances
                .compare_exchange(0, 1, Ordering::AcqRel, Ordering::Acquire)
                .is_err()
            {
                return Err(error(FmiErrorKind::OnlyOncePerProcess, None));
            }
        } else {
            library.live_instances.fetch_add(1, Ordering::AcqRel);
        }
        let environment = Environment3::allocate(instance_name);
        // SAFETY: just allocated, only shared from now on.
        let logger: &LoggerContext = unsafe { &(*environment.as_ptr()).logger };
        let mark = logger.mark();
        let environment_pointer = environment.as_ptr().cast::<c_void>();
        let (visible, logging_on) = (boolean(options.visible), boolean(options.logging_on));
        let instance = match interface {
            Interface::CoSimulation => match library.co_simulation {
                // SAFETY: the strings are NUL-terminated and kept with the instance; the
                // environment lives until after fmi3FreeInstance; no required intermediate
                // variables (NULL, 0) and no intermediate-update callback; the function
                // belongs to the library the instance keeps loaded.
                Some(functions) => unsafe {
                    (functions.fmi3InstantiateCoSimulation)(
                        strings[0].as_ptr(),
                        strings[1].as_ptr(),
                        strings[2].as_ptr(),
                        visible,
                        logging_on,
                        fmi3False,
                        fmi3False,
                        std::ptr::null(),
                        0,
                        environment_pointer,
                        Some(log_message),
                        None,
                    )
                },
                None => std::ptr::null_mut(),
            },
            Interface::ModelExchange => match library.model_exchange {
                // SAFETY: as above.
                Some(functions) => unsafe {
                    (functions.fmi3InstantiateModelExchange)(
                        strings[0].as_ptr(),
                        strings[1].as_ptr(),
                        strings[2].as_ptr(),
                        visible,
                        logging_on,
                        environment_pointer,
                        Some(log_message),
                    )
                },
                None => std::ptr::null_mut(),
            },
        };
        if let Some(trace) = &options.call_trace {
            let mut line = trace.line(function, None);
            line.quoted("instanceName", instance_name)
                .quoted("instantiationToken", &md.instantiation_token)
                .quoted("resourcePath", fmu.resource_path())
                .flag("visible", options.visible)
                .flag("loggingOn", options.logging_on);
            if interface == Interface::CoSimulation {
                line.flag("eventModeUsed", false)
                    .flag("earlyReturnAllowed", false)
                    .integer("nRequiredIntermediateVariables", 0);
            }
            trace.emit(instance_name, line.instantiated(instance.cast_const()));
        }
        let Some(instance) = NonNull::new(instance) else {
            let logged = logger.message_since(mark);
            // SAFETY: no instance exists that could log into the environment.
            unsafe { Environment3::free(environment) };
            library.live_instances.fetch_sub(1, Ordering::AcqRel);
            let kind = if attributes.needs_execution_tool {
                FmiErrorKind::NeedsExecutionTool
            } else {
                FmiErrorKind::InstantiateFailed
            };
            return Err(error(kind, logged));
        };
        Ok(Instance3 {
            instance,
            environment,
            library,
            _dir: Arc::clone(&fmu.dir),
            _strings: strings,
            interface,
            name: instance_name.to_owned(),
            model_identifier,
            variables: fmu.variable_table(),
            experiment: (None, 0.0, None),
            fatal: false,
            trace: options.call_trace,
            booleans: Vec::new(),
            pointers: Vec::new(),
            sizes: Vec::new(),
        })
    }

    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model identifier of the interface instantiated.
    pub fn model_identifier(&self) -> &str {
        &self.model_identifier
    }

    /// The interface instantiated.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// True once a call returned `fmi3Fatal`.
    pub fn is_fatal(&self) -> bool {
        self.fatal
    }

    /// How many messages the FMU logged with status fmi3Warning or worse, and the first.
    pub fn logged_problems(&self) -> (u64, Option<String>) {
        self.logger().problems()
    }

    /// The latest message the FMU logged, if any.
    pub fn last_logged_message(&self) -> Option<String> {
        self.logger().last_message()
    }

    fn c(&self) -> fmi3Instance {
        self.instance.as_ptr()
    }

    fn logger(&self) -> &LoggerContext {
        // SAFETY: the environment lives as long as `self` and is only shared.
        unsafe { &(*self.environment.as_ptr()).logger }
    }

    fn error(
        &self,
        function: &'static str,
        kind: FmiErrorKind,
        logged: Option<String>,
    ) -> FmiError {
        FmiError {
            instance_name: self.name.clone(),
            model_identifier: self.model_identifier.clone(),
            function,
            kind,
            logged_message: logged,
        }
    }

    #[inline]
    fn begin(&mut self, function: &'static str) -> Result<u64, FmiError> {
        if self.fatal {
            return Err(self.error(function, FmiErrorKind::AfterFatal, None));
        }
        Ok(self.logger().mark())
    }

    #[inline]
    fn finish(
        &mut self,
        function: &'static str,
        status: fmi3Status,
        mark: u64,
    ) -> Result<(), FmiError> {
        match status {
            fmi3Status::OK => Ok(()),
            fmi3Status::Warning => {
                self.warn(function, mark);
                Ok(())
            }
            status => Err(self.failure(function, status, mark)),
        }
    }

    #[cold]
    fn warn(&self, function: &'static str, mark: u64) {
        match self.logger().message_since(mark) {
            Some(message) => log::warn!(
                "{} ({}): {function} returned fmi3Warning; the FMU logged: \"{message}\"",
                self.name,
                self.model_identifier
            ),
            None => log::warn!(
                "{} ({}): {function} returned fmi3Warning",
                self.name,
                self.model_identifier
            ),
        }
    }

    #[cold]
    fn failure(&mut self, function: &'static str, status: fmi3Status, mark: u64) -> FmiError {
        if status == fmi3Status::Fatal {
            self.fatal = true;
        }
        let logged = self.logger().message_since(mark);
        self.error(function, FmiErrorKind::Fmi3Status(status), logged)
    }

    /// Every value reference names a variable of type `base` (an Enumeration is an Int64), and
    /// `values` is the sum of their element counts.
    #[inline]
    fn check_values(
        &self,
        function: &'static str,
        base: Base3,
        vrs: &[u32],
        values: usize,
    ) -> Result<(), FmiError> {
        let mut total = 0usize;
        for vr in vrs {
            match self.variables.get(vr) {
                Some(&(variable_base, len)) if variable_base == base => total += len,
                Some(&(variable_base, _)) => {
                    return Err(self.error(
                        function,
                        FmiErrorKind::OutOfRange(format!(
                            "value reference {vr} is a {variable_base}, not a {base}"
                        )),
                        None,
                    ));
                }
                None => {
                    return Err(self.error(
                        function,
                        FmiErrorKind::OutOfRange(format!(
                            "value reference {vr} is not a variable of the model description"
                        )),
                        None,
                    ));
                }
            }
        }
        if total == values {
            Ok(())
        } else {
            Err(self.error(
                function,
                FmiErrorKind::LengthMismatch {
                    value_references: total,
                    values,
                },
                None,
            ))
        }
    }

    /// A call without arguments besides the instance.
    fn simple_call(
        &mut self,
        function: &'static str,
        pointer: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    ) -> Result<(), FmiError> {
        let mark = self.begin(function)?;
        // SAFETY: the instance is live and the function belongs to its library.
        let status = unsafe { pointer(self.c()) };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(function, Some(self.c()));
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(function, status, mark)
    }

    /// Keeps the tolerance, start and stop time for `enter_initialization_mode` (FMI 3.0 passes
    /// them there); calls nothing.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmiError> {
        self.experiment = (tolerance, start_time, stop_time);
        Ok(())
    }

    /// `fmi3EnterInitializationMode` with the experiment of `setup_experiment`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi3EnterInitializationMode";
        let mark = self.begin(F)?;
        let (tolerance, start_time, stop_time) = self.experiment;
        let (tolerance_defined, tolerance) = (tolerance.is_some(), tolerance.unwrap_or(0.0));
        let (stop_defined, stop) = (stop_time.is_some(), stop_time.unwrap_or(0.0));
        // SAFETY: scalar arguments; the instance is live.
        let status = unsafe {
            (self.library.functions.fmi3EnterInitializationMode)(
                self.c(),
                boolean(tolerance_defined),
                tolerance,
                start_time,
                boolean(stop_defined),
                stop,
            )
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.flag("toleranceDefined", tolerance_defined)
                .real("tolerance", tolerance)
                .real("startTime", start_time)
                .flag("stopTimeDefined", stop_defined)
                .real("stopTime", stop);
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        let function = self.library.functions.fmi3ExitInitializationMode;
        self.simple_call("fmi3ExitInitializationMode", function)
    }

    /// `fmi3EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<(), FmiError> {
        let function = self.library.functions.fmi3EnterEventMode;
        self.simple_call("fmi3EnterEventMode", function)
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        let function = self.library.functions.fmi3Terminate;
        self.simple_call("fmi3Terminate", function)
    }

    /// `fmi3Reset`.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        let function = self.library.functions.fmi3Reset;
        self.simple_call("fmi3Reset", function)
    }

    /// `fmi3GetDirectionalDerivative`: `sensitivity = J seed` for the Jacobian of the Float64
    /// variables `unknowns` with respect to the Float64 variables `knowns`, every element of an
    /// array (`seed` has one value per element of the knowns, row-major, `sensitivity` one per
    /// element of the unknowns). Refused, naming the capability, when the model description
    /// does not declare `providesDirectionalDerivatives` (nothing is called). No allocation.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi3GetDirectionalDerivative";
        self.check_values(F, Base3::Float64, knowns, seed.len())?;
        self.check_values(F, Base3::Float64, unknowns, sensitivity.len())?;
        let Some(function) = self.library.functions.fmi3GetDirectionalDerivative else {
            return Err(self.error(
                F,
                FmiErrorKind::Unsupported("providesDirectionalDerivatives"),
                None,
            ));
        };
        let mark = self.begin(F)?;
        // SAFETY: each slice has the length passed with it, which the model description's
        // element counts agree with (checked above), and outlives the call; the function is
        // this instance's library's fmi3GetDirectionalDerivative.
        let status = unsafe {
            function(
                self.c(),
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                sensitivity.as_mut_ptr(),
                sensitivity.len(),
            )
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("unknowns", unknowns)
                .integer("nUnknowns", unknowns.len())
                .value_references("knowns", knowns)
                .integer("nKnowns", knowns.len())
                .reals("seed", seed)
                .integer("nSeed", seed.len())
                .reals("sensitivity", sensitivity)
                .integer("nSensitivity", sensitivity.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    typed_access! {
        get_float32, set_float32, f32, Base3::Float32, fmi3GetFloat32, fmi3SetFloat32, reals32;
        get_float64, set_float64, f64, Base3::Float64, fmi3GetFloat64, fmi3SetFloat64, reals;
        get_int8, set_int8, i8, Base3::Int8, fmi3GetInt8, fmi3SetInt8, displayed;
        get_uint8, set_uint8, u8, Base3::UInt8, fmi3GetUInt8, fmi3SetUInt8, displayed;
        get_int16, set_int16, i16, Base3::Int16, fmi3GetInt16, fmi3SetInt16, displayed;
        get_uint16, set_uint16, u16, Base3::UInt16, fmi3GetUInt16, fmi3SetUInt16, displayed;
        get_int32, set_int32, i32, Base3::Int32, fmi3GetInt32, fmi3SetInt32, displayed;
        get_uint32, set_uint32, u32, Base3::UInt32, fmi3GetUInt32, fmi3SetUInt32, displayed;
        get_int64, set_int64, i64, Base3::Int64, fmi3GetInt64, fmi3SetInt64, displayed;
        get_uint64, set_uint64, u64, Base3::UInt64, fmi3GetUInt64, fmi3SetUInt64, displayed;
    }

    /// `fmi3GetBoolean` (through a buffer kept in the instance: C's `bool` is read as non-zero).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetBoolean";
        self.check_values(F, Base3::Boolean, vrs, values.len())?;
        let mark = self.begin(F)?;
        self.booleans.clear();
        self.booleans.resize(values.len(), fmi3False);
        // SAFETY: `booleans` has `values.len()` elements, the count the FMU writes (checked).
        let status = unsafe {
            (self.library.functions.fmi3GetBoolean)(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                self.booleans.as_mut_ptr(),
                values.len(),
            )
        };
        for (value, &raw) in values.iter_mut().zip(&self.booleans) {
            *value = raw != fmi3False;
        }
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("valueReferences", vrs)
                .integer("nValueReferences", vrs.len())
                .booleans("values", values)
                .integer("nValues", values.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetBoolean";
        self.check_values(F, Base3::Boolean, vrs, values.len())?;
        let mark = self.begin(F)?;
        self.booleans.clear();
        self.booleans
            .extend(values.iter().map(|&value| boolean(value)));
        // SAFETY: both buffers are live and agree with the model description (checked).
        let status = unsafe {
            (self.library.functions.fmi3SetBoolean)(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                self.booleans.as_ptr(),
                values.len(),
            )
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("valueReferences", vrs)
                .integer("nValueReferences", vrs.len())
                .booleans("values", values)
                .integer("nValues", values.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3GetString`: the strings are copied (the FMU's pointers are valid until its next
    /// call only).
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetString";
        self.check_values(F, Base3::String, vrs, values.len())?;
        let mark = self.begin(F)?;
        let mut pointers: Vec<fmi3String> = vec![std::ptr::null(); values.len()];
        // SAFETY: `pointers` has the count the FMU writes (checked).
        let status = unsafe {
            (self.library.functions.fmi3GetString)(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
                values.len(),
            )
        };
        if matches!(status, fmi3Status::OK | fmi3Status::Warning) {
            for (value, pointer) in values.iter_mut().zip(&pointers) {
                if pointer.is_null() {
                    return Err(self.error(F, FmiErrorKind::NullPointer, None));
                }
                // SAFETY: non-NULL, NUL-terminated and valid until the next call (standard).
                *value = unsafe { CStr::from_ptr(*pointer) }
                    .to_string_lossy()
                    .into_owned();
            }
        }
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("valueReferences", vrs)
                .integer("nValueReferences", vrs.len())
                .strings("values", values)
                .integer("nValues", values.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3SetString`.
    pub fn set_string<S: AsRef<str>>(&mut self, vrs: &[u32], values: &[S]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetString";
        self.check_values(F, Base3::String, vrs, values.len())?;
        let strings = values
            .iter()
            .map(|value| CString::new(value.as_ref()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.error(F, FmiErrorKind::InteriorNul, None))?;
        let pointers: Vec<fmi3String> = strings.iter().map(|string| string.as_ptr()).collect();
        let mark = self.begin(F)?;
        // SAFETY: `pointers` holds NUL-terminated strings alive for the call; counts checked.
        let status = unsafe {
            (self.library.functions.fmi3SetString)(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_ptr(),
                values.len(),
            )
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("valueReferences", vrs)
                .integer("nValueReferences", vrs.len())
                .strings("values", values)
                .integer("nValues", values.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3GetBinary`: the bytes are copied.
    pub fn get_binary(&mut self, vrs: &[u32], values: &mut [Vec<u8>]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetBinary";
        self.check_values(F, Base3::Binary, vrs, values.len())?;
        let mark = self.begin(F)?;
        self.pointers.clear();
        self.pointers.resize(values.len(), std::ptr::null());
        self.sizes.clear();
        self.sizes.resize(values.len(), 0);
        // SAFETY: both buffers have the count the FMU writes (checked).
        let status = unsafe {
            (self.library.functions.fmi3GetBinary)(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                self.sizes.as_mut_ptr(),
                self.pointers.as_mut_ptr(),
                values.len(),
            )
        };
        if matches!(status, fmi3Status::OK | fmi3Status::Warning) {
            for ((value, &pointer), &size) in values.iter_mut().zip(&self.pointers).zip(&self.sizes)
            {
                value.clear();
                if size == 0 {
                    continue;
                }
                if pointer.is_null() {
                    return Err(self.error(F, FmiErrorKind::NullPointer, None));
                }
                // SAFETY: the FMU gives `size` readable bytes at `pointer`, valid until its
                // next call (standard).
                value.extend_from_slice(unsafe { std::slice::from_raw_parts(pointer, size) });
            }
        }
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("valueReferences", vrs)
                .integer("nValueReferences", vrs.len())
                .integer("nValues", values.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3SetBinary`.
    pub fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetBinary";
        self.check_values(F, Base3::Binary, vrs, values.len())?;
        let mark = self.begin(F)?;
        self.pointers.clear();
        self.pointers
            .extend(values.iter().map(|bytes| bytes.as_ptr()));
        self.sizes.clear();
        self.sizes.extend(values.iter().map(|bytes| bytes.len()));
        // SAFETY: the byte slices, their pointers and sizes are live for the call.
        let status = unsafe {
            (self.library.functions.fmi3SetBinary)(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                self.sizes.as_ptr(),
                self.pointers.as_ptr(),
                values.len(),
            )
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.value_references("valueReferences", vrs)
                .integer("nValueReferences", vrs.len())
                .integer("nValues", values.len());
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)
    }

    /// `fmi3DoStep(t, h, noSetFMUStatePriorToCurrentPoint)`.
    pub fn do_step(
        &mut self,
        current_communication_point: f64,
        communication_step_size: f64,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<DoStepResult, FmiError> {
        const F: &str = "fmi3DoStep";
        let Some(functions) = self.library.co_simulation else {
            return Err(self.error(
                F,
                FmiErrorKind::NotModelExchange("the FMU does not declare <CoSimulation>"),
                None,
            ));
        };
        if self.interface != Interface::CoSimulation {
            return Err(self.error(
                F,
                FmiErrorKind::NotModelExchange("the instance is a Model Exchange instance"),
                None,
            ));
        }
        let mark = self.begin(F)?;
        let (mut event, mut terminate, mut early) = (fmi3False, fmi3False, fmi3False);
        let mut last = current_communication_point;
        // SAFETY: the out-pointers point at live locals; the instance is live.
        let status = unsafe {
            (functions.fmi3DoStep)(
                self.c(),
                current_communication_point,
                communication_step_size,
                boolean(no_set_fmu_state_prior_to_current_point),
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        let result = DoStepResult {
            event_handling_needed: event != fmi3False,
            terminate_simulation: terminate != fmi3False,
            early_return: early != fmi3False,
            last_successful_time: last,
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.real("currentCommunicationPoint", current_communication_point)
                .real("communicationStepSize", communication_step_size)
                .flag(
                    "noSetFMUStatePriorToCurrentPoint",
                    no_set_fmu_state_prior_to_current_point,
                )
                .flag("eventHandlingNeeded", result.event_handling_needed)
                .flag("terminateSimulation", result.terminate_simulation)
                .flag("earlyReturn", result.early_return)
                .real("lastSuccessfulTime", last);
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        match status {
            // A discard with terminateSimulation is the FMU asking to end: the caller sees the
            // flag in the result.
            fmi3Status::Discard if result.terminate_simulation => Ok(result),
            _ => self.finish(F, status, mark).map(|()| result),
        }
    }

    /// `fmi3UpdateDiscreteStates`: one pass of the event iteration, in FMI 2.0's terms.
    pub fn update_discrete_states(&mut self) -> Result<EventInfo, FmiError> {
        const F: &str = "fmi3UpdateDiscreteStates";
        let mark = self.begin(F)?;
        let (mut update, mut terminate, mut nominals, mut values, mut defined) =
            (fmi3False, fmi3False, fmi3False, fmi3False, fmi3False);
        let mut next = 0.0;
        // SAFETY: every out-pointer points at a live local; the instance is live.
        let status = unsafe {
            (self.library.functions.fmi3UpdateDiscreteStates)(
                self.c(),
                &mut update,
                &mut terminate,
                &mut nominals,
                &mut values,
                &mut defined,
                &mut next,
            )
        };
        let info = EventInfo {
            new_discrete_states_needed: update != fmi3False,
            terminate_simulation: terminate != fmi3False,
            nominals_of_continuous_states_changed: nominals != fmi3False,
            values_of_continuous_states_changed: values != fmi3False,
            next_event_time: (defined != fmi3False).then_some(next),
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.flag("discreteStatesNeedUpdate", info.new_discrete_states_needed)
                .flag("terminateSimulation", info.terminate_simulation)
                .flag(
                    "nominalsOfContinuousStatesChanged",
                    info.nominals_of_continuous_states_changed,
                )
                .flag(
                    "valuesOfContinuousStatesChanged",
                    info.values_of_continuous_states_changed,
                )
                .flag("nextEventTimeDefined", defined != fmi3False)
                .real("nextEventTime", next);
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)?;
        Ok(info)
    }
}

/// The Model Exchange calls.
impl Instance3 {
    fn me(
        &self,
        function: &'static str,
    ) -> Result<super::library::ModelExchangeFunctions, FmiError> {
        match (self.interface, self.library.model_exchange) {
            (Interface::ModelExchange, Some(functions)) => Ok(functions),
            _ => Err(self.error(
                function,
                FmiErrorKind::NotModelExchange("the instance is not a Model Exchange instance"),
                None,
            )),
        }
    }

    /// `fmi3EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi3EnterContinuousTimeMode";
        let function = self.me(F)?.fmi3EnterContinuousTimeMode;
        self.simple_call(F, function)
    }

    /// `fmi3CompletedIntegratorStep`.
    pub fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<StepCompletion, FmiError> {
        const F: &str = "fmi3CompletedIntegratorStep";
        let function = self.me(F)?.fmi3CompletedIntegratorStep;
        let mark = self.begin(F)?;
        let (mut enter_event_mode, mut terminate) = (fmi3False, fmi3False);
        // SAFETY: both out-pointers point at live locals.
        let status = unsafe {
            function(
                self.c(),
                boolean(no_set_fmu_state_prior_to_current_point),
                &mut enter_event_mode,
                &mut terminate,
            )
        };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(F, Some(self.c()));
            line.flag(
                "noSetFMUStatePriorToCurrentPoint",
                no_set_fmu_state_prior_to_current_point,
            )
            .flag("enterEventMode", enter_event_mode != fmi3False)
            .flag("terminateSimulation", terminate != fmi3False);
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(F, status, mark)?;
        Ok(StepCompletion {
            enter_event_mode: enter_event_mode != fmi3False,
            terminate_simulation: terminate != fmi3False,
        })
    }

    /// `fmi3SetTime`. No allocation.
    pub fn set_time(&mut self, time: f64) -> Result<(), FmiError> {
        const F: &str = "fmi3SetTime";
        let function = self.me(F)?.fmi3SetTime;
        // SAFETY: the function is this instance's library's fmi3SetTime.
        unsafe { me_calls::set_time(self, F, function, time) }
    }

    /// `fmi3SetContinuousStates`. No allocation.
    pub fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi3SetContinuousStates",
            values: "continuousStates",
            count: "nContinuousStates",
        };
        let function = self.me(CALL.function)?.fmi3SetContinuousStates;
        // SAFETY: the function is this instance's library's fmi3SetContinuousStates.
        unsafe { me_calls::set_vector(self, &CALL, function, states) }
    }

    /// `fmi3GetContinuousStates`. No allocation.
    pub fn get_continuous_states(&mut self, states: &mut [f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi3GetContinuousStates",
            values: "continuousStates",
            count: "nContinuousStates",
        };
        let function = self.me(CALL.function)?.fmi3GetContinuousStates;
        // SAFETY: the function is this instance's library's fmi3GetContinuousStates.
        unsafe { me_calls::get_vector(self, &CALL, function, states) }
    }

    /// `fmi3GetContinuousStateDerivatives`. No allocation.
    pub fn get_derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi3GetContinuousStateDerivatives",
            values: "derivatives",
            count: "nContinuousStates",
        };
        let function = self.me(CALL.function)?.fmi3GetContinuousStateDerivatives;
        // SAFETY: the function is this instance's library's
        // fmi3GetContinuousStateDerivatives.
        unsafe { me_calls::get_vector(self, &CALL, function, derivatives) }
    }

    /// `fmi3GetEventIndicators`. No allocation.
    pub fn get_event_indicators(&mut self, indicators: &mut [f64]) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi3GetEventIndicators",
            values: "eventIndicators",
            count: "nEventIndicators",
        };
        let function = self.me(CALL.function)?.fmi3GetEventIndicators;
        // SAFETY: the function is this instance's library's fmi3GetEventIndicators.
        unsafe { me_calls::get_vector(self, &CALL, function, indicators) }
    }

    /// `fmi3GetNominalsOfContinuousStates`.
    pub fn get_nominals_of_continuous_states(
        &mut self,
        nominals: &mut [f64],
    ) -> Result<(), FmiError> {
        const CALL: VectorCall = VectorCall {
            function: "fmi3GetNominalsOfContinuousStates",
            values: "nominals",
            count: "nContinuousStates",
        };
        let function = self.me(CALL.function)?.fmi3GetNominalsOfContinuousStates;
        // SAFETY: the function is this instance's library's
        // fmi3GetNominalsOfContinuousStates.
        unsafe { me_calls::get_vector(self, &CALL, function, nominals) }
    }

    /// `fmi3GetNumberOfContinuousStates`.
    pub fn number_of_continuous_states(&mut self) -> Result<usize, FmiError> {
        const F: &str = "fmi3GetNumberOfContinuousStates";
        let function = self.me(F)?.fmi3GetNumberOfContinuousStates;
        self.get_count(F, function, "nContinuousStates")
    }

    /// `fmi3GetNumberOfEventIndicators`.
    pub fn number_of_event_indicators(&mut self) -> Result<usize, FmiError> {
        const F: &str = "fmi3GetNumberOfEventIndicators";
        let function = self.me(F)?.fmi3GetNumberOfEventIndicators;
        self.get_count(F, function, "nEventIndicators")
    }

    fn get_count(
        &mut self,
        function: &'static str,
        pointer: unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status,
        name: &str,
    ) -> Result<usize, FmiError> {
        let mark = self.begin(function)?;
        let mut count = 0usize;
        // SAFETY: the out-pointer points at a live local.
        let status = unsafe { pointer(self.c(), &mut count) };
        if let Some(trace) = &self.trace {
            let mut line = trace.line(function, Some(self.c()));
            line.integer(name, count);
            trace.emit(&self.name, line.status(as_fmi2(status)));
        }
        self.finish(function, status, mark)?;
        Ok(count)
    }
}

impl CallSite for Instance3 {
    type Status = fmi3Status;

    fn begin(&mut self, function: &'static str) -> Result<u64, FmiError> {
        Instance3::begin(self, function)
    }

    fn finish(
        &mut self,
        function: &'static str,
        status: fmi3Status,
        mark: u64,
    ) -> Result<(), FmiError> {
        Instance3::finish(self, function, status, mark)
    }

    fn handle(&self) -> *mut c_void {
        self.c()
    }

    fn tracing(&self) -> (&str, Option<&CallTrace>) {
        (&self.name, self.trace.as_ref())
    }

    fn traced(status: fmi3Status) -> fmi2Status {
        as_fmi2(status)
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        if self.fatal {
            // The standard forbids any call after fmi3Fatal: the instance and its environment
            // are leaked, with the library kept loaded (`std::mem::forget` of a clone).
            std::mem::forget(Arc::clone(&self.library));
            return;
        }
        if let Some(trace) = &self.trace {
            let mut line = trace.line("fmi3FreeInstance", Some(self.c()));
            trace.emit(&self.name, line.no_status());
        }
        // SAFETY: the instance is live and freed once, here; afterwards the FMU holds no
        // pointer into the environment, which is freed once.
        unsafe {
            (self.library.functions.fmi3FreeInstance)(self.c());
            Environment3::free(self.environment);
        }
        self.library.live_instances.fetch_sub(1, Ordering::AcqRel);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instance_is_send() {
        fn send<T: Send>() {}
        send::<Instance3>();
    }
}
