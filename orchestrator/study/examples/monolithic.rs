//! The CE150 + FISC closed loop as one monolithic Rust loop: the benchmark baseline of issue 4.
//!
//! It calls the model code directly ([`fmu_plant::integrate`], [`DecentralizedController`]):
//! no export layer, no importer, no dynamic loading, no value references. Each communication
//! point t_k = k h does what the orchestrator's Gauss-Seidel master does over the two FMUs
//! (docs/model.md section 6):
//!
//! 1. the scenario's references (and disturbances) are evaluated at t_k;
//! 2. the controller's outputs u_k follow from x_k, the references and its state c_k;
//! 3. the values of t_k are recorded into preallocated columns: by default the 32 columns the
//!    orchestrator records for this system (`--record all`: plant states, angles, disturbances,
//!    references, every controller output), or only psi, phi, u1, u2 (`--record angles`);
//! 4. the controller advances c by one forward-Euler step with x_k and u_k held, and the plant
//!    integrates (4.1) over [t_k, t_k + h] by RK4 with `ceil(h / max_step)` sub-steps and u_k
//!    held.
//!
//! The same operations in the same order, so the trajectory is bit-identical to the
//! orchestrator's (`tests/monolithic_matches.rs` checks every column). Recording the same columns
//! matters for a fair comparison: writing 33 columns of 50001 rows touches 13 MB of fresh memory,
//! several milliseconds of a run that takes tens of milliseconds.
//!
//! ```text
//! cargo run --release -p ce150-study --example monolithic -- [--runs 5] [--record all|angles]
//!     [--scenario step] [--preset paper] [--step-size 0.001] [--output-file X.csv]
//! ```
//!
//! prints `monolithic_seconds S`: the smallest wall time of `--runs` runs of the loop (building
//! the controller, allocating the columns and stepping 0..50 s), for `tests/bench/bench.py`.
//! Runs after the first in one process are warm: the allocator hands the freed result columns
//! back, so they skip the page faults of first touching that memory (about 10 ms for the 33
//! columns here). The benchmark therefore starts one process per run (`--runs 1`), as each
//! orchestrator run is one process.
//!
//! The test `monolithic_matches.rs` includes this file as a module (`#[path]`), so that both run
//! the same loop: the items it uses are `pub`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use ce150_study::scenarios::{self, Scenario, SignalFn};
use clap::Parser;
use fmu_controller::presets::{PresetValue, preset, preset_names};
use fmu_controller::sliding::Reference;
use fmu_controller::{ControllerConfig, ControllerInputs, DecentralizedController};
use fmu_plant::{Ce150Inputs, Ce150Parameters, STATE_DIM, State, integrate};

/// Relative tolerance for "the stop time is a whole number of steps" (the orchestrator's
/// `STEP_COUNT_TOLERANCE`).
const STEP_COUNT_TOLERANCE: f64 = 1e-9;

/// Every column the loop can record, in the order of the orchestrator's results CSV for the
/// bundled system (`time`, then per component in model-variable order its outputs and the inputs
/// fed by system inputs).
pub const ALL_COLUMNS: [&str; 33] = [
    "time",
    "plant.x[1]",
    "plant.x[2]",
    "plant.x[3]",
    "plant.x[4]",
    "plant.x[5]",
    "plant.x[6]",
    "plant.x[7]",
    "plant.x[8]",
    "plant.x[9]",
    "plant.psi",
    "plant.phi",
    "plant.d_psi",
    "plant.d_phi",
    "controller.psi_ref",
    "controller.dpsi_ref",
    "controller.ddpsi_ref",
    "controller.phi_ref",
    "controller.dphi_ref",
    "controller.ddphi_ref",
    "controller.u1",
    "controller.u2",
    "controller.sigma_h",
    "controller.sigma_v",
    "controller.ufs_h",
    "controller.ufs_v",
    "controller.a_h21",
    "controller.a_h22",
    "controller.a_h23",
    "controller.a_v22",
    "controller.a_v23",
    "controller.a_v25",
    "controller.a_v55",
];

