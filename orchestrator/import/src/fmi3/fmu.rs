//! [`Fmu3`]: an FMI 3.0 FMU opened from a `.fmu` archive or an extracted directory: its model
//! description read and checked, its scalar view built, the library of each interface it
//! declares (Co-Simulation, Model Exchange) loaded.

use std::collections::HashMap;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::fmi3::{self, BaseType as Base3, InterfaceAttributes, Problem};

use super::library::{Interface, LoadedLibrary3, Served};
use super::scalar::{Shadow, shadow_of};
use super::view::ScalarView;
use crate::archive;
use crate::error::ImportError;
use crate::fmu::{FmuOptions, UnpackDir, archive_error, read_model_description_text};

/// The FMI 3.0 name of this platform's binary directory (`<architecture>-<os>`) and its library
/// extension.
pub const PLATFORM3: Option<(&str, &str)> =
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Some(("x86_64-linux", "so"))
    } else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
        Some(("aarch64-linux", "so"))
    } else if cfg!(all(windows, target_arch = "x86_64")) {
        Some(("x86_64-windows", "dll"))
    } else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
        Some(("x86_64-darwin", "dylib"))
    } else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
        Some(("aarch64-darwin", "dylib"))
    } else {
        None
    };

/// An FMI 3.0 FMU, ready to instantiate for each interface it declares.
///
/// Opening refuses what cannot run: a model description with errors (unless the check is
/// switched off: `FmuOptions`), an FMU with neither Co-Simulation nor Model Exchange (a
/// Scheduled Execution FMU such as the Reference FMU Clocks), arrays whose sizes the importer
/// cannot allocate, a missing binary or function. An `Fmu3` is `Send` and `Sync`.
pub struct Fmu3 {
    /// Declared before `dir`: libraries are unloaded before the directory is removed.
    pub(crate) co_simulation_library: Option<Arc<LoadedLibrary3>>,
    pub(crate) model_exchange_library: Option<Arc<LoadedLibrary3>>,
    pub(crate) dir: Arc<UnpackDir>,
    source: PathBuf,
    model_description: fmi3::ModelDescription,
    view: Arc<ScalarView>,
    /// FMI 3.0 value reference -> (type, element count), for the instances' checks.
    variable_table: Arc<HashMap<u32, (Base3, usize)>>,
    /// Per view variable: the start values of one the master may set.
    initial_shadows: Arc<Vec<Option<Shadow>>>,
    resource_path: String,
    warnings: Vec<Problem>,
}

impl std::fmt::Debug for Fmu3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu3")
            .field("source", &self.source)
            .field("model_name", &self.model_description.model_name)
            .field("unpack_dir", &self.dir.path())
            .finish_non_exhaustive()
    }
}

impl Fmu3 {
    /// Opens a `.fmu` archive (extracted with the limits of [`archive`] into a private
    /// temporary directory, removed with the last user).
    pub fn open_with(path: &Path, options: FmuOptions) -> Result<Fmu3, ImportError> {
        let dir = archive::extract_to_temp(path, "orchestrator-fmu-")
            .map_err(|error| archive_error(path, error))?;
        Fmu3::from_unpacked(path, UnpackDir::Temporary(dir), options)
    }

    /// Opens an extracted FMU directory in place.
    pub fn open_dir_with(dir: &Path, options: FmuOptions) -> Result<Fmu3, ImportError> {
        let absolute = std::path::absolute(dir).map_err(|source| ImportError::Io {
            path: dir.to_path_buf(),
            action: "resolving the directory".to_owned(),
            source,
        })?;
        if !absolute.is_dir() {
            return Err(ImportError::Io {
                path: dir.to_path_buf(),
                action: "opening the FMU directory".to_owned(),
                source: io::Error::new(io::ErrorKind::NotFound, "not a directory"),
            });
        }
        Fmu3::from_unpacked(dir, UnpackDir::Existing(absolute), options)
    }

    pub(crate) fn from_unpacked(
        source: &Path,
        dir: UnpackDir,
        options: FmuOptions,
    ) -> Result<Fmu3, ImportError> {
        let root = dir.path();
        let text = read_model_description_text(source, root)?;
        let model_description = fmi3::ModelDescription::from_xml(&text).map_err(|error| {
            ImportError::ModelDescription {
                path: source.to_path_buf(),
                source: error,
            }
        })?;
        drop(text);
        Fmu3::from_model_description(source, dir, model_description, options)
    }

