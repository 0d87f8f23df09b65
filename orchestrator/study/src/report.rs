//! The whole study as one self-contained HTML page: every scenario flown by every controller
//! found on the search path (each variant its study annotation declares, each preset its FMU
//! ships), the metrics tables, the overlays, the figure of every run, the paper's claims with
//! what the runs measure, and the provenance.
//!
//! Nothing here names a controller's code: the runs come from the systems found
//! ([`crate::locate::controllers`]); only the claims table names the paper's laws and its PID
//! comparison by their study names (`fisc:sign`, `pid`), and a claim whose runs are missing is
//! reported as not measured.
//!
//! The page has no script, no external style sheet, font or image: figures are inline PNG
//! (`data:` URLs), so it opens from a file with no network.

use std::fmt::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use cosim_master::Silent;

use crate::StudyError;
use crate::layout::SeriesRole;
use crate::locate;
use crate::metrics::AxisMetrics;
use crate::plot::{self, PanelGeometry};
use crate::run::{self, ControllerChoice, FmuInfo, StudyRequest, StudyRun};
use crate::scenarios::{Measures, SCENARIOS, Scenario};

mod files;
pub use files::{WrittenReport, write};

/// One run of the study.
#[derive(Clone, Debug)]
pub struct PlannedRun {
    pub scenario: &'static Scenario,
    pub controller: ControllerChoice,
    pub preset: String,
}

impl PlannedRun {
    /// `step fisc:sign paper`.
    pub fn key(&self) -> String {
        format!("{} {} {}", self.scenario.name, self.controller, self.preset)
    }
}

/// Every scenario x every controller on the search path x each of its variants x each of its
/// presets.
pub fn plan(search_dirs: &[PathBuf]) -> Result<Vec<PlannedRun>, StudyError> {
    let names = locate::controllers(&locate::search_path(search_dirs));
    if names.is_empty() {
        return Err(StudyError(
            "no study system (ce150-NAME.ssp) on the search path: run `cargo xtask fmus`, or \
             give --system-dir"
                .to_string(),
        ));
    }
    let mut choices: Vec<(ControllerChoice, Vec<String>)> = Vec::new();
    for name in names {
        let (layout, presets) = run::describe_controller(&name, search_dirs)?;
        let variants: Vec<Option<String>> = if layout.variants.is_empty() {
            vec![None]
        } else {
            layout
                .variants
                .iter()
                .map(|v| Some(v.name.clone()))
                .collect()
        };
        for variant in variants {
            choices.push((
                ControllerChoice {
                    name: name.clone(),
                    variant,
                },
                presets.clone(),
            ));
        }
    }
    let mut plan = Vec::new();
    for scenario in &SCENARIOS {
        for (controller, presets) in &choices {
            for preset in presets {
                plan.push(PlannedRun {
                    scenario,
                    controller: controller.clone(),
                    preset: preset.clone(),
                });
            }
        }
    }
    Ok(plan)
}

/// `f` over `items` on `jobs` threads, results in the order of `items`; `done` is called after
/// each item.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: impl Fn(&T) -> R + Sync,
    done: &(dyn Fn() + Sync),
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else {
                        break;
                    };
                    let result = f(item);
                    if let Ok(mut slots) = results.lock() {
                        slots[i] = Some(result);
                    }
                    done();
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect()
}

/// A finished run of the report with its figure.
pub struct ReportRun {
    pub planned: PlannedRun,
    pub study: StudyRun,
    /// The figure as PNG, and where its panels are.
    pub png: Vec<u8>,
    pub panels: Vec<PanelGeometry>,
}

/// An overlay of every controller on one scenario and preset.
pub struct Overlay {
    pub scenario: &'static str,
    pub preset: String,
    pub png: Vec<u8>,
    pub panels: Vec<PanelGeometry>,
}

/// The figure as PNG, also written to `dir/name.png`.
fn png(
    figure: &plot::Figure,
    dir: &std::path::Path,
    name: &str,
) -> Result<(Vec<u8>, Vec<PanelGeometry>), String> {
    let path = dir.join(format!("{name}.png"));
    let (bytes, panels) = figure.png()?;
    // Never through a symbolic link (the report's folder may hold one).
    crate::output::write_new_file(&path, &bytes).map_err(|e| e.to_string())?;
    Ok((bytes, panels))
}

