//! The results table: `time`, then one column per recorded value (`component.variable`), and
//! the CSV writer that streams rows to a file as they are recorded.
//!
//! Memory stays bounded for any run length: a run streams its rows to the output file (when one
//! is given) and keeps in memory only the columns its caller asks for ([`Retain`]), and never
//! more than [`MAX_RETAINED_VALUES`] numbers; a run that would need more is refused before it
//! starts, with a message saying what to do.

use std::io::Write;
use std::path::Path;

use super::error::MasterError;

/// The most numbers (rows times kept columns, `time` included) a run keeps in memory: 10^8, i.e.
/// 800 MB. A run that would keep more is refused before it starts; the rows streamed to the
/// output file are not counted (they are written as they are recorded and never held).
pub const MAX_RETAINED_VALUES: usize = 100_000_000;

/// Which recorded columns a run keeps in memory (the returned [`Results`]); the output file, if
/// any, gets every recorded column either way.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Retain {
    /// Every recorded column (the default).
    #[default]
    All,
    /// `time` and these columns (result-column names or aliases: system output connectors). A
    /// name that is not among the recorded columns is recorded for memory only.
    Columns(Vec<String>),
    /// Nothing: the returned results have the column names and no rows (a run that only
    /// streams to a file).
    Nothing,
}

/// Recorded values, column by column (all as f64: Booleans as 0/1).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Results {
    /// `names[0]` is `time`.
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// Other names for columns (system output connectors -> the column of what feeds them).
    aliases: Vec<(String, usize)>,
}

impl Results {
    /// An empty table with these columns (after `time`), with room for `rows` rows.
    pub fn with_capacity(names: Vec<String>, rows: usize) -> Self {
        let mut all = Vec::with_capacity(names.len() + 1);
        all.push("time".to_string());
        all.extend(names);
        let columns = all.iter().map(|_| Vec::with_capacity(rows)).collect();
        Self {
            names: all,
            columns,
            aliases: Vec::new(),
        }
    }

    /// Appends a row: the time and one value per column after `time`, in order. Allocates only
    /// beyond the capacity given to [`with_capacity`](Self::with_capacity).
    pub fn push_row(&mut self, t: f64, values: &[f64]) {
        self.columns[0].push(t);
        for (column, value) in self.columns[1..].iter_mut().zip(values) {
            column.push(*value);
        }
    }

    /// Appends a row from the values of all recorded columns: `row[kept[i]]` goes to column
    /// `i + 1`. Within the preallocated capacity (the master's case) it allocates nothing.
    #[inline]
    pub(crate) fn push_selected(&mut self, t: f64, row: &[f64], kept: &[usize]) {
        self.columns[0].push(t);
        for (column, &index) in self.columns[1..].iter_mut().zip(kept) {
            column.push(row[index]);
        }
    }

    /// Makes `alias` another name of column `column` (ignored if it names a column already).
    pub fn add_alias(&mut self, alias: &str, column: &str) {
        if self.names.iter().any(|n| n == alias) {
            return;
        }
        if let Some(index) = self.names.iter().position(|n| n == column) {
            self.aliases.push((alias.to_string(), index));
        }
    }

    /// Column names, `time` first.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The time column.
    pub fn time(&self) -> &[f64] {
        self.columns.first().map_or(&[], Vec::as_slice)
    }

