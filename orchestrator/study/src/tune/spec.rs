//! The tuning spec: a TOML file in the habits of the sweep spec (README "Tuning"): the
//! controller and the preset the search starts from, the parameters with their bounds, the
//! scenarios, the objective (weights of the metrics of README "Metrics"), the constraints, the
//! Monte Carlo sample of plant uncertainty (a sweep spec's `[monte_carlo]` and `[pass]`, read
//! from that file) and the optimizer's budget. `tuning/` has the spec of the FISC's `tuned`
//! preset.
//!
//! Parsing is two steps, as for the sweep spec: `toml` + serde into raw structs (unknown keys
//! refused), then validation; every error is one line naming the key.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::StudyError;
use crate::scenarios;
use crate::sweep::SweepSpec;
use crate::sweep::spec::{finite, positive, refuse};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    controller: Option<String>,
    system: Option<PathBuf>,
    preset: Option<String>,
    reference: Option<String>,
    scenarios: Vec<String>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    parameters: BTreeMap<String, RawParameter>,
    #[serde(default)]
    objective: BTreeMap<String, f64>,
    #[serde(default)]
    constraints: RawConstraints,
    monte_carlo: Option<RawMonteCarlo>,
    #[serde(default)]
    optimizer: RawOptimizer,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    low: f64,
    high: f64,
    start: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstraints {
    #[serde(default = "default_true")]
    no_divergence: bool,
    #[serde(default)]
    relative: BTreeMap<String, f64>,
    #[serde(default)]
    max: BTreeMap<String, f64>,
}

/// No `[constraints]` table: divergence is still a violation.
impl Default for RawConstraints {
    fn default() -> Self {
        Self {
            no_divergence: true,
            relative: BTreeMap::new(),
            max: BTreeMap::new(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMonteCarlo {
    sweep: PathBuf,
    samples: Option<i64>,
    #[serde(default)]
    weight: f64,
    #[serde(default)]
    at_least_reference: bool,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOptimizer {
    method: Option<String>,
    max_evaluations: Option<i64>,
    initial_step: Option<f64>,
    penalty: Option<f64>,
    tolerance: Option<f64>,
}

fn default_true() -> bool {
    true
}

/// A tuned parameter: `component.variable` within `[low, high]`, started at `start` (`None`:
/// its value under the spec's preset).
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub low: f64,
    pub high: f64,
    pub start: Option<f64>,
}

/// Which runs a metric key selects: `metric` (every scenario and axis), `axis.metric`,
/// `scenario:metric` or `scenario:axis.metric`. The metric names are the sweep table's
/// (README "Sweeps": `iae`, `control_tv_per_second`, `overshoot_percent`, ...).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MetricKey {
    /// The key as written (for messages and tables).
    pub text: String,
    pub scenario: Option<String>,
    pub axis: Option<String>,
    pub metric: String,
}

impl MetricKey {
    /// Parses `text`; the scenario (if any) must be one of `scenarios`.
    pub fn parse(text: &str, scenarios: &[String]) -> Result<Self, String> {
        let (scenario, rest) = match text.split_once(':') {
            Some((scenario, rest)) => {
                if !scenarios.iter().any(|s| s == scenario) {
                    return Err(format!(
                        "the scenario \"{scenario}\" is not among the spec's scenarios ({})",
                        scenarios.join(", ")
                    ));
                }
                (Some(scenario.to_string()), rest)
            }
            None => (None, text),
        };
        let (axis, metric) = match rest.split_once('.') {
            Some((axis, metric)) => (Some(axis.to_string()), metric),
            None => (None, rest),
        };
        if metric.is_empty() || axis.as_deref().is_some_and(str::is_empty) {
            return Err(format!(
                "\"{text}\" is not a metric key (metric, axis.metric, scenario:metric or \
                 scenario:axis.metric)"
            ));
        }
        Ok(Self {
            text: text.to_string(),
            scenario,
            axis,
            metric: metric.to_string(),
        })
    }

    /// Whether the key selects `axis.metric` (a sweep table column) of `scenario`.
    pub fn selects(&self, scenario: &str, column: &str) -> bool {
        let (axis, metric) = column.split_once('.').unwrap_or(("", column));
        self.scenario.as_deref().is_none_or(|s| s == scenario)
            && self.axis.as_deref().is_none_or(|a| a == axis)
            && self.metric == metric
    }
}

/// The Monte Carlo part: the runs of a sweep spec (its scenario, distributions, seed and
/// `[pass]`), the first `samples` of its samples.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarloPart {
    /// The sweep spec (its controller, preset and system are replaced by the tuning spec's).
    pub sweep: SweepSpec,
    pub samples: usize,
    /// The objective adds `weight * (1 - pass rate)`.
    pub weight: f64,
    /// A constraint: the pass rate at least the reference preset's.
    pub at_least_reference: bool,
}

/// The optimizer (argmin's Nelder-Mead) and its budget.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimizerSpec {
    /// The number of objective evaluations at most (each is every scenario run and the Monte
    /// Carlo sample).
    pub max_evaluations: usize,
    /// The initial simplex' edge, as a fraction of each parameter's range.
    pub initial_step: f64,
    /// The weight of a unit of constraint violation in the penalized objective.
    pub penalty: f64,
    /// Stop when the standard deviation of the simplex' costs falls below this.
    pub tolerance: f64,
}

/// A validated tuning spec.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneSpec {
    pub file: PathBuf,
    pub controller: Option<String>,
    pub system: Option<PathBuf>,
    /// The preset the runs start from (the tuned values replace its values); default `paper`.
    pub preset: String,
    /// The preset the relative constraints and the normalization compare with; default the
    /// start preset.
    pub reference: String,
    pub scenarios: Vec<String>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    /// In name order.
    pub parameters: Vec<Parameter>,
    /// `(key, weight)`: the objective is the sum over the selected scenario-axis metrics of
    /// `weight * value / reference value`.
    pub objective: Vec<(MetricKey, f64)>,
    pub no_divergence: bool,
    /// `(key, factor)`: value <= factor * the reference's value, wherever the reference did
    /// not diverge.
    pub relative: Vec<(MetricKey, f64)>,
    /// `(key, bound)`: value <= bound.
    pub max: Vec<(MetricKey, f64)>,
    pub monte_carlo: Option<MonteCarloPart>,
    pub optimizer: OptimizerSpec,
}