/// A file name for a key: letters, digits and `-`.
fn file_name(key: &str) -> String {
    key.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

/// The work of a report: runs, then figures (each run's and the overlays).
pub struct ReportWork {
    pub runs: Vec<ReportRun>,
    pub overlays: Vec<Overlay>,
    /// Runs that could not be made: `(key, message)`.
    pub failures: Vec<(String, String)>,
}

/// Runs `plan` on `jobs` threads and draws every figure into `figures_dir`; `done` is called
/// after each of `plan.len()` runs and each figure (`figure_count(plan)` in all).
pub fn execute(
    plan: &[PlannedRun],
    search_dirs: &[PathBuf],
    figures_dir: &std::path::Path,
    jobs: usize,
    done: &(dyn Fn() + Sync),
) -> ReportWork {
    let studies = parallel_map(
        plan,
        jobs,
        |planned| {
            let request = StudyRequest {
                preset: planned.preset.clone(),
                search_dirs: search_dirs.to_vec(),
                ..StudyRequest::new(planned.scenario)
            }
            .with_controller(&planned.controller);
            run::run(&request, &mut Silent)
        },
        done,
    );
    let mut failures = Vec::new();
    let mut finished: Vec<(PlannedRun, StudyRun)> = Vec::new();
    for (planned, study) in plan.iter().zip(studies) {
        match study {
            Ok(study) => finished.push((planned.clone(), study)),
            Err(e) => failures.push((planned.key(), e.to_string())),
        }
    }
    // Figures: one per run, one overlay per scenario and preset.
    let mut groups: Vec<(&'static str, String)> = Vec::new();
    for (planned, _) in &finished {
        let group = (planned.scenario.name, planned.preset.clone());
        if !groups.contains(&group) {
            groups.push(group);
        }
    }
    enum Job {
        Run(usize),
        Overlay(usize),
    }
    let jobs_list: Vec<Job> = (0..finished.len())
        .map(Job::Run)
        .chain((0..groups.len()).map(Job::Overlay))
        .collect();
    let figures = parallel_map(
        &jobs_list,
        jobs,
        |job| match job {
            Job::Run(i) => {
                let (planned, study) = &finished[*i];
                let title = format!(
                    "{}: {}, preset {}",
                    planned.scenario.name,
                    study.label(),
                    planned.preset
                );
                let figure = plot::run_figure(
                    &title,
                    &study.layout.panels,
                    &|name| study.run.results.column(name),
                    &|name| study.start_value(name),
                )?;
                png(&figure, figures_dir, &file_name(&planned.key()))
            }
            Job::Overlay(g) => {
                let (scenario, preset) = &groups[*g];
                let members: Vec<&(PlannedRun, StudyRun)> = finished
                    .iter()
                    .filter(|(p, _)| p.scenario.name == *scenario && p.preset == *preset)
                    .collect();
                let labels: Vec<String> = members
                    .iter()
                    .map(|(p, _)| p.controller.to_string())
                    .collect();
                let overlay: Vec<plot::OverlayRun<'_>> = members
                    .iter()
                    .zip(&labels)
                    .map(|((_, study), label)| plot::OverlayRun {
                        label,
                        axes: &study.layout.axes,
                        columns: Box::new(|name| study.run.results.column(name)),
                        start_values: Box::new(|name| study.start_value(name)),
                    })
                    .collect();
                let figure = plot::overlay_figure(
                    &format!("{scenario}, preset {preset}: every controller"),
                    &overlay,
                )?;
                png(
                    &figure,
                    figures_dir,
                    &file_name(&format!("{scenario} {preset} overlay")),
                )
            }
        },
        done,
    );
    let mut runs = Vec::new();
    let mut overlays = Vec::new();
    let mut figures = figures.into_iter();
    for (planned, study) in finished {
        match figures.next() {
            Some(Ok((png, panels))) => runs.push(ReportRun {
                planned,
                study,
                png,
                panels,
            }),
            Some(Err(e)) => failures.push((planned.key(), e)),
            None => failures.push((planned.key(), "no figure".to_string())),
        }
    }
    for (scenario, preset) in groups {
        match figures.next() {
            Some(Ok((png, panels))) => overlays.push(Overlay {
                scenario,
                preset,
                png,
                panels,
            }),
            Some(Err(e)) => failures.push((format!("{scenario} {preset} overlay"), e)),
            None => {}
        }
    }
    ReportWork {
        runs,
        overlays,
        failures,
    }
}

/// How many times [`execute`] calls `done` for `plan`: each run, its figure, and one overlay
/// per scenario and preset.
pub fn step_count(plan: &[PlannedRun]) -> usize {
    let mut groups: Vec<(&str, &str)> = Vec::new();
    for p in plan {
        if !groups.contains(&(p.scenario.name, p.preset.as_str())) {
            groups.push((p.scenario.name, &p.preset));
        }
    }
    2 * plan.len() + groups.len()
}

/// What the runs say about one of the paper's claims.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    pub claim: String,
    /// The numbers, one item per run and axis.
    pub measured: Vec<String>,
    pub verdict: Verdict,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Supported,
    NotSupported,
    NotMeasured,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::NotSupported => "not supported",
            Verdict::NotMeasured => "not measured",
        }
    }
}

