//! The master's step loop allocates nothing, also while it streams its rows and keeps columns
//! in memory: a run of 100 000 steps makes as many allocations as a run of 1000 (all of them
//! before the loop).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../ssp/tests/system_support/mod.rs"]
mod system_support;

use cosim_master::{CoSimulationUnit, Master, MasterSettings, Retain, Signals, UnitError};
use fmu_conformance::allocations::{CountingAllocator, allocations_during};
use ssp_system::ResolvedSystem;
use system_support::{VarExt, model, var};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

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

fn allocations_of_a_run(steps: usize, retain: Retain) -> usize {
    let md = model(
        "Clock",
        vec![
            var("y", 1).output().real(0.0),
            var("z", 2).output().real(0.0),
        ],
        &[],
    );
    let system = ResolvedSystem::single_component("clock", &md).unwrap();
    let mut settings = MasterSettings::new(0.0, steps as f64 * 1e-3, 1e-3);
    settings.retain = retain;
    let mut master =
        Master::new(&system, vec![Clock { t: 0.0 }], Signals::new(), settings).unwrap();
    // Buffered like the command line's output file, into a sink.
    let mut stream = std::io::BufWriter::with_capacity(1 << 16, std::io::sink());
    let count = allocations_during(|| {
        let results = master.run_streaming(Some(&mut stream), |_| {}).unwrap();
        drop(results);
    });
    assert_eq!(master.rows_recorded(), steps + 1);
    count
}

#[test]
fn the_step_loop_allocates_nothing_while_streaming_and_keeping() {
    for retain in [
        Retain::All,
        Retain::Columns(vec!["clock.z".to_string()]),
        Retain::Nothing,
    ] {
        let short = allocations_of_a_run(1_000, retain.clone());
        let long = allocations_of_a_run(100_000, retain.clone());
        assert!(short > 0, "the counting allocator is not installed");
        assert_eq!(
            short, long,
            "{retain:?}: allocations grow with the run length"
        );
    }
}