/// The default budget: small enough for a laptop, about 150 x (scenarios + samples) runs.
pub const DEFAULT_MAX_EVALUATIONS: usize = 150;
/// The largest budget a spec may ask for.
pub const MAX_EVALUATIONS: usize = 100_000;

impl TuneSpec {
    /// Reads and validates the spec file at `path` (a regular file, at most
    /// [`crate::spec_file::MAX_SPEC_SIZE`]), and the Monte Carlo part's sweep spec.
    pub fn read(path: &Path) -> Result<Self, StudyError> {
        let (raw, _) = crate::spec_file::read(path)?;
        Self::validate(raw, path)
    }

    /// Parses and validates spec `text`; `file` names it in messages and anchors relative
    /// paths.
    pub fn parse(text: &str, file: &Path) -> Result<Self, StudyError> {
        Self::validate(crate::spec_file::parse(text, file)?, file)
    }

    fn validate(raw: RawSpec, file: &Path) -> Result<Self, StudyError> {
        let relative_to_spec = |path: PathBuf| {
            if path.is_relative() {
                file.parent().unwrap_or(Path::new("")).join(path)
            } else {
                path
            }
        };
        if raw.scenarios.is_empty() {
            return Err(refuse(file, "scenarios", "name at least one scenario"));
        }
        for (i, name) in raw.scenarios.iter().enumerate() {
            if scenarios::scenario(name).is_none() {
                return Err(refuse(
                    file,
                    "scenarios",
                    format!(
                        "no scenario \"{name}\" (choose among {})",
                        scenarios::names().join(", ")
                    ),
                ));
            }
            if raw.scenarios[..i].contains(name) {
                return Err(refuse(file, "scenarios", format!("\"{name}\" twice")));
            }
        }
        if let Some(stop) = raw.stop_time {
            positive(file, "stop_time", stop)?;
        }
        if let Some(step) = raw.step_size {
            positive(file, "step_size", step)?;
        }
        if raw.parameters.is_empty() {
            return Err(refuse(file, "parameters", "name at least one parameter"));
        }
        let mut parameters = Vec::new();
        for (name, p) in raw.parameters {
            let key = format!("parameters.\"{name}\"");
            match name.split_once('.') {
                Some((c, v)) if !c.is_empty() && !v.is_empty() => {}
                _ => {
                    return Err(refuse(
                        file,
                        &key,
                        format!("\"{name}\" is not a component.variable name"),
                    ));
                }
            }
            let low = finite(file, &format!("{key}.low"), p.low)?;
            let high = finite(file, &format!("{key}.high"), p.high)?;
            if high <= low {
                return Err(refuse(
                    file,
                    &key,
                    format!("high ({high}) must be above low ({low})"),
                ));
            }
            if let Some(start) = p.start {
                finite(file, &format!("{key}.start"), start)?;
                if !(low..=high).contains(&start) {
                    return Err(refuse(
                        file,
                        &format!("{key}.start"),
                        format!("{start} is outside [{low}, {high}]"),
                    ));
                }
            }
            parameters.push(Parameter {
                name,
                low,
                high,
                start: p.start,
            });
        }
        let keys = |table: BTreeMap<String, f64>,
                    section: &str,
                    check: fn(&Path, &str, f64) -> Result<f64, StudyError>|
         -> Result<Vec<(MetricKey, f64)>, StudyError> {
            table
                .into_iter()
                .map(|(text, value)| {
                    let key = format!("{section}.\"{text}\"");
                    let metric = MetricKey::parse(&text, &raw.scenarios)
                        .map_err(|e| refuse(file, &key, e))?;
                    Ok((metric, check(file, &key, value)?))
                })
                .collect()
        };
        let objective = keys(raw.objective, "objective", finite)?;
        let relative = keys(raw.constraints.relative, "constraints.relative", positive)?;
        let max = keys(raw.constraints.max, "constraints.max", finite)?;
        let monte_carlo = match raw.monte_carlo {
            None => None,
            Some(mc) => {
                let path = relative_to_spec(mc.sweep);
                let sweep = SweepSpec::read(&path).map_err(|e| {
                    StudyError(format!("{}: monte_carlo.sweep: {e}", file.display()))
                })?;
                let Some(draws) = &sweep.monte_carlo else {
                    return Err(refuse(
                        file,
                        "monte_carlo.sweep",
                        format!("{} has no [monte_carlo] table", path.display()),
                    ));
                };
                if !sweep.grid.is_empty() {
                    return Err(refuse(
                        file,
                        "monte_carlo.sweep",
                        format!(
                            "{} has a [grid]: the tuned parameters are the only grid",
                            path.display()
                        ),
                    ));
                }
                for variable in &draws.variables {
                    if parameters.iter().any(|p| p.name == variable.name) {
                        return Err(refuse(
                            file,
                            "monte_carlo.sweep",
                            format!("{} is both tuned and drawn", variable.name),
                        ));
                    }
                }
                let samples = match mc.samples {
                    None => draws.samples,
                    Some(n) if n >= 1 && (n as u64) <= draws.samples as u64 => n as usize,
                    Some(n) => {
                        return Err(refuse(
                            file,
                            "monte_carlo.samples",
                            format!(
                                "must be between 1 and the sweep's {} samples, got {n}",
                                draws.samples
                            ),
                        ));
                    }
                };
                let weight = finite(file, "monte_carlo.weight", mc.weight)?;
                if weight < 0.0 {
                    return Err(refuse(file, "monte_carlo.weight", "must not be negative"));
                }
                Some(MonteCarloPart {
                    sweep,
                    samples,
                    weight,
                    at_least_reference: mc.at_least_reference,
                })
            }
        };
        let o = raw.optimizer;
        if let Some(method) = &o.method
            && method != "nelder-mead"
        {
            return Err(refuse(
                file,
                "optimizer.method",
                format!("\"{method}\": the method is nelder-mead (argmin's)"),
            ));
        }
        let minimum = parameters.len() + 1;
        let max_evaluations = match o.max_evaluations {
            None => DEFAULT_MAX_EVALUATIONS.max(minimum),
            Some(n) if n >= minimum as i64 && n <= MAX_EVALUATIONS as i64 => n as usize,
            Some(n) => {
                return Err(refuse(
                    file,
                    "optimizer.max_evaluations",
                    format!(
                        "must be between {minimum} (the initial simplex of {} parameters) and \
                         {MAX_EVALUATIONS}, got {n}",
                        parameters.len()
                    ),
                ));
            }
        };
        let initial_step = positive(
            file,
            "optimizer.initial_step",
            o.initial_step.unwrap_or(0.1),
        )?;
        if initial_step > 0.5 {
            return Err(refuse(
                file,
                "optimizer.initial_step",
                format!("a fraction of the range up to 0.5, got {initial_step}"),
            ));
        }
        let penalty = positive(file, "optimizer.penalty", o.penalty.unwrap_or(100.0))?;
        let tolerance = finite(file, "optimizer.tolerance", o.tolerance.unwrap_or(1e-6))?;
        if tolerance < 0.0 {
            return Err(refuse(file, "optimizer.tolerance", "must not be negative"));
        }
        if objective.is_empty() && monte_carlo.as_ref().is_none_or(|mc| mc.weight == 0.0) {
            return Err(refuse(
                file,
                "objective",
                "nothing to minimize: give [objective] weights or a monte_carlo.weight",
            ));
        }
        let preset = raw.preset.unwrap_or_else(|| "paper".to_string());
        Ok(Self {
            file: file.to_path_buf(),
            controller: raw.controller,
            system: raw.system.map(relative_to_spec),
            reference: raw.reference.unwrap_or_else(|| preset.clone()),
            preset,
            scenarios: raw.scenarios,
            stop_time: raw.stop_time,
            step_size: raw.step_size,
            parameters,
            objective,
            no_divergence: raw.constraints.no_divergence,
            relative,
            max,
            monte_carlo,
            optimizer: OptimizerSpec {
                max_evaluations,
                initial_step,
                penalty,
                tolerance,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenarios() -> Vec<String> {
        vec!["step".to_string(), "track-sine".to_string()]
    }

    #[test]
    fn metric_keys_select_scenarios_axes_and_metrics() {
        let s = scenarios();
        let all = MetricKey::parse("iae", &s).unwrap();
        assert!(all.selects("step", "psi.iae") && all.selects("track-sine", "phi.iae"));
        assert!(!all.selects("step", "psi.control_tv_per_second"));
        let axis = MetricKey::parse("phi.iae", &s).unwrap();
        assert!(axis.selects("step", "phi.iae") && !axis.selects("step", "psi.iae"));
        let one = MetricKey::parse("step:psi.overshoot_percent", &s).unwrap();
        assert!(one.selects("step", "psi.overshoot_percent"));
        assert!(!one.selects("track-sine", "psi.overshoot_percent"));
        let message = MetricKey::parse("track-square:iae", &s).unwrap_err();
        assert!(message.contains("not among"), "{message}");
        assert!(MetricKey::parse("psi.", &s).is_err());
        assert!(MetricKey::parse(".iae", &s).is_err());
    }

    fn parse(text: &str) -> Result<TuneSpec, String> {
        TuneSpec::parse(text, Path::new("t.toml")).map_err(|e| e.0)
    }

    const MINIMAL: &str = r#"
scenarios = ["step"]
[parameters."controller.W_h"]
low = 0.5
high = 3.0
[objective]
iae = 1.0
"#;

    #[test]
    fn a_minimal_spec_takes_the_defaults() {
        let spec = parse(MINIMAL).unwrap();
        assert_eq!(spec.preset, "paper");
        assert_eq!(spec.reference, "paper");
        assert!(spec.no_divergence);
        assert_eq!(spec.optimizer.max_evaluations, DEFAULT_MAX_EVALUATIONS);
        assert_eq!(spec.parameters[0].name, "controller.W_h");
        assert_eq!(spec.objective[0].0.metric, "iae");
    }

    #[test]
    fn bad_specs_are_refused_with_the_key() {
        let cases = [
            (MINIMAL.replace("[\"step\"]", "[]"), "scenarios"),
            (
                MINIMAL.replace("\"step\"", "\"hover\""),
                "no scenario \"hover\"",
            ),
            (
                MINIMAL.replace("high = 3.0", "high = 0.1"),
                "must be above low",
            ),
            (
                MINIMAL.replace("controller.W_h", "W_h"),
                "not a component.variable",
            ),
            (MINIMAL.replace("iae = 1.0", "\"x:iae\" = 1.0"), "not among"),
            (
                format!("{MINIMAL}\n[optimizer]\nmax_evaluations = 1\n"),
                "optimizer.max_evaluations",
            ),
            (
                format!("{MINIMAL}\n[optimizer]\nmethod = \"cma\"\n"),
                "optimizer.method",
            ),
            (format!("wat = 1\n{MINIMAL}"), "unknown field"),
            (MINIMAL.replace("iae = 1.0", ""), "nothing to minimize"),
            (
                MINIMAL.replace("high = 3.0", "high = 3.0\nstart = 4.0"),
                "outside",
            ),
        ];
        for (text, expected) in cases {
            let message = parse(&text).unwrap_err();
            assert!(message.contains(expected), "{expected}: {message}");
            assert!(!message.contains('\n'), "{message}");
        }
    }
}