/// The FISC's laws and the PID by their study names (the claims are the paper's, about these).
const TAKAGI_SUGENO: &str = "fisc:takagi-sugeno";
const SIGN: &str = "fisc:sign";
const ZIEGLER_NICHOLS: &str = "pid";
/// The chattering claim holds when the sign law's TV(u)/s is at least this many times the
/// fuzzy law's.
const CHATTERING_RATIO: f64 = 100.0;
/// Overshoots within this many percentage points count as equal (FISC against PID).
const OVERSHOOT_TIE: f64 = 1.0;
/// The offset claim: steady-state error below this (rad).
const OFFSET_BOUND: f64 = 1e-3;
/// The preset `orchestrator tune` made for the FISC (tuning/fisc-tuned.toml).
const TUNED: &str = "tuned";
/// The tuned preset's TV(u)/s budget: this many times the paper preset's.
const TUNED_TV_FACTOR: f64 = 2.0;

fn find<'a>(
    runs: &'a [ReportRun],
    scenario: &str,
    controller: &str,
    preset: &str,
) -> Option<&'a ReportRun> {
    runs.iter().find(|r| {
        r.planned.scenario.name == scenario
            && r.planned.controller.to_string() == controller
            && r.planned.preset == preset
    })
}

fn presets_of(runs: &[ReportRun]) -> Vec<String> {
    let mut presets: Vec<String> = Vec::new();
    for r in runs {
        if !presets.contains(&r.planned.preset) {
            presets.push(r.planned.preset.clone());
        }
    }
    presets
}

fn verdict(measured_any: bool, all_hold: bool) -> Verdict {
    match (measured_any, all_hold) {
        (false, _) => Verdict::NotMeasured,
        (true, true) => Verdict::Supported,
        (true, false) => Verdict::NotSupported,
    }
}

fn opt(value: Option<f64>, unit: &str) -> String {
    value.map_or("never".to_string(), |v| format!("{v:.2} {unit}"))
}

