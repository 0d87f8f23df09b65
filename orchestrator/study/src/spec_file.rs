//! The TOML spec files of the study's batch commands (`sweep`, and any later one such as
//! `tune`): one reader with one set of limits, and one-line errors.
//!
//! A spec is read through the importer's capped reader ([`fmi_import::archive`]): only a
//! regular file is opened (a FIFO, `/dev/zero` or `/dev/urandom` is refused before it is opened,
//! so nothing blocks or grows), of at most [`MAX_SPEC_SIZE`], as UTF-8 text. It is parsed into
//! the command's own raw type with `toml` + serde; a parse error is one line with the file, the
//! line and the text of that line.
//!
//! For a new command: `let (raw, text): (RawTune, String) = spec_file::read(path)?;` then
//! validate `raw` (naming the key of each refusal, as `sweep::spec` does).

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::StudyError;

/// The largest spec file read. A hand-written spec is a few kilobytes; a generated grid of a
/// hundred thousand values is about 2 MB.
pub const MAX_SPEC_SIZE: u64 = 16 << 20;

/// The text of the spec file at `path` (a regular file of at most [`MAX_SPEC_SIZE`], UTF-8).
pub fn read_text(path: &Path) -> Result<String, StudyError> {
    let bytes = fmi_import::archive::read_file_limited(path, MAX_SPEC_SIZE, "spec files")
        .map_err(|e| StudyError(format!("{}: {e}", path.display())))?;
    String::from_utf8(bytes)
        .map_err(|e| StudyError(format!("{}: not UTF-8 text ({e})", path.display())))
}

/// Parses spec `text` (from `file`, for messages) into `T`; an error is one line.
pub fn parse<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T, StudyError> {
    toml::from_str(text).map_err(|e| {
        // toml's own Display is several lines with a snippet; one line: file, line, the
        // text of the line (which holds the key) and the message.
        let message = e.message().replace('\n', " ");
        match e.span() {
            Some(span) => {
                let line = line_of(text, span.start);
                let source = text.lines().nth(line - 1).unwrap_or("").trim();
                StudyError(format!(
                    "{}:{line}: {message} (in `{source}`)",
                    file.display()
                ))
            }
            None => StudyError(format!("{}: {message}", file.display())),
        }
    })
}

/// Reads and parses the spec file at `path`; also returns its text.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<(T, String), StudyError> {
    let text = read_text(path)?;
    Ok((parse(&text, path)?, text))
}

/// The line (1-based) of byte `offset` of `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()
        .iter()
        .take(offset)
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Raw {
        #[allow(dead_code)]
        name: String,
    }

    #[test]
    fn a_parse_error_is_one_line_with_the_line_and_its_text() {
        let e = parse::<Raw>("\nname = 3\n", Path::new("x.toml"))
            .unwrap_err()
            .0;
        assert!(!e.contains('\n'), "{e}");
        assert!(
            e.starts_with("x.toml:2: ") && e.contains("(in `name = 3`)"),
            "{e}"
        );
        let e = parse::<Raw>("name = \"a\"\nother = 1\n", Path::new("x.toml"))
            .unwrap_err()
            .0;
        assert!(e.contains("other"), "{e}");
    }

    #[test]
    fn only_regular_files_of_at_most_the_limit_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let large = dir.path().join("large.toml");
        let file = std::fs::File::create(&large).unwrap();
        file.set_len(MAX_SPEC_SIZE + 1).unwrap();
        let e = read_text(&large).unwrap_err().0;
        assert!(e.contains("large.toml") && e.contains("16 MiB"), "{e}");
        let e = read_text(dir.path()).unwrap_err().0;
        assert!(e.contains("only regular files"), "{e}");
        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, b"name = \"\xff\"\n").unwrap();
        assert!(read_text(&bad).unwrap_err().0.contains("UTF-8"));
        #[cfg(unix)]
        for device in ["/dev/zero", "/dev/urandom", "/dev/null"] {
            let e = read_text(Path::new(device)).unwrap_err().0;
            assert!(e.contains(device) && e.contains("character device"), "{e}");
        }
    }
}
