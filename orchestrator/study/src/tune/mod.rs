//! Robust tuning of a controller's parameters on the study: `orchestrator tune SPEC.toml`.
//!
//! - [`spec`]: the TOML spec (parameters and bounds, scenarios, objective, constraints, the
//!   Monte Carlo sample, the optimizer's budget);
//! - [`score`]: the objective, the constraint violation and the penalized total of one
//!   candidate's runs;
//! - [`preset`]: the best parameters as an SSP parameter-value file (a preset).
//!
//! **How a candidate is evaluated.** On the sweep engine: [`Tuner::prepare`] prepares one
//! [`Sweep`] per scenario (its grid axes are the tuned parameters) and one for the Monte Carlo
//! sample (the sweep spec's distributions and `[pass]`), each opening the system once. A
//! candidate is every scenario run and every Monte Carlo sample at the candidate's values, run
//! in parallel on worker threads (`std::thread::scope`) with instances reused through
//! `fmi2Reset` (a pool of idle sets per sweep). Every run's values come from the spec, the candidate and the sample index
//! alone, so a candidate's score is the same for any number of jobs, and the optimizer, which
//! is deterministic given its costs, takes the same path: the whole search is reproducible.
//!
//! **The optimizer** is argmin's Nelder-Mead (a well-kept crate; derivative-free, as the
//! objective, made of simulations with saturations and a divergence flag, has no useful
//! gradient). It works in normalized coordinates `z = (x - low) / (high - low)`: a candidate
//! outside `[0, 1]` is run at the nearest point inside and pays `penalty` per unit of distance
//! outside, so the search stays within the bounds. The initial simplex is the start point and
//! one step of `initial_step` along each coordinate (inwards at an upper bound). The search
//! ends after `max_evaluations` distinct candidates or when the simplex' costs agree to
//! `tolerance`. A candidate met twice is not run again.

pub mod preset;
pub mod score;
pub mod spec;

use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use fmi_import::AnyInstance as Instance;

use crate::StudyError;
use crate::run::{self, ControllerChoice, StudyRequest, SystemChoice};
use crate::scenarios;
use crate::sweep::spec::{GridAxis, OutputSpec};
use crate::sweep::{Sweep, SweepOptions, SweepSpec, table};
use ssp_system::ParameterValue;

pub use score::{Outcome, ScenarioOutcome, Score};
pub use spec::TuneSpec;

/// The prepared runs of one preset: one sweep per scenario and the Monte Carlo sweep.
struct Bench {
    scenarios: Vec<Sweep>,
    monte_carlo: Option<Sweep>,
    /// Idle instance sets, per sweep (scenarios first, then the Monte Carlo sweep).
    idle: Vec<Mutex<Vec<Vec<Instance>>>>,
}

/// A scenario sweep's spec: the scenario, the tuning spec's system and `preset`, a grid axis
/// per tuned parameter (its one value only probes that it can be set; runs bind the
/// candidate's values).
fn scenario_spec(spec: &TuneSpec, scenario: &str, preset: &str) -> SweepSpec {
    SweepSpec {
        file: spec.file.clone(),
        scenario: scenario.to_string(),
        controller: spec.controller.clone(),
        system: spec.system.clone(),
        preset: Some(preset.to_string()),
        stop_time: spec.stop_time,
        step_size: spec.step_size,
        set: Vec::new(),
        grid: grid(spec),
        monte_carlo: None,
        output: no_output(),
        pass: Vec::new(),
    }
}

fn grid(spec: &TuneSpec) -> Vec<GridAxis> {
    spec.parameters
        .iter()
        .map(|p| GridAxis {
            name: p.name.clone(),
            values: vec![p.start.unwrap_or(p.low)],
        })
        .collect()
}

fn no_output() -> OutputSpec {
    OutputSpec {
        trajectories: Vec::new(),
        trajectory_interval: None,
        heatmap: None,
        histograms: None,
        figures: false,
    }
}

