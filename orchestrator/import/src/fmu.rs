//! [`Fmu`]: an FMU opened from a `.fmu` archive or an extracted directory, its model description
//! read and its library loaded.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::{CoSimulation, ModelDescription};

use super::error::ImportError;
use super::library::{Fmi2Functions, LoadedLibrary};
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
    Temporary(tempfile::TempDir),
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

/// An FMI 2.0 Co-Simulation FMU, ready to instantiate.
///
/// [`open`](Fmu::open) extracts the archive into a private temporary directory, removed when the
/// `Fmu` and all its [`Instance`](super::Instance)s are dropped; [`open_dir`](Fmu::open_dir) uses
/// an already-extracted FMU in place. Either way the model description is read, the
/// Co-Simulation interface is required, the binary for this platform is located and loaded, and
/// every FMI 2.0 Co-Simulation function is resolved: an `Fmu` that exists can be instantiated.
///
/// An `Fmu` is `Send` and `Sync`; instances of it may live on different threads.
pub struct Fmu {
    /// Declared before `dir`: the library is unloaded before its directory is removed (Windows
    /// cannot delete a loaded DLL).
    pub(crate) library: Arc<LoadedLibrary>,
    pub(crate) dir: Arc<UnpackDir>,
    source: PathBuf,
    model_description: ModelDescription,
    co_simulation: CoSimulation,
    resource_uri: String,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("source", &self.source)
            .field("model_identifier", &self.co_simulation.model_identifier)
            .field("unpack_dir", &self.dir.path())
            .finish_non_exhaustive()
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
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        let dir = tempfile::Builder::new()
            .prefix("orchestrator-fmu-")
            .tempdir()
            .map_err(|source| ImportError::Io {
                path: path.to_path_buf(),
                action: "creating a temporary directory to extract into".to_owned(),
                source,
            })?;
        extract(path, dir.path())?;
        Fmu::from_unpacked(path, UnpackDir::Temporary(dir))
    }

    /// Opens an already-extracted FMU directory in place (nothing is copied or removed).
    pub fn open_dir(dir: &Path) -> Result<Fmu, ImportError> {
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
        Fmu::from_unpacked(dir, UnpackDir::Existing(absolute))
    }

    fn from_unpacked(source: &Path, dir: UnpackDir) -> Result<Fmu, ImportError> {
        let root = dir.path();
        let model_description = read_description(source, root)?;
        let Some(co_simulation) = model_description.co_simulation.clone() else {
            return Err(ImportError::NotCoSimulation {
                path: source.to_path_buf(),
                is_model_exchange: model_description.has_model_exchange,
            });
        };
        let identifier = &co_simulation.model_identifier;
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
        let library_path = locate_binary(source, root, identifier)?;
        let mut library = LoadedLibrary::load(&library_path)?;
        // Model Exchange in the same library (as the Reference FMUs and ours carry it); under
        // another identifier it would be another binary, which is not loaded.
        if model_description
            .model_exchange
            .as_ref()
            .is_some_and(|me| me.model_identifier == *identifier)
        {
            library.resolve_model_exchange()?;
        }
        let resource_uri = file_uri(&root.join("resources"));
        Ok(Fmu {
            library: Arc::new(library),
            dir: Arc::new(dir),
            source: source.to_path_buf(),
            model_description,
            co_simulation,
            resource_uri,
        })
    }

    /// The model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.model_description
    }

    /// The `<CoSimulation>` element (present in every `Fmu`).
    pub fn co_simulation(&self) -> &CoSimulation {
        &self.co_simulation
    }

    /// The Co-Simulation model identifier (the library's base name).
    pub fn model_identifier(&self) -> &str {
        &self.co_simulation.model_identifier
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

    /// The loaded library's path.
    pub fn library_path(&self) -> &Path {
        &self.library.path
    }

    /// The library's Model Exchange functions, when the FMU declares `<ModelExchange>` with the
    /// Co-Simulation model identifier (then [`Instance::instantiate_model_exchange`] works).
    ///
    /// [`Instance::instantiate_model_exchange`]: super::Instance::instantiate_model_exchange
    pub fn model_exchange_functions(&self) -> Option<&ModelExchangeFunctions> {
        self.library.model_exchange.as_ref()
    }

    /// The library's FMI functions, for callers that need the raw C API (calling them is
    /// `unsafe`; [`Instance`](super::Instance) is the safe API).
    pub fn functions(&self) -> &Fmi2Functions {
        &self.library.functions
    }
}

/// The path of an archive entry relative to the extraction directory, or why it is refused.
///
/// Both `/` and `\` separate components (zip files written on Windows may use either). Empty and
/// `.` components are skipped; an entry that is only a directory marker yields an empty path.
fn entry_relative_path(name: &str) -> Result<PathBuf, &'static str> {
    if name.contains('\0') {
        return Err("contains a NUL character");
    }
    let normalized = name.replace('\\', "/");
    let bytes = normalized.as_bytes();
    if normalized.starts_with('/') || (bytes.len() >= 2 && bytes[1] == b':') {
        return Err("is an absolute path (it would be written outside the extraction directory)");
    }
    let mut relative = PathBuf::new();
    for component in normalized.split('/') {
        match component {
            "" | "." => {}
            ".." => {
                return Err(
                    "has a '..' component (it would be written outside the extraction \
                            directory)",
                );
            }
            normal => relative.push(normal),
        }
    }
    Ok(relative)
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
    let dir = tempfile::Builder::new()
        .prefix("orchestrator-info-")
        .tempdir()
        .map_err(|source| ImportError::Io {
            path: path.to_path_buf(),
            action: "creating a temporary directory to extract into".to_owned(),
            source,
        })?;
    extract(path, dir.path())?;
    let model_description = read_description(path, dir.path())?;
    let mut platforms: Vec<String> = fs::read_dir(dir.path().join("binaries"))
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .filter_map(|e| e.file_name().to_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    platforms.sort();
    Ok(FmuInfo {
        model_description,
        platforms,
    })
}