/// The columns of [`Record::Angles`]: indices into [`ALL_COLUMNS`] (time, psi, phi, u1, u2).
const ANGLE_COLUMNS: [usize; 5] = [0, 10, 11, 20, 21];

/// Which columns the loop records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Record {
    /// All of [`ALL_COLUMNS`]: the same columns as the orchestrator's default recording.
    #[default]
    All,
    /// `time`, `plant.psi`, `plant.phi`, `controller.u1`, `controller.u2`.
    Angles,
}

impl Record {
    /// The recorded columns, as indices into [`ALL_COLUMNS`].
    fn indices(self) -> Vec<usize> {
        match self {
            Self::All => (0..ALL_COLUMNS.len()).collect(),
            Self::Angles => ANGLE_COLUMNS.to_vec(),
        }
    }
}

/// A scenario's signals, looked up once: the six references of the controller and the two
/// disturbances of the plant (constant 0 where the scenario does not drive them, as the
/// orchestrator holds an undriven system input at its start value 0).
#[derive(Clone, Copy, Debug)]
pub struct ScenarioSignals {
    pub psi_ref: SignalFn,
    pub dpsi_ref: SignalFn,
    pub ddpsi_ref: SignalFn,
    pub phi_ref: SignalFn,
    pub dphi_ref: SignalFn,
    pub ddphi_ref: SignalFn,
    pub d_psi: SignalFn,
    pub d_phi: SignalFn,
}

impl ScenarioSignals {
    /// The signals of `scenario`, by the bundled system's input connector names.
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            psi_ref: scenario.signal("psi_ref"),
            dpsi_ref: scenario.signal("dpsi_ref"),
            ddpsi_ref: scenario.signal("ddpsi_ref"),
            phi_ref: scenario.signal("phi_ref"),
            dphi_ref: scenario.signal("dphi_ref"),
            ddphi_ref: scenario.signal("ddphi_ref"),
            d_psi: scenario.signal("d_psi"),
            d_phi: scenario.signal("d_phi"),
        }
    }
}

/// The recorded trajectory: one row per communication point t_0..t_n, columns named as in the
/// orchestrator's results (see [`ALL_COLUMNS`]).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Trajectory {
    /// Indices into [`ALL_COLUMNS`] of the recorded columns, in order.
    indices: Vec<usize>,
    columns: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Empty columns with room for `rows` rows (so that the loop never reallocates).
    pub fn with_capacity(record: Record, rows: usize) -> Self {
        let indices = record.indices();
        let columns = indices.iter().map(|_| Vec::with_capacity(rows)).collect();
        Self { indices, columns }
    }

    /// Appends one row: the values of every column of [`ALL_COLUMNS`]; the recorded ones are
    /// kept.
    #[inline]
    fn push(&mut self, row: &[f64; ALL_COLUMNS.len()]) {
        for (column, &i) in self.columns.iter_mut().zip(&self.indices) {
            column.push(row[i]);
        }
    }

    /// The names of the recorded columns, `time` first.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.indices.iter().map(|&i| ALL_COLUMNS[i])
    }

    /// A recorded column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names()
            .position(|n| n == name)
            .map(|j| self.columns[j].as_slice())
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the columns as CSV: a header of names, then one row per time; numbers in the
    /// shortest form that reads back to the same f64 (as the orchestrator writes them, though
    /// not always character for character: this writes `0.0` where it writes `0`).
    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
        let error = |e: std::io::Error| format!("writing {}: {e}", path.display());
        let file = std::fs::File::create(path).map_err(error)?;
        let mut out = std::io::BufWriter::new(file);
        writeln!(out, "{}", self.names().collect::<Vec<_>>().join(",")).map_err(error)?;
        for k in 0..self.len() {
            for (j, column) in self.columns.iter().enumerate() {
                let separator = if j == 0 { "" } else { "," };
                write!(out, "{separator}{:?}", column[k]).map_err(error)?;
            }
            writeln!(out).map_err(error)?;
        }
        out.flush().map_err(error)
    }
}

