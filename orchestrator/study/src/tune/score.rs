//! The score of one candidate: the objective (a weighted sum of metrics, each divided by the
//! reference preset's value on the same scenario and axis), the constraint violation (zero when
//! every constraint holds) and the penalized total the optimizer minimizes,
//! `objective + penalty * violation`. Pure functions of the runs' outcomes, so that the rules
//! are tested without running anything.

use crate::sweep::RunStatus;

use super::spec::{MetricKey, TuneSpec};

/// What a metric that a run does not have (a failed run, a step metric that never happened)
/// adds to the objective per unit of weight, and to the violation: as bad as ten times the
/// reference.
pub const MISSING_METRIC: f64 = 10.0;

/// One scenario's run.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioOutcome {
    pub scenario: String,
    pub status: RunStatus,
    pub message: String,
    /// `(axis.metric, value)`, the sweep table's columns.
    pub metrics: Vec<(String, Option<f64>)>,
}

impl ScenarioOutcome {
    /// The value of column `axis.metric`, if the run has it.
    pub fn metric(&self, column: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|(name, _)| name == column)
            .and_then(|(_, v)| *v)
    }
}

/// Everything one candidate's runs gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// In the spec's scenario order.
    pub scenarios: Vec<ScenarioOutcome>,
    /// The Monte Carlo sample's pass rate (the sweep spec's `[pass]`), if there is one.
    pub pass_rate: Option<f64>,
}

/// The score of an outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Score {
    pub objective: f64,
    /// The sum of the constraints' normalized excesses; 0 when feasible.
    pub violation: f64,
    /// `objective + penalty * violation`.
    pub total: f64,
    /// One phrase per violated constraint.
    pub violated: Vec<String>,
}

impl Score {
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }

    /// `every constraint met`, or `violated: ` and the violated constraints.
    pub fn verdict(&self) -> String {
        if self.feasible() {
            "every constraint met".to_string()
        } else {
            format!("violated: {}", self.violated.join("; "))
        }
    }
}

/// The reference's value of `column` on `scenario`, where the reference ran without diverging
/// and the value is finite.
fn reference_value(reference: Option<&Outcome>, scenario: &str, column: &str) -> Option<f64> {
    let run = reference?
        .scenarios
        .iter()
        .find(|s| s.scenario == scenario && s.status == RunStatus::Ok)?;
    run.metric(column).filter(|v| v.is_finite())
}

/// The `(scenario, column)` pairs `key` selects in `outcome`.
fn selected<'a>(
    outcome: &'a Outcome,
    key: &'a MetricKey,
) -> impl Iterator<Item = (&'a ScenarioOutcome, &'a str)> + 'a {
    outcome.scenarios.iter().flat_map(move |run| {
        run.metrics
            .iter()
            .filter(move |(column, _)| key.selects(&run.scenario, column))
            .map(move |(column, _)| (run, column.as_str()))
    })
}

