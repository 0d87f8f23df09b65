//! Loading an FMI 3.0 FMU's shared library and resolving its functions: the common ones, then
//! those of each interface the model description declares.

use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

use fmi3_abi::*;
use model_description::fmi3::InterfaceAttributes;

use crate::error::ImportError;
use crate::library::{open_library, resolve_symbol};

/// Declares a struct of typed function pointers and its resolver from one list (as FMI 2.0's
/// `Fmi2Functions`): required functions must be exported; optional ones belong to a capability
/// of the interface element and are `None` when not exported and not declared (a declared
/// capability whose function is missing is an error naming both), or are not used by this
/// importer at all (capability `""`: never required).
macro_rules! fmi3_functions {
    (
        $(#[$meta:meta])*
        $struct:ident
        required { $($name:ident: $type:ty,)* }
        optional { $($opt:ident: $opt_type:ty => $capability:literal,)* }
    ) => {
        $(#[$meta])*
        #[allow(non_snake_case)]
        #[derive(Clone, Copy, Debug)]
        pub struct $struct {
            $(
                #[doc = concat!("`", stringify!($name), "`.")]
                pub $name: $type,
            )*
            $(
                #[doc = concat!("`", stringify!($opt), "` (optional).")]
                pub $opt: Option<$opt_type>,
            )*
        }

        impl $struct {
            /// The C names of the required functions, then of the optional ones.
            pub const NAMES: &[&str] = &[$(stringify!($name),)* $(stringify!($opt)),*];

            /// Looks every function up in `library` (at `path`, for messages); `declared`
            /// tells whether the interface declares a capability flag.
            ///
            /// # Safety
            /// Each symbol found must be the FMI 3.0 function of that name with the C signature
            /// of `fmi3FunctionTypes.h`, and the pointers must not outlive `library`.
            pub(crate) unsafe fn resolve(
                library: &libloading::Library,
                path: &Path,
                declared: &dyn Fn(&str) -> bool,
            ) -> Result<Self, ImportError> {
                // A struct without optional functions does not look at the capabilities.
                let _ = declared;
                Ok(Self {
                    $(
                        // SAFETY: the caller guarantees the symbol's type and keeps `library`
                        // loaded while the pointer is used (`LoadedLibrary3` owns both).
                        $name: unsafe { resolve_symbol::<$type>(library, path, stringify!($name)) }?,
                    )*
                    $(
                        // SAFETY: as above.
                        $opt: match unsafe { resolve_symbol::<$opt_type>(library, path, stringify!($opt)) } {
                            Ok(function) => Some(function),
                            Err(ImportError::MissingFunction { library, function, reason })
                                if !$capability.is_empty() && declared($capability) =>
                            {
                                return Err(ImportError::MissingDeclaredFunction {
                                    library,
                                    function,
                                    capability: $capability,
                                    reason,
                                });
                            }
                            Err(_) => None,
                        },
                    )*
                })
            }
        }
    };
}

fmi3_functions! {
    /// The FMI 3.0 functions every interface shares (those this importer calls are required;
    /// FMU state, derivatives, configuration mode, clocks and variable dependencies are
    /// optional). Valid while the library is loaded; calling them is `unsafe`, the instance
    /// types are the safe API.
    Fmi3Functions
    required {
        fmi3GetVersion: fmi3GetVersionTYPE,
        fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE,
        fmi3FreeInstance: fmi3FreeInstanceTYPE,
        fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE,
        fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
        fmi3EnterEventMode: fmi3EnterEventModeTYPE,
        fmi3Terminate: fmi3TerminateTYPE,
        fmi3Reset: fmi3ResetTYPE,
        fmi3GetFloat32: fmi3GetFloat32TYPE,
        fmi3GetFloat64: fmi3GetFloat64TYPE,
        fmi3GetInt8: fmi3GetInt8TYPE,
        fmi3GetUInt8: fmi3GetUInt8TYPE,
        fmi3GetInt16: fmi3GetInt16TYPE,
        fmi3GetUInt16: fmi3GetUInt16TYPE,
        fmi3GetInt32: fmi3GetInt32TYPE,
        fmi3GetUInt32: fmi3GetUInt32TYPE,
        fmi3GetInt64: fmi3GetInt64TYPE,
        fmi3GetUInt64: fmi3GetUInt64TYPE,
        fmi3GetBoolean: fmi3GetBooleanTYPE,
        fmi3GetString: fmi3GetStringTYPE,
        fmi3GetBinary: fmi3GetBinaryTYPE,
        fmi3SetFloat32: fmi3SetFloat32TYPE,
        fmi3SetFloat64: fmi3SetFloat64TYPE,
        fmi3SetInt8: fmi3SetInt8TYPE,
        fmi3SetUInt8: fmi3SetUInt8TYPE,
        fmi3SetInt16: fmi3SetInt16TYPE,
        fmi3SetUInt16: fmi3SetUInt16TYPE,
        fmi3SetInt32: fmi3SetInt32TYPE,
        fmi3SetUInt32: fmi3SetUInt32TYPE,
        fmi3SetInt64: fmi3SetInt64TYPE,
        fmi3SetUInt64: fmi3SetUInt64TYPE,
        fmi3SetBoolean: fmi3SetBooleanTYPE,
        fmi3SetString: fmi3SetStringTYPE,
        fmi3SetBinary: fmi3SetBinaryTYPE,
        fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE,
    }
    optional {
        fmi3GetClock: fmi3GetClockTYPE => "",
        fmi3SetClock: fmi3SetClockTYPE => "",
        fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE => "",
        fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE => "",
        fmi3GetFMUState: fmi3GetFMUStateTYPE => "canGetAndSetFMUState",
        fmi3SetFMUState: fmi3SetFMUStateTYPE => "canGetAndSetFMUState",
        fmi3FreeFMUState: fmi3FreeFMUStateTYPE => "canGetAndSetFMUState",
        fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE => "canSerializeFMUState",
        fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE => "canSerializeFMUState",
        fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE => "canSerializeFMUState",
        fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE => "providesDirectionalDerivatives",
        fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE => "providesAdjointDerivatives",
        fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE => "",
        fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE => "",
        fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE => "",
        fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE => "",
        fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE => "",
        fmi3GetShiftFraction: fmi3GetShiftFractionTYPE => "",
        fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE => "",
        fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE => "",
        fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE => "",
        fmi3SetShiftFraction: fmi3SetShiftFractionTYPE => "",
        fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE => "providesEvaluateDiscreteStates",
    }
}

fmi3_functions! {
    /// The Co-Simulation functions of an FMI 3.0 library.
    CoSimulationFunctions
    required {
        fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE,
        fmi3DoStep: fmi3DoStepTYPE,
    }
    optional {
        fmi3EnterStepMode: fmi3EnterStepModeTYPE => "hasEventMode",
        fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE => "maxOutputDerivativeOrder",
    }
}

fmi3_functions! {
    /// The Model Exchange functions of an FMI 3.0 library.
    ModelExchangeFunctions
    required {
        fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE,
        fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE,
        fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE,
        fmi3SetTime: fmi3SetTimeTYPE,
        fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE,
        fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE,
        fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE,
        fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE,
        fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE,
        fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE,
        fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE,
    }
    optional {}
}

/// Which interface a library is loaded for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    /// "Co-Simulation" or "Model Exchange".
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// An interface a library serves: which, its attributes, and its own capability flags.
pub(crate) type Served<'a> = (Interface, &'a InterfaceAttributes, &'a dyn Fn(&str) -> bool);

/// One FMI 3.0 library, loaded, with its common functions and the functions of the interfaces
/// it serves resolved. Shared behind an `Arc` by the FMU and its instances.
pub(crate) struct LoadedLibrary3 {
    pub(crate) functions: Fmi3Functions,
    pub(crate) co_simulation: Option<CoSimulationFunctions>,
    pub(crate) model_exchange: Option<ModelExchangeFunctions>,
    pub(crate) path: PathBuf,
    /// Instances alive now (for `canBeInstantiatedOnlyOncePerProcess`).
    pub(crate) live_instances: AtomicUsize,
    /// Declared last: the pointers above must not outlive it.
    _library: libloading::Library,
}

impl LoadedLibrary3 {
    /// Loads the library at `path` and resolves the common functions (their optional ones by
    /// the capabilities of `interfaces`, the interfaces this library serves) and each
    /// interface's own. `fmi3GetVersion` must say 3.x.
    pub(crate) fn load(
        path: &Path,
        interfaces: &[Served<'_>],
    ) -> Result<LoadedLibrary3, ImportError> {
        let declared = |capability: &str| {
            interfaces.iter().any(|(_, attributes, own)| {
                own(capability)
                    || match capability {
                        "canGetAndSetFMUState" => attributes.can_get_and_set_fmu_state,
                        "canSerializeFMUState" => attributes.can_serialize_fmu_state,
                        "providesDirectionalDerivatives" => {
                            attributes.provides_directional_derivatives
                        }
                        "providesAdjointDerivatives" => attributes.provides_adjoint_derivatives,
                        _ => false,
                    }
            })
        };
        let library = open_library(path)?;
        // SAFETY: the library is an FMI 3.0 FMU's binary, found where the standard puts it, so
        // its fmi3* symbols are the standard's functions with the standard's signatures; the
        // pointers are stored next to `library` below.
        let functions = unsafe { Fmi3Functions::resolve(&library, path, &declared) }?;
        // SAFETY: fmi3GetVersion takes no arguments and may be called before any instance
        // exists; it returns a static NUL-terminated string (checked for NULL).
        let version = unsafe { (functions.fmi3GetVersion)() };
        let version = if version.is_null() {
            "(NULL)".to_owned()
        } else {
            // SAFETY: non-NULL, NUL-terminated static string per the standard.
            unsafe { CStr::from_ptr(version) }
                .to_string_lossy()
                .into_owned()
        };
        if !version.starts_with("3.") {
            return Err(ImportError::WrongFmiVersion {
                library: path.to_path_buf(),
                found: version,
            });
        }
        let mut loaded = LoadedLibrary3 {
            functions,
            co_simulation: None,
            model_exchange: None,
            path: path.to_path_buf(),
            live_instances: AtomicUsize::new(0),
            _library: library,
        };
        for (interface, _, own) in interfaces {
            match interface {
                Interface::CoSimulation => {
                    // SAFETY: as above: the library's fmi3* symbols have the standard's
                    // signatures, and the pointers live next to the library in `loaded`.
                    let functions =
                        unsafe { CoSimulationFunctions::resolve(&loaded._library, path, own) }?;
                    loaded.co_simulation = Some(functions);
                }
                Interface::ModelExchange => {
                    // SAFETY: as above.
                    let functions =
                        unsafe { ModelExchangeFunctions::resolve(&loaded._library, path, own) }?;
                    loaded.model_exchange = Some(functions);
                }
            }
        }
        Ok(loaded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_structs_cover_every_standard_function_but_scheduled_execution() {
        let mut ours: Vec<&str> = Fmi3Functions::NAMES.to_vec();
        ours.extend(CoSimulationFunctions::NAMES);
        ours.extend(ModelExchangeFunctions::NAMES);
        let mut standard: Vec<&str> = COMMON_FUNCTION_NAMES.to_vec();
        standard.extend(CO_SIMULATION_FUNCTION_NAMES);
        standard.extend(MODEL_EXCHANGE_FUNCTION_NAMES);
        ours.sort_unstable();
        standard.sort_unstable();
        assert_eq!(ours, standard);
    }

    #[test]
    fn a_library_that_is_not_an_fmu_is_refused_naming_the_first_missing_function() {
        if !cfg!(target_os = "linux") {
            return;
        }
        let error = LoadedLibrary3::load(Path::new("libc.so.6"), &[])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            error.contains("does not export the FMI 3.0 function fmi3GetVersion"),
            "{error}"
        );
    }
}