/// The paper's claims, each with the numbers the runs give.
pub fn claims(runs: &[ReportRun]) -> Vec<Claim> {
    let presets = presets_of(runs);
    let mut claims = Vec::new();

    // 1. Chattering.
    let (mut measured, mut all, mut any) = (Vec::new(), true, false);
    for preset in &presets {
        if let (Some(fuzzy), Some(sign)) = (
            find(runs, "step", TAKAGI_SUGENO, preset),
            find(runs, "step", SIGN, preset),
        ) {
            for (f, s) in fuzzy.study.metrics.iter().zip(&sign.study.metrics) {
                let ratio = s.control_tv_per_s / f.control_tv_per_s;
                any = true;
                all &= ratio >= CHATTERING_RATIO;
                measured.push(format!(
                    "{preset}, {}: TV(u)/s sign {:.4} / Takagi-Sugeno {:.4} = {:.0}x",
                    f.axis, s.control_tv_per_s, f.control_tv_per_s, ratio
                ));
            }
        }
    }
    claims.push(Claim {
        claim: format!(
            "The fuzzy switching term removes the chattering of the sign law (step; TV(u)/s of \
             sign at least {CHATTERING_RATIO:.0}x that of Takagi-Sugeno)"
        ),
        measured,
        verdict: verdict(any, all),
    });

    // 2. Offset.
    let (mut measured, mut all, mut any) = (Vec::new(), true, false);
    for preset in &presets {
        if let Some(r) = find(runs, "step", TAKAGI_SUGENO, preset) {
            for m in &r.study.metrics {
                if let Some(e) = m.steady_state_error_rad {
                    any = true;
                    all &= e < OFFSET_BOUND;
                    measured.push(format!("{preset}, {}: {e:.2e} rad", m.axis));
                }
            }
        }
    }
    claims.push(Claim {
        claim: format!(
            "The integral sliding surface removes the steady-state offset (step, Takagi-Sugeno; \
             mean |e| over the last 5 s below {OFFSET_BOUND:.0e} rad)"
        ),
        measured,
        verdict: verdict(any, all),
    });

    // 3. Disturbance rejection.
    let (mut measured, mut all, mut any) = (Vec::new(), true, false);
    for scenario in SCENARIOS
        .iter()
        .filter(|s| matches!(s.measures, Measures::Disturbance { .. }))
    {
        for preset in &presets {
            if let Some(r) = find(runs, scenario.name, TAKAGI_SUGENO, preset) {
                for m in &r.study.metrics {
                    if let Some(d) = &m.disturbance {
                        any = true;
                        all &= d.recovery_time.is_some() && !m.diverged;
                        measured.push(format!(
                            "{} {preset}, {}: max deviation {:.4} rad, back within {:.3} rad \
                             after {}",
                            scenario.name,
                            m.axis,
                            d.max_deviation,
                            d.band,
                            opt(d.recovery_time, "s")
                        ));
                    }
                }
            }
        }
    }
    claims.push(Claim {
        claim: "The controller rejects the disturbances of Figs. 8-9 (Takagi-Sugeno; back \
                within 2 % of the step for good by t = 40 s)"
            .to_string(),
        measured,
        verdict: verdict(any, all),
    });

    // 4. Identifier.
    let (mut measured, mut all, mut any) = (Vec::new(), true, false);
    for preset in &presets {
        if let Some(r) = find(runs, "step", TAKAGI_SUGENO, preset) {
            let estimates = r
                .study
                .layout
                .panels
                .iter()
                .flat_map(|p| &p.series)
                .filter(|s| s.role == SeriesRole::Estimate);
            let mut parts = Vec::new();
            for series in estimates {
                let Some(values) = r.study.run.results.column(&series.column) else {
                    continue;
                };
                let (Some(first), Some(last)) = (values.first(), values.last()) else {
                    continue;
                };
                any = true;
                let finite = values.iter().all(|v| v.is_finite());
                let moved = values.iter().any(|v| v != first);
                all &= finite && moved;
                parts.push(format!(
                    "{} {:.3} -> {:.3}{}",
                    series.label,
                    first,
                    last,
                    if finite { "" } else { " (not finite)" }
                ));
            }
            if !parts.is_empty() {
                measured.push(format!("{preset}: {}", parts.join(", ")));
            }
        }
    }
    // Runs of controllers with an identifier (estimates in their figure) that diverged.
    let has_estimates = |r: &ReportRun| {
        r.study
            .layout
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .any(|s| s.role == SeriesRole::Estimate)
    };
    let diverged_fisc: Vec<String> = runs
        .iter()
        .filter(|r| has_estimates(r) && r.study.metrics.iter().any(|m| m.diverged))
        .map(|r| r.planned.key())
        .collect();
    if !diverged_fisc.is_empty() {
        measured.push(format!("runs that diverged: {}", diverged_fisc.join(", ")));
    }
    claims.push(Claim {
        claim: "The series-parallel identifier adapts its estimates online from the Jacobian \
                Ahat(0), and they stay bounded (step, Takagi-Sugeno; Ahat(0) -> Ahat(50 s))"
            .to_string(),
        measured,
        verdict: verdict(any, all),
    });

    // 5. FISC against Ziegler-Nichols.
    let (mut measured, mut all, mut any) = (Vec::new(), true, false);
    for preset in &presets {
        if let (Some(fisc), Some(pid)) = (
            find(runs, "step", TAKAGI_SUGENO, preset),
            find(runs, "step", ZIEGLER_NICHOLS, preset),
        ) {
            for (f, p) in fisc.study.metrics.iter().zip(&pid.study.metrics) {
                any = true;
                let better_iae = f.iae_rad_s < p.iae_rad_s;
                let better_overshoot = f.overshoot_percent.unwrap_or(f64::INFINITY)
                    <= p.overshoot_percent.unwrap_or(f64::INFINITY) + OVERSHOOT_TIE;
                all &= better_iae && better_overshoot;
                measured.push(format!(
                    "{preset}, {}: overshoot FISC {:.2} % vs PID {:.2} %, IAE {:.4} vs {:.4} rad s",
                    f.axis,
                    f.overshoot_percent.unwrap_or(f64::NAN),
                    p.overshoot_percent.unwrap_or(f64::NAN),
                    f.iae_rad_s,
                    p.iae_rad_s
                ));
            }
        }
    }
    claims.push(Claim {
        claim: format!(
            "The FISC outperforms the Ziegler-Nichols PID (step, Takagi-Sugeno against the PID: \
             smaller IAE, and an overshoot no more than {OVERSHOOT_TIE} percentage point above \
             the PID's, on both axes)"
        ),
        measured,
        verdict: verdict(any, all),
    });

    // 6. Not a claim of the paper: the paper preset on the square wave.
    let (mut measured, mut any) = (Vec::new(), false);
    let mut all = true;
    for preset in &presets {
        if let Some(r) = find(runs, "track-square", TAKAGI_SUGENO, preset) {
            any = true;
            let diverged = r.study.metrics.iter().any(|m| m.diverged);
            all &= !diverged;
            let worst = r
                .study
                .metrics
                .iter()
                .map(|m| m.max_abs_error_rad)
                .fold(0.0, f64::max);
            measured.push(format!(
                "{preset}: {} (max |e| {worst:.3} rad)",
                if diverged {
                    "diverged"
                } else {
                    "stays bounded"
                }
            ));
        }
    }
    claims.push(Claim {
        claim: "(Not claimed by the paper; docs/model.md section 5.8) Every preset keeps the loop \
                on the square wave of track-square (Takagi-Sugeno)"
            .to_string(),
        measured,
        verdict: verdict(any, all),
    });

    // 7. Not a claim of the paper: the tuned preset against paper, robust and the PID.
    let (mut measured, mut all, mut any) = (Vec::new(), true, false);
    for scenario in SCENARIOS {
        let Some(tuned) = find(runs, scenario.name, TAKAGI_SUGENO, TUNED) else {
            continue;
        };
        any = true;
        let diverged = |r: &ReportRun| r.study.metrics.iter().any(|m| m.diverged);
        all &= !diverged(tuned);
        let paper = find(runs, scenario.name, TAKAGI_SUGENO, "paper");
        let robust = find(runs, scenario.name, TAKAGI_SUGENO, "robust");
        let pid = find(runs, scenario.name, ZIEGLER_NICHOLS, "paper");
        for (i, t) in tuned.study.metrics.iter().enumerate() {
            fn axis_of(r: Option<&ReportRun>, i: usize) -> Option<&AxisMetrics> {
                r.and_then(|r| r.study.metrics.get(i))
            }
            let iae = |r: Option<&ReportRun>| {
                r.zip(axis_of(r, i)).map_or("-".to_string(), |(r, m)| {
                    format!(
                        "{:.4}{}",
                        m.iae_rad_s,
                        if diverged(r) { " (diverged)" } else { "" }
                    )
                })
            };
            let mut compared = "";
            if let (Some(p), Some(pm)) = (paper, axis_of(paper, i))
                && !diverged(p)
            {
                let holds = t.iae_rad_s <= pm.iae_rad_s
                    && t.control_tv_per_s <= TUNED_TV_FACTOR * pm.control_tv_per_s;
                all &= holds;
                compared = if holds { "" } else { " (goal missed)" };
            }
            measured.push(format!(
                "{} {}: IAE tuned {}{}, paper {}, robust {}, PID {}; TV(u)/s tuned {:.4}, paper {}",
                scenario.name,
                t.axis,
                iae(Some(tuned)),
                compared,
                iae(paper),
                iae(robust),
                iae(pid),
                t.control_tv_per_s,
                axis_of(paper, i).map_or("-".to_string(), |m| format!("{:.4}", m.control_tv_per_s)),
            ));
        }
        if diverged(tuned) {
            measured.push(format!("{}: tuned diverged", scenario.name));
        }
    }
    claims.push(Claim {
        claim: format!(
            "(Not claimed by the paper; docs/model.md section 5.10) The tuned preset keeps the loop \
             on all five scenarios, with an IAE no larger than the paper preset's and TV(u)/s at \
             most {TUNED_TV_FACTOR:.0}x the paper's on every axis of every scenario where the \
             paper preset does not diverge (Takagi-Sugeno; against robust and the PID for \
             comparison)"
        ),
        measured,
        verdict: verdict(any, all),
    });
    claims
}

