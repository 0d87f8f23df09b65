//! The one way user files come in: archives (`.fmu`, `.ssp`) extracted into registered private
//! temporary directories, and text files read with a size cap. Every front end (the importer,
//! the SSP reader, the CSV input reader) goes through here, so there is one set of limits.
//!
//! **Limits** (all refused with a clear error, before anything large is written or allocated):
//! - an archive unpacks to at most [`MAX_UNPACKED_SIZE`] (4 GiB, all entries together, by their
//!   declared sizes) in at most [`MAX_ENTRIES`] entries, and no entry inflates to more than its
//!   header declares;
//! - no entry is written outside the extraction directory (absolute paths, `..`, symbolic links);
//! - an XML file (modelDescription.xml, .ssd, .ssv) is at most [`MAX_XML_SIZE`] (256 MiB), an
//!   input CSV at most [`MAX_CSV_SIZE`] (1 GiB);
//! - only regular files are opened (checked before opening, so a FIFO never blocks and a device
//!   such as `/dev/zero` is never read); directories only where an extracted FMU is allowed.
//!
//! **Cleanup.** Each [`ExtractionDir`] is listed in a process-wide registry while it lives and
//! removed when dropped. [`remove_extractions_on_signals`] makes SIGINT, SIGTERM and SIGHUP
//! remove the listed directories before the process exits with 128 + the signal number.

use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The most an archive may unpack to, all entries together (by their declared sizes).
pub const MAX_UNPACKED_SIZE: u64 = 4 << 30;
/// The most entries an archive may have.
pub const MAX_ENTRIES: usize = 65_536;
/// The largest XML file read (modelDescription.xml, .ssd, .ssv). Real ones are kilobytes to a
/// few tens of megabytes.
pub const MAX_XML_SIZE: u64 = 256 << 20;
/// The largest input CSV file read.
pub const MAX_CSV_SIZE: u64 = 1 << 30;

/// File type bits of a Unix mode.
const S_IFMT: u32 = 0o170_000;
/// Symbolic link.
const S_IFLNK: u32 = 0o120_000;

/// Why an archive was refused or could not be extracted (the caller names the archive).
#[derive(Debug)]
pub enum ArchiveError {
    /// The operating system refused something; `action` says what was being done.
    Io { action: String, source: io::Error },
    /// The file is not a readable zip archive (the zip reader's message).
    NotAZip(String),
    /// An entry that is refused, and why (the archive is refused as a whole).
    UnsafeEntry { entry: String, reason: String },
}

impl std::fmt::Display for ArchiveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArchiveError::Io { action, source } => write!(f, "{action}: {source}"),
            ArchiveError::NotAZip(reason) => write!(f, "not a readable zip archive: {reason}"),
            ArchiveError::UnsafeEntry { entry, reason } => {
                write!(f, "refusing the archive: entry \"{entry}\" {reason}")
            }
        }
    }
}

impl std::error::Error for ArchiveError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ArchiveError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// The extraction directories alive in this process (see [`remove_extractions_on_signals`]).
static LIVE_DIRS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live_dirs() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was held leaves it consistent (push/retain), so poison is ignored.
    LIVE_DIRS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The extraction directories alive now (for tests and diagnostics).
pub fn live_extraction_dirs() -> Vec<PathBuf> {
    live_dirs().clone()
}

/// A private temporary directory, listed in the process-wide registry while it lives, removed
/// (with its content) when dropped.
#[derive(Debug)]
pub struct ExtractionDir {
    dir: Option<tempfile::TempDir>,
    path: PathBuf,
}

