//! Loading an FMU's shared library and resolving its FMI 2.0 functions: those common to both
//! interfaces and the Co-Simulation ones ([`Fmi2Functions`]), the Model Exchange ones
//! ([`ModelExchangeFunctions`]) when the library serves that interface.

use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

use fmi2_abi::*;

use super::error::ImportError;
use super::me::ModelExchangeFunctions;

/// Declares [`Fmi2Functions`] (one typed field per function) and its resolver from one list, so
/// that the struct, the names looked up and the check against
/// [`fmi2_abi::CO_SIMULATION_FUNCTION_NAMES`] cannot disagree.
///
/// Functions listed as `optional` belong to a capability of the interface element: the library
/// need not export them when the model description does not declare the capability
/// (`canGetAndSetFMUstate="false"`, ...), so such an FMU loads and runs; their fields are
/// `None` then, and a call that needs one is refused naming the flag. A function whose
/// capability is declared must be exported (as FMPy requires).
///
/// Functions listed as `co_simulation` are Co-Simulation's own: a library loaded for Model
/// Exchange only (a Model-Exchange-only FMU, or the ME binary of an FMU whose two interfaces have
/// different model identifiers) need not export them, and a missing one is replaced by a stand-in
/// of [`absent`] that returns `fmi2Error` (the Model Exchange master never calls them; a call
/// through [`Instance`](super::Instance) fails as the FMU would refuse it).
macro_rules! fmi2_functions {
    (
        required { $($name:ident: $type:ty,)* }
        co_simulation { $($cs:ident: $cs_type:ty = $stand_in:path,)* }
        optional { $($opt:ident: $opt_type:ty => $capability:literal,)* }
    ) => {
        /// The FMI 2.0 Co-Simulation functions of one loaded FMU library, as typed function
        /// pointers (field names are the C names); the optional ones are `None` when the
        /// library does not export them (and the model description does not declare them).
        ///
        /// Valid as long as the library is loaded: the importer keeps the library alive for as long
        /// as the [`Fmu`](super::Fmu) or any of its [`Instance`](super::Instance)s lives. Calling a
        /// pointer is `unsafe` (the FMU trusts every pointer it is given); [`Instance`](super::Instance)
        /// is the safe API over them.
        #[allow(non_snake_case)]
        #[derive(Clone, Copy, Debug)]
        pub struct Fmi2Functions {
            $(
                #[doc = concat!("`", stringify!($name), "`.")]
                pub $name: $type,
            )*
            $(
                #[doc = concat!("`", stringify!($cs), "` (a stand-in returning `fmi2Error` in a \
                                 library loaded for Model Exchange only that does not export it).")]
                pub $cs: $cs_type,
            )*
            $(
                #[doc = concat!("`", stringify!($opt), "` (needed for `", $capability, "`).")]
                pub $opt: Option<$opt_type>,
            )*
        }

        impl Fmi2Functions {
            /// The C names of the required functions, the Co-Simulation ones, then the optional
            /// ones.
            pub const NAMES: &[&str] =
                &[$(stringify!($name),)* $(stringify!($cs),)* $(stringify!($opt)),*];

            /// The Co-Simulation functions that a Model-Exchange-only library need not export.
            pub const CO_SIMULATION_ONLY: &[&str] = &[$(stringify!($cs)),*];

            /// The optional functions with the capability flag each belongs to.
            pub const OPTIONAL: &[(&str, &str)] = &[$((stringify!($opt), $capability)),*];

            /// Looks every function up in `library` (at `path`, for messages); `declared` tells
            /// whether the model description declares a capability flag; `co_simulation`
            /// whether the library serves Co-Simulation (then its functions are required).
            ///
            /// # Safety
            /// Each symbol found must be the FMI 2.0 function of that name, with the C signature of
            /// `fmi2FunctionTypes.h`: the pointers are typed on that assumption.
            unsafe fn resolve(
                library: &libloading::Library,
                path: &Path,
                declared: &dyn Fn(&str) -> bool,
                co_simulation: bool,
            ) -> Result<Self, ImportError> {
                Ok(Self {
                    $(
                        // SAFETY: the caller guarantees the symbol has this function's C type; the
                        // pointer is copied out of the `Symbol` and stays valid as long as
                        // `library` is loaded, which `LoadedLibrary` (the only caller) guarantees by
                        // owning the library next to the pointers.
                        $name: unsafe { resolve_symbol::<$type>(library, path, stringify!($name)) }?,
                    )*
                    $(
                        // SAFETY: as above; the stand-in has the same C type.
                        $cs: match unsafe { resolve_symbol::<$cs_type>(library, path, stringify!($cs)) } {
                            Ok(function) => function,
                            Err(error) if co_simulation => return Err(error),
                            Err(_) => $stand_in,
                        },
                    )*
                    $(
                        // SAFETY: as above.
                        $opt: match unsafe { resolve_symbol::<$opt_type>(library, path, stringify!($opt)) } {
                            Ok(function) => Some(function),
                            Err(ImportError::MissingFunction { library, function, reason })
                                if declared($capability) =>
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

fmi2_functions! {
    required {
        fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
        fmi2GetVersion: fmi2GetVersionTYPE,
        fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
        fmi2Instantiate: fmi2InstantiateTYPE,
        fmi2FreeInstance: fmi2FreeInstanceTYPE,
        fmi2SetupExperiment: fmi2SetupExperimentTYPE,
        fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
        fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
        fmi2Terminate: fmi2TerminateTYPE,
        fmi2Reset: fmi2ResetTYPE,
        fmi2GetReal: fmi2GetRealTYPE,
        fmi2GetInteger: fmi2GetIntegerTYPE,
        fmi2GetBoolean: fmi2GetBooleanTYPE,
        fmi2GetString: fmi2GetStringTYPE,
        fmi2SetReal: fmi2SetRealTYPE,
        fmi2SetInteger: fmi2SetIntegerTYPE,
        fmi2SetBoolean: fmi2SetBooleanTYPE,
        fmi2SetString: fmi2SetStringTYPE,
    }
    co_simulation {
        fmi2DoStep: fmi2DoStepTYPE = absent::do_step,
        fmi2CancelStep: fmi2CancelStepTYPE = absent::cancel_step,
        fmi2GetStatus: fmi2GetStatusTYPE = absent::get_status,
        fmi2GetRealStatus: fmi2GetRealStatusTYPE = absent::get_real_status,
        fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE = absent::get_integer_status,
        fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE = absent::get_boolean_status,
        fmi2GetStringStatus: fmi2GetStringStatusTYPE = absent::get_string_status,
    }
    optional {
        fmi2GetFMUstate: fmi2GetFMUstateTYPE => "canGetAndSetFMUstate",
        fmi2SetFMUstate: fmi2SetFMUstateTYPE => "canGetAndSetFMUstate",
        fmi2FreeFMUstate: fmi2FreeFMUstateTYPE => "canGetAndSetFMUstate",
        fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE => "canSerializeFMUstate",
        fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE => "canSerializeFMUstate",
        fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE => "canSerializeFMUstate",
        fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE => "providesDirectionalDerivative",
        fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE => "canInterpolateInputs",
        fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE => "maxOutputDerivativeOrder",
    }
}

/// Stand-ins for the Co-Simulation functions a library loaded for Model Exchange only does not
/// export: each returns `fmi2Error` and touches none of its arguments.
mod absent {
    use fmi2_abi::*;

    pub(super) unsafe extern "C" fn do_step(
        _: fmi2Component,
        _: fmi2Real,
        _: fmi2Real,
        _: fmi2Boolean,
    ) -> fmi2Status {
        fmi2Status::Error
    }

    pub(super) unsafe extern "C" fn cancel_step(_: fmi2Component) -> fmi2Status {
        fmi2Status::Error
    }

    pub(super) unsafe extern "C" fn get_status(
        _: fmi2Component,
        _: fmi2StatusKind,
        _: *mut fmi2Status,
    ) -> fmi2Status {
        fmi2Status::Error
    }

    pub(super) unsafe extern "C" fn get_real_status(
        _: fmi2Component,
        _: fmi2StatusKind,
        _: *mut fmi2Real,
    ) -> fmi2Status {
        fmi2Status::Error
    }

    pub(super) unsafe extern "C" fn get_integer_status(
        _: fmi2Component,
        _: fmi2StatusKind,
        _: *mut fmi2Integer,
    ) -> fmi2Status {
        fmi2Status::Error
    }

    pub(super) unsafe extern "C" fn get_boolean_status(
        _: fmi2Component,
        _: fmi2StatusKind,
        _: *mut fmi2Boolean,
    ) -> fmi2Status {
        fmi2Status::Error
    }

    pub(super) unsafe extern "C" fn get_string_status(
        _: fmi2Component,
        _: fmi2StatusKind,
        _: *mut fmi2String,
    ) -> fmi2Status {
        fmi2Status::Error
    }
}

/// Looks one function up.
///
/// # Safety
/// The symbol `name`, if present, must have the type `T`.
pub(crate) unsafe fn resolve_symbol<T: Copy>(
    library: &libloading::Library,
    path: &Path,
    name: &'static str,
) -> Result<T, ImportError> {
    // SAFETY: the caller guarantees the symbol's type. The value is copied out of the `Symbol`
    // (a function pointer), whose validity is tied to the library by the caller.
    let symbol = unsafe { library.get::<T>(name.as_bytes()) };
    match symbol {
        Ok(symbol) => Ok(*symbol),
        Err(error) => Err(ImportError::MissingFunction {
            library: path.to_path_buf(),
            function: name,
            reason: error.to_string(),
        }),
    }
}

/// An FMU's library, loaded, with its functions resolved.
///
/// Shared (behind an `Arc`) by the [`Fmu`](super::Fmu) and its instances, so that the code stays
/// mapped while any instance exists.
pub(crate) struct LoadedLibrary {
    pub(crate) functions: Fmi2Functions,
    /// The Model Exchange functions, when the FMU declares that interface (`me.rs`).
    pub(crate) model_exchange: Option<ModelExchangeFunctions>,
    pub(crate) path: PathBuf,
    /// Instances of this library alive now (for `canBeInstantiatedOnlyOncePerProcess`).
    pub(crate) live_instances: AtomicUsize,
    /// Declared last: the pointers above must not outlive it (fields drop in order).
    _library: libloading::Library,
}

/// Which interfaces one library serves (the FMU's interfaces with its model identifier), and
/// so which functions it must export.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Serves<'a> {
    pub co_simulation: Option<&'a model_description::CoSimulation>,
    pub model_exchange: Option<&'a model_description::ModelExchange>,
}

impl LoadedLibrary {
    /// Loads the library at `path`, resolves the FMI 2.0 functions of the interfaces it `serves`
    /// (every common function; the Co-Simulation ones when it serves Co-Simulation; the ten
    /// Model Exchange ones when it serves Model Exchange) and checks `fmi2GetTypesPlatform()` (a
    /// library built for another types platform would not match our C types). The capability
    /// flags of the interfaces decide which optional functions must be there (a flag either
    /// interface declares).
    pub(crate) fn load(path: &Path, serves: Serves<'_>) -> Result<LoadedLibrary, ImportError> {
        let (cs, me) = (serves.co_simulation, serves.model_exchange);
        let either = |cs_flag: fn(&model_description::CoSimulation) -> bool,
                      me_flag: fn(&model_description::ModelExchange) -> bool| {
            cs.is_some_and(cs_flag) || me.is_some_and(me_flag)
        };
        let declared = |capability: &str| match capability {
            "canGetAndSetFMUstate" => either(
                |cs| cs.can_get_and_set_fmu_state,
                |me| me.can_get_and_set_fmu_state,
            ),
            "canSerializeFMUstate" => either(
                |cs| cs.can_serialize_fmu_state,
                |me| me.can_serialize_fmu_state,
            ),
            "providesDirectionalDerivative" => either(
                |cs| cs.provides_directional_derivative,
                |me| me.provides_directional_derivative,
            ),
            "canInterpolateInputs" => cs.is_some_and(|cs| cs.can_interpolate_inputs),
            "maxOutputDerivativeOrder" => cs.is_some_and(|cs| cs.max_output_derivative_order > 0),
            _ => true,
        };
        let library = open_library(path)?;
        // SAFETY: the library is an FMI 2.0 FMU's binary (we found it at the place the standard
        // gives it), so its fmi2* symbols are the standard's functions with the standard's
        // signatures; `functions` is stored next to `library` below.
        let functions = unsafe { Fmi2Functions::resolve(&library, path, &declared, cs.is_some()) }?;
        // SAFETY: fmi2GetTypesPlatform takes no arguments and may be called at any time, before
        // any instance exists; it returns a static NUL-terminated string (checked for NULL).
        let platform = unsafe { (functions.fmi2GetTypesPlatform)() };
        let found = if platform.is_null() {
            "(NULL)".to_owned()
        } else {
            // SAFETY: non-NULL, and the standard makes it a NUL-terminated static string.
            unsafe { CStr::from_ptr(platform) }
                .to_string_lossy()
                .into_owned()
        };
        if found.as_bytes() != FMI2_TYPES_PLATFORM.to_bytes() {
            return Err(ImportError::WrongTypesPlatform {
                library: path.to_path_buf(),
                found,
            });
        }
        // SAFETY: as for fmi2GetTypesPlatform.
        let version = unsafe { (functions.fmi2GetVersion)() };
        if !version.is_null() {
            // SAFETY: non-NULL, NUL-terminated static string per the standard.
            let version = unsafe { CStr::from_ptr(version) }.to_string_lossy();
            if !version.starts_with("2.") {
                log::warn!(
                    "{}: fmi2GetVersion() returned \"{version}\", expected \"2.0\"; going on",
                    path.display()
                );
            }
        }
        let model_exchange = match me {
            // SAFETY: as above; the pointers are stored next to the library they point into.
            Some(_) => Some(unsafe { ModelExchangeFunctions::resolve(&library, path) }?),
            None => None,
        };
        Ok(LoadedLibrary {
            functions,
            model_exchange,
            path: path.to_path_buf(),
            live_instances: AtomicUsize::new(0),
            _library: library,
        })
    }
}

/// Opens a shared library the way FMI 2.0 asks: on Windows the library's own directory is searched
/// for the DLLs it depends on; elsewhere the library's symbols stay local to it (two FMUs
/// exporting the same `fmi2*` names must not see each other's).
pub(crate) fn open_library(path: &Path) -> Result<libloading::Library, ImportError> {
    let error = |e: libloading::Error| ImportError::LoadLibrary {
        library: path.to_path_buf(),
        reason: e.to_string(),
    };
    #[cfg(windows)]
    {
        use libloading::os::windows::{LOAD_WITH_ALTERED_SEARCH_PATH, Library};
        // SAFETY: loading runs the DLL's initialisation code; the FMU's code is trusted as much
        // as the functions we are about to call.
        unsafe { Library::load_with_flags(path, LOAD_WITH_ALTERED_SEARCH_PATH) }
            .map(Into::into)
            .map_err(error)
    }
    #[cfg(not(windows))]
    {
        // SAFETY: loading runs the library's initialisers; the FMU's code is trusted as much as
        // the functions we are about to call. libloading's default is RTLD_LAZY | RTLD_LOCAL.
        unsafe { libloading::Library::new(path) }.map_err(error)
    }
}

/// Loads a shared library for the rest of the process with its symbols made global, so that FMU
/// libraries loaded afterwards can use them.
///
/// This is for FMUs that expect their host to provide a runtime: a pythonfmu FMU's binary uses
/// the Python C API (`Py_Initialize`, `_Py_NoneStruct`, ...) without linking libpython, because
/// its usual host (FMPy) is a Python process. Preloading the matching `libpython3.X.so` with this
/// function makes such an FMU loadable from a Rust process (the alternative is `LD_PRELOAD`).
///
/// The library is never unloaded: FMU libraries loaded later may hold pointers into it.
/// On Windows, where symbols are not shared this way, it is merely loaded (the loader finds an
/// already-loaded DLL by name).
pub fn preload_global_library(path: &Path) -> Result<(), ImportError> {
    let error = |e: libloading::Error| ImportError::LoadLibrary {
        library: path.to_path_buf(),
        reason: e.to_string(),
    };
    #[cfg(unix)]
    let library: libloading::Library = {
        use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
        // SAFETY: loading runs the library's initialisers; the caller names a library it wants in
        // the process (it is the caller's runtime dependency).
        unsafe { Library::open(Some(path), RTLD_NOW | RTLD_GLOBAL) }
            .map_err(error)?
            .into()
    };
    #[cfg(not(unix))]
    // SAFETY: as above.
    let library: libloading::Library = unsafe { libloading::Library::new(path) }.map_err(error)?;
    // Deliberately kept for the life of the process (see the doc comment).
    std::mem::forget(library);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_struct_has_one_field_per_standard_function() {
        let mut ours = Fmi2Functions::NAMES.to_vec();
        let mut standard = CO_SIMULATION_FUNCTION_NAMES.to_vec();
        ours.sort_unstable();
        standard.sort_unstable();
        assert_eq!(ours, standard);
        for (name, _) in Fmi2Functions::OPTIONAL {
            assert!(Fmi2Functions::NAMES.contains(name), "{name}");
        }
        // Co-Simulation's own functions: those after the common ones, but the two optional
        // ones (input and output derivatives).
        let mut own: Vec<&str> = CO_SIMULATION_FUNCTION_NAMES[COMMON_FUNCTION_COUNT..]
            .iter()
            .copied()
            .filter(|name| !Fmi2Functions::OPTIONAL.iter().any(|(o, _)| o == name))
            .collect();
        let mut listed = Fmi2Functions::CO_SIMULATION_ONLY.to_vec();
        own.sort_unstable();
        listed.sort_unstable();
        assert_eq!(own, listed);
    }

    #[test]
    fn the_stand_ins_return_an_error_and_touch_nothing() {
        let null = std::ptr::null_mut();
        // SAFETY: the stand-ins dereference none of their arguments.
        let statuses = unsafe {
            [
                absent::do_step(null, 0.0, 1.0, fmi2True),
                absent::cancel_step(null),
                absent::get_status(null, fmi2StatusKind::DoStepStatus, std::ptr::null_mut()),
                absent::get_real_status(
                    null,
                    fmi2StatusKind::LastSuccessfulTime,
                    std::ptr::null_mut(),
                ),
                absent::get_integer_status(
                    null,
                    fmi2StatusKind::DoStepStatus,
                    std::ptr::null_mut(),
                ),
                absent::get_boolean_status(null, fmi2StatusKind::Terminated, std::ptr::null_mut()),
                absent::get_string_status(
                    null,
                    fmi2StatusKind::PendingStatus,
                    std::ptr::null_mut(),
                ),
            ]
        };
        assert!(statuses.iter().all(|&status| status == fmi2Status::Error));
    }

    #[test]
    fn a_library_that_is_not_an_fmu_is_refused_naming_the_first_missing_function() {
        // The C library of this very process exports no fmi2* function.
        let libc = if cfg!(target_os = "linux") {
            Path::new("libc.so.6")
        } else {
            return;
        };
        let cs = model_description::CoSimulation::default();
        let serves = Serves {
            co_simulation: Some(&cs),
            model_exchange: None,
        };
        let error = LoadedLibrary::load(libc, serves)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            error.contains("does not export the FMI 2.0 function fmi2GetTypesPlatform"),
            "{error}"
        );
        assert!(error.contains("libc.so.6"), "{error}");
    }

    #[test]
    fn a_missing_library_file_is_a_load_error_naming_it() {
        let cs = model_description::CoSimulation::default();
        let serves = Serves {
            co_simulation: Some(&cs),
            model_exchange: None,
        };
        let error = LoadedLibrary::load(Path::new("/nonexistent/dir/Model.so"), serves)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            error.starts_with("cannot load /nonexistent/dir/Model.so: "),
            "{error}"
        );
    }
}