/// Provenance of the report.
pub struct Provenance {
    pub tool: String,
    pub date_utc: String,
    pub step_sizes: Vec<f64>,
    pub algorithms: Vec<String>,
    pub fmus: Vec<FmuInfo>,
    pub wall_time_s: f64,
    pub jobs: usize,
}

impl Provenance {
    pub fn of(runs: &[ReportRun], tool: String, wall_time_s: f64, jobs: usize) -> Self {
        let mut step_sizes: Vec<f64> = Vec::new();
        let mut algorithms: Vec<String> = Vec::new();
        let mut fmus: Vec<FmuInfo> = Vec::new();
        for r in runs {
            let settings = &r.study.run.settings;
            if !step_sizes.contains(&settings.step_size) {
                step_sizes.push(settings.step_size);
            }
            let algorithm = format!("{:?}", settings.algorithm);
            if !algorithms.contains(&algorithm) {
                algorithms.push(algorithm);
            }
            for fmu in &r.study.fmus {
                if !fmus.iter().any(|f| f.guid == fmu.guid) {
                    fmus.push(fmu.clone());
                }
            }
        }
        Self {
            tool,
            date_utc: utc_now(),
            step_sizes,
            algorithms,
            fmus,
            wall_time_s,
            jobs,
        }
    }
}