impl Bench {
    fn prepare(spec: &TuneSpec, preset: &str, options: &SweepOptions) -> Result<Self, StudyError> {
        let scenarios = spec
            .scenarios
            .iter()
            .map(|s| Sweep::prepare(scenario_spec(spec, s, preset), options))
            .collect::<Result<Vec<_>, _>>()?;
        let monte_carlo = match &spec.monte_carlo {
            None => None,
            Some(mc) => {
                let mut sweep = mc.sweep.clone();
                sweep.controller = spec.controller.clone();
                sweep.system = spec.system.clone();
                sweep.preset = Some(preset.to_string());
                sweep.grid = grid(spec);
                sweep.output = no_output();
                Some(Sweep::prepare(sweep, options)?)
            }
        };
        let sweeps = scenarios.len() + usize::from(monte_carlo.is_some());
        Ok(Self {
            scenarios,
            monte_carlo,
            idle: (0..sweeps).map(|_| Mutex::new(Vec::new())).collect(),
        })
    }

    fn sweep(&self, i: usize) -> Option<&Sweep> {
        self.scenarios.get(i).or_else(|| {
            self.monte_carlo
                .as_ref()
                .filter(|_| i == self.scenarios.len())
        })
    }

    /// The parameters' values in this bench's system (its preset), or their spec's start.
    fn start_values(&self, spec: &TuneSpec) -> Result<Vec<f64>, StudyError> {
        let first = self
            .scenarios
            .first()
            .ok_or_else(|| StudyError("the tuning spec has no scenario".to_string()))?;
        spec.parameters
            .iter()
            .map(|p| {
                first.start_value(&p.name).ok_or_else(|| {
                    StudyError(format!(
                        "{}: parameters.\"{}\": the system gives it no value to start from; \
                         give a start",
                        spec.file.display(),
                        p.name
                    ))
                })
            })
            .collect()
    }

    /// Runs every scenario and Monte Carlo sample at `values` on `jobs` worker threads (each
    /// takes the next run from a counter; instances come from the sweeps' idle sets).
    fn evaluate(&self, values: &[f64], samples: usize, jobs: usize) -> Outcome {
        let mut work: Vec<(usize, usize)> = (0..self.scenarios.len()).map(|i| (i, 0)).collect();
        if self.monte_carlo.is_some() {
            work.extend((0..samples).map(|s| (self.scenarios.len(), s)));
        }
        let next = AtomicUsize::new(0);
        let done: Mutex<Vec<Option<(usize, crate::sweep::RunRow)>>> =
            Mutex::new(vec![None; work.len()]);
        let run = |k: usize| {
            let (i, sample) = work[k];
            let sweep = self.sweep(i)?;
            let units = self.idle[i].lock().ok().and_then(|mut idle| idle.pop());
            let (row, units) =
                sweep.run_values(sample, sweep.values_at(values, sample), units, true);
            if let (Some(units), Ok(mut idle)) = (units, self.idle[i].lock()) {
                idle.push(units);
            }
            Some((i, row))
        };
        std::thread::scope(|scope| {
            for _ in 0..jobs.clamp(1, work.len().max(1)) {
                scope.spawn(|| {
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= work.len() {
                            break;
                        }
                        let result = run(k);
                        if let Ok(mut done) = done.lock() {
                            done[k] = result;
                        }
                    }
                });
            }
        });
        let rows: Vec<(usize, crate::sweep::RunRow)> = done
            .into_inner()
            .unwrap_or_else(|p| p.into_inner())
            .into_iter()
            .flatten()
            .collect();
        let mut scenarios = Vec::new();
        let mut passed = 0usize;
        let mut drawn = 0usize;
        for (i, row) in &rows {
            match self.scenarios.get(*i) {
                Some(sweep) => scenarios.push(ScenarioOutcome {
                    scenario: sweep.spec.scenario.clone(),
                    status: row.status,
                    message: row.message.clone(),
                    metrics: sweep
                        .metric_columns
                        .iter()
                        .enumerate()
                        .map(|(k, name)| (name.clone(), row.metrics.get(k).copied().flatten()))
                        .collect(),
                }),
                None => {
                    if let Some(mc) = &self.monte_carlo {
                        drawn += 1;
                        passed += usize::from(table::passes(mc, row));
                    }
                }
            }
        }
        Outcome {
            scenarios,
            pass_rate: (drawn > 0).then(|| passed as f64 / drawn as f64),
        }
    }
}

