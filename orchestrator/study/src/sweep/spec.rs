//! The sweep spec: a TOML file naming the system, the controller, the preset, grid axes and
//! Monte Carlo distributions, the stop time and what to write. The README's "Sweeps" section
//! documents every key; `sweeps/` has examples.
//!
//! Reading is [`crate::spec_file`]'s (a regular file of at most 16 MiB; `toml` + serde into the
//! raw structs below, unknown keys refused), then [`SweepSpec::validate`] checks values. Every
//! error is one line naming the key at fault.
//!
//! **Limits.** A spec asks for at most [`MAX_RUNS`] runs: the product of the axes' lengths and
//! the samples is computed with checked arithmetic (16 axes of 16 values overflow 64 bits), and
//! refused beyond the limit. Numbers must be finite, and a Monte Carlo law must draw finite
//! values: a uniform law's `high - low` and a normal law's `mean +- 64 std_dev` must be finite
//! (`-1.7e308..1.7e308` is refused: its width is infinite).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::StudyError;

/// The name of the grid axis over the communication step (not a `component.variable`).
pub const STEP_SIZE_AXIS: &str = "step_size";

/// The most runs one spec may ask for. A sweep's summary keeps each run's metrics (about half a
/// kilobyte a run: 0.5 GB at the limit), and a million runs of `step` are days of CPU; split a
/// larger study into several specs.
pub const MAX_RUNS: usize = 1_000_000;

/// A normal law's draws are taken to lie within this many standard deviations of the mean
/// (the standard normal sampler of `rand_distr` stays far inside it).
pub const NORMAL_REACH: f64 = 64.0;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    scenario: String,
    controller: Option<String>,
    system: Option<PathBuf>,
    preset: Option<String>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    /// Fixed `component.variable = value` settings applied to every run.
    #[serde(default)]
    set: BTreeMap<String, f64>,
    #[serde(default)]
    grid: BTreeMap<String, Vec<f64>>,
    monte_carlo: Option<RawMonteCarlo>,
    #[serde(default)]
    output: RawOutput,
    /// `"axis.metric" = bound`: a run passes when it is `ok` and each metric is <= its bound.
    #[serde(default)]
    pass: BTreeMap<String, f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMonteCarlo {
    samples: i64,
    seed: i64,
    #[serde(default)]
    vary: BTreeMap<String, RawDistribution>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDistribution {
    distribution: String,
    low: Option<f64>,
    high: Option<f64>,
    mean: Option<f64>,
    std_dev: Option<f64>,
    #[serde(default)]
    relative: bool,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    #[serde(default)]
    trajectories: Vec<String>,
    trajectory_interval: Option<f64>,
    heatmap: Option<String>,
    histograms: Option<Vec<String>>,
    #[serde(default = "default_true")]
    figures: bool,
}

fn default_true() -> bool {
    true
}

/// The law of a Monte Carlo variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    Uniform { low: f64, high: f64 },
    Normal { mean: f64, std_dev: f64 },
}

impl Law {
    /// The smallest and largest values the law draws (a normal law's within
    /// [`NORMAL_REACH`] standard deviations).
    pub fn extremes(&self) -> (f64, f64) {
        match *self {
            Law::Uniform { low, high } => (low, high),
            Law::Normal { mean, std_dev } => {
                (mean - NORMAL_REACH * std_dev, mean + NORMAL_REACH * std_dev)
            }
        }
    }
}

/// One Monte Carlo variable: its law, drawn as the value itself (absolute) or as a fraction of
/// the nominal value (relative: value = nominal * (1 + X)).
#[derive(Clone, Debug, PartialEq)]
pub struct RandomVariable {
    pub name: String,
    pub law: Law,
    pub relative: bool,
}

/// The Monte Carlo part of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarlo {
    pub samples: usize,
    pub seed: u64,
    /// In name order: the order of the draws of each sample.
    pub variables: Vec<RandomVariable>,
}

/// One grid axis: a `component.variable` or [`STEP_SIZE_AXIS`], and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct GridAxis {
    pub name: String,
    pub values: Vec<f64>,
}