/// The controller configuration of preset `name` (`paper` or `robust`): the defaults (which
/// are the paper's values) with the preset's start values applied to the fields the FMU
/// variables of the same names set, then validated.
pub fn controller_config(name: &str) -> Result<ControllerConfig, String> {
    let values = preset(name).ok_or_else(|| {
        format!(
            "no preset \"{name}\" (choose one of {})",
            preset_names().collect::<Vec<_>>().join(", ")
        )
    })?;
    let mut config = ControllerConfig::default();
    for &(variable, value) in values {
        let PresetValue::Real(value) = value else {
            return Err(format!(
                "preset {name}: {variable} is not a Real; the monolithic loop sets Reals only"
            ));
        };
        let field = match variable {
            "W_h" => &mut config.hs.law.switching.w,
            "Phi_h" => &mut config.hs.law.switching.phi,
            "u1_min" => &mut config.hs.law.u_min,
            "u1_max" => &mut config.hs.law.u_max,
            "W_v" => &mut config.vs.law.switching.w,
            "Phi_v" => &mut config.vs.law.switching.phi,
            "u2_min" => &mut config.vs.law.u_min,
            "u2_max" => &mut config.vs.law.u_max,
            other => {
                return Err(format!(
                    "preset {name} sets {other}, which the monolithic loop does not map"
                ));
            }
        };
        *field = value;
    }
    config.validate()?;
    Ok(config)
}

/// The number of steps n of a run from 0 to `stop_time` with step `step_size`; the stop time
/// must be a whole number of steps (within a relative 1e-9).
pub fn step_count(stop_time: f64, step_size: f64) -> Result<usize, String> {
    if !(step_size.is_finite() && step_size > 0.0 && stop_time.is_finite() && stop_time >= 0.0) {
        return Err(format!(
            "need a positive step size and a non-negative stop time, got h = {step_size} s, \
             stop = {stop_time} s"
        ));
    }
    let ratio = stop_time / step_size;
    let nearest = ratio.round();
    if (ratio - nearest).abs() > STEP_COUNT_TOLERANCE * nearest.max(1.0) || nearest > 1e12 {
        return Err(format!(
            "the stop time {stop_time} s is not a whole number of steps of {step_size} s"
        ));
    }
    // Integral, non-negative and at most 1e12: the conversion is exact.
    Ok(nearest as usize)
}

/// Runs the closed loop from rest at t = 0 to `stop_time` with communication step `step_size`
/// (see the module docs for the scheme) and returns the recorded trajectory.
///
/// t_k = k h by multiplication, t_n = `stop_time` exactly (as the orchestrator's time grid).
/// Fails if the plant's integrator refuses the step or the plant state becomes non-finite.
pub fn simulate(
    signals: &ScenarioSignals,
    config: &ControllerConfig,
    plant: &Ce150Parameters,
    stop_time: f64,
    step_size: f64,
    record: Record,
) -> Result<Trajectory, String> {
    let steps = step_count(stop_time, step_size)?;
    let mut trajectory = Trajectory::with_capacity(record, steps + 1);
    let mut x: State = [0.0; STATE_DIM];
    let mut controller = DecentralizedController::new(*config);
    controller.reset(&x);
    for k in 0..=steps {
        let t = if k == steps {
            stop_time
        } else {
            k as f64 * step_size
        };
        let inputs = ControllerInputs {
            x,
            psi: Reference {
                value: (signals.psi_ref)(t),
                rate: (signals.dpsi_ref)(t),
                acceleration: (signals.ddpsi_ref)(t),
            },
            phi: Reference {
                value: (signals.phi_ref)(t),
                rate: (signals.dphi_ref)(t),
                acceleration: (signals.ddphi_ref)(t),
            },
        };
        let (d_psi, d_phi) = ((signals.d_psi)(t), (signals.d_phi)(t));
        // The identifier's estimates at t_k, before the step advances them.
        let (a_h, a_v) = (
            &controller.state.hs.estimate.system_matrix,
            &controller.state.vs.estimate.system_matrix,
        );
        let estimates = [
            a_h[(1, 0)],
            a_h[(1, 1)],
            a_h[(1, 2)],
            a_v[(1, 1)],
            a_v[(1, 2)],
            a_v[(1, 4)],
            a_v[(4, 4)],
        ];
        // u_k from x_k and c_k; at t_n nothing is stepped any more.
        let outputs = if k == steps {
            controller.outputs(&inputs)
        } else {
            controller.step(&inputs, step_size)
        };
        let (hs, vs) = (&outputs.hs, &outputs.vs);
        let (psi, phi) = (&inputs.psi, &inputs.phi);
        trajectory.push(&[
            t,
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            x[5],
            x[6],
            x[7],
            x[8],
            x[0],
            x[4],
            d_psi,
            d_phi,
            psi.value,
            psi.rate,
            psi.acceleration,
            phi.value,
            phi.rate,
            phi.acceleration,
            hs.limited,
            vs.limited,
            hs.sigma,
            vs.sigma,
            hs.switching,
            vs.switching,
            estimates[0],
            estimates[1],
            estimates[2],
            estimates[3],
            estimates[4],
            estimates[5],
            estimates[6],
        ]);
        if k == steps {
            break;
        }
        let plant_inputs = Ce150Inputs {
            u1: hs.limited,
            u2: vs.limited,
            d_psi,
            d_phi,
        };
        integrate(plant, &mut x, &plant_inputs, step_size)
            .map_err(|e| format!("plant step at t = {t} s: {e}"))?;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "the plant state became non-finite in the step from t = {t} s: {x:?}"
            ));
        }
    }
    Ok(trajectory)
}