/// One evaluated candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// 0 for the reference, then 1, 2, ... in the optimizer's order.
    pub index: usize,
    /// The parameters' values, in the spec's order.
    pub values: Vec<f64>,
    pub outcome: Outcome,
    pub score: Score,
}

/// How a tuning runs (not part of its result).
#[derive(Clone, Debug, Default)]
pub struct TuneOptions {
    pub sweep: SweepOptions,
    /// Overrides the spec's `optimizer.max_evaluations`.
    pub max_evaluations: Option<usize>,
}

/// What a tuning found.
#[derive(Clone, Debug)]
pub struct TuneResult {
    /// The reference preset at its own values (index 0).
    pub reference: Evaluation,
    /// The start point (index 1, the first vertex of the simplex).
    pub start: Evaluation,
    /// Every candidate run, in order (index 1 on).
    pub evaluations: Vec<Evaluation>,
    /// The index in `evaluations` of the best: the lowest total among the feasible, else the
    /// lowest total.
    pub best: usize,
    /// Why the search ended.
    pub stopped: String,
}

impl TuneResult {
    pub fn best(&self) -> &Evaluation {
        &self.evaluations[self.best]
    }
}

/// A tuning ready to run: the spec and the prepared benches of the start and reference presets.
pub struct Tuner {
    pub spec: TuneSpec,
    bench: Bench,
    reference: Bench,
    start: Vec<f64>,
    reference_values: Vec<f64>,
}

/// Called after each candidate with it and the budget.
pub type Progress<'a> = dyn FnMut(&Evaluation, usize) + Send + 'a;

/// The optimizer's problem: normalized coordinates to a penalized cost, with the evaluations
/// recorded (and cached by the exact values run).
struct Problem<'a> {
    tuner: &'a Tuner,
    reference: &'a Outcome,
    jobs: usize,
    budget: usize,
    samples: usize,
    record: &'a Mutex<Record>,
    progress: Mutex<&'a mut Progress<'a>>,
}

#[derive(Default)]
struct Record {
    evaluations: Vec<Evaluation>,
    cache: HashMap<Vec<u64>, usize>,
}

/// The error by which the problem ends the search when the budget is spent.
#[derive(Debug)]
struct BudgetSpent;

impl std::fmt::Display for BudgetSpent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the evaluation budget is spent")
    }
}

impl std::error::Error for BudgetSpent {}

impl Problem<'_> {
    /// The physical values of normalized `z` (clamped into the bounds) and the distance outside.
    fn physical(&self, z: &[f64]) -> (Vec<f64>, f64) {
        let mut outside = 0.0;
        let values = self
            .tuner
            .spec
            .parameters
            .iter()
            .zip(z)
            .map(|(p, &z)| {
                let clamped = if z.is_nan() { 0.5 } else { z.clamp(0.0, 1.0) };
                outside += (z - clamped).abs();
                p.low + clamped * (p.high - p.low)
            })
            .collect();
        (values, if outside.is_finite() { outside } else { 1e6 })
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, z: &Self::Param) -> Result<f64, ArgminError> {
        let (values, outside) = self.physical(z);
        let key: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        let known = self
            .record
            .lock()
            .ok()
            .and_then(|r| r.cache.get(&key).map(|&i| r.evaluations[i].score.total));
        let total = match known {
            Some(total) => total,
            None => {
                let done = self.record.lock().map(|r| r.evaluations.len()).unwrap_or(0);
                if done >= self.budget {
                    return Err(BudgetSpent.into());
                }
                let outcome = self.tuner.bench.evaluate(&values, self.samples, self.jobs);
                let score = score::score(&self.tuner.spec, &outcome, Some(self.reference));
                let evaluation = Evaluation {
                    index: done + 1,
                    values,
                    outcome,
                    score,
                };
                let total = evaluation.score.total;
                if let Ok(mut progress) = self.progress.lock() {
                    (*progress)(&evaluation, self.budget);
                }
                if let Ok(mut record) = self.record.lock() {
                    let i = record.evaluations.len();
                    record.cache.insert(key, i);
                    record.evaluations.push(evaluation);
                }
                total
            }
        };
        Ok(total + self.tuner.spec.optimizer.penalty * outside)
    }
}

