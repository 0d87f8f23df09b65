//! The importer's two error types: [`ImportError`] (opening an FMU: archive, model description,
//! binary, library) and [`FmiError`] (a call into an instance that failed).

use std::fmt;
use std::path::PathBuf;

use fmi2_abi::fmi2Status;
use fmi3_abi::fmi3Status;

/// Why an FMU could not be opened or its library loaded.
///
/// Every message names the FMU (the `.fmu` file or the directory) so that it can be printed as a
/// one-line error by itself.
#[derive(Debug)]
#[non_exhaustive]
pub enum ImportError {
    /// The file could not be read (does not exist, no permission, ...).
    Io {
        /// The FMU or file concerned.
        path: PathBuf,
        /// What was being done, e.g. "reading" or "extracting resources/data.csv".
        action: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not a readable zip archive.
    NotAZip {
        /// The `.fmu` file.
        path: PathBuf,
        /// The zip reader's message.
        reason: String,
    },
    /// An archive entry would be written outside the extraction directory (absolute path, `..`,
    /// or a symbolic link): the archive is refused as a whole.
    UnsafeEntry {
        /// The `.fmu` file.
        path: PathBuf,
        /// The entry's name as stored in the archive.
        entry: String,
        /// Why it is refused.
        reason: String,
    },
    /// `modelDescription.xml` is absent from the archive's root.
    MissingModelDescription {
        /// The FMU.
        path: PathBuf,
    },
    /// `modelDescription.xml` is not UTF-8 text.
    ModelDescriptionNotUtf8 {
        /// The FMU.
        path: PathBuf,
    },
    /// `modelDescription.xml` could not be read (not XML, missing required parts, ...).
    ModelDescription {
        /// The FMU.
        path: PathBuf,
        /// The reader's error (names the line and the element).
        source: model_description::ReadError,
    },
    /// The model description breaks rules of FMI 2.0 (`ModelDescription::check`) with problems
    /// of severity error: the FMU is not run unless the check is switched off (`FmuOptions`).
    InvalidModelDescription {
        /// The FMU.
        path: PathBuf,
        /// Each error, `location: what is wrong` (the warnings are not listed).
        problems: Vec<String>,
    },
    /// The model description has neither `<CoSimulation>` nor `<ModelExchange>`.
    NoInterface {
        /// The FMU.
        path: PathBuf,
    },
    /// The model identifier cannot name a library file (empty, or a path).
    InvalidModelIdentifier {
        /// The FMU.
        path: PathBuf,
        /// The `modelIdentifier` attribute.
        model_identifier: String,
    },
    /// This platform has no FMI 2.0 platform name (only linux64, win64 and darwin64 are known).
    UnsupportedPlatform {
        /// The FMU.
        path: PathBuf,
    },
    /// The FMU has no binary for this platform.
    MissingBinary {
        /// The FMU.
        path: PathBuf,
        /// The path looked for, relative to the FMU root (e.g. `binaries/linux64/Foo.so`).
        expected: String,
        /// The platform directories the FMU does have under `binaries/` (sorted).
        available_platforms: Vec<String>,
        /// The files in `binaries/<this platform>/`, when that directory exists (sorted).
        files_in_platform_dir: Vec<String>,
    },
    /// The operating system's loader refused the library.
    LoadLibrary {
        /// The library file.
        library: PathBuf,
        /// The loader's message (e.g. an undefined symbol of a dependency).
        reason: String,
    },
    /// The library does not export one of the FMI 2.0 Co-Simulation functions.
    MissingFunction {
        /// The library file.
        library: PathBuf,
        /// The function's name, e.g. `fmi2DoStep`.
        function: &'static str,
        /// The loader's message.
        reason: String,
    },
    /// The model description declares a capability whose function the library does not export.
    MissingDeclaredFunction {
        /// The library file.
        library: PathBuf,
        /// The function's name, e.g. `fmi2GetFMUstate`.
        function: &'static str,
        /// The flag, e.g. `canGetAndSetFMUstate`.
        capability: &'static str,
        /// The loader's message.
        reason: String,
    },
    /// The library reports an FMI types platform other than "default": its C types would not
    /// match ours.
    WrongTypesPlatform {
        /// The library file.
        library: PathBuf,
        /// What `fmi2GetTypesPlatform` returned.
        found: String,
    },
    /// An FMI 3.0 library whose `fmi3GetVersion` is not 3.x.
    WrongFmiVersion {
        /// The library file.
        library: PathBuf,
        /// What `fmi3GetVersion` returned.
        found: String,
    },
    /// An FMI 3.0 model description with errors of `fmi3::ModelDescription::check` (its
    /// warnings do not refuse the FMU): not run unless the check is switched off.
    InvalidFmi3ModelDescription {
        /// The FMU.
        path: PathBuf,
        /// Each error, `location: what is wrong`.
        problems: Vec<String>,
    },
    /// An FMI 3.0 FMU this importer cannot run: Scheduled Execution only (Clocks), or a
    /// feature named in `reason`.
    UnsupportedFmi3 {
        /// The FMU.
        path: PathBuf,
        /// What is not supported.
        reason: String,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Io {
                path,
                action,
                source,
            } => {
                write!(f, "{}: {action}: {source}", path.display())
            }
            ImportError::NotAZip { path, reason } => write!(
                f,
                "{}: not a readable FMU (an FMU is a zip archive): {reason}",
                path.display()
            ),
            ImportError::UnsafeEntry {
                path,
                entry,
                reason,
            } => write!(
                f,
                "{}: refusing the archive: entry \"{entry}\" {reason}",
                path.display()
            ),
            ImportError::MissingModelDescription { path } => write!(
                f,
                "{}: no modelDescription.xml at the root of the FMU",
                path.display()
            ),
            ImportError::ModelDescriptionNotUtf8 { path } => write!(
                f,
                "{}: modelDescription.xml is not UTF-8 text",
                path.display()
            ),
            ImportError::InvalidModelDescription { path, problems } => {
                // One line: the first few errors; `orchestrator info` lists them all.
                const SHOWN: usize = 5;
                let shown = problems.get(..SHOWN).unwrap_or(problems);
                let more = if problems.len() > shown.len() {
                    format!(
                        "; and {} more (orchestrator info lists them)",
                        problems.len() - shown.len()
                    )
                } else {
                    String::new()
                };
                write!(
                    f,
                    "{}: the model description breaks FMI 2.0's rules ({} error{}: {}{more}); \
                     --no-check runs it anyway",
                    path.display(),
                    problems.len(),
                    if problems.len() == 1 { "" } else { "s" },
                    shown.join("; ")
                )
            }
            ImportError::ModelDescription { path, source } => {
                write!(f, "{}: {source}", path.display())
            }
            ImportError::NoInterface { path } => write!(
                f,
                "{}: the model description has neither <CoSimulation> nor <ModelExchange>: \
                 there is nothing to run",
                path.display()
            ),
            ImportError::InvalidModelIdentifier {
                path,
                model_identifier,
            } => write!(
                f,
                "{}: modelIdentifier=\"{model_identifier}\" cannot name a library file",
                path.display()
            ),
            ImportError::UnsupportedPlatform { path } => write!(
                f,
                "{}: this platform has no FMI 2.0 binary directory name (supported: linux64, \
                 win64, darwin64)",
                path.display()
            ),
            ImportError::MissingBinary {
                path,
                expected,
                available_platforms,
                files_in_platform_dir,
            } => {
                write!(
                    f,
                    "{}: no binary for this platform: {expected} not found",
                    path.display()
                )?;
                if !files_in_platform_dir.is_empty() {
                    write!(
                        f,
                        "; that directory has: {}",
                        files_in_platform_dir.join(", ")
                    )?;
                }
                if available_platforms.is_empty() {
                    write!(f, "; the FMU has no binaries at all (a source-only FMU?)")
                } else {
                    write!(
                        f,
                        "; the FMU has binaries for: {}",
                        available_platforms.join(", ")
                    )
                }
            }
            ImportError::LoadLibrary { library, reason } => {
                write!(f, "cannot load {}: {reason}", library.display())
            }
            ImportError::MissingFunction {
                library,
                function,
                reason,
            } if function.starts_with("fmi3") => write!(
                f,
                "{} does not export the FMI 3.0 function {function} (every FMI 3.0 FMU of its \
                 interfaces must): {reason}",
                library.display()
            ),
            ImportError::MissingFunction {
                library,
                function,
                reason,
            } => write!(
                f,
                "{} does not export the FMI 2.0 function {function} (every Co-Simulation FMU must): \
                 {reason}",
                library.display()
            ),
            ImportError::MissingDeclaredFunction {
                library,
                function,
                capability,
                reason,
            } => write!(
                f,
                "{} does not export {function}, although the model description declares \
                 {capability}: {reason}",
                library.display()
            ),
            ImportError::WrongTypesPlatform { library, found } => write!(
                f,
                "{}: fmi2GetTypesPlatform() returned \"{found}\", expected \"default\"",
                library.display()
            ),
            ImportError::WrongFmiVersion { library, found } => write!(
                f,
                "{}: fmi3GetVersion() returned \"{found}\", expected \"3.0\"",
                library.display()
            ),
            ImportError::InvalidFmi3ModelDescription { path, problems } => write!(
                f,
                "{}: the model description breaks FMI 3.0's rules ({} error{}: {}); \
                 --no-check runs it anyway",
                path.display(),
                problems.len(),
                if problems.len() == 1 { "" } else { "s" },
                problems.join("; ")
            ),
            ImportError::UnsupportedFmi3 { path, reason } => {
                write!(f, "{}: {reason}", path.display())
            }
        }
    }
}