/// Runs [`simulate`] `runs` times; returns the last trajectory and the smallest wall time.
pub fn best_of(
    runs: usize,
    signals: &ScenarioSignals,
    config: &ControllerConfig,
    plant: &Ce150Parameters,
    stop_time: f64,
    step_size: f64,
    record: Record,
) -> Result<(Trajectory, Duration), String> {
    let mut best = Duration::MAX;
    let mut last = Trajectory::default();
    for _ in 0..runs.max(1) {
        let started = Instant::now();
        let trajectory = simulate(signals, config, plant, stop_time, step_size, record)?;
        best = best.min(started.elapsed());
        last = std::hint::black_box(trajectory);
    }
    Ok((last, best))
}

/// The command line.
#[derive(Parser, Debug)]
#[command(
    about = "The CE150 + FISC closed loop as a monolithic Rust loop (no FMI): the benchmark \
             baseline. Prints `monolithic_seconds S`, the best wall time of --runs runs."
)]
struct Args {
    /// Runs of the loop; the smallest wall time is reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// A built-in scenario (as `orchestrator scenario NAME`).
    #[arg(long, default_value = "step")]
    scenario: String,
    /// Controller preset: paper or robust.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Communication step h [s].
    #[arg(long, default_value_t = 1e-3)]
    step_size: f64,
    /// Which columns to record: `all` (the orchestrator's columns) or `angles` (psi, phi, u1,
    /// u2).
    #[arg(long, value_enum, default_value_t = Record::All)]
    record: Record,
    /// Write the recorded columns of the last run as CSV.
    #[arg(long)]
    output_file: Option<PathBuf>,
}

fn run(args: &Args) -> Result<(), String> {
    let scenario = scenarios::scenario(&args.scenario).ok_or_else(|| {
        format!(
            "no scenario \"{}\" (choose one of {})",
            args.scenario,
            scenarios::names().join(", ")
        )
    })?;
    let config = controller_config(&args.preset)?;
    let plant = Ce150Parameters::default();
    plant.validate()?;
    let signals = ScenarioSignals::of(scenario);
    let (trajectory, best) = best_of(
        args.runs,
        &signals,
        &config,
        &plant,
        scenario.stop_time,
        args.step_size,
        args.record,
    )?;
    if let Some(path) = &args.output_file {
        trajectory.write_csv(path)?;
    }
    println!(
        "simulated {} s in {:.1} ms ({} communication steps of {} s, {} columns, best of {} \
         runs)",
        scenario.stop_time,
        best.as_secs_f64() * 1e3,
        trajectory.len().saturating_sub(1),
        args.step_size,
        trajectory.names().count(),
        args.runs.max(1)
    );
    println!("monolithic_seconds {:.6}", best.as_secs_f64());
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("monolithic: {message}");
            ExitCode::FAILURE
        }
    }
}
