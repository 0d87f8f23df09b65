//! Recording the communication points into the results, and reporting progress: what every
//! master algorithm calls once per communication point.

use super::buffers::{Buffers, Slot};
use super::results::Results;
use super::settings::RecordEvery;

/// Records communication points into the preallocated results, and reports progress.
pub(crate) struct Recorder<'a> {
    pub results: &'a mut Results,
    pub columns: &'a [(String, Slot)],
    pub every: RecordEvery,
    pub progress: &'a mut dyn FnMut(Progress),
    pub progress_every: usize,
    pub steps: usize,
}

impl Recorder<'_> {
    #[inline]
    pub fn record(&mut self, k: usize, t: f64, buffers: &Buffers) {
        if self.every.records(k) {
            self.results.push_time(t);
            for (j, (_, slot)) in self.columns.iter().enumerate() {
                self.results.push(j + 1, buffers.read(*slot));
            }
        }
        if k.is_multiple_of(self.progress_every) || k == self.steps {
            (self.progress)(Progress {
                time: t,
                step: k,
                steps: self.steps,
            });
        }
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