/// What to write besides the table.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputSpec {
    /// Result columns whose trajectories are written, decimated.
    pub trajectories: Vec<String>,
    /// The decimation interval of the trajectories (s); `None`: every recorded point.
    pub trajectory_interval: Option<f64>,
    /// The metric column of the heat map of a 2-D grid (`None`: the first axis' IAE).
    pub heatmap: Option<String>,
    /// The metric columns histogrammed for a Monte Carlo (`None`: every axis' IAE).
    pub histograms: Option<Vec<String>>,
    /// Whether to draw figures at all.
    pub figures: bool,
}

/// A validated sweep spec.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// The spec file (for messages); relative `system` paths are relative to its folder.
    pub file: PathBuf,
    pub scenario: String,
    /// `NAME[:VARIANT]`.
    pub controller: Option<String>,
    pub system: Option<PathBuf>,
    pub preset: Option<String>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub set: Vec<(String, f64)>,
    /// In name order; the first axis varies slowest.
    pub grid: Vec<GridAxis>,
    pub monte_carlo: Option<MonteCarlo>,
    pub output: OutputSpec,
    pub pass: Vec<(String, f64)>,
}

pub(crate) fn refuse(file: &Path, key: &str, message: impl std::fmt::Display) -> StudyError {
    StudyError(format!("{}: {key}: {message}", file.display()))
}

/// A `component.variable` name: both parts non-empty.
fn check_variable_name(file: &Path, key: &str, name: &str) -> Result<(), StudyError> {
    match name.split_once('.') {
        Some((component, variable)) if !component.is_empty() && !variable.is_empty() => Ok(()),
        _ => Err(refuse(
            file,
            key,
            format!("\"{name}\" is not a component.variable name"),
        )),
    }
}

pub(crate) fn positive(file: &Path, key: &str, value: f64) -> Result<f64, StudyError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(refuse(
            file,
            key,
            format!("must be a positive number, got {value}"),
        ))
    }
}

pub(crate) fn finite(file: &Path, key: &str, value: f64) -> Result<f64, StudyError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(refuse(file, key, format!("must be finite, got {value}")))
    }
}

impl SweepSpec {
    /// Reads and validates the spec file at `path` (a regular file, at most
    /// [`crate::spec_file::MAX_SPEC_SIZE`]).
    pub fn read(path: &Path) -> Result<Self, StudyError> {
        let (raw, _) = crate::spec_file::read(path)?;
        Self::validate(raw, path)
    }

    /// Parses and validates spec `text`; `file` names it in messages.
    pub fn parse(text: &str, file: &Path) -> Result<Self, StudyError> {
        Self::validate(crate::spec_file::parse(text, file)?, file)
    }