impl ExtractionDir {
    /// Creates `<temp dir>/<prefix>XXXXXX` (`TMPDIR` on Unix) and registers it.
    pub fn new(prefix: &str) -> io::Result<Self> {
        // Held while creating, so that a signal handler never misses a directory that exists.
        let mut live = live_dirs();
        let dir = tempfile::Builder::new().prefix(prefix).tempdir()?;
        let path = dir.path().to_path_buf();
        live.push(path.clone());
        Ok(Self {
            dir: Some(dir),
            path,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ExtractionDir {
    fn drop(&mut self) {
        let mut live = live_dirs();
        live.retain(|p| *p != self.path);
        // Removed while the list is held: the signal handler sees it either listed or gone.
        drop(self.dir.take());
    }
}

/// Removes every live extraction directory (what the signal handler does before exiting).
pub fn remove_live_extraction_dirs() {
    let mut live = live_dirs();
    for path in live.drain(..) {
        let _ = fs::remove_dir_all(&path);
    }
}

/// From now on SIGINT, SIGTERM and SIGHUP remove the live extraction directories, then exit the
/// process with status 128 + the signal's number (as a shell reports a process killed by it).
/// Idempotent. The work is done on a thread of its own, not in the signal handler, so it may
/// lock and allocate.
#[cfg(unix)]
pub fn remove_extractions_on_signals() -> io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static INSTALLED: OnceLock<()> = OnceLock::new();
    if INSTALLED.get().is_some() {
        return Ok(());
    }
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("extraction-cleanup".to_owned())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // Held until exit: no new directory is created once cleanup has begun.
                let mut live = live_dirs();
                for path in live.drain(..) {
                    let _ = fs::remove_dir_all(&path);
                }
                std::process::exit(128 + signal);
            }
        })?;
    let _ = INSTALLED.set(());
    Ok(())
}

/// On platforms without these signals there is nothing to install.
#[cfg(not(unix))]
pub fn remove_extractions_on_signals() -> io::Result<()> {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    let _ = INSTALLED.set(());
    Ok(())
}

/// What kind of non-regular file `metadata` describes, in words.
fn file_kind(metadata: &fs::Metadata) -> &'static str {
    let file_type = metadata.file_type();
    if file_type.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

fn not_regular(metadata: &fs::Metadata) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{} (only regular files are read)", file_kind(metadata)),
    )
}

/// Opens `path` for reading if it is a regular file (a symbolic link to one is followed). The
/// type is checked before opening, so that opening a FIFO cannot block, and again on the opened
/// file, in case the path was replaced in between.
pub fn open_regular_file(path: &Path) -> io::Result<fs::File> {
    let metadata = fs::metadata(path)?;
    if !metadata.is_file() {
        return Err(not_regular(&metadata));
    }
    let file = fs::File::open(path)?;
    let opened = file.metadata()?;
    if !opened.is_file() {
        return Err(not_regular(&opened));
    }
    Ok(file)
}

/// Whether `path` is a directory (then it is used as an extracted FMU); anything else that is not
/// a regular file is refused by [`open_regular_file`].
pub fn is_directory(path: &Path) -> bool {
    fs::metadata(path).is_ok_and(|m| m.is_dir())
}

/// Reads a regular file of at most `limit` bytes; `what` names the kind of file in the error
/// ("an XML file"). A larger file is refused without reading past the limit.
pub fn read_file_limited(path: &Path, limit: u64, what: &str) -> io::Result<Vec<u8>> {
    let file = open_regular_file(path)?;
    let too_large = || {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("larger than {} (the limit for {what})", size_text(limit)),
        )
    };
    let length = file.metadata()?.len();
    if length > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(usize::try_from(length).unwrap_or(0));
    // The file may grow after the length was read: never read past the limit.
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if u64::try_from(bytes.len()).unwrap_or(u64::MAX) > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// Reads an XML file (at most [`MAX_XML_SIZE`]) as bytes.
pub fn read_xml_file(path: &Path) -> io::Result<Vec<u8>> {
    read_file_limited(path, MAX_XML_SIZE, "XML files")
}

/// `4 GiB`, `256 MiB`, `1000 bytes`.
fn size_text(bytes: u64) -> String {
    if bytes >= 1 << 30 && bytes & ((1 << 30) - 1) == 0 {
        format!("{} GiB", bytes >> 30)
    } else if bytes >= 1 << 20 && bytes & ((1 << 20) - 1) == 0 {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} bytes")
    }
}

/// Whether `path` is a regular file that starts with a zip signature.
pub fn is_zip(path: &Path) -> io::Result<bool> {
    let mut file = open_regular_file(path)?;
    let mut signature = [0u8; 4];
    match file.read_exact(&mut signature) {
        Ok(()) => Ok(&signature == b"PK\x03\x04"),
        // Shorter than a zip signature: not an archive.
        Err(_) => Ok(false),
    }
}