/// Reads and parses `root/modelDescription.xml`; `source` names the FMU in errors.
fn read_description(source: &Path, root: &Path) -> Result<ModelDescription, ImportError> {
    let description_path = root.join("modelDescription.xml");
    let bytes = match fs::read(&description_path) {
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
    let text = std::str::from_utf8(&bytes).map_err(|_| ImportError::ModelDescriptionNotUtf8 {
        path: source.to_path_buf(),
    })?;
    // A UTF-8 byte order mark is allowed in XML; the reader wants text after it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let model_description =
        ModelDescription::from_xml(text).map_err(|error| ImportError::ModelDescription {
            path: source.to_path_buf(),
            source: error,
        })?;
    Ok(model_description)
}

/// The most an FMU may unpack to, all entries together (by their declared sizes).
const MAX_UNPACKED_SIZE: u64 = 4 << 30;

/// File type bits of a Unix mode.
const S_IFMT: u32 = 0o170_000;
/// Symbolic link.
const S_IFLNK: u32 = 0o120_000;

/// Extracts the archive at `archive_path` into the (empty) directory `into`, after checking every
/// entry: nothing is written when one entry is unsafe.
fn extract(archive_path: &Path, into: &Path) -> Result<(), ImportError> {
    let file = fs::File::open(archive_path).map_err(|source| ImportError::Io {
        path: archive_path.to_path_buf(),
        action: "opening".to_owned(),
        source,
    })?;
    let not_a_zip = |error: zip::result::ZipError| ImportError::NotAZip {
        path: archive_path.to_path_buf(),
        reason: error.to_string(),
    };
    let mut archive = zip::ZipArchive::new(io::BufReader::new(file)).map_err(not_a_zip)?;

    let mut entries = Vec::with_capacity(archive.len());
    let mut unpacked_size: u64 = 0;
    for index in 0..archive.len() {
        let entry = archive.by_index_raw(index).map_err(not_a_zip)?;
        let name = entry.name().to_owned();
        unpacked_size = unpacked_size.saturating_add(entry.size());
        if unpacked_size > MAX_UNPACKED_SIZE {
            return Err(ImportError::UnsafeEntry {
                path: archive_path.to_path_buf(),
                entry: name,
                reason: "makes the archive unpack to more than 4 GiB (a zip bomb?)",
            });
        }
        let unsafe_entry = |reason| ImportError::UnsafeEntry {
            path: archive_path.to_path_buf(),
            entry: name.clone(),
            reason,
        };
        if entry
            .unix_mode()
            .is_some_and(|mode| mode & S_IFMT == S_IFLNK)
        {
            return Err(unsafe_entry(
                "is a symbolic link (links could point outside the extraction directory)",
            ));
        }
        let relative = entry_relative_path(&name).map_err(unsafe_entry)?;
        entries.push((index, relative, entry.is_dir()));
    }

    for (index, relative, is_dir) in entries {
        if relative.as_os_str().is_empty() {
            continue;
        }
        let target = into.join(&relative);
        let io_error = |source| ImportError::Io {
            path: archive_path.to_path_buf(),
            action: format!("extracting {}", relative.display()),
            source,
        };
        if is_dir {
            fs::create_dir_all(&target).map_err(io_error)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(io_error)?;
        }
        let mut entry = archive.by_index(index).map_err(not_a_zip)?;
        let declared = entry.size();
        let mut output = fs::File::create(&target).map_err(io_error)?;
        // Decompression errors (a corrupt entry, a CRC mismatch) surface here as io errors. Never
        // write more than the entry declares: the size check above relies on the declarations.
        let written = io::copy(
            &mut io::Read::take(&mut entry, declared.saturating_add(1)),
            &mut output,
        )
        .map_err(io_error)?;
        if written > declared {
            return Err(ImportError::UnsafeEntry {
                path: archive_path.to_path_buf(),
                entry: relative.display().to_string(),
                reason: "holds more data than its header declares",
            });
        }
    }
    Ok(())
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
        let bytes = text.as_bytes();
        if bytes.len() >= 2 && bytes[1] == b':' {
            uri.push_str("file:///");
            uri.push_str(&text[..2]);
            &text[2..]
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

    #[test]
    fn entry_paths_that_escape_are_refused() {
        assert!(entry_relative_path("../evil.so").is_err());
        assert!(entry_relative_path("resources/../../evil").is_err());
        assert!(entry_relative_path("..\\evil").is_err());
        assert!(entry_relative_path("/etc/passwd").is_err());
        assert!(entry_relative_path("\\server\\share").is_err());
        assert!(entry_relative_path("C:/Windows/evil.dll").is_err());
        assert!(entry_relative_path("a\0b").is_err());
        assert_eq!(
            entry_relative_path("binaries\\win64\\M.dll").ok(),
            Some(PathBuf::from("binaries/win64/M.dll"))
        );
        assert_eq!(
            entry_relative_path("./resources//data.csv").ok(),
            Some(PathBuf::from("resources/data.csv"))
        );
        assert_eq!(entry_relative_path("./").ok(), Some(PathBuf::new()));
    }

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