    fn validate(raw: RawSpec, file: &Path) -> Result<Self, StudyError> {
        if raw.scenario.is_empty() {
            return Err(refuse(file, "scenario", "is empty"));
        }
        if let Some(stop) = raw.stop_time {
            positive(file, "stop_time", stop)?;
        }
        if let Some(step) = raw.step_size {
            positive(file, "step_size", step)?;
        }
        let mut set = Vec::new();
        for (name, value) in raw.set {
            let key = format!("set.\"{name}\"");
            check_variable_name(file, &key, &name)?;
            set.push((name, finite(file, &key, value)?));
        }
        let mut grid = Vec::new();
        for (name, values) in raw.grid {
            let key = format!("grid.\"{name}\"");
            if name != STEP_SIZE_AXIS {
                check_variable_name(file, &key, &name)?;
            }
            if values.is_empty() {
                return Err(refuse(file, &key, "the axis has no values (empty grid)"));
            }
            for &value in &values {
                if name == STEP_SIZE_AXIS {
                    positive(file, &key, value)?;
                } else {
                    finite(file, &key, value)?;
                }
            }
            grid.push(GridAxis { name, values });
        }
        let monte_carlo = match raw.monte_carlo {
            None => None,
            Some(mc) => Some(Self::validate_monte_carlo(mc, file)?),
        };
        if let Some(mc) = &monte_carlo {
            for variable in &mc.variables {
                if grid.iter().any(|axis| axis.name == variable.name) {
                    return Err(refuse(
                        file,
                        &format!("monte_carlo.vary.\"{}\"", variable.name),
                        "also a grid axis: vary a variable one way",
                    ));
                }
            }
        }
        let mut runs: usize = 1;
        let mut factors = Vec::new();
        for count in grid
            .iter()
            .map(|axis| axis.values.len())
            .chain(monte_carlo.iter().map(|mc| mc.samples))
        {
            factors.push(count.to_string());
            runs = runs.checked_mul(count).filter(|&n| n <= MAX_RUNS).ok_or_else(|| {
                refuse(
                    file,
                    "grid",
                    format!(
                        "the spec asks for more than {MAX_RUNS} runs (the grid's axes times the \
                         samples: {}); split it into several specs",
                        factors.join(" x ")
                    ),
                )
            })?;
        }
        if grid.is_empty() && monte_carlo.is_none() {
            return Err(refuse(
                file,
                "grid",
                "the spec varies nothing: give a [grid] axis or a [monte_carlo] table",
            ));
        }
        let output = raw.output;
        for name in &output.trajectories {
            if name.is_empty() {
                return Err(refuse(file, "output.trajectories", "an empty column name"));
            }
        }
        if let Some(interval) = output.trajectory_interval {
            positive(file, "output.trajectory_interval", interval)?;
        }
        let mut pass = Vec::new();
        for (name, bound) in raw.pass {
            pass.push((
                name.clone(),
                finite(file, &format!("pass.\"{name}\""), bound)?,
            ));
        }
        Ok(Self {
            file: file.to_path_buf(),
            scenario: raw.scenario,
            controller: raw.controller,
            system: raw.system.map(|system| {
                if system.is_relative() {
                    file.parent().unwrap_or(Path::new("")).join(system)
                } else {
                    system
                }
            }),
            preset: raw.preset,
            stop_time: raw.stop_time,
            step_size: raw.step_size,
            set,
            grid,
            monte_carlo,
            output: OutputSpec {
                trajectories: output.trajectories,
                trajectory_interval: output.trajectory_interval,
                heatmap: output.heatmap,
                histograms: output.histograms,
                figures: output.figures,
            },
            pass,
        })
    }

    fn validate_monte_carlo(mc: RawMonteCarlo, file: &Path) -> Result<MonteCarlo, StudyError> {
        if mc.samples <= 0 {
            return Err(refuse(
                file,
                "monte_carlo.samples",
                format!("must be at least 1, got {}", mc.samples),
            ));
        }
        let samples = usize::try_from(mc.samples)
            .ok()
            .filter(|&n| n <= MAX_RUNS)
            .ok_or_else(|| {
                refuse(
                    file,
                    "monte_carlo.samples",
                    format!("{}: at most {MAX_RUNS} runs in one spec", mc.samples),
                )
            })?;
        if mc.seed < 0 {
            return Err(refuse(
                file,
                "monte_carlo.seed",
                format!("must be a non-negative integer, got {}", mc.seed),
            ));
        }
        if mc.vary.is_empty() {
            return Err(refuse(
                file,
                "monte_carlo.vary",
                "no variable to vary (add [monte_carlo.vary.\"component.variable\"])",
            ));
        }
        let mut variables = Vec::new();
        for (name, d) in mc.vary {
            let key = format!("monte_carlo.vary.\"{name}\"");
            check_variable_name(file, &key, &name)?;
            let unused = |what: &str, present: bool| {
                if present {
                    Err(refuse(
                        file,
                        &format!("{key}.{what}"),
                        format!("not a parameter of the {} distribution", d.distribution),
                    ))
                } else {
                    Ok(())
                }
            };
            let need = |what: &str, value: Option<f64>| {
                value
                    .ok_or_else(|| {
                        refuse(
                            file,
                            &format!("{key}.{what}"),
                            format!("missing (the {} distribution needs it)", d.distribution),
                        )
                    })
                    .and_then(|v| finite(file, &format!("{key}.{what}"), v))
            };
            let law = match d.distribution.as_str() {
                "uniform" => {
                    unused("mean", d.mean.is_some())?;
                    unused("std_dev", d.std_dev.is_some())?;
                    let (low, high) = (need("low", d.low)?, need("high", d.high)?);
                    if high < low {
                        return Err(refuse(
                            file,
                            &format!("{key}.high"),
                            format!("high ({high}) is below low ({low})"),
                        ));
                    }
                    Law::Uniform { low, high }
                }
                "normal" => {
                    unused("low", d.low.is_some())?;
                    unused("high", d.high.is_some())?;
                    let (mean, std_dev) = (need("mean", d.mean)?, need("std_dev", d.std_dev)?);
                    if std_dev < 0.0 {
                        return Err(refuse(
                            file,
                            &format!("{key}.std_dev"),
                            format!("must not be negative, got {std_dev}"),
                        ));
                    }
                    Law::Normal { mean, std_dev }
                }
                other => {
                    return Err(refuse(
                        file,
                        &format!("{key}.distribution"),
                        format!("\"{other}\": expected \"uniform\" or \"normal\""),
                    ));
                }
            };
            let (lowest, highest) = law.extremes();
            if !(lowest.is_finite() && highest.is_finite() && (highest - lowest).is_finite()) {
                return Err(refuse(
                    file,
                    &key,
                    format!(
                        "the law's draws would not be finite numbers (from {lowest:e} to \
                         {highest:e}, {}): narrow it",
                        match law {
                            Law::Uniform { .. } => "high - low overflows".to_string(),
                            Law::Normal { .. } => format!("mean +- {NORMAL_REACH} std_dev"),
                        }
                    ),
                ));
            }
            variables.push(RandomVariable {
                name,
                law,
                relative: d.relative,
            });
        }
        Ok(MonteCarlo {
            samples,
            seed: mc.seed as u64,
            variables,
        })
    }

