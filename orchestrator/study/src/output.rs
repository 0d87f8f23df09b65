//! Files the commands write.
//!
//! - [`OutputFile`]: a results file (`--output-file`, a sweep's table) is created only when the
//!   run writes its first byte, i.e. once the run has been accepted (its system opened, its
//!   names resolved, its FMUs instantiated), so a refused run neither creates a file nor
//!   truncates an existing one. A run that fails after its first row keeps the rows it wrote
//!   (flushed when the file is dropped): the trajectory up to a failure is what a user needs to
//!   see why it failed.
//! - [`write_new_file`], [`refuse_link`]: the report's files are never written through a
//!   symbolic link (a link in the output folder could point anywhere): a link where a file is to
//!   be written is refused, checked before the work starts and again, atomically, when the file
//!   is opened (`O_NOFOLLOW`).

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The buffer of an [`OutputFile`].
const BUFFER: usize = 1 << 16;

/// A results file created at its first write (see the module documentation).
#[derive(Debug)]
pub struct OutputFile {
    path: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl OutputFile {
    /// Nothing is created yet.
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            writer: None,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn writer(&mut self) -> io::Result<&mut BufWriter<File>> {
        if self.writer.is_none() {
            let named =
                |e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", self.path.display()));
            if let Some(parent) = self.path.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).map_err(named)?;
            }
            let file = File::create(&self.path).map_err(named)?;
            self.writer = Some(BufWriter::with_capacity(BUFFER, file));
        }
        self.writer
            .as_mut()
            .ok_or_else(|| io::Error::other("the output file is not open"))
    }

    /// Flushes and keeps the file (an empty one if nothing was written).
    pub fn finish(mut self) -> io::Result<()> {
        let path = self.path.clone();
        let named = |e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", path.display()));
        self.writer()?.flush().map_err(named)
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer()?.write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        match self.writer.as_mut() {
            Some(writer) => writer.flush(),
            None => Ok(()),
        }
    }
}

/// An error if `path` is a symbolic link (a missing path is fine).
pub fn refuse_link(path: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(metadata) if metadata.file_type().is_symlink() => Err(link_error(path)),
        _ => Ok(()),
    }
}

fn link_error(path: &Path) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!(
            "{} is a symbolic link: not written through (remove it, or write elsewhere)",
            path.display()
        ),
    )
}

/// Creates (or truncates) `path` and writes `bytes`, never through a symbolic link.
pub fn write_new_file(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW);
    }
    #[cfg(not(unix))]
    refuse_link(path)?;
    let mut file = match options.open(path) {
        Ok(file) => file,
        // ELOOP: the last component is a link.
        Err(_) if refuse_link(path).is_err() => return Err(link_error(path)),
        Err(e) => return Err(io::Error::new(e.kind(), format!("{}: {e}", path.display()))),
    };
    file.write_all(bytes)
        .map_err(|e| io::Error::new(e.kind(), format!("writing {}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_file_exists_only_once_written_and_keeps_the_rows_of_a_failed_run() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/out.csv");
        drop(OutputFile::new(&path));
        assert!(!path.exists() && !dir.path().join("sub").exists());
        // An existing file is left alone by a run that never writes.
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "old").unwrap();
        drop(OutputFile::new(&path));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        // Written, then the command fails: the rows written so far are kept.
        let mut failed = OutputFile::new(&path);
        failed.write_all(b"time\n0\n").unwrap();
        drop(failed);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "time\n0\n");
        let mut done = OutputFile::new(&path);
        done.write_all(b"time\n0\n").unwrap();
        done.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "time\n0\n");
        OutputFile::new(&path).finish().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "");
    }

    #[cfg(unix)]
    #[test]
    fn a_file_is_never_written_through_a_symbolic_link() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("precious.txt");
        std::fs::write(&target, "keep me").unwrap();
        let link = dir.path().join("index.html");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let e = refuse_link(&link).unwrap_err().to_string();
        assert!(e.contains("index.html is a symbolic link"), "{e}");
        let e = write_new_file(&link, b"report").unwrap_err().to_string();
        assert!(e.contains("index.html is a symbolic link"), "{e}");
        // A dangling link too (it would create the target).
        let dangling = dir.path().join("metrics.json");
        std::os::unix::fs::symlink(dir.path().join("elsewhere.json"), &dangling).unwrap();
        assert!(write_new_file(&dangling, b"{}").is_err());
        assert!(!dir.path().join("elsewhere.json").exists());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
        refuse_link(&dir.path().join("missing")).unwrap();
        write_new_file(&dir.path().join("plain.html"), b"ok").unwrap();
        write_new_file(&dir.path().join("plain.html"), b"ok2").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("plain.html")).unwrap(),
            "ok2"
        );
    }
}
