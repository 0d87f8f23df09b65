//! [`Fmu`]: an FMU opened from a `.fmu` archive or an extracted directory, its model description
//! read and its library loaded.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::{CoSimulation, ModelDescription, ModelExchange, Problem};

use super::archive::{self, ArchiveError, ExtractionDir};
use super::error::ImportError;
use super::library::{Fmi2Functions, LoadedLibrary, Serves};
use super::me::ModelExchangeFunctions;

/// The FMI 2.0 name of this platform's binary directory and its library extension.
pub const PLATFORM: Option<(&str, &str)> =
    if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
        Some(("linux64", "so"))
    } else if cfg!(all(windows, target_pointer_width = "64")) {
        Some(("win64", "dll"))
    } else if cfg!(all(target_os = "macos", target_pointer_width = "64")) {
        Some(("darwin64", "dylib"))
    } else {
        None
    };

/// Where the FMU's files are: a private temporary directory (removed when the last user is
/// dropped) or a directory the caller gave.
#[derive(Debug)]
pub(crate) enum UnpackDir {
    Temporary(ExtractionDir),
    Existing(PathBuf),
}

impl UnpackDir {
    pub(crate) fn path(&self) -> &Path {
        match self {
            UnpackDir::Temporary(dir) => dir.path(),
            UnpackDir::Existing(path) => path,
        }
    }
}

/// An FMI 2.0 FMU (Co-Simulation, Model Exchange or both), ready to instantiate.
///
/// [`open`](Fmu::open) extracts the archive into a private temporary directory, removed when the
/// `Fmu` and all its [`Instance`](super::Instance)s are dropped; [`open_dir`](Fmu::open_dir) uses
/// an already-extracted FMU in place. Either way the model description is read and each
/// interface's binary for this platform is located by that interface's model identifier
/// (`binaries/<platform>/<modelIdentifier>.<ext>`), loaded, and its functions resolved: one
/// library when `<CoSimulation>` and `<ModelExchange>` share a model identifier (as the
/// Reference FMUs and ours do), two when they differ. An FMU with Co-Simulation must load its
/// Co-Simulation binary; a separate Model Exchange binary that cannot be loaded is reported when
/// a Model Exchange instance is asked for (the FMU still runs as Co-Simulation). A
/// Model-Exchange-only FMU must load its Model Exchange binary.
///
/// An `Fmu` is `Send` and `Sync`; instances of it may live on different threads.
pub struct Fmu {
    /// Declared before `dir`: the libraries are unloaded before their directory is removed
    /// (Windows cannot delete a loaded DLL). `library` is Co-Simulation's, or Model Exchange's
    /// for a Model-Exchange-only FMU.
    pub(crate) library: Arc<LoadedLibrary>,
    /// Model Exchange's library: the same as `library` under one model identifier, its own
    /// under another; `None` without `<ModelExchange>` or when its binary could not be loaded
    /// (`model_exchange_unavailable` says why).
    pub(crate) model_exchange_library: Option<Arc<LoadedLibrary>>,
    model_exchange_unavailable: Option<String>,
    pub(crate) dir: Arc<UnpackDir>,
    source: PathBuf,
    model_description: ModelDescription,
    co_simulation: Option<CoSimulation>,
    resource_uri: String,
    /// The warnings of [`ModelDescription::check`] (empty when the check was switched off).
    warnings: Vec<Problem>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("source", &self.source)
            .field("model_identifier", &self.model_identifier())
            .field("unpack_dir", &self.dir.path())
            .finish_non_exhaustive()
    }
}

/// How an FMU is opened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FmuOptions {
    /// Check the model description against FMI 2.0's semantic rules
    /// ([`ModelDescription::check`]): refuse it when a problem is an error (listed in the
    /// error), keep the warnings ([`Fmu::model_description_warnings`]) and go on. On by
    /// default; off is FMPy's `validate=False` (the CLI's `--no-check`).
    pub check_model_description: bool,
}