/// Extracts the archive at `archive_path` into a new [`ExtractionDir`] named `<prefix>XXXXXX`.
/// On any error the directory is removed again.
pub fn extract_to_temp(archive_path: &Path, prefix: &str) -> Result<ExtractionDir, ArchiveError> {
    let dir = ExtractionDir::new(prefix).map_err(|source| ArchiveError::Io {
        action: "creating a temporary directory to extract into".to_owned(),
        source,
    })?;
    extract(archive_path, dir.path())?;
    Ok(dir)
}

/// The path of an archive entry relative to the extraction directory, or why it is refused.
///
/// Both `/` and `\` separate components (zip files written on Windows may use either). Empty and
/// `.` components are skipped; an entry that is only a directory marker yields an empty path.
pub(crate) fn entry_relative_path(name: &str) -> Result<PathBuf, &'static str> {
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

/// Extracts the archive at `archive_path` into the (empty) directory `into`, after checking every
/// entry: nothing is written when one entry is unsafe, and an entry that inflates past its
/// declared size stops the extraction there.
pub fn extract(archive_path: &Path, into: &Path) -> Result<(), ArchiveError> {
    let file = open_regular_file(archive_path).map_err(|source| ArchiveError::Io {
        action: "opening".to_owned(),
        source,
    })?;
    let not_a_zip = |error: zip::result::ZipError| ArchiveError::NotAZip(error.to_string());
    let mut archive = zip::ZipArchive::new(io::BufReader::new(file)).map_err(not_a_zip)?;
    if archive.len() > MAX_ENTRIES {
        return Err(ArchiveError::UnsafeEntry {
            entry: format!("#{MAX_ENTRIES}"),
            reason: format!(
                "is one of {} entries, more than the {MAX_ENTRIES} allowed",
                archive.len()
            ),
        });
    }

    let mut entries = Vec::with_capacity(archive.len());
    let mut unpacked_size: u64 = 0;
    for index in 0..archive.len() {
        let entry = archive.by_index_raw(index).map_err(not_a_zip)?;
        let name = entry.name().to_owned();
        unpacked_size = unpacked_size.saturating_add(entry.size());
        let unsafe_entry = |reason: &str| ArchiveError::UnsafeEntry {
            entry: name.clone(),
            reason: reason.to_owned(),
        };
        if unpacked_size > MAX_UNPACKED_SIZE {
            return Err(unsafe_entry(&format!(
                "makes the archive unpack to more than {} (a zip bomb?)",
                size_text(MAX_UNPACKED_SIZE)
            )));
        }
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
        let io_error = |source| ArchiveError::Io {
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
            return Err(ArchiveError::UnsafeEntry {
                entry: relative.display().to_string(),
                reason: "holds more data than its header declares".to_owned(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::panic_in_result_fn)] // a failed assertion is a failed test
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

    #[test]
    fn extraction_dirs_are_listed_while_alive() -> io::Result<()> {
        let dir = ExtractionDir::new("archive-test-")?;
        let path = dir.path().to_path_buf();
        assert!(path.is_dir());
        assert!(live_extraction_dirs().contains(&path));
        drop(dir);
        assert!(!path.exists());
        assert!(!live_extraction_dirs().contains(&path));
        Ok(())
    }

    #[test]
    fn reads_are_capped() -> io::Result<()> {
        let dir = tempfile::tempdir()?;
        let path = dir.path().join("big.xml");
        fs::write(&path, vec![b'x'; 2000])?;
        assert_eq!(read_file_limited(&path, 2000, "tests")?.len(), 2000);
        let error = read_file_limited(&path, 1999, "tests").err();
        assert!(
            error
                .as_ref()
                .is_some_and(|e| e.to_string().contains("larger than 1999 bytes")),
            "{error:?}"
        );
        let error = read_file_limited(dir.path(), 10, "tests").err();
        assert!(
            error
                .as_ref()
                .is_some_and(|e| e.to_string().contains("a directory")),
            "{error:?}"
        );
        Ok(())
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn devices_are_not_read() {
        let error = read_xml_file(Path::new("/dev/zero")).err();
        assert!(
            error
                .as_ref()
                .is_some_and(|e| e.to_string().contains("a character device")),
            "{error:?}"
        );
    }

    #[test]
    fn sizes_read_as_units() {
        assert_eq!(size_text(MAX_UNPACKED_SIZE), "4 GiB");
        assert_eq!(size_text(MAX_XML_SIZE), "256 MiB");
        assert_eq!(size_text(1000), "1000 bytes");
    }
}