    fn from_model_description(
        source: &Path,
        dir: UnpackDir,
        model_description: fmi3::ModelDescription,
        options: FmuOptions,
    ) -> Result<Fmu3, ImportError> {
        let unsupported = |reason: String| ImportError::UnsupportedFmi3 {
            path: source.to_path_buf(),
            reason,
        };
        if model_description.co_simulation.is_none() && model_description.model_exchange.is_none() {
            return Err(unsupported(
                if model_description.scheduled_execution.is_some() {
                    "an FMI 3.0 Scheduled Execution FMU (its model partitions run on clocks): the \
                 orchestrator runs FMI 3.0 Co-Simulation and Model Exchange, not Scheduled \
                 Execution"
                        .to_owned()
                } else {
                    "the model description has neither <CoSimulation> nor <ModelExchange>"
                        .to_owned()
                },
            ));
        }
        let warnings = if options.check_model_description {
            let (errors, warnings): (Vec<Problem>, Vec<Problem>) = model_description
                .check()
                .into_iter()
                .partition(Problem::is_error);
            if !errors.is_empty() {
                return Err(ImportError::InvalidFmi3ModelDescription {
                    path: source.to_path_buf(),
                    problems: errors.iter().map(ToString::to_string).collect(),
                });
            }
            warnings
        } else {
            Vec::new()
        };
        let view = ScalarView::new(&model_description).map_err(unsupported)?;
        let variable_table: HashMap<u32, (Base3, usize)> = view
            .variables()
            .iter()
            .map(|variable| (variable.value_reference, (variable.base_type, variable.len)))
            .collect();
        let settable = |variable: &fmi3::Variable| {
            matches!(
                variable.causality,
                fmi3::Causality::Input | fmi3::Causality::Parameter
            ) || matches!(
                variable.effective_initial(),
                Some(fmi3::Initial::Exact | fmi3::Initial::Approx)
            )
        };
        // The view's variables are the model's in document order, Clocks left out.
        let initial_shadows: Vec<Option<Shadow>> = model_description
            .model_variables
            .iter()
            .filter(|variable| !matches!(variable.kind, fmi3::VariableKind::Clock(_)))
            .zip(view.variables())
            .map(|(variable, view_variable)| {
                settable(variable)
                    .then(|| shadow_of(variable, view_variable.len))
                    .flatten()
            })
            .collect();
        let root = dir.path();
        let cs = model_description.co_simulation.as_ref();
        let me = model_description.model_exchange.as_ref();
        let cs_flags = |capability: &str| {
            cs.is_some_and(|cs| match capability {
                "hasEventMode" => cs.has_event_mode,
                "maxOutputDerivativeOrder" => cs.max_output_derivative_order > 0,
                "providesEvaluateDiscreteStates" => cs.provides_evaluate_discrete_states,
                _ => false,
            })
        };
        let me_flags = |capability: &str| {
            me.is_some_and(|me| {
                capability == "providesEvaluateDiscreteStates"
                    && me.provides_evaluate_discrete_states
            })
        };
        let mut interfaces: Vec<Served<'_>> = Vec::new();
        if let Some(cs) = cs {
            interfaces.push((Interface::CoSimulation, &cs.interface, &cs_flags));
        }
        if let Some(me) = me {
            interfaces.push((Interface::ModelExchange, &me.interface, &me_flags));
        }
        // One library per model identifier: ME and CS share it when their identifiers agree
        // (the Reference FMUs, ours), else each interface loads its own binary.
        let mut loaded: Vec<(String, Arc<LoadedLibrary3>)> = Vec::new();
        let mut identifiers: Vec<&str> = interfaces
            .iter()
            .map(|(_, attributes, _)| attributes.model_identifier.as_str())
            .collect();
        identifiers.dedup();
        for identifier in identifiers {
            check_identifier(source, identifier)?;
            let serves: Vec<Served<'_>> = interfaces
                .iter()
                .filter(|(_, attributes, _)| attributes.model_identifier == identifier)
                .map(|(interface, attributes, flags)| (*interface, *attributes, *flags))
                .collect();
            let path = locate_binary3(source, root, identifier)?;
            let library = LoadedLibrary3::load(&path, &serves)?;
            loaded.push((identifier.to_owned(), Arc::new(library)));
        }
        let library_of = |attributes: Option<&InterfaceAttributes>| {
            attributes.and_then(|attributes| {
                loaded
                    .iter()
                    .find(|(identifier, _)| *identifier == attributes.model_identifier)
                    .map(|(_, library)| Arc::clone(library))
            })
        };
        let co_simulation_library = library_of(cs.map(|cs| &cs.interface));
        let model_exchange_library = library_of(me.map(|me| &me.interface));
        let resources = root.join("resources");
        let mut resource_path = resources.to_string_lossy().into_owned();
        resource_path.push(std::path::MAIN_SEPARATOR);
        Ok(Fmu3 {
            co_simulation_library,
            model_exchange_library,
            dir: Arc::new(dir),
            source: source.to_path_buf(),
            model_description,
            view: Arc::new(view),
            variable_table: Arc::new(variable_table),
            initial_shadows: Arc::new(initial_shadows),
            resource_path,
            warnings,
        })
    }