/// The current date and time, UTC, ISO 8601 (civil from days: H. Hinnant's algorithm).
pub fn utc_now() -> String {
    let seconds = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rest) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rest / 3600,
        rest % 3600 / 60,
        rest % 60
    )
}

/// Standard base64 (RFC 4648) of `bytes`.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> (18 - 6 * k) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// `text` safe in HTML text and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn number(value: Option<f64>, decimals: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:.decimals$}"),
        Some(_) => "non-finite".to_string(),
        None => "-".to_string(),
    }
}

/// The scenario's own metrics of one axis, as table cells.
fn scenario_cells(measures: Measures, m: &AxisMetrics) -> Vec<String> {
    match measures {
        Measures::Step => vec![
            number(m.overshoot_percent, 2),
            number(m.rise_time_s, 3),
            number(m.settling_time_s, 3),
            m.steady_state_error_rad
                .map_or("-".to_string(), |e| format!("{e:.2e}")),
        ],
        Measures::Disturbance { .. } => vec![
            number(m.disturbance.as_ref().map(|d| d.max_deviation), 4),
            m.disturbance.as_ref().map_or("-".to_string(), |d| {
                d.recovery_time
                    .map_or("not back".to_string(), |t| format!("{t:.3}"))
            }),
        ],
        Measures::Tracking { .. } => {
            let t = m.tracking.as_ref();
            let mut cells = vec![
                number(t.map(|t| t.rms_error_rad), 4),
                number(t.map(|t| t.max_abs_error_rad), 4),
            ];
            if let Some(t) = t.filter(|t| !t.segments.is_empty()) {
                cells.push(
                    t.segments
                        .iter()
                        .map(|s| {
                            format!(
                                "{:.0}-{:.0} s: {}",
                                s.start_s,
                                s.end_s,
                                number(Some(s.max_abs_error_rad), 3)
                            )
                        })
                        .collect::<Vec<_>>()
                        .join("<br>"),
                );
            }
            cells
        }
    }
}

