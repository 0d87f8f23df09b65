//! The export layer: a model written once becomes an FMI 2.0 FMU (Co-Simulation, and Model
//! Exchange for models that declare continuous states); the core is independent of the standard.
//!
//! A model crate implements [`Model`] for an adapter type and declares its variables once in an
//! [`FmuDeclaration`]. From that one declaration this crate derives
//! - the C ABI: [`export_fmi2!`] emits every FMI 2.0 function for the type, each going through
//!   the one guard (state machine table, pointer checks, panic catching, logging);
//! - the `modelDescription.xml`, the GUID and the HTML documentation ([`fmi2::describe`]);
//! - saving and restoring the variables in FMU states, and setting them by name ([`variables`]).
//!
//! The core, the same for every standard, inner to outer: [`declaration`] and [`model`] (what a
//! model provides), [`state_machine`] (the states of both standards, masks, the call-table
//! trait), [`instance`] (one instance in safe Rust), [`variables`] and [`snapshot`] (FMU state),
//! [`logging`], [`call`] (status, errors and the guard's logic) and [`handle`] (the shared FFI
//! layer: instance pointers, host arrays, FMU-state pointers). One front per standard on top:
//! [`fmi2`] (its call table, C functions and XML writer).
pub mod call;
pub mod declaration;
pub mod fmi2;
pub mod handle;
pub mod instance;
pub mod logging;
pub mod model;
pub mod snapshot;
pub mod state_machine;
pub mod variables;

pub use declaration::*;
pub use model::Model;
pub use snapshot::{StateReader, StateWriter};
pub use variables::{VariableValue, set_by_name};

/// Re-exported for the expansion of [`export_fmi2!`].
#[doc(hidden)]
pub use fmi2_abi as abi;

/// Emits the 44 FMI 2.0 functions (the 34 of Co-Simulation and the 10 of Model Exchange) for
/// `$model` (a type implementing [`Model`]), under their standard C names. Invoke it once, in the FMU's `cdylib` crate only: a library
/// that links two models must not export both.
/// A Real [`Variable`] of `$model` over one field path: a getter and, for inputs and parameters,
/// a setter on the same path. One form per causality:
///
/// ```text
/// real_variable!(M; output "y", 1, Some("rad"), DEPENDS_ON, "description", outputs.y)
/// real_variable!(M; input "u", 2, Some("MU"), "description", inputs.u)
/// real_variable!(M; parameter Fixed "k", 3, None, Some(0.0), "description", config.k)
/// ```
#[macro_export]
macro_rules! real_variable {
    ($model:ty; output $name:literal, $vr:literal, $unit:expr, $depends_on:expr,
     $description:literal, $($path:tt)+) => {
        $crate::Variable {
            name: $name,
            value_reference: $vr,
            description: $description,
            causality: $crate::Causality::Output,
            variability: $crate::Variability::Continuous,
            initial: None,
            value: $crate::Value::Real {
                unit: $unit,
                min: None,
                max: None,
                get: |m: &$model| m.$($path)+,
                set: None,
            },
            depends_on: $depends_on,
        }
    };
    ($model:ty; input $name:literal, $vr:literal, $unit:expr, $description:literal,
     $($path:tt)+) => {
        $crate::real_variable!(@settable $model; $name, $vr, Input, Continuous, $unit, None,
                               $description, $($path)+)
    };
    ($model:ty; parameter $variability:ident $name:literal, $vr:literal, $unit:expr, $min:expr,
     $description:literal, $($path:tt)+) => {
        $crate::real_variable!(@settable $model; $name, $vr, Parameter, $variability, $unit,
                               $min, $description, $($path)+)
    };
    (@settable $model:ty; $name:literal, $vr:literal, $causality:ident, $variability:ident,
     $unit:expr, $min:expr, $description:literal, $($path:tt)+) => {
        $crate::Variable {
            name: $name,
            value_reference: $vr,
            description: $description,
            causality: $crate::Causality::$causality,
            variability: $crate::Variability::$variability,
            initial: None,
            value: $crate::Value::Real {
                unit: $unit,
                min: $min,
                max: None,
                get: |m: &$model| m.$($path)+,
                set: Some(|m: &mut $model, v: f64| m.$($path)+ = v),
            },
            depends_on: &[],
        }
    };
}

#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        mod fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use $crate::abi::*;
            use $crate::fmi2::ffi;
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
                ffi::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
                ffi::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                logging_on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_debug_logging::<M>(c, logging_on, n, categories) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                instance_name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resource_location: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe {
                    ffi::instantiate::<M>(
                        instance_name,
                        fmu_type,
                        guid,
                        resource_location,
                        functions,
                        visible,
                        logging_on,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start_time: fmi2Real,
                stop_time_defined: fmi2Boolean,
                stop_time: fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe {
                    ffi::setup_experiment::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start_time,
                        stop_time_defined,
                        stop_time,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_real::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_integer::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_boolean::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_string::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_real::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_integer::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_boolean::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_string::<M>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_fmu_state::<M>(c, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_fmu_state::<M>(c, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::free_fmu_state::<M>(c, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::serialized_fmu_state_size::<M>(c, state, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                serialized: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::serialize_fmu_state::<M>(c, state, serialized, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serialized: *const fmi2Byte,
                size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::deserialize_fmu_state::<M>(c, serialized, size, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                unknowns: *const fmi2ValueReference,
                n_unknowns: usize,
                knowns: *const fmi2ValueReference,
                n_knowns: usize,
                dv_known: *const fmi2Real,
                dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe {
                    ffi::get_directional_derivative::<M>(
                        c, unknowns, n_unknowns, knowns, n_knowns, dv_known, dv_unknown,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_real_input_derivatives::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_real_output_derivatives::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                current_communication_point: fmi2Real,
                communication_step_size: fmi2Real,
                no_set_fmu_state_prior_to_current_point: fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe {
                    ffi::do_step::<M>(
                        c,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior_to_current_point,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::cancel_step::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_status::<M>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_real_status::<M>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_integer_status::<M>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_boolean_status::<M>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_string_status::<M>(c, kind, value) }
            }

            // ---- Model Exchange (refused by the state table on a Co-Simulation instance;
            // a model without continuous states is never instantiated as Model Exchange) ----
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::enter_event_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                event_info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::new_discrete_states::<M>(c, event_info) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::enter_continuous_time_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_set_fmu_state_prior_to_current_point: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate_simulation: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe {
                    ffi::completed_integrator_step::<M>(
                        c,
                        no_set_fmu_state_prior_to_current_point,
                        enter_event_mode,
                        terminate_simulation,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_time::<M>(c, time) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::set_continuous_states::<M>(c, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                derivatives: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_derivatives::<M>(c, derivatives, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                indicators: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_event_indicators::<M>(c, indicators, ni) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_continuous_states::<M>(c, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x_nominal: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: forwarded under the FMI pointer contract the caller accepted.
                unsafe { ffi::get_nominals_of_continuous_states::<M>(c, x_nominal, nx) }
            }
        }
    };
}