    /// A column by name (or alias).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let index = self.names.iter().position(|n| n == name).or_else(|| {
            self.aliases
                .iter()
                .find(|(alias, _)| alias == name)
                .map(|&(_, i)| i)
        })?;
        Some(&self.columns[index])
    }

    /// Renames the columns after `time` (e.g. to drop the `component.` prefix of a one-FMU run).
    pub fn rename_columns(&mut self, mut rename: impl FnMut(&str) -> String) {
        for name in self.names.iter_mut().skip(1) {
            *name = rename(name);
        }
    }

    /// One table of several runs on the same time grid: `time`, then every column of each run
    /// as `<label>/<column>`. Runs on different grids are refused.
    pub fn side_by_side(runs: &[(&str, &Results)]) -> Result<Results, MasterError> {
        let Some((_, first)) = runs.first() else {
            return Ok(Results::default());
        };
        let mut names = vec!["time".to_string()];
        let mut columns = vec![first.time().to_vec()];
        for (label, run) in runs {
            if run.time() != first.time() {
                return Err(MasterError::InvalidSettings(format!(
                    "the run {label} has other communication points than the first run"
                )));
            }
            for (name, column) in run.names.iter().zip(&run.columns).skip(1) {
                names.push(format!("{label}/{name}"));
                columns.push(column.clone());
            }
        }
        Ok(Results {
            names,
            columns,
            aliases: Vec::new(),
        })
    }

    /// Writes the table as CSV: a header row of names, then one row per time; numbers in the
    /// shortest form that reads back to the same f64.
    pub fn write_csv(&self, path: &Path) -> Result<(), MasterError> {
        let io_error = |source| MasterError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(io_error)?;
        let mut writer = std::io::BufWriter::new(file);
        self.write_csv_to(&mut writer).map_err(io_error)?;
        writer.flush().map_err(io_error)
    }

    /// Writes the table as CSV to any writer.
    pub fn write_csv_to(&self, writer: &mut impl Write) -> std::io::Result<()> {
        write_header(writer, self.names.iter().map(String::as_str))?;
        for i in 0..self.len() {
            for (j, column) in self.columns.iter().enumerate() {
                if j > 0 {
                    writer.write_all(b",")?;
                }
                write_number(writer, column[i])?;
            }
            writer.write_all(b"\n")?;
        }
        Ok(())
    }
}

/// The header row: names separated by commas, a name with a comma, a quote or a line break
/// quoted (RFC 4180, quotes doubled), then a line break.
pub(crate) fn write_header<'n>(
    writer: &mut (impl Write + ?Sized),
    names: impl Iterator<Item = &'n str>,
) -> std::io::Result<()> {
    for (j, name) in names.enumerate() {
        if j > 0 {
            writer.write_all(b",")?;
        }
        if name.contains([',', '"', '\n', '\r']) {
            write!(writer, "\"{}\"", name.replace('"', "\"\""))?;
        } else {
            writer.write_all(name.as_bytes())?;
        }
    }
    writer.write_all(b"\n")
}

/// One row: the time, then `values`, in the form of [`write_number`]; allocates nothing.
#[inline]
pub(crate) fn write_row(
    writer: &mut (impl Write + ?Sized),
    t: f64,
    values: &[f64],
) -> std::io::Result<()> {
    write_number(writer, t)?;
    for value in values {
        writer.write_all(b",")?;
        write_number(writer, *value)?;
    }
    writer.write_all(b"\n")
}

/// The shortest representation that reads back to the same bits (`ryu`: plain for ordinary
/// magnitudes, exponent notation for tiny and huge ones), several times faster than `{}` through
/// `fmt` — a 50 s run at 1 ms writes 1.6 million numbers. Non-finite values as Rust prints them.
#[inline]
fn write_number(writer: &mut (impl Write + ?Sized), value: f64) -> std::io::Result<()> {
    if value.is_finite() {
        writer.write_all(ryu::Buffer::new().format_finite(value).as_bytes())
    } else {
        write!(writer, "{value}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_round_trip_exactly() {
        let values = [
            0.1,
            1.0 / 3.0,
            -2.5e-7,
            6.02214076e23,
            f64::MIN_POSITIVE,
            -0.0,
            123456.789,
            f64::NAN,
            f64::INFINITY,
        ];
        let mut results = Results::with_capacity(vec!["a,b".to_string()], values.len());
        for (i, v) in values.iter().enumerate() {
            results.push_row(i as f64, &[*v]);
        }
        let mut out = Vec::new();
        results.write_csv_to(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("time,\"a,b\""));
        for (line, v) in lines.zip(values) {
            let field = line.split(',').nth(1).unwrap();
            let back: f64 = field.parse().unwrap();
            assert!(
                back.to_bits() == v.to_bits() || (back.is_nan() && v.is_nan()),
                "{v:e} written as {field}"
            );
            assert!(field.len() < 30, "{field}");
        }
    }

    #[test]
    fn columns_by_name_and_alias() {
        let mut results = Results::with_capacity(vec!["plant.psi".to_string()], 2);
        results.push_row(0.0, &[0.5]);
        results.add_alias("psi", "plant.psi");
        assert_eq!(results.column("psi"), Some(&[0.5][..]));
        assert_eq!(results.column("plant.psi"), Some(&[0.5][..]));
        assert_eq!(results.time(), &[0.0]);
        assert!(results.column("phi").is_none());
        results.rename_columns(|n| n.trim_start_matches("plant.").to_string());
        assert_eq!(results.names(), &["time".to_string(), "psi".to_string()]);
    }
}