impl Tuner {
    /// Prepares every sweep of the start and reference presets and checks every name; nothing
    /// runs.
    pub fn prepare(spec: TuneSpec, options: &SweepOptions) -> Result<Self, StudyError> {
        let bench = Bench::prepare(&spec, &spec.preset, options)?;
        let reference = Bench::prepare(&spec, &spec.reference, options)?;
        let mut start = bench.start_values(&spec)?;
        for (value, p) in start.iter_mut().zip(&spec.parameters) {
            *value = p.start.unwrap_or(*value);
        }
        for (p, &value) in spec.parameters.iter().zip(&start) {
            if !(p.low..=p.high).contains(&value) {
                return Err(StudyError(format!(
                    "{}: parameters.\"{}\": it starts at {value} (preset {}), outside [{}, {}]; \
                     widen the bounds or give a start",
                    spec.file.display(),
                    p.name,
                    spec.preset,
                    p.low,
                    p.high
                )));
            }
        }
        let reference_values = reference.start_values(&spec)?;
        // Every metric key selects something: a misspelt metric is refused, not ignored.
        let keys = spec
            .objective
            .iter()
            .map(|(k, _)| ("objective", k))
            .chain(
                spec.relative
                    .iter()
                    .map(|(k, _)| ("constraints.relative", k)),
            )
            .chain(spec.max.iter().map(|(k, _)| ("constraints.max", k)));
        for (section, key) in keys {
            let selects = bench.scenarios.iter().any(|sweep| {
                sweep
                    .metric_columns
                    .iter()
                    .any(|column| key.selects(&sweep.spec.scenario, column))
            });
            if !selects {
                let mut metrics: Vec<&str> = bench
                    .scenarios
                    .iter()
                    .flat_map(|s| s.metric_columns.iter())
                    .map(|c| c.split_once('.').map_or(c.as_str(), |(_, m)| m))
                    .collect();
                metrics.sort_unstable();
                metrics.dedup();
                return Err(StudyError(format!(
                    "{}: {section}.\"{}\": selects no metric of the scenarios (the metrics are \
                     {})",
                    spec.file.display(),
                    key.text,
                    metrics.join(", ")
                )));
            }
        }
        Ok(Self {
            spec,
            bench,
            reference,
            start,
            reference_values,
        })
    }

    /// The parameters' start values.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The number of Monte Carlo samples per candidate.
    pub fn samples(&self) -> usize {
        self.spec.monte_carlo.as_ref().map_or(0, |mc| mc.samples)
    }