    /// The number of grid points (1 without a grid; at most [`MAX_RUNS`] in a validated spec).
    pub fn grid_points(&self) -> usize {
        self.grid
            .iter()
            .map(|axis| axis.values.len())
            .try_fold(1usize, usize::checked_mul)
            .unwrap_or(usize::MAX)
    }

    /// The number of Monte Carlo samples per grid point (1 without Monte Carlo).
    pub fn samples(&self) -> usize {
        self.monte_carlo.as_ref().map_or(1, |mc| mc.samples)
    }

    /// The number of runs: every grid point times every sample.
    pub fn runs(&self) -> usize {
        self.grid_points().saturating_mul(self.samples())
    }

    /// The varied columns, in table order: grid axes, then Monte Carlo variables.
    pub fn varied(&self) -> Vec<&str> {
        self.grid
            .iter()
            .map(|axis| axis.name.as_str())
            .chain(
                self.monte_carlo
                    .iter()
                    .flat_map(|mc| mc.variables.iter().map(|v| v.name.as_str())),
            )
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepSpec, StudyError> {
        SweepSpec::parse(text, Path::new("spec.toml"))
    }

    const GOOD: &str = r#"
scenario = "step"
controller = "fisc"
stop_time = 2.0
[grid]
"controller.W_h" = [0.5, 1.0]
step_size = [0.001, 0.002, 0.004]
[monte_carlo]
samples = 5
seed = 7
[monte_carlo.vary."plant.a1"]
distribution = "uniform"
low = -0.2
high = 0.2
relative = true
[monte_carlo.vary."plant.x[1]"]
distribution = "normal"
mean = 0.0
std_dev = 0.01
"#;

    #[test]
    fn a_good_spec_counts_its_runs() {
        let spec = parse(GOOD).unwrap();
        assert_eq!(spec.grid_points(), 6);
        assert_eq!(spec.runs(), 30);
        // Name order: "controller.W_h" < "step_size"; "plant.a1" < "plant.x[1]".
        assert_eq!(
            spec.varied(),
            ["controller.W_h", "step_size", "plant.a1", "plant.x[1]"]
        );
    }

    fn error(text: &str) -> String {
        let message = parse(text).unwrap_err().0;
        assert!(!message.contains('\n'), "one line: {message}");
        message
    }

    #[test]
    fn refusals_name_the_key() {
        let e = error("scenario = \"step\"\n[grid]\n\"controller.W_h\" = []\n");
        assert!(
            e.contains("grid.\"controller.W_h\"") && e.contains("empty"),
            "{e}"
        );
        let e = error(&GOOD.replace("samples = 5", "samples = 0"));
        assert!(e.contains("monte_carlo.samples"), "{e}");
        let e = error(&GOOD.replace("std_dev = 0.01", "std_dev = -0.01"));
        assert!(e.contains("std_dev") && e.contains("negative"), "{e}");
        let e = error(&GOOD.replace("high = 0.2", "high = -0.3"));
        assert!(e.contains("\"plant.a1\".high"), "{e}");
        let e = error(&GOOD.replace("step_size = [0.001", "step_size = [-0.001"));
        assert!(
            e.contains("grid.\"step_size\"") && e.contains("positive"),
            "{e}"
        );
        let e = error(&GOOD.replace("stop_time = 2.0", "stop_time = \"two\""));
        assert!(e.contains("spec.toml:4") && e.contains("stop_time"), "{e}");
        let e = error(&GOOD.replace("seed = 7", "seed = 7\nsede = 3"));
        assert!(e.contains("sede"), "{e}");
        let e = error(&GOOD.replace("\"uniform\"", "\"triangular\""));
        assert!(
            e.contains("distribution") && e.contains("triangular"),
            "{e}"
        );
        let e = error("scenario = \"step\"\n");
        assert!(e.contains("varies nothing"), "{e}");
        let e = error("scenario = \"step\"\n[grid]\nW_h = [1.0]\n");
        assert!(e.contains("component.variable"), "{e}");
    }

    /// `axes` grid axes of `values` values each.
    fn grid(axes: usize, values: usize) -> String {
        let list = (0..values)
            .map(|v| format!("{v}.0"))
            .collect::<Vec<_>>()
            .join(", ");
        let mut text = "scenario = \"step\"\n[grid]\n".to_string();
        for a in 0..axes {
            text.push_str(&format!("\"plant.p{a:02}\" = [{list}]\n"));
        }
        text
    }

    /// Issue 15: run counts wrapped (16 axes of 16 values: 2^64, "0 runs") or were accepted far
    /// beyond what memory holds (8 axes of 1000, 10^12 samples).
    #[test]
    fn run_counts_are_checked_products_with_a_maximum() {
        for (text, product) in [
            (grid(16, 16), "16 x 16 x 16"),
            (grid(8, 1000), "1000 x 1000"),
            (grid(2, 1001), "1001 x 1001"),
        ] {
            let e = error(&text);
            assert!(
                e.contains("grid: the spec asks for more than 1000000 runs") && e.contains(product),
                "{e}"
            );
        }
        let e = error(&GOOD.replace("samples = 5", "samples = 1000000000000"));
        assert!(
            e.contains("monte_carlo.samples: 1000000000000: at most 1000000"),
            "{e}"
        );
        let e = error(&GOOD.replace("samples = 5", "samples = 200000"));
        assert!(e.contains("2 x 3 x 200000"), "{e}");
        // At the limit, accepted.
        let spec = parse(&grid(2, 1000)).unwrap();
        assert_eq!(spec.runs(), MAX_RUNS);
        assert_eq!(spec.grid_points(), MAX_RUNS);
        let spec = parse(&GOOD.replace("samples = 5", "samples = 166666")).unwrap();
        assert_eq!(spec.runs(), 999_996);
    }

    /// Issue 15: uniform bounds of -1.7e308/1.7e308 made the sampler draw inf (every run
    /// failed); a normal law whose draws overflow likewise.
    #[test]
    fn laws_whose_draws_are_not_finite_are_refused() {
        let e = error(
            &GOOD
                .replace("low = -0.2", "low = -1.7e308")
                .replace("high = 0.2", "high = 1.7e308"),
        );
        assert!(
            e.contains("monte_carlo.vary.\"plant.a1\": the law's draws would not be finite")
                && e.contains("high - low overflows"),
            "{e}"
        );
        let e = error(&GOOD.replace("std_dev = 0.01", "std_dev = 1e307"));
        assert!(
            e.contains("monte_carlo.vary.\"plant.x[1]\"") && e.contains("mean +- 64 std_dev"),
            "{e}"
        );
        let e = error(&GOOD.replace("low = -0.2", "low = -inf"));
        assert!(e.contains("low: must be finite"), "{e}");
        // Wide but finite: accepted.
        parse(
            &GOOD
                .replace("low = -0.2", "low = -8e307")
                .replace("high = 0.2", "high = 8e307"),
        )
        .unwrap();
    }
}
