//! The orchestrator's closed loop in-process, for the benchmark next to the monolithic loop
//! (`examples/monolithic.rs`): the bundled system (CE150.fmu + FISC.fmu, paper preset) on the
//! `step` scenario under `Master::run` with no output sink, recording the same columns as the
//! monolithic loop and keeping them in memory (`--record all`: the 33 columns of the default
//! recording; `--record angles`: time, psi, phi, u1, u2).
//!
//! ```text
//! cargo run --release -p ce150-study --example in_process -- [--runs 1] [--record all|angles]
//!     [--system-dir target/fmu] [--step-size 0.001]
//! ```
//!
//! prints `in_process_seconds S`: the smallest wall time of `Master::run` over `--runs` runs
//! (initialization, every step with its recording, termination; the FMUs are opened and
//! instantiated and the master planned before the clock starts, as the monolithic loop's
//! clock starts after its set-up). As with the monolithic loop, a run after the first in one
//! process reuses freed memory, so `tests/bench/bench.py` starts one process per run.

use std::hint::black_box;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use ce150_study::run::{self, StudyRequest};
use ce150_study::scenarios;
use clap::Parser;
use cosim_master::{Master, Recording, Retain};

/// Which columns the run records and keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Record {
    /// The default recording (33 columns with `time`), as `--record all` of the monolithic loop.
    All,
    /// `time`, `plant.psi`, `plant.phi`, `controller.u1`, `controller.u2`.
    Angles,
}

#[derive(Parser, Debug)]
#[command(
    about = "The orchestrator's closed loop under Master::run with no output sink: the \
                   in-process benchmark. Prints `in_process_seconds S`."
)]
struct Args {
    /// Runs; the smallest wall time is reported.
    #[arg(long, default_value_t = 1)]
    runs: usize,
    /// Which columns to record and keep.
    #[arg(long, value_enum, default_value_t = Record::All)]
    record: Record,
    /// Where the packaged system and FMUs are (`ce150-fisc.ssp`).
    #[arg(long, default_value = "target/fmu")]
    system_dir: PathBuf,
    /// Communication step h [s].
    #[arg(long, default_value_t = 1e-3)]
    step_size: f64,
}

fn run(args: &Args) -> Result<(), String> {
    let scenario = scenarios::scenario("step").ok_or("no step scenario")?;
    let request = StudyRequest {
        search_dirs: vec![args.system_dir.clone()],
        ..StudyRequest::new(scenario)
    };
    let (open, _, _, _) = run::prepare(&request).map_err(|e| e.0)?;
    let mut best = Duration::MAX;
    let mut rows = 0;
    let mut columns = 0;
    for _ in 0..args.runs.max(1) {
        let signals = run::scenario_signals(&open, scenario, None).map_err(|e| e.0)?;
        let mut settings = open
            .settings(None, Some(args.step_size), Some(scenario.stop_time))
            .map_err(|e| e.0)?;
        settings.recording = match args.record {
            Record::All => Recording::Default,
            Record::Angles => Recording::Variables(
                ["plant.psi", "plant.phi", "controller.u1", "controller.u2"]
                    .map(str::to_string)
                    .to_vec(),
            ),
        };
        settings.retain = Retain::All;
        let units = open.instantiate(false).map_err(|e| e.0)?;
        let mut master =
            Master::new(&open.system, units, signals, settings).map_err(|e| e.to_string())?;
        let started = Instant::now();
        let results = master.run().map_err(|e| e.to_string())?;
        best = best.min(started.elapsed());
        rows = results.len();
        columns = results.names().len();
        black_box(results);
    }
    println!(
        "ran {} s in {:.1} ms ({} rows, {columns} columns, best of {} runs)",
        scenario.stop_time,
        best.as_secs_f64() * 1e3,
        rows,
        args.runs.max(1)
    );
    println!("in_process_seconds {:.6}", best.as_secs_f64());
    Ok(())
}

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("in_process: {message}");
            ExitCode::FAILURE
        }
    }
}