    /// Runs the reference and the search. `progress(evaluation, budget)` after each candidate.
    pub fn run(
        &self,
        options: &TuneOptions,
        progress: &mut Progress<'_>,
    ) -> Result<TuneResult, StudyError> {
        let jobs = match options.sweep.jobs {
            Some(jobs) => jobs.max(1),
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let samples = self.samples();
        let outcome = self
            .reference
            .evaluate(&self.reference_values, samples, jobs);
        let reference = Evaluation {
            index: 0,
            values: self.reference_values.clone(),
            // Scored against itself, so that its objective is on the candidates' scale (1 per
            // selected metric) and it meets its own relative constraints.
            score: score::score(&self.spec, &outcome, Some(&outcome)),
            outcome,
        };
        let n = self.spec.parameters.len();
        let budget = options
            .max_evaluations
            .unwrap_or(self.spec.optimizer.max_evaluations)
            .max(n + 1);
        let record = Mutex::new(Record::default());
        let problem = Problem {
            tuner: self,
            reference: &reference.outcome,
            jobs,
            budget,
            samples,
            record: &record,
            progress: Mutex::new(progress),
        };
        let simplex = self.initial_simplex();
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(self.spec.optimizer.tolerance)
            .map_err(|e| StudyError(format!("the optimizer: {e}")))?;
        // Each iteration evaluates at least one new candidate (or meets a known one): the
        // budget, not the iteration count, ends the search.
        let max_iterations = (budget as u64).saturating_mul(4);
        let run = Executor::new(problem, solver)
            .configure(|state| state.max_iters(max_iterations))
            .run();
        let stopped = match run {
            Ok(result) => result.state().get_termination_reason().map_or_else(
                || "the optimizer stopped".to_string(),
                |r| format!("the optimizer: {}", r.text()),
            ),
            Err(e) if e.downcast_ref::<BudgetSpent>().is_some() => {
                format!("the budget of {budget} evaluations is spent")
            }
            Err(e) => return Err(StudyError(format!("the optimizer: {e}"))),
        };
        let record = record
            .into_inner()
            .map_err(|_| StudyError("a tuning worker panicked".into()))?;
        finish(reference, record.evaluations, stopped)
    }

    /// The best candidate of `result` as the preset `name` (`.ssv` text), with its header
    /// comment saying where it comes from (`spec_label`, the spec as the user named it) and a
    /// description listing the tuned parameters; what `orchestrator tune` writes to
    /// `--preset-file` and the Python `tune` returns.
    pub fn best_preset_text(
        &self,
        result: &TuneResult,
        name: &str,
        spec_label: &str,
        options: &SweepOptions,
    ) -> Result<String, StudyError> {
        let best = result.best();
        let comment = vec![
            format!(
                "Written by `orchestrator tune {spec_label}`: evaluation {} of {} ({}).",
                best.index,
                result.evaluations.len(),
                result.stopped
            ),
            format!(
                "Objective {:.6} ({}); start preset {}, reference {}.",
                best.score.objective,
                best.score.verdict(),
                self.spec.preset,
                self.spec.reference
            ),
        ];
        let description = format!(
            "{name}: {} tuned by orchestrator tune from the {} preset",
            self.spec
                .parameters
                .iter()
                .map(|p| p.name.split_once('.').map_or(p.name.as_str(), |(_, v)| v))
                .collect::<Vec<_>>()
                .join(", "),
            self.spec.preset
        );
        self.preset_text(name, &best.values, &description, &comment, options)
    }

    /// The preset `name` for `values` (in the spec's order): the start preset's values, with
    /// the tuned parameters replaced (so that it can be applied after any other preset), as
    /// `.ssv` text. Every tuned parameter must belong to the component whose FMU ships the
    /// presets.
    pub fn preset_text(
        &self,
        name: &str,
        values: &[f64],
        description: &str,
        comment: &[String],
        options: &SweepOptions,
    ) -> Result<String, StudyError> {
        let first = self
            .spec
            .scenarios
            .first()
            .and_then(|s| scenarios::scenario(s))
            .ok_or_else(|| StudyError("the tuning spec has no scenario".to_string()))?;
        let mut request = StudyRequest::new(first);
        if let Some(controller) = &self.spec.controller {
            let choice: ControllerChoice = controller.parse()?;
            request = request.with_controller(&choice);
        }
        if let Some(system) = &self.spec.system {
            request.system = SystemChoice::File(system.clone());
        }
        request.preset = self.spec.preset.clone();
        request.search_dirs = options.search_dirs.clone();
        request.fmu_overrides = options.fmu_overrides.clone();
        let (open, layout, _, _) = run::prepare(&request)?;
        let component = open.component(&layout.presets)?;
        let file = open.fmus[component]
            .unpack_dir()
            .join("resources")
            .join(format!("{}.ssv", self.spec.preset));
        let mut parameters: Vec<(String, ParameterValue)> = ssp_system::read_ssv(&file)?
            .parameters
            .into_iter()
            .map(|p| (p.name, p.value))
            .collect();
        for (p, &value) in self.spec.parameters.iter().zip(values) {
            let variable = p
                .name
                .strip_prefix(&format!("{}.", layout.presets))
                .ok_or_else(|| {
                    StudyError(format!(
                        "{}: parameters.\"{}\": a preset holds parameters of the component {} \
                         only",
                        self.spec.file.display(),
                        p.name,
                        layout.presets
                    ))
                })?;
            match parameters.iter_mut().find(|(n, _)| n == variable) {
                Some((_, v)) => *v = ParameterValue::Real(value),
                None => parameters.push((variable.to_string(), ParameterValue::Real(value))),
            }
        }
        Ok(preset::ssv_text(name, description, comment, &parameters))
    }

    /// The simplex: the start and one step along each normalized coordinate.
    fn initial_simplex(&self) -> Vec<Vec<f64>> {
        let z0: Vec<f64> = self
            .spec
            .parameters
            .iter()
            .zip(&self.start)
            .map(|(p, &x)| (x - p.low) / (p.high - p.low))
            .collect();
        let step = self.spec.optimizer.initial_step;
        let mut simplex = vec![z0.clone()];
        for i in 0..z0.len() {
            let mut vertex = z0.clone();
            vertex[i] = if vertex[i] + step <= 1.0 {
                vertex[i] + step
            } else {
                vertex[i] - step
            };
            simplex.push(vertex);
        }
        simplex
    }
}

/// The result from the reference and the candidates.
fn finish(
    reference: Evaluation,
    evaluations: Vec<Evaluation>,
    stopped: String,
) -> Result<TuneResult, StudyError> {
    let better = |a: &Evaluation, b: &Evaluation| {
        (!a.score.feasible(), a.score.total) < (!b.score.feasible(), b.score.total)
    };
    let mut best = 0;
    for (i, e) in evaluations.iter().enumerate() {
        if better(e, &evaluations[best]) {
            best = i;
        }
    }
    let start = evaluations
        .first()
        .cloned()
        .ok_or_else(|| StudyError("the optimizer evaluated nothing".to_string()))?;
    Ok(TuneResult {
        reference,
        start,
        evaluations,
        best,
        stopped,
    })
}

/// The columns of the evaluation table after the parameters: per scenario its status and every
/// metric an objective or constraint key selects, then the Monte Carlo pass rate.
fn metric_columns(spec: &TuneSpec, outcome: &Outcome) -> Vec<(usize, String)> {
    let keys: Vec<&spec::MetricKey> = spec
        .objective
        .iter()
        .chain(&spec.relative)
        .chain(&spec.max)
        .map(|(k, _)| k)
        .collect();
    let mut columns = Vec::new();
    for (i, run) in outcome.scenarios.iter().enumerate() {
        for (column, _) in &run.metrics {
            if keys.iter().any(|k| k.selects(&run.scenario, column)) {
                columns.push((i, column.clone()));
            }
        }
    }
    columns
}

fn number(value: f64) -> String {
    if value.is_finite() {
        ryu::Buffer::new().format_finite(value).to_string()
    } else {
        format!("{value}")
    }
}

impl TuneResult {
    /// The table of every evaluation as CSV: `evaluation` (0 the reference), the parameters,
    /// `feasible`, `objective`, `violation`, `total`, per scenario `SCENARIO:status` and the
    /// metrics the spec's keys select (`SCENARIO:axis.metric`), `monte_carlo.pass_rate`, and
    /// `violated` (the violated constraints).
    pub fn table_csv(&self, spec: &TuneSpec) -> String {
        let columns = metric_columns(spec, &self.reference.outcome);
        let mut out = String::from("evaluation");
        for p in &spec.parameters {
            out.push(',');
            out.push_str(&p.name);
        }
        out.push_str(",feasible,objective,violation,total");
        for s in &spec.scenarios {
            out.push_str(&format!(",{s}:status"));
        }
        for (i, column) in &columns {
            out.push_str(&format!(",{}:{column}", spec.scenarios[*i]));
        }
        if spec.monte_carlo.is_some() {
            out.push_str(",monte_carlo.pass_rate");
        }
        out.push_str(",violated\n");
        for e in std::iter::once(&self.reference).chain(&self.evaluations) {
            out.push_str(&e.index.to_string());
            for v in &e.values {
                out.push(',');
                out.push_str(&number(*v));
            }
            out.push_str(&format!(
                ",{},{},{},{}",
                u8::from(e.score.feasible()),
                number(e.score.objective),
                number(e.score.violation),
                number(e.score.total)
            ));
            for run in &e.outcome.scenarios {
                out.push(',');
                out.push_str(run.status.as_str());
            }
            for (i, column) in &columns {
                out.push(',');
                if let Some(v) = e.outcome.scenarios.get(*i).and_then(|r| r.metric(column)) {
                    out.push_str(&number(v));
                }
            }
            if spec.monte_carlo.is_some() {
                out.push(',');
                if let Some(rate) = e.outcome.pass_rate {
                    out.push_str(&number(rate));
                }
            }
            out.push(',');
            let violated = e.score.violated.join("; ").replace('"', "'");
            if !violated.is_empty() {
                out.push_str(&format!("\"{violated}\""));
            }
            out.push('\n');
        }
        out
    }

