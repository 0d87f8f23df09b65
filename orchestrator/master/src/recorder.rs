//! Recording the communication points, and reporting progress: what every master algorithm
//! calls once per communication point.
//!
//! A recorded row goes to two places, each optional: the output stream (CSV, every recorded
//! column, written as it is recorded) and the in-memory [`Results`] (only the columns the caller
//! keeps, preallocated before the run). Neither allocates during the run.

use std::io::Write;

use super::buffers::{Buffers, Slot};
use super::error::MasterError;
use super::results::{Results, write_row};
use super::settings::RecordEvery;

/// Records communication points, and reports progress.
pub(crate) struct Recorder<'a> {
    /// Every recorded column: the output stream's first, then those kept for memory only.
    pub columns: &'a [(String, Slot)],
    /// The values of one row (one per column), reused.
    pub row: Vec<f64>,
    /// The output stream and how many of `columns` (from the first) it gets.
    pub stream: Option<(&'a mut dyn Write, usize)>,
    /// The kept results and, per kept column after `time`, its index in `columns`.
    pub results: &'a mut Results,
    pub kept: &'a [usize],
    /// False when nothing is kept in memory (not even the time).
    pub keep_rows: bool,
    pub every: RecordEvery,
    pub progress: &'a mut dyn FnMut(Progress),
    pub progress_every: usize,
    pub steps: usize,
    /// Rows recorded so far.
    pub rows: usize,
}

impl<'a> Recorder<'a> {
    /// A recorder for rows that are not on a fixed grid of communication points (the Model
    /// Exchange master's output points and the two rows of every event): every
    /// [`record`](Self::record) call records a row, and `k` is the output point reached (of
    /// `steps`), for progress. The same columns, stream and kept results as the co-simulation
    /// master's.
    #[allow(clippy::too_many_arguments)]
    pub fn every_call(
        columns: &'a [(String, Slot)],
        stream: Option<(&'a mut dyn Write, usize)>,
        results: &'a mut Results,
        kept: &'a [usize],
        keep_rows: bool,
        progress: &'a mut dyn FnMut(Progress),
        steps: usize,
    ) -> Self {
        Recorder {
            columns,
            row: vec![0.0; columns.len()],
            stream,
            results,
            kept,
            keep_rows,
            every: RecordEvery { every: 1, steps },
            progress,
            progress_every: (steps / 100).max(1),
            steps,
            rows: 0,
        }
    }
}

impl Recorder<'_> {
    #[inline]
    pub fn record(&mut self, k: usize, t: f64, buffers: &Buffers) -> Result<(), MasterError> {
        if self.every.records(k) {
            for (value, (_, slot)) in self.row.iter_mut().zip(self.columns) {
                *value = buffers.read(*slot);
            }
            if let Some((writer, count)) = &mut self.stream {
                write_row(*writer, t, &self.row[..*count]).map_err(MasterError::Output)?;
            }
            if self.keep_rows {
                self.results.push_selected(t, &self.row, self.kept);
            }
            self.rows += 1;
        }
        if k.is_multiple_of(self.progress_every) || k == self.steps {
            (self.progress)(Progress {
                time: t,
                step: k,
                steps: self.steps,
            });
        }
        Ok(())
    }
}

/// Where a run is (reported about a hundred times per run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub time: f64,
    /// Communication points done: 0..=steps.
    pub step: usize,
    pub steps: usize,
}

impl Progress {
    /// 0..=1.
    pub fn fraction(&self) -> f64 {
        if self.steps == 0 {
            1.0
        } else {
            self.step as f64 / self.steps as f64
        }
    }
}