    /// The FMI 3.0 model description.
    pub fn model_description(&self) -> &fmi3::ModelDescription {
        &self.model_description
    }

    /// The scalar view: every array element a variable of an FMI 2.0-shaped description (see
    /// [`ScalarView`]), what the systems, the masters and the results see.
    pub fn view(&self) -> &ScalarView {
        &self.view
    }

    pub(crate) fn shared_view(&self) -> Arc<ScalarView> {
        Arc::clone(&self.view)
    }

    pub(crate) fn variable_table(&self) -> Arc<HashMap<u32, (Base3, usize)>> {
        Arc::clone(&self.variable_table)
    }

    pub(crate) fn initial_shadows(&self) -> &[Option<Shadow>] {
        &self.initial_shadows
    }

    pub(crate) fn shared_initial_shadows(&self) -> Arc<Vec<Option<Shadow>>> {
        Arc::clone(&self.initial_shadows)
    }

    /// The model description's warnings (empty when opened without the check).
    pub fn model_description_warnings(&self) -> &[Problem] {
        &self.warnings
    }

    /// One line about the model description's warnings, for the start of a run: `None` without
    /// any, else `N model-description warning(s) (first: ...); orchestrator info lists them`.
    pub fn model_description_warning_line(&self) -> Option<String> {
        let first = self.warnings.first()?;
        let count = self.warnings.len();
        Some(format!(
            "{count} model-description warning{} (first: {first}); orchestrator info lists {}",
            if count == 1 { "" } else { "s" },
            if count == 1 { "it" } else { "them" }
        ))
    }

    /// The Co-Simulation model identifier, else the Model Exchange one.
    pub fn model_identifier(&self) -> &str {
        let md = &self.model_description;
        md.co_simulation
            .as_ref()
            .map(|cs| cs.interface.model_identifier.as_str())
            .or_else(|| {
                md.model_exchange
                    .as_ref()
                    .map(|me| me.interface.model_identifier.as_str())
            })
            .unwrap_or("")
    }

    /// The absolute path of the FMU's `resources` directory with a trailing separator, as
    /// `fmi3Instantiate...` takes it (FMI 3.0 passes a path, not a URI). It need not exist.
    pub fn resource_path(&self) -> &str {
        &self.resource_path
    }

    /// The directory the FMU's files are in.
    pub fn unpack_dir(&self) -> &Path {
        self.dir.path()
    }

    /// The `.fmu` file or directory this FMU was opened from.
    pub fn source_path(&self) -> &Path {
        &self.source
    }

    /// Whether the FMU can be instantiated for this interface.
    pub fn supports(&self, interface: Interface) -> bool {
        match interface {
            Interface::CoSimulation => self.co_simulation_library.is_some(),
            Interface::ModelExchange => self.model_exchange_library.is_some(),
        }
    }

    /// The library path of an interface.
    pub fn library_path(&self, interface: Interface) -> Option<&Path> {
        match interface {
            Interface::CoSimulation => self.co_simulation_library.as_deref(),
            Interface::ModelExchange => self.model_exchange_library.as_deref(),
        }
        .map(|library| library.path.as_path())
    }
}

fn check_identifier(source: &Path, identifier: &str) -> Result<(), ImportError> {
    if identifier.is_empty()
        || identifier == "."
        || identifier == ".."
        || identifier.contains(['/', '\\', '\0'])
    {
        return Err(ImportError::InvalidModelIdentifier {
            path: source.to_path_buf(),
            model_identifier: identifier.to_owned(),
        });
    }
    Ok(())
}

/// Finds `binaries/<arch>-<os>/<model_identifier>.<ext>` under `root`.
fn locate_binary3(
    source: &Path,
    root: &Path,
    model_identifier: &str,
) -> Result<PathBuf, ImportError> {
    let Some((platform, extension)) = PLATFORM3 else {
        return Err(ImportError::UnsupportedPlatform {
            path: source.to_path_buf(),
        });
    };
    crate::fmu::locate_binary_in(source, root, platform, extension, model_identifier)
}