    /// The summary for stdout: how the search ended, the best parameters against the start and
    /// the reference, and per scenario and selected metric the reference's value and the best's.
    pub fn text(&self, spec: &TuneSpec) -> String {
        let best = self.best();
        let mut out = format!(
            "{} evaluations ({}); best: evaluation {}, {} (objective {:.6}, total {:.6})\n",
            self.evaluations.len(),
            self.stopped,
            best.index,
            best.score.verdict(),
            best.score.objective,
            best.score.total
        );
        out.push_str(&format!(
            "{:<28} {:>14} {:>14} {:>14}\n",
            "parameter",
            format!("reference ({})", spec.reference),
            "start",
            "best"
        ));
        for (i, p) in spec.parameters.iter().enumerate() {
            out.push_str(&format!(
                "{:<28} {:>14.6} {:>14.6} {:>14.6}\n",
                p.name, self.reference.values[i], self.start.values[i], best.values[i]
            ));
        }
        out.push_str(&format!(
            "{:<40} {:>14} {:>14}\n",
            "metric", "reference", "best"
        ));
        for (i, column) in metric_columns(spec, &self.reference.outcome) {
            let value = |e: &Evaluation| {
                e.outcome
                    .scenarios
                    .get(i)
                    .map(|r| match (r.status, r.metric(&column)) {
                        (crate::sweep::RunStatus::Failed, _) => "failed".to_string(),
                        (status, Some(v)) => {
                            let flag = if status == crate::sweep::RunStatus::Ok {
                                ""
                            } else {
                                " (diverged)"
                            };
                            format!("{v:.6}{flag}")
                        }
                        (_, None) => "-".to_string(),
                    })
                    .unwrap_or_default()
            };
            out.push_str(&format!(
                "{:<40} {:>14} {:>14}\n",
                format!("{}:{column}", spec.scenarios[i]),
                value(&self.reference),
                value(best)
            ));
        }
        if let (Some(r), Some(b)) = (self.reference.outcome.pass_rate, best.outcome.pass_rate) {
            out.push_str(&format!(
                "{:<40} {:>14.4} {:>14.4}\n",
                "monte_carlo.pass_rate", r, b
            ));
        }
        out
    }
}