impl Default for FmuOptions {
    fn default() -> Self {
        Self {
            check_model_description: true,
        }
    }
}

impl Fmu {
    /// Opens a `.fmu` archive: extracts it into a private temporary directory (refusing any entry
    /// that would land outside it: an absolute path, a `..` component, a symbolic link), then
    /// as [`open_dir`](Fmu::open_dir).
    ///
    /// The temporary directory is created under the system's temporary directory (`TMPDIR` on
    /// Unix). It must allow executing mapped code: on a `noexec` mount the library cannot be
    /// loaded; point `TMPDIR` elsewhere then.
    ///
    /// The model description must pass [`ModelDescription::check`]; see
    /// [`open_with`](Fmu::open_with) to skip that.
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        Fmu::open_with(path, FmuOptions::default())
    }

    /// [`open`](Fmu::open) with options.
    pub fn open_with(path: &Path, options: FmuOptions) -> Result<Fmu, ImportError> {
        let dir = archive::extract_to_temp(path, "orchestrator-fmu-")
            .map_err(|error| archive_error(path, error))?;
        Fmu::from_unpacked(path, UnpackDir::Temporary(dir), options)
    }

    /// Opens an already-extracted FMU directory in place (nothing is copied or removed). The
    /// model description must pass [`ModelDescription::check`].
    pub fn open_dir(dir: &Path) -> Result<Fmu, ImportError> {
        Fmu::open_dir_with(dir, FmuOptions::default())
    }

    /// [`open_dir`](Fmu::open_dir) with options.
    pub fn open_dir_with(dir: &Path, options: FmuOptions) -> Result<Fmu, ImportError> {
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
        Fmu::from_unpacked(dir, UnpackDir::Existing(absolute), options)
    }

    pub(crate) fn from_unpacked(
        source: &Path,
        dir: UnpackDir,
        options: FmuOptions,
    ) -> Result<Fmu, ImportError> {
        let root = dir.path();
        let model_description = read_description(source, root)?;
        let co_simulation = model_description.co_simulation.clone();
        let model_exchange = model_description.model_exchange.clone();
        if co_simulation.is_none() && model_exchange.is_none() {
            return Err(ImportError::NoInterface {
                path: source.to_path_buf(),
            });
        }
        let warnings = if options.check_model_description {
            let (errors, warnings): (Vec<Problem>, Vec<Problem>) = model_description
                .check()
                .into_iter()
                .partition(Problem::is_error);
            if !errors.is_empty() {
                return Err(ImportError::InvalidModelDescription {
                    path: source.to_path_buf(),
                    problems: errors.iter().map(ToString::to_string).collect(),
                });
            }
            warnings
        } else {
            Vec::new()
        };
        for identifier in [
            co_simulation.as_ref().map(|cs| &cs.model_identifier),
            model_exchange.as_ref().map(|me| &me.model_identifier),
        ]
        .into_iter()
        .flatten()
        {
            if identifier.is_empty()
                || identifier == "."
                || identifier == ".."
                || identifier.contains(['/', '\\', '\0'])
            {
                return Err(ImportError::InvalidModelIdentifier {
                    path: source.to_path_buf(),
                    model_identifier: identifier.clone(),
                });
            }
        }
        let load =
            |identifier: &str, serves: Serves<'_>| -> Result<Arc<LoadedLibrary>, ImportError> {
                let path = locate_binary(source, root, identifier)?;
                Ok(Arc::new(LoadedLibrary::load(&path, serves)?))
            };
        let (library, model_exchange_library, model_exchange_unavailable) =
            match (&co_simulation, &model_exchange) {
                (Some(cs), me) => {
                    let shared = me
                        .as_ref()
                        .filter(|me| me.model_identifier == cs.model_identifier);
                    let serves = Serves {
                        co_simulation: Some(cs),
                        model_exchange: shared,
                    };
                    let library = load(&cs.model_identifier, serves)?;
                    match me {
                        None => (library, None, None),
                        Some(_) if shared.is_some() => (Arc::clone(&library), Some(library), None),
                        Some(me) => {
                            let serves = Serves {
                                co_simulation: None,
                                model_exchange: Some(me),
                            };
                            match load(&me.model_identifier, serves) {
                                Ok(own) => (library, Some(own), None),
                                Err(error) => (library, None, Some(error.to_string())),
                            }
                        }
                    }
                }
                (None, Some(me)) => {
                    let serves = Serves {
                        co_simulation: None,
                        model_exchange: Some(me),
                    };
                    let library = load(&me.model_identifier, serves)?;
                    (Arc::clone(&library), Some(library), None)
                }
                (None, None) => {
                    return Err(ImportError::NoInterface {
                        path: source.to_path_buf(),
                    });
                }
            };
        let resource_uri = file_uri(&root.join("resources"));
        Ok(Fmu {
            library,
            model_exchange_library,
            model_exchange_unavailable,
            dir: Arc::new(dir),
            source: source.to_path_buf(),
            model_description,
            co_simulation,
            resource_uri,
            warnings,
        })
    }

    /// The model description's problems of severity warning (FMI 2.0 rules that exporters
    /// commonly break and that do not keep the FMU from running), in document order; empty
    /// when the FMU was opened without the check.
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

    /// The model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.model_description
    }

    /// The `<CoSimulation>` element; `None` for a Model-Exchange-only FMU.
    pub fn co_simulation(&self) -> Option<&CoSimulation> {
        self.co_simulation.as_ref()
    }

    /// The `<ModelExchange>` element; `None` for a Co-Simulation-only FMU.
    pub fn model_exchange(&self) -> Option<&ModelExchange> {
        self.model_description.model_exchange.as_ref()
    }

    /// The model identifier: Co-Simulation's (the base name of [`library_path`]), or Model
    /// Exchange's for a Model-Exchange-only FMU.
    ///
    /// [`library_path`]: Fmu::library_path
    pub fn model_identifier(&self) -> &str {
        match (&self.co_simulation, self.model_exchange()) {
            (Some(cs), _) => &cs.model_identifier,
            (None, Some(me)) => &me.model_identifier,
            (None, None) => "",
        }
    }

    /// The model identifier of one interface (`None` when the FMU does not have it).
    pub fn model_identifier_of(&self, interface: Interface) -> Option<&str> {
        match interface {
            Interface::CoSimulation => self.co_simulation().map(|cs| cs.model_identifier.as_str()),
            Interface::ModelExchange => {
                self.model_exchange().map(|me| me.model_identifier.as_str())
            }
        }
    }

    /// Why a Model Exchange instance cannot be made, or `None` when it can: the FMU has no
    /// `<ModelExchange>`, or its Model Exchange binary (under its own model identifier) could
    /// not be loaded.
    pub fn model_exchange_unavailable(&self) -> Option<String> {
        if self.model_exchange_library.is_some() {
            return None;
        }
        Some(
            self.model_exchange_unavailable
                .clone()
                .unwrap_or_else(|| "the FMU does not declare <ModelExchange>".to_owned()),
        )
    }

    /// The `file://` URI of the FMU's `resources` directory, as passed to `fmi2Instantiate`:
    /// percent-encoded like Python's `pathlib.Path.as_uri()` (which FMPy uses), without a
    /// trailing slash, e.g. `file:///tmp/orchestrator-fmu-x1/resources`. The directory need not
    /// exist (an FMU without resources).
    pub fn resource_uri(&self) -> &str {
        &self.resource_uri
    }

    /// The directory the FMU's files are in (the temporary extraction directory, or the directory
    /// given to [`open_dir`](Fmu::open_dir)).
    pub fn unpack_dir(&self) -> &Path {
        self.dir.path()
    }

    /// The `.fmu` file or directory this FMU was opened from.
    pub fn source_path(&self) -> &Path {
        &self.source
    }

    /// The loaded library's path (Co-Simulation's; Model Exchange's for a Model-Exchange-only
    /// FMU).
    pub fn library_path(&self) -> &Path {
        &self.library.path
    }

    /// The path of the Model Exchange library (the same as [`library_path`](Fmu::library_path)
    /// under one model identifier), when it is loaded.
    pub fn model_exchange_library_path(&self) -> Option<&Path> {
        self.model_exchange_library
            .as_ref()
            .map(|library| library.path.as_path())
    }

    /// The Model Exchange functions, when the FMU declares `<ModelExchange>` and its library is
    /// loaded (then [`Instance::instantiate_model_exchange`] works).
    ///
    /// [`Instance::instantiate_model_exchange`]: super::Instance::instantiate_model_exchange
    pub fn model_exchange_functions(&self) -> Option<&ModelExchangeFunctions> {
        self.model_exchange_library
            .as_ref()
            .and_then(|library| library.model_exchange.as_ref())
    }

    /// The FMI functions of [`library_path`](Fmu::library_path), for callers that need the raw C
    /// API (calling them is `unsafe`; [`Instance`](super::Instance) is the safe API).
    pub fn functions(&self) -> &Fmi2Functions {
        &self.library.functions
    }
}

