//! Input files in the FMPy / fmusim convention.
//!
//! A header row, then one row per sample: the first column is the time (named `time`), the others
//! are named after what they feed: a system input connector (`psi_ref`), a component input
//! (`plant.d_psi`), or, for a system of one FMU, the FMU's input variable (`u1`). Names may be
//! quoted; blank lines and lines starting with `#` are skipped. Times must not decrease; a time
//! repeated on consecutive rows is a discontinuity (see [`TableSignal`] for
//! how it is evaluated).

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::signals::{Signal, Signals, TableSignal};

/// An error in an input file, with its line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CsvError {
    pub file: Option<PathBuf>,
    /// 1-based line.
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.file {
            Some(file) => write!(f, "{}", file.display())?,
            None => write!(f, "input")?,
        }
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for CsvError {}

/// A parsed input file: the time column and one column per named signal.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvInput {
    /// The file it was read from (for messages), if any.
    pub file: Option<PathBuf>,
    /// Column names after `time`.
    pub names: Vec<String>,
    pub time: Arc<[f64]>,
    /// `columns[j][i]` is the value of `names[j]` at `time[i]`.
    pub columns: Vec<Vec<f64>>,
}

impl CsvInput {
    /// Reads and parses an input file: a regular file of at most
    /// [`fmi_import::archive::MAX_CSV_SIZE`] (1 GiB).
    pub fn read(path: &Path) -> Result<Self, CsvError> {
        let cannot_read = |e: std::io::Error| CsvError {
            file: Some(path.to_path_buf()),
            line: None,
            message: format!("cannot read the file: {e}"),
        };
        let bytes = fmi_import::archive::read_file_limited(
            path,
            fmi_import::archive::MAX_CSV_SIZE,
            "input CSV files",
        )
        .map_err(cannot_read)?;
        let text = String::from_utf8(bytes).map_err(|_| {
            cannot_read(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "stream did not contain valid UTF-8",
            ))
        })?;
        Self::parse(&text, Some(path))
    }

    /// Parses the text of an input file; `file` names it in errors.
    pub fn parse(text: &str, file: Option<&Path>) -> Result<Self, CsvError> {
        let error = |line: Option<usize>, message: String| CsvError {
            file: file.map(Path::to_path_buf),
            line,
            message,
        };
        let mut rows = text
            .split('\n')
            .enumerate()
            .map(|(i, line)| (i + 1, line.trim_end_matches('\r').trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));

        let Some((header_line, header)) = rows.next() else {
            return Err(error(
                None,
                "the file is empty (expected a header row)".to_string(),
            ));
        };
        let names: Vec<String> = header.split(',').map(unquote).collect();
        if !names[0].eq_ignore_ascii_case("time") {
            return Err(error(
                Some(header_line),
                format!("the first column must be 'time', not '{}'", names[0]),
            ));
        }
        for (j, name) in names.iter().enumerate().skip(1) {
            if name.is_empty() {
                return Err(error(
                    Some(header_line),
                    format!("column {} has no name", j + 1),
                ));
            }
            if names[..j].contains(name) {
                return Err(error(
                    Some(header_line),
                    format!("column '{name}' appears twice"),
                ));
            }
        }

        let mut time: Vec<f64> = Vec::new();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len() - 1];
        let mut previous: Option<(f64, usize)> = None;
        for (line, row) in rows {
            let fields: Vec<&str> = row.split(',').collect();
            if fields.len() != names.len() {
                return Err(error(
                    Some(line),
                    format!(
                        "{} values, but the header has {} columns",
                        fields.len(),
                        names.len()
                    ),
                ));
            }
            for (j, field) in fields.iter().enumerate() {
                let field = field.trim();
                let value: f64 = field.parse().map_err(|_| {
                    error(
                        Some(line),
                        format!("column '{}': '{field}' is not a number", names[j]),
                    )
                })?;
                if j == 0 {
                    if !value.is_finite() {
                        return Err(error(
                            Some(line),
                            format!("time '{field}' is not a finite number"),
                        ));
                    }
                    if let Some((before, before_line)) = previous
                        && value < before
                    {
                        return Err(error(
                            Some(line),
                            format!(
                                "time {value} is before the time {before} of line {before_line}: \
                                 times must not decrease"
                            ),
                        ));
                    }
                    previous = Some((value, line));
                    time.push(value);
                } else {
                    columns[j - 1].push(value);
                }
            }
        }
        if time.is_empty() {
            return Err(error(
                Some(header_line),
                "no data rows after the header".to_string(),
            ));
        }
        Ok(Self {
            file: file.map(Path::to_path_buf),
            names: names[1..].to_vec(),
            time: time.into(),
            columns,
        })
    }

    /// Adds every column of the file to `signals` (a table signal per column, named by its
    /// header).
    pub fn add_to(&self, signals: &mut Signals) {
        for (name, values) in self.names.iter().zip(&self.columns) {
            signals.insert(
                name.clone(),
                Signal::Table(TableSignal::from_shared(
                    Arc::clone(&self.time),
                    values.clone(),
                )),
            );
        }
    }

    /// The signals of the file: one per column.
    pub fn to_signals(&self) -> Signals {
        let mut signals = Signals::new();
        self.add_to(&mut signals);
        signals
    }

    /// The column `name` as a signal.
    pub fn signal(&self, name: &str) -> Option<TableSignal> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(TableSignal::from_shared(
            Arc::clone(&self.time),
            self.columns[j].clone(),
        ))
    }
}

fn unquote(field: &str) -> String {
    let field = field.trim();
    field
        .strip_prefix('"')
        .and_then(|f| f.strip_suffix('"'))
        .unwrap_or(field)
        .to_string()
}