impl std::error::Error for ImportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ImportError::Io { source, .. } => Some(source),
            ImportError::ModelDescription { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// What went wrong in a call into an FMU instance.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FmiErrorKind {
    /// The FMU returned `fmi2Discard`, `fmi2Error`, `fmi2Fatal` (or `fmi2Pending`, or a value
    /// outside the enumeration).
    Status(fmi2Status),
    /// An earlier call returned `fmi2Fatal`: the instance is not called any more.
    AfterFatal,
    /// `fmi2Instantiate` returned NULL.
    InstantiateFailed,
    /// `fmi2Instantiate` returned NULL, and the FMU declares `needsExecutionTool`: it runs inside
    /// the tool that exported it, which must be installed (and licensed) here.
    NeedsExecutionTool,
    /// The slices passed disagree in length (checked before calling the FMU, which is not called).
    LengthMismatch {
        /// Number of value references.
        value_references: usize,
        /// Number of values.
        values: usize,
    },
    /// A string passed to the FMU contains a NUL byte (nothing was called).
    InteriorNul,
    /// The FMU returned a NULL pointer where a value was expected.
    NullPointer,
    /// The model description does not declare the capability this call needs (nothing was called).
    Unsupported(&'static str),
    /// The FMU state belongs to another instance (nothing was called).
    ForeignState,
    /// The model description declares `canBeInstantiatedOnlyOncePerProcess` and an instance of
    /// this FMU exists.
    OnlyOncePerProcess,
    /// A Model Exchange call on an FMU (or instance) without that interface (nothing was called).
    NotModelExchange(&'static str),
    /// An FMI 3.0 FMU returned `fmi3Discard`, `fmi3Error`, `fmi3Fatal` (or a value outside the
    /// enumeration).
    Fmi3Status(fmi3Status),
    /// A value does not fit the type it is passed as (an FMI 3.0 Int64 read into the master's
    /// 32-bit Integer, a negative Integer set into a UInt64, bytes that are not hexadecimal);
    /// nothing of the batch was set.
    OutOfRange(String),
    /// A Co-Simulation instance of an FMU without `<CoSimulation>` (nothing was called).
    NotCoSimulation,
    /// A Model Exchange instance of an FMU whose Model Exchange binary could not be loaded (or
    /// that has no `<ModelExchange>`): why (nothing was called).
    ModelExchangeUnavailable(String),
}

/// A failed call into an FMU instance.
///
/// The message names the instance, the FMU (its model identifier), the FMI function, what went
/// wrong and the last message the FMU logged during the call, e.g.
/// `plant (CE150): fmi2DoStep returned fmi2Discard; the FMU logged: "step size too large"`.
#[derive(Clone, Debug, PartialEq)]
pub struct FmiError {
    pub(crate) instance_name: String,
    pub(crate) model_identifier: String,
    pub(crate) function: &'static str,
    pub(crate) kind: FmiErrorKind,
    pub(crate) logged_message: Option<String>,
}

impl FmiError {
    /// The instance's name (as passed to `fmi2Instantiate`).
    pub fn instance_name(&self) -> &str {
        &self.instance_name
    }

    /// The FMU's model identifier.
    pub fn model_identifier(&self) -> &str {
        &self.model_identifier
    }

    /// The FMI function concerned, e.g. `fmi2DoStep`.
    pub fn function(&self) -> &'static str {
        self.function
    }

    /// What went wrong.
    pub fn kind(&self) -> &FmiErrorKind {
        &self.kind
    }

    /// The status the FMU returned, when the error is a status.
    pub fn status(&self) -> Option<fmi2Status> {
        match self.kind {
            FmiErrorKind::Status(status) => Some(status),
            _ => None,
        }
    }

    /// True for `fmi2Discard` (or `fmi3Discard`): the FMU refused this step (or value) but can
    /// go on, e.g. with a smaller step after restoring a state.
    pub fn is_discard(&self) -> bool {
        self.status() == Some(fmi2Status::Discard)
            || self.kind == FmiErrorKind::Fmi3Status(fmi3Status::Discard)
    }

    /// The last message the FMU logged during the failed call (a warning or worse if there was
    /// one, else the last message of any status), if it logged any.
    pub fn logged_message(&self) -> Option<&str> {
        self.logged_message.as_deref()
    }
}

impl fmt::Display for FmiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}): {} ",
            self.instance_name, self.model_identifier, self.function
        )?;
        match &self.kind {
            FmiErrorKind::Status(status) => write!(f, "returned {}", status.name())?,
            FmiErrorKind::AfterFatal => {
                write!(f, "not called: an earlier call returned fmi2Fatal")?;
            }
            FmiErrorKind::InstantiateFailed => write!(f, "returned NULL")?,
            FmiErrorKind::NeedsExecutionTool => write!(
                f,
                "returned NULL; the FMU declares needsExecutionTool=\"true\": it runs inside the \
                 tool that exported it, which must be installed, licensed and reachable on this \
                 machine"
            )?,
            FmiErrorKind::LengthMismatch {
                value_references,
                values,
            } => write!(
                f,
                "not called: {value_references} value references but {values} values"
            )?,
            FmiErrorKind::InteriorNul => write!(f, "not called: a string contains a NUL byte")?,
            FmiErrorKind::NullPointer => write!(f, "returned a NULL pointer")?,
            FmiErrorKind::Unsupported(capability) => write!(
                f,
                "not called: the model description does not declare {capability}=\"true\""
            )?,
            FmiErrorKind::ForeignState => {
                write!(
                    f,
                    "not called: the FMU state was taken from another instance"
                )?;
            }
            FmiErrorKind::OnlyOncePerProcess => write!(
                f,
                "not called: the FMU declares canBeInstantiatedOnlyOncePerProcess=\"true\" and \
                 an instance of it exists"
            )?,
            FmiErrorKind::NotModelExchange(reason) => write!(f, "not called: {reason}")?,
            FmiErrorKind::Fmi3Status(status) => write!(f, "returned {}", status.name())?,
            FmiErrorKind::OutOfRange(reason) => write!(f, "not called: {reason}")?,
            FmiErrorKind::ModelExchangeUnavailable(reason) => write!(f, "not called: {reason}")?,
            FmiErrorKind::NotCoSimulation => write!(
                f,
                "not called: the FMU declares Model Exchange only (run it with --interface-type me)"
            )?,
        }
        match &self.logged_message {
            Some(message) => write!(f, "; the FMU logged: \"{message}\""),
            None if matches!(
                self.kind,
                FmiErrorKind::Status(_)
                    | FmiErrorKind::Fmi3Status(_)
                    | FmiErrorKind::InstantiateFailed
                    | FmiErrorKind::NeedsExecutionTool
            ) =>
            {
                write!(f, "; the FMU logged no message during the call")
            }
            None => Ok(()),
        }
    }
}

impl std::error::Error for FmiError {}