/// An FMI 2.0 interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

/// What `orchestrator info` shows of an FMU without loading its binary (like `fmpy info`): the
/// model description and the platform folders under `binaries/`.
#[derive(Debug)]
pub struct FmuInfo {
    pub model_description: ModelDescription,
    pub platforms: Vec<String>,
}

/// Reads an `.fmu` for inspection: extracted (with the same safety checks as [`Fmu::open`]) into
/// a temporary directory that is removed again; nothing is loaded or executed, so an FMU with a
/// broken or foreign binary can still be inspected.
pub fn inspect(path: &Path) -> Result<FmuInfo, ImportError> {
    let dir = archive::extract_to_temp(path, "orchestrator-info-")
        .map_err(|error| archive_error(path, error))?;
    let model_description = read_description(path, dir.path())?;
    Ok(FmuInfo {
        model_description,
        platforms: binary_platforms(dir.path()),
    })
}

/// The platform folders under `root/binaries`, sorted.
pub(crate) fn binary_platforms(root: &Path) -> Vec<String> {
    let mut platforms: Vec<String> = fs::read_dir(root.join("binaries"))
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .filter_map(|e| e.file_name().to_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    platforms.sort();
    platforms
}

/// Reads and parses `root/modelDescription.xml`; `source` names the FMU in errors.
pub(crate) fn read_description(
    source: &Path,
    root: &Path,
) -> Result<ModelDescription, ImportError> {
    let text = read_model_description_text(source, root)?;
    let model_description =
        ModelDescription::from_xml(&text).map_err(|error| ImportError::ModelDescription {
            path: source.to_path_buf(),
            source: error,
        })?;
    Ok(model_description)
}

/// The text of `root/modelDescription.xml` (size-capped, UTF-8, without a byte order mark);
/// `source` names the FMU in errors. Shared by the FMI 2.0 and FMI 3.0 readers.
pub(crate) fn read_model_description_text(
    source: &Path,
    root: &Path,
) -> Result<String, ImportError> {
    let description_path = root.join("modelDescription.xml");
    let bytes = match archive::read_xml_file(&description_path) {
        Ok(bytes) => bytes,
        Err(error) if error.kind() == io::ErrorKind::NotFound => {
            return Err(ImportError::MissingModelDescription {
                path: source.to_path_buf(),
            });
        }
        Err(error) => {
            return Err(ImportError::Io {
                path: source.to_path_buf(),
                action: "reading modelDescription.xml".to_owned(),
                source: error,
            });
        }
    };
    let text = String::from_utf8(bytes).map_err(|_| ImportError::ModelDescriptionNotUtf8 {
        path: source.to_path_buf(),
    })?;
    // A UTF-8 byte order mark is allowed in XML; the reader wants text after it.
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    })
}