/// Scores `outcome` against `spec` and the reference's outcome (`None` while the reference
/// itself is scored: no normalization, no relative constraints).
pub fn score(spec: &TuneSpec, outcome: &Outcome, reference: Option<&Outcome>) -> Score {
    let mut objective = 0.0;
    for (key, weight) in &spec.objective {
        for (run, column) in selected(outcome, key) {
            let term = match run.metric(column) {
                None => MISSING_METRIC,
                Some(v) => match reference_value(reference, &run.scenario, column) {
                    Some(r) if r > 0.0 => v / r,
                    _ => v,
                },
            };
            objective += weight * term;
        }
    }
    let mut violation = 0.0;
    let mut violated = Vec::new();
    if spec.no_divergence {
        for run in &outcome.scenarios {
            if run.status != RunStatus::Ok {
                violation += 1.0;
                violated.push(format!("{} {}", run.scenario, run.status.as_str()));
            }
        }
    }
    // A constraint `value <= limit`: the excess relative to the limit's size.
    let mut check = |what: String, value: Option<f64>, limit: f64| match value {
        None => {
            violation += 1.0;
            violated.push(format!("{what}: no value"));
        }
        Some(v) if v > limit => {
            violation += (v - limit) / limit.abs().max(1e-9);
            violated.push(format!("{what} = {v:.6} > {limit:.6}"));
        }
        Some(_) => {}
    };
    for (key, factor) in &spec.relative {
        for (run, column) in selected(outcome, key) {
            if let Some(r) = reference_value(reference, &run.scenario, column) {
                check(
                    format!("{}:{column} (<= {factor} x reference)", run.scenario),
                    run.metric(column),
                    factor * r,
                );
            }
        }
    }
    for (key, bound) in &spec.max {
        for (run, column) in selected(outcome, key) {
            check(
                format!("{}:{column}", run.scenario),
                run.metric(column),
                *bound,
            );
        }
    }
    if let (Some(mc), Some(rate)) = (&spec.monte_carlo, outcome.pass_rate) {
        objective += mc.weight * (1.0 - rate);
        let reference_rate = reference.and_then(|r| r.pass_rate);
        if let (true, Some(wanted)) = (mc.at_least_reference, reference_rate)
            && rate < wanted
        {
            violation += (wanted - rate) / wanted.max(1.0 / mc.samples as f64);
            violated.push(format!(
                "Monte Carlo pass rate {rate:.4} < reference {wanted:.4}"
            ));
        }
    }
    Score {
        objective,
        violation,
        total: objective + spec.optimizer.penalty * violation,
        violated,
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn spec(extra: &str) -> TuneSpec {
        let text = format!(
            "scenarios = [\"step\", \"track-square\"]\n\
             [parameters.\"controller.W_h\"]\nlow = 0.5\nhigh = 3.0\n{extra}"
        );
        TuneSpec::parse(&text, Path::new("t.toml")).unwrap()
    }

    fn run(
        scenario: &str,
        status: RunStatus,
        psi_iae: f64,
        phi_iae: Option<f64>,
    ) -> ScenarioOutcome {
        ScenarioOutcome {
            scenario: scenario.to_string(),
            status,
            message: String::new(),
            metrics: vec![
                ("psi.iae".to_string(), Some(psi_iae)),
                ("phi.iae".to_string(), phi_iae),
                ("psi.control_tv_per_second".to_string(), Some(0.01)),
            ],
        }
    }

    fn outcome(runs: Vec<ScenarioOutcome>) -> Outcome {
        Outcome {
            scenarios: runs,
            pass_rate: None,
        }
    }

    #[test]
    fn the_objective_is_normalized_by_the_reference_where_it_ran() {
        let spec = spec("[objective]\niae = 1.0\n[constraints]\nno_divergence = false\n");
        let reference = outcome(vec![
            run("step", RunStatus::Ok, 2.0, Some(0.5)),
            run("track-square", RunStatus::Diverged, 3.0, Some(600.0)),
        ]);
        let candidate = outcome(vec![
            run("step", RunStatus::Ok, 1.0, Some(0.5)),
            run("track-square", RunStatus::Ok, 3.0, Some(6.0)),
        ]);
        let s = score(&spec, &candidate, Some(&reference));
        // step: 1/2 + 0.5/0.5; track-square (reference diverged): raw 3 + 6.
        assert_eq!(s.objective, 0.5 + 1.0 + 3.0 + 6.0);
        assert!(s.feasible());
        assert_eq!(s.total, s.objective);
        // Without a reference: raw values.
        assert_eq!(
            score(&spec, &candidate, None).objective,
            1.0 + 0.5 + 3.0 + 6.0
        );
    }

    #[test]
    fn divergence_relative_and_absolute_limits_are_violations() {
        let spec = spec(
            "[objective]\n\"psi.iae\" = 1.0\n[constraints.relative]\niae = 1.0\n\
             [constraints.max]\n\"step:psi.control_tv_per_second\" = 0.005\n\
             [optimizer]\npenalty = 10.0\n",
        );
        let reference = outcome(vec![
            run("step", RunStatus::Ok, 2.0, Some(0.5)),
            run("track-square", RunStatus::Diverged, 3.0, Some(600.0)),
        ]);
        let candidate = outcome(vec![
            run("step", RunStatus::Ok, 3.0, None),
            run("track-square", RunStatus::Diverged, 3.0, Some(6.0)),
        ]);
        let s = score(&spec, &candidate, Some(&reference));
        // Diverged track-square: 1. step psi.iae 3 > 2: 0.5. step phi.iae missing: 1.
        // track-square is not compared (the reference diverged there). TV 0.01 > 0.005: 1.
        assert_eq!(s.violation, 1.0 + 0.5 + 1.0 + 1.0);
        assert_eq!(s.violated.len(), 4, "{:?}", s.violated);
        assert_eq!(s.objective, 3.0 / 2.0 + 3.0);
        assert_eq!(s.total, s.objective + 10.0 * s.violation);
    }

    #[test]
    fn a_missing_metric_counts_as_ten_references() {
        let spec = spec("[objective]\n\"phi.iae\" = 2.0\n");
        let candidate = outcome(vec![
            run("step", RunStatus::Failed, 0.0, None),
            run("track-square", RunStatus::Ok, 3.0, Some(6.0)),
        ]);
        let s = score(&spec, &candidate, None);
        assert_eq!(s.objective, 2.0 * MISSING_METRIC + 2.0 * 6.0);
        assert_eq!(s.violation, 1.0);
    }
}