fn scenario_headers(scenario: &Scenario) -> Vec<&'static str> {
    match scenario.measures {
        Measures::Step => vec!["overshoot %", "rise s", "settling s", "steady-state e rad"],
        Measures::Disturbance { .. } => vec!["max deviation rad", "recovery s"],
        Measures::Tracking { segment, .. } => {
            let mut h = vec!["RMS e rad (t >= 10 s)", "max |e| rad"];
            if segment.is_some() {
                h.push("max |e| per segment");
            }
            h
        }
    }
}

/// Where an image's panels are, for the browser test: `x0,y0,x1,y1` per panel, `;`-separated.
fn panel_attribute(panels: &[PanelGeometry]) -> String {
    panels
        .iter()
        .map(|g| {
            let (x0, y0, x1, y1) = g.plot_area;
            format!("{x0},{y0},{x1},{y1}")
        })
        .collect::<Vec<_>>()
        .join(";")
}

fn image(png: &[u8], panels: &[PanelGeometry], alt: &str) -> String {
    format!(
        "<img class=\"figure\" alt=\"{}\" data-panels=\"{}\" src=\"data:image/png;base64,{}\">",
        escape(alt),
        panel_attribute(panels),
        base64(png)
    )
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em auto;padding:0 1.5em;max-width:1650px;color:#222;line-height:1.35}\
h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:1.6em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}\
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:right;vertical-align:top}\
th{background:#f2f2f2}td.text,th.text{text-align:left}\
.supported{background:#e6f3ec}.not-supported{background:#fbe9df}.not-measured{background:#f2f2f2}\
.diverged{background:#fbe9df;font-weight:bold}\
img.figure{width:100%;max-width:1600px;border:1px solid #ddd;margin:.4em 0}\
details{margin:.3em 0}summary{cursor:pointer}code{background:#f4f4f4;padding:0 .2em}";

/// The report page.
pub fn html(work: &ReportWork, provenance: &Provenance) -> String {
    let runs = &work.runs;
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>CE150 study report</title><style>{STYLE}</style></head><body>\n\
         <h1>CE150 helicopter: the FISC study</h1>\n<p>{} runs ({} scenarios, every controller \
         variant and preset) made by {} on {} in {:.1} s on {} threads. Metrics and claims: \
         README section \"Metrics\", docs/model.md sections 8-9.</p>\n",
        runs.len(),
        SCENARIOS.len(),
        escape(&provenance.tool),
        escape(&provenance.date_utc),
        provenance.wall_time_s,
        provenance.jobs
    );
    let diverged: Vec<String> = runs
        .iter()
        .filter(|r| r.study.metrics.iter().any(|m| m.diverged))
        .map(|r| r.planned.key())
        .collect();
    if !diverged.is_empty() {
        let _ = writeln!(
            out,
            "<p class=\"diverged\">Diverged runs: {}</p>",
            escape(&diverged.join(", "))
        );
    }
    if !work.failures.is_empty() {
        out.push_str("<h2>Runs that failed</h2><ul>");
        for (key, message) in &work.failures {
            let _ = write!(
                out,
                "<li><code>{}</code>: {}</li>",
                escape(key),
                escape(message)
            );
        }
        out.push_str("</ul>\n");
    }

    out.push_str(
        "<h2 id=\"claims\">The paper's claims</h2>\n<table id=\"claims-table\"><tr>\
         <th class=\"text\">claim</th><th class=\"text\">verdict</th>\
         <th class=\"text\">measured</th></tr>\n",
    );
    for claim in claims(runs) {
        let class = claim.verdict.text().replace(' ', "-");
        let _ = writeln!(
            out,
            "<tr class=\"{class}\"><td class=\"text\">{}</td><td class=\"text\">{}</td>\
             <td class=\"text\">{}</td></tr>",
            escape(&claim.claim),
            claim.verdict.text(),
            claim
                .measured
                .iter()
                .map(|m| escape(m))
                .collect::<Vec<_>>()
                .join("<br>")
        );
    }
    out.push_str("</table>\n");

    out.push_str("<h2 id=\"metrics\">Metrics by scenario</h2>\n");
    for scenario in &SCENARIOS {
        let rows: Vec<&ReportRun> = runs
            .iter()
            .filter(|r| r.planned.scenario.name == scenario.name)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let headers = scenario_headers(scenario);
        let _ = write!(
            out,
            "<h3>{}</h3><p>{}</p><table class=\"metrics\"><tr><th class=\"text\">controller</th>\
             <th class=\"text\">preset</th><th class=\"text\">axis</th>",
            escape(scenario.name),
            escape(scenario.description)
        );
        for h in headers
            .iter()
            .chain(&["IAE rad s", "TV(u)/s", "at a limit %", "diverged"])
        {
            let _ = write!(out, "<th>{h}</th>");
        }
        out.push_str("</tr>\n");
        for r in rows {
            for m in &r.study.metrics {
                let _ = write!(
                    out,
                    "<tr{}><td class=\"text\">{}</td><td class=\"text\">{}</td><td class=\"text\">{}</td>",
                    if m.diverged {
                        " class=\"diverged\""
                    } else {
                        ""
                    },
                    escape(&r.planned.controller.to_string()),
                    escape(&r.planned.preset),
                    escape(&m.axis)
                );
                for cell in scenario_cells(scenario.measures, m) {
                    let _ = write!(out, "<td>{cell}</td>");
                }
                let _ = writeln!(
                    out,
                    "<td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    number(Some(m.iae_rad_s), 4),
                    number(Some(m.control_tv_per_s), 4),
                    number(m.at_limit_fraction.map(|f| 100.0 * f), 1),
                    if m.diverged { "yes" } else { "no" }
                );
            }
        }
        out.push_str("</table>\n");
    }

    out.push_str("<h2 id=\"overlays\">Every controller on one scenario</h2>\n");
    for overlay in &work.overlays {
        let _ = writeln!(
            out,
            "<h3>{}, preset {}</h3>{}",
            escape(overlay.scenario),
            escape(&overlay.preset),
            image(
                &overlay.png,
                &overlay.panels,
                &format!("{} {} overlay", overlay.scenario, overlay.preset)
            )
        );
    }

    out.push_str("<h2 id=\"runs\">Every run</h2>\n");
    for r in runs {
        let key = r.planned.key();
        let _ = writeln!(
            out,
            "<details><summary>{}{}</summary>{}</details>",
            escape(&key),
            if r.study.metrics.iter().any(|m| m.diverged) {
                " (diverged)"
            } else {
                ""
            },
            image(&r.png, &r.panels, &key)
        );
    }

    out.push_str("<h2 id=\"provenance\">Provenance</h2>\n<table><tr><th class=\"text\">item</th><th class=\"text\">value</th></tr>");
    let steps: Vec<String> = provenance
        .step_sizes
        .iter()
        .map(|h| format!("{h} s"))
        .collect();
    for (item, value) in [
        ("tool", provenance.tool.clone()),
        ("date (UTC)", provenance.date_utc.clone()),
        ("communication step h", steps.join(", ")),
        ("master algorithm", provenance.algorithms.join(", ")),
    ] {
        let _ = write!(
            out,
            "<tr><td class=\"text\">{}</td><td class=\"text\">{}</td></tr>",
            escape(item),
            escape(&value)
        );
    }
    out.push_str("</table>\n<table><tr><th class=\"text\">component</th><th class=\"text\">model</th><th class=\"text\">GUID</th><th class=\"text\">generated by</th></tr>");
    for fmu in &provenance.fmus {
        let _ = write!(
            out,
            "<tr><td class=\"text\">{}</td><td class=\"text\">{}</td><td class=\"text\"><code>{}</code></td><td class=\"text\">{}</td></tr>",
            escape(&fmu.component),
            escape(&fmu.model_name),
            escape(&fmu.guid),
            escape(fmu.generation_tool.as_deref().unwrap_or("-"))
        );
    }
    out.push_str("</table>\n</body></html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn escaping() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
    }

    #[test]
    fn parallel_map_keeps_the_order() {
        let items: Vec<usize> = (0..50).collect();
        let count = AtomicUsize::new(0);
        let out = parallel_map(&items, 3, |i| i * 2, &|| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(out, items.iter().map(|i| i * 2).collect::<Vec<_>>());
        assert_eq!(count.load(Ordering::Relaxed), 50);
    }

    #[test]
    fn the_date_is_iso_8601() {
        let date = utc_now();
        assert_eq!(date.len(), 20, "{date}");
        assert!(date.starts_with("20") && date.ends_with('Z'));
    }
}