/// An archive error as an import error naming the `.fmu`.
pub(crate) fn archive_error(path: &Path, error: ArchiveError) -> ImportError {
    match error {
        ArchiveError::Io { action, source } => ImportError::Io {
            path: path.to_path_buf(),
            action,
            source,
        },
        ArchiveError::NotAZip(reason) => ImportError::NotAZip {
            path: path.to_path_buf(),
            reason,
        },
        ArchiveError::UnsafeEntry { entry, reason } => ImportError::UnsafeEntry {
            path: path.to_path_buf(),
            entry,
            reason,
        },
    }
}

/// Finds `binaries/<platform>/<model_identifier>.<ext>` under `root`.
fn locate_binary(
    source: &Path,
    root: &Path,
    model_identifier: &str,
) -> Result<PathBuf, ImportError> {
    let Some((platform, extension)) = PLATFORM else {
        return Err(ImportError::UnsupportedPlatform {
            path: source.to_path_buf(),
        });
    };
    locate_binary_in(source, root, platform, extension, model_identifier)
}

/// Finds `binaries/<platform>/<model_identifier>.<extension>` under `root` (FMI 2.0 and 3.0 name
/// the platform folders differently); the error lists what the FMU has instead.
pub(crate) fn locate_binary_in(
    source: &Path,
    root: &Path,
    platform: &str,
    extension: &str,
    model_identifier: &str,
) -> Result<PathBuf, ImportError> {
    let relative = format!("binaries/{platform}/{model_identifier}.{extension}");
    let library = root
        .join("binaries")
        .join(platform)
        .join(format!("{model_identifier}.{extension}"));
    if library.is_file() {
        return Ok(library);
    }
    let names_in = |dir: &Path, want_dirs: bool| -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|entry| entry.path().is_dir() == want_dirs)
            .map(|entry| entry.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    Err(ImportError::MissingBinary {
        path: source.to_path_buf(),
        expected: relative,
        available_platforms: names_in(&root.join("binaries"), true),
        files_in_platform_dir: names_in(&root.join("binaries").join(platform), false),
    })
}

