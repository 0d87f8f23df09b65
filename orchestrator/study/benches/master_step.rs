#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! Criterion benchmarks of issue 16: what one communication step costs.
//!
//! - `master_step/orchestrator`: `Master::run` over the packaged FMUs (CE150.fmu + FISC.fmu, the
//!   `step` scenario, paper preset, h = 1 ms), no output sink, keeping time, psi, phi, u1, u2 in
//!   memory: initialization, 2000 steps, termination (the instances are made and the master is
//!   planned outside the timed part);
//! - `master_step/monolithic`: the monolithic loop of `examples/monolithic.rs` (the model code
//!   called directly, no FMI) on the same 2000 steps, recording the same five columns;
//! - `sweep/per_run`: a sweep's per-run path on one thread (`Sweep::run_rows`: bind the run's
//!   values, plan the master, run it with the online metrics and nothing kept, reset the
//!   instances), 8 runs of 2 s of a Monte Carlo over the plant's coefficients per iteration
//!   (the instances are made once per iteration and reused by its 8 runs, as a sweep's worker
//!   reuses them).
//!
//! Each reports a throughput in steps ("elements"): 1 / throughput is the time per step. They
//! need the packaged FMUs (`cargo xtask fmus`); without them they print why and measure
//! nothing. `cargo xtask bench` runs them after the whole-process benchmarks.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use ce150_study::run::{self, StudyRequest};
use ce150_study::scenarios;
use ce150_study::sweep::{Sweep, SweepOptions, SweepSpec};
use cosim_master::{Master, Recording, Retain};
use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};

#[path = "../examples/monolithic.rs"]
#[allow(dead_code)]
mod monolithic;

/// Simulated time per iteration, and its steps at h = 1 ms.
const STOP_TIME: f64 = 2.0;
const STEPS: u64 = 2000;
const SWEEP_RUNS: usize = 8;

/// `target/fmu` of the workspace (cargo runs a bench in its package's folder).
fn fmu_dir() -> Option<PathBuf> {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from)?;
    let dir = manifest.join("../../target/fmu");
    if dir.join("ce150-fisc.ssp").exists() {
        Some(dir)
    } else {
        eprintln!(
            "skipped: {} has no ce150-fisc.ssp (run `cargo xtask fmus`)",
            dir.display()
        );
        None
    }
}

fn master_step(c: &mut Criterion) {
    let Some(dir) = fmu_dir() else {
        return;
    };
    let scenario = scenarios::scenario("step").expect("the step scenario");
    let request = StudyRequest {
        search_dirs: vec![dir],
        ..StudyRequest::new(scenario)
    };
    let (open, _, _, _) = run::prepare(&request).expect("the bundled system");
    let mut group = c.benchmark_group("master_step");
    group.throughput(Throughput::Elements(STEPS));
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(5));
    group.bench_function("orchestrator, FMUs, 5 columns kept", |b| {
        b.iter_batched(
            || {
                let signals = run::scenario_signals(&open, scenario, None).expect("signals");
                let mut settings = open
                    .settings(Some(STOP_TIME), Some(1e-3), None)
                    .expect("settings");
                settings.recording = Recording::Variables(
                    ["plant.psi", "plant.phi", "controller.u1", "controller.u2"]
                        .map(str::to_string)
                        .to_vec(),
                );
                settings.retain = Retain::All;
                let units = open.instantiate(false).expect("instances");
                Master::new(&open.system, units, signals, settings).expect("master")
            },
            |mut master| black_box(master.run().expect("run")),
            BatchSize::PerIteration,
        );
    });
    let signals = monolithic::ScenarioSignals::of(scenario);
    let config = monolithic::controller_config("paper").expect("paper preset");
    let plant = fmu_plant::Ce150Parameters::default();
    group.bench_function("monolithic, 5 columns kept", |b| {
        b.iter(|| {
            black_box(
                monolithic::simulate(
                    &signals,
                    &config,
                    &plant,
                    STOP_TIME,
                    1e-3,
                    monolithic::Record::Angles,
                )
                .expect("monolithic run"),
            )
        });
    });
    group.finish();
}

fn sweep_per_run(c: &mut Criterion) {
    let Some(dir) = fmu_dir() else {
        return;
    };
    let mut spec = format!(
        "scenario = \"step\"\ncontroller = \"fisc\"\nstop_time = {STOP_TIME:?}\n\
         [monte_carlo]\nsamples = {SWEEP_RUNS}\nseed = 2026\n"
    );
    for name in [
        "a1", "b1", "a2", "b2", "tau_g", "I_psi", "I_phi", "b_psi", "b_phi",
    ] {
        spec.push_str(&format!(
            "[monte_carlo.vary.\"plant.{name}\"]\ndistribution = \"uniform\"\nlow = -0.2\n\
             high = 0.2\nrelative = true\n"
        ));
    }
    let spec = SweepSpec::parse(&spec, &dir.join("bench.toml")).expect("the spec");
    let options = SweepOptions {
        jobs: Some(1),
        search_dirs: vec![dir],
        ..SweepOptions::default()
    };
    let sweep = Sweep::prepare(spec, &options).expect("the sweep");
    let mut group = c.benchmark_group("sweep");
    group.throughput(Throughput::Elements(STEPS * SWEEP_RUNS as u64));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("per_run, 1 job", |b| {
        b.iter(|| {
            let mut ok = 0;
            sweep
                .run_rows(
                    &options,
                    &mut |row| {
                        ok += usize::from(row.status == ce150_study::sweep::RunStatus::Ok);
                        Ok(())
                    },
                    &mut |_, _| {},
                )
                .expect("the runs");
            black_box(ok)
        });
    });
    group.finish();
}

criterion_group!(benches, master_step, sweep_per_run);
criterion_main!(benches);
