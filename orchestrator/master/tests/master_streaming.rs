//! Issue 11 item 3: results streamed as they are recorded; memory bounded for any run length.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../ssp/tests/system_support/mod.rs"]
mod system_support;

use std::io::Write;

use cosim_master::{
    CoSimulationUnit, MAX_RETAINED_VALUES, Master, MasterError, MasterSettings, Results, Retain,
    Signals, UnitError,
};
use ssp_system::ResolvedSystem;
use system_support::{VarExt, model, var};

/// y = t, z = 2 t: no log, nothing allocated per step.
struct Clock {
    t: f64,
}

impl CoSimulationUnit for Clock {
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        start: f64,
        _: Option<f64>,
    ) -> Result<(), UnitError> {
        self.t = start;
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
    fn set_real(&mut self, _: &[u32], _: &[f64]) -> Result<(), UnitError> {
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), UnitError> {
        for (vr, v) in vrs.iter().zip(values) {
            *v = self.t * f64::from(*vr);
        }
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        self.t = t + h;
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), UnitError> {
        Ok(())
    }
}

fn clock_system() -> ResolvedSystem {
    let md = model(
        "Clock",
        vec![
            var("y", 1).output().real(0.0),
            var("z", 2).output().real(0.0),
        ],
        &[],
    );
    ResolvedSystem::single_component("clock", &md).unwrap()
}

fn master(steps: usize, retain: Retain) -> Result<Master<Clock>, MasterError> {
    let mut settings = MasterSettings::new(0.0, steps as f64 * 1e-3, 1e-3);
    settings.retain = retain;
    Master::new(
        &clock_system(),
        vec![Clock { t: 0.0 }],
        Signals::new(),
        settings,
    )
}

/// Counts bytes and lines, keeps the last line.
#[derive(Default)]
struct Tail {
    bytes: usize,
    lines: usize,
    last: Vec<u8>,
    current: Vec<u8>,
}

impl Write for Tail {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.bytes += data.len();
        for &b in data {
            if b == b'\n' {
                self.lines += 1;
                self.last = std::mem::take(&mut self.current);
            } else {
                self.current.push(b);
            }
        }
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// 2e6 steps streamed: every row reaches the stream, the memory keeps one column and nothing
/// more than asked.
#[test]
fn two_million_steps_stream_every_row_and_keep_only_the_kept_column() {
    let steps = 2_000_000;
    let mut master = master(steps, Retain::Columns(vec!["clock.z".to_string()])).unwrap();
    let mut tail = Tail::default();
    let results = master.run_streaming(Some(&mut tail), |_| {}).unwrap();
    assert_eq!(tail.lines, steps + 2);
    assert_eq!(
        String::from_utf8(tail.last.clone()).unwrap(),
        "2000.0,2000.0,4000.0"
    );
    assert_eq!(results.names(), ["time", "clock.z"]);
    assert_eq!(results.len(), steps + 1);
    assert_eq!(results.column("clock.z").unwrap()[steps], 4000.0);
    assert!(results.column("clock.y").is_none());
    assert_eq!(master.rows_recorded(), steps + 1);

    // Nothing kept: no rows in memory at all, the stream is the same.
    let mut master = master_fresh(steps, Retain::Nothing);
    let mut again = Tail::default();
    let results = master.run_streaming(Some(&mut again), |_| {}).unwrap();
    assert!(results.is_empty());
    assert_eq!(again.bytes, tail.bytes);
}

fn master_fresh(steps: usize, retain: Retain) -> Master<Clock> {
    master(steps, retain).unwrap()
}

/// The stream has exactly the bytes of the in-memory table's CSV.
#[test]
fn the_stream_is_byte_identical_to_the_written_table() {
    let mut master = master_fresh(1234, Retain::All);
    let mut streamed = Vec::new();
    let results: Results = master.run_streaming(Some(&mut streamed), |_| {}).unwrap();
    let mut written = Vec::new();
    results.write_csv_to(&mut written).unwrap();
    assert_eq!(streamed, written);
}

/// A run that would keep more than the bound in memory is refused before it starts, saying what
/// to do; streamed without keeping, the same run is accepted.
#[test]
fn keeping_more_than_the_bound_is_refused_before_the_run() {
    let steps = 1_000_000_000;
    let error = master(steps, Retain::All).err().unwrap();
    assert!(matches!(error, MasterError::TooManyValues { rows, columns: 3 } if rows == steps + 1));
    let message = error.to_string();
    assert!(
        message.contains("--output-file") && message.contains(&MAX_RETAINED_VALUES.to_string()),
        "{message}"
    );
    assert!(master(steps, Retain::Nothing).is_ok());
    // Just within the bound: accepted.
    let rows = MAX_RETAINED_VALUES / 3;
    assert!(master(rows - 1, Retain::All).is_ok());
}

/// Keeps every row it sees.
#[derive(Default)]
struct Rows(Vec<(f64, Vec<f64>)>);

impl cosim_master::RowObserver for Rows {
    fn row(&mut self, time: f64, values: &[f64]) {
        self.0.push((time, values.to_vec()));
    }
}

/// An observer sees every recorded row, the recorded columns first, then the observed ones not
/// recorded; with nothing retained and no stream the run keeps nothing itself.
#[test]
fn an_observer_sees_every_recorded_row_and_the_observed_columns() {
    let steps = 1000;
    let mut settings = MasterSettings::new(0.0, steps as f64 * 1e-3, 1e-3);
    settings.recording = cosim_master::Recording::Variables(vec!["clock.z".to_string()]);
    settings.retain = Retain::Nothing;
    settings.observe = vec!["clock.y".to_string(), "clock.z".to_string()];
    let mut master = Master::new(
        &clock_system(),
        vec![Clock { t: 0.0 }],
        Signals::new(),
        settings.clone(),
    )
    .unwrap();
    assert_eq!(master.column_names().collect::<Vec<_>>(), ["clock.z"]);
    let (y, z) = (
        master.column_index("clock.y").unwrap(),
        master.column_index("clock.z").unwrap(),
    );
    assert_eq!((z, y), (0, 1));
    assert_eq!(master.column_index("clock.w"), None);
    let mut rows = Rows::default();
    let results = master.run_observed(None, Some(&mut rows), |_| {}).unwrap();
    assert!(results.is_empty());
    assert_eq!(rows.0.len(), steps + 1);
    for (k, (t, values)) in rows.0.iter().enumerate() {
        assert_eq!(*t, k as f64 * 1e-3);
        // The clock adds h step by step: its time is the master's to rounding.
        assert!((values[y] - t).abs() < 1e-12, "{t}: {values:?}");
        assert_eq!(values[z], 2.0 * values[y]);
    }
    // Every 10th point: the observer sees the recorded points only.
    settings.output_interval = Some(1e-2);
    let mut master = Master::new(
        &clock_system(),
        vec![Clock { t: 0.0 }],
        Signals::new(),
        settings,
    )
    .unwrap();
    let mut rows = Rows::default();
    master.run_observed(None, Some(&mut rows), |_| {}).unwrap();
    assert_eq!(rows.0.len(), steps / 10 + 1);
    assert_eq!(master.rows_recorded(), steps / 10 + 1);
}