/// Percent-encodes `path` into a `file://` URI the way Python's `pathlib.Path.as_uri()` does:
/// every byte except ASCII letters, digits, `_.-~` and the separator `/` becomes `%XX`
/// (uppercase hex); on Windows the drive (`C:`) stays as is after `file:///` and `\` becomes `/`.
pub(crate) fn file_uri(path: &Path) -> String {
    let text = path.to_string_lossy();
    let mut uri = String::with_capacity(text.len() + 8);
    let rest: &str = if cfg!(windows) {
        let drive = text
            .split_at_checked(2)
            .filter(|(drive, _)| drive.as_bytes().get(1) == Some(&b':'));
        if let Some((drive, rest)) = drive {
            uri.push_str("file:///");
            uri.push_str(drive);
            rest
        } else {
            uri.push_str("file:");
            &text
        }
    } else {
        uri.push_str("file://");
        &text
    };
    for byte in rest.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'_' | b'.' | b'-' | b'~' | b'/' => {
                uri.push(char::from(byte));
            }
            b'\\' if cfg!(windows) => uri.push('/'),
            _ => {
                const HEX: &[u8; 16] = b"0123456789ABCDEF";
                uri.push('%');
                uri.push(char::from(HEX[usize::from(byte >> 4)]));
                uri.push(char::from(HEX[usize::from(byte & 0xf)]));
            }
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn file_uris_are_percent_encoded_like_pathlib() {
        // Expected values from Python 3.11: pathlib.PurePosixPath(p).as_uri().
        assert_eq!(
            file_uri(Path::new("/tmp/x/resources")),
            "file:///tmp/x/resources"
        );
        assert_eq!(
            file_uri(Path::new("/tmp/my dir/a+b%c#d/resources")),
            "file:///tmp/my%20dir/a%2Bb%25c%23d/resources"
        );
        assert_eq!(file_uri(Path::new("/tmp/ü~_.-")), "file:///tmp/%C3%BC~_.-");
    }
}
