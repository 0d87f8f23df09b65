//! Input files in the FMPy / fmusim convention.
//!
//! A header row, then one row per sample: the first column is the time (named `time`), the others
//! are named after what they feed: a system input connector (`psi_ref`), a component input
//! (`plant.d_psi`), or, for a system of one FMU, the FMU's input variable (`u1`). Names may be
//! quoted (RFC 4180, as the results writer quotes them); blank lines and lines starting with `#`
//! are skipped. Times must not decrease; a time
//! repeated on consecutive rows is a discontinuity (see [`TableSignal`] for
//! how it is evaluated).

use std::collections::HashSet;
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
    ///
    /// Fields follow RFC 4180 (the `csv` crate): a name with a comma or a quote is quoted, with
    /// quotes doubled, exactly as [`Results::write_csv`](crate::Results::write_csv) writes it, so
    /// a results file reads back as an input file. Fields are trimmed. Linear in the size of the
    /// text (names are checked for duplicates through a hash set).
    pub fn parse(text: &str, file: Option<&Path>) -> Result<Self, CsvError> {
        let error = |line: Option<usize>, message: String| CsvError {
            file: file.map(Path::to_path_buf),
            line,
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut record = csv::StringRecord::new();
        // Line numbers from byte offsets, counted incrementally (the records come in order), so
        // that blank and comment lines count as the editor shows them.
        let bytes = text.as_bytes();
        let (mut counted_to, mut line_at) = (0usize, 1usize);
        let mut line_of = move |byte: u64| -> usize {
            let mut byte = (byte as usize).min(bytes.len());
            // The reader reports a record after blank lines at the start of those lines.
            while byte < bytes.len() && matches!(bytes[byte], b'\n' | b'\r') {
                byte += 1;
            }
            if byte >= counted_to {
                line_at += bytes[counted_to..byte]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count();
                counted_to = byte;
            }
            line_at
        };
        // The next record that is not blank, with its 1-based line.
        let mut next = |record: &mut csv::StringRecord| -> Result<Option<usize>, CsvError> {
            loop {
                match reader.read_record(record) {
                    Ok(false) => return Ok(None),
                    Ok(true) => {
                        let line = record.position().map_or(0, |p| line_of(p.byte()));
                        if record.len() == 1 && record[0].is_empty() {
                            continue;
                        }
                        return Ok(Some(line));
                    }
                    Err(e) => {
                        let line = e.position().map(|p| line_of(p.byte()));
                        let message = match e.kind() {
                            csv::ErrorKind::Utf8 { .. } => {
                                "the text is not valid UTF-8".to_string()
                            }
                            _ => format!("not readable as CSV: {e}"),
                        };
                        return Err(error(line, message));
                    }
                }
            }
        };

        let Some(header_line) = next(&mut record)? else {
            return Err(error(
                None,
                "the file is empty (expected a header row)".to_string(),
            ));
        };
        let names: Vec<String> = record.iter().map(str::to_string).collect();
        if !names[0].eq_ignore_ascii_case("time") {
            return Err(error(
                Some(header_line),
                format!("the first column must be 'time', not '{}'", names[0]),
            ));
        }
        let mut seen: HashSet<&str> = HashSet::with_capacity(names.len());
        for (j, name) in names.iter().enumerate().skip(1) {
            if name.is_empty() {
                return Err(error(
                    Some(header_line),
                    format!("column {} has no name", j + 1),
                ));
            }
            if !seen.insert(name) {
                return Err(error(
                    Some(header_line),
                    format!("column '{name}' appears twice"),
                ));
            }
        }
        drop(seen);

        let mut time: Vec<f64> = Vec::new();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len() - 1];
        let mut previous: Option<(f64, usize)> = None;
        while let Some(line) = next(&mut record)? {
            if record.len() != names.len() {
                return Err(error(
                    Some(line),
                    format!(
                        "{} values, but the header has {} columns",
                        record.len(),
                        names.len()
                    ),
                ));
            }
            for (j, field) in record.iter().enumerate() {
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
        let mut names = names;
        names.remove(0);
        Ok(Self {
            file: file.map(Path::to_path_buf),
            names,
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
