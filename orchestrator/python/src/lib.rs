//! The orchestrator from Python: one function per command of the command line that a Python
//! user calls (`run`, `scenario`, `compare`, `report`, `sweep`, `linearize`, `tune`), each
//! calling the same study
//! function the command calls, and the study's search path. The thin Python package
//! `ce150_orchestrator` wraps these into NumPy arrays and pandas DataFrames, with the
//! docstrings and type hints.
//!
//! Results cross as raw little-endian f64 bytes per column (read back with `numpy.frombuffer`,
//! bit for bit), the sweep and tuning tables as the CSV bytes the command writes (the same
//! writer) and linear models as the JSON text the command writes (shortest round-trip
//! numbers), so Python sees exactly what the command line writes. Runs release the GIL. An error is an
//! `OrchestratorError` (a `ValueError`) with the command line's one-line message.
//!
//! The package declares its own data folder (the FMUs and systems the wheel ships) as the
//! study's installed folder (`ce150_study::locate::set_installed_dirs`), so the search path is
//! `system_dirs`, the package's data, the current folder; never the interpreter's folder.
//!
//! A new command of the command line that Python users call gets a `#[pyfunction]` here calling the study function the command calls, registered in
//! `_native`, and a wrapper with its docstring in `python/ce150_orchestrator/__init__.py`
//! (`tests/test_python_package.py` checks that every command has one or is listed as
//! command-line only).

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use ce150_study::metrics::{self, AxisMetrics};
use ce150_study::run::{self, ControllerChoice, StudyRequest, SystemChoice};
use ce150_study::scenarios::{self, Scenario};
use ce150_study::sweep::{self, Sweep, SweepOptions, SweepSpec};
use ce150_study::tune::{TuneOptions, TuneSpec, Tuner};
use ce150_study::{bode, compare, locate, report};
use cosim_master::session::{self, OpenSystem, Silent};
use cosim_master::{Results, Signals};
use fmi_import::FmuOptions;
use linear_analysis::system::{self as linear, LinearizeRequest, ZieglerNicholsRequest};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

create_exception!(
    ce150_orchestrator,
    OrchestratorError,
    PyValueError,
    "A command that failed, with the command line's one-line message."
);

/// The last prepared sweep of this process, by (spec text, file, system folders): the chunks of
/// a distributed sweep that land on the same worker open the system and load the FMU
/// libraries once, not once per chunk.
type PreparedKey = (String, String, Vec<PathBuf>);
static PREPARED: Mutex<Option<(PreparedKey, Arc<Sweep>)>> = Mutex::new(None);

fn prepared(
    text: &str,
    file: &str,
    system_dirs: Vec<PathBuf>,
) -> Result<Arc<Sweep>, ce150_study::StudyError> {
    let key = (text.to_string(), file.to_string(), system_dirs);
    if let Ok(cache) = PREPARED.lock()
        && let Some((cached, sweep)) = cache.as_ref()
        && *cached == key
    {
        return Ok(Arc::clone(sweep));
    }
    let spec = SweepSpec::parse(text, &PathBuf::from(file))?;
    let options = SweepOptions {
        search_dirs: key.2.clone(),
        ..SweepOptions::default()
    };
    let sweep = Arc::new(Sweep::prepare(spec, &options)?);
    if let Ok(mut cache) = PREPARED.lock() {
        *cache = Some((key, Arc::clone(&sweep)));
    }
    Ok(sweep)
}

/// The command line's one-line message as an `OrchestratorError`.
fn error(e: impl std::fmt::Display) -> PyErr {
    OrchestratorError::new_err(ce150_study::one_line(&e.to_string()))
}

/// Every column as `(names, bytes)`: each column's f64 values as little-endian bytes.
fn columns(py: Python<'_>, results: &Results) -> PyResult<Py<PyDict>> {
    let out = PyDict::new(py);
    for name in results.names() {
        let Some(values) = results.column(name) else {
            continue;
        };
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        out.set_item(name, PyBytes::new(py, &bytes))?;
    }
    Ok(out.unbind())
}

/// `{axis: {metric: value}}` with the metrics of `scenario` (the sweep table's names).
fn metrics_dict(py: Python<'_>, axes: &[AxisMetrics], scenario: &Scenario) -> PyResult<Py<PyDict>> {
    let out = PyDict::new(py);
    for axis in axes {
        let values = PyDict::new(py);
        for (metric, value) in sweep::axis_metric_values(axis, Some(scenario.measures)) {
            values.set_item(metric, value)?;
        }
        out.set_item(&axis.axis, values)?;
    }
    Ok(out.unbind())
}

/// The command line's divergence warning of a run, without the exit code: `WHAT diverged (WHY)`.
fn divergence(what: &str, axes: &[AxisMetrics]) -> Option<String> {
    metrics::divergence(axes).map(|why| format!("{what} diverged ({why})"))
}

/// The options `scenario` and `compare` share (the commands' study and run options), as a dict
/// of the Python wrappers (`_study_options`).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct StudyOptions {
    preset: Option<String>,
    start_values: Vec<String>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    system_dirs: Vec<PathBuf>,
}

impl StudyOptions {
    /// The request of scenario `name` with these options, as the command line makes it.
    fn request(self, name: &str) -> PyResult<(&'static Scenario, StudyRequest)> {
        let scenario = scenarios::find(name).map_err(error)?;
        let mut request = StudyRequest::new(scenario);
        if let Some(preset) = self.preset {
            request.preset = preset;
        }
        request.start_values = self.start_values;
        request.stop_time = self.stop_time;
        request.step_size = self.step_size;
        request.search_dirs = self.system_dirs;
        Ok((scenario, request))
    }
}

/// Declares the package's own folders (its data) as the study's installed folders, in place of
/// the executable's (the interpreter's); called once when the package is imported.
#[pyfunction]
fn set_installed_dirs(dirs: Vec<PathBuf>) -> PyResult<()> {
    locate::set_installed_dirs(dirs).map_err(error)
}

/// The folders searched for systems and FMUs: `system_dirs`, the installed folders, `.`.
#[pyfunction]
#[pyo3(signature = (system_dirs=Vec::new()))]
fn search_path(system_dirs: Vec<PathBuf>) -> Vec<PathBuf> {
    locate::search_path(&system_dirs)
}

/// The system file of controller `controller` on the search path.
#[pyfunction]
#[pyo3(signature = (controller, system_dirs=Vec::new()))]
fn find_system(controller: &str, system_dirs: Vec<PathBuf>) -> PyResult<PathBuf> {
    locate::find_system(controller, &locate::search_path(&system_dirs)).map_err(error)
}

/// The controllers whose systems are on the search path, sorted.
#[pyfunction]
#[pyo3(signature = (system_dirs=Vec::new()))]
fn controllers(system_dirs: Vec<PathBuf>) -> Vec<String> {
    locate::controllers(&locate::search_path(&system_dirs))
}

/// Runs an SSP system (.ssd or .ssp) like `orchestrator run`: `start_values` are
/// `component.variable=value` texts; returns `{column: bytes}`.
#[pyfunction]
#[pyo3(signature = (system, start_values=Vec::new(), stop_time=None, step_size=None, fmu_dirs=Vec::new(), input_file=None))]
fn run_system(
    py: Python<'_>,
    system: PathBuf,
    start_values: Vec<String>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    fmu_dirs: Vec<PathBuf>,
    input_file: Option<PathBuf>,
) -> PyResult<Py<PyDict>> {
    let results = py
        .allow_threads(|| {
            let locator = session::locator(&[], fmu_dirs)?;
            let mut open = OpenSystem::open(&system, &locator)?;
            open.apply_start_values(&start_values, "start_values")?;
            let mut signals = Signals::new();
            session::add_input_file(&mut signals, input_file.as_deref())?;
            let settings = open.settings(stop_time, step_size, None)?;
            open.run(signals, settings, false, &mut Silent)
                .map(|run| run.results)
        })
        .map_err(error)?;
    columns(py, &results)
}

/// Flies scenario `name` like `orchestrator scenario`; returns `({column: bytes}, {axis:
/// {metric: value}}, divergence warning or None)`.
#[pyfunction]
#[pyo3(signature = (name, options, controller=None, system=None))]
fn scenario(
    py: Python<'_>,
    name: &str,
    options: StudyOptions,
    controller: Option<String>,
    system: Option<PathBuf>,
) -> PyResult<(Py<PyDict>, Py<PyDict>, Option<String>)> {
    let (scenario, mut request) = options.request(name)?;
    if let Some(controller) = controller {
        let choice: ControllerChoice = controller.parse().map_err(error)?;
        request = request.with_controller(&choice);
    }
    if let Some(system) = system {
        request.system = SystemChoice::File(system);
    }
    let study = py
        .allow_threads(|| run::run(&request, &mut Silent))
        .map_err(error)?;
    let warning = divergence(
        &format!("{} on {}", study.label(), scenario.name),
        &study.metrics,
    );
    Ok((
        columns(py, &study.run.results)?,
        metrics_dict(py, &study.metrics, scenario)?,
        warning,
    ))
}

/// One controller of a comparison: `(label, {column: bytes}, {axis: {metric: value}},
/// divergence warning or None)`.
type ComparedRun = (String, Py<PyDict>, Py<PyDict>, Option<String>);

/// Flies scenario `name` with each of `controllers` (none: the FISC and the PID) like
/// `orchestrator compare`; returns one [`ComparedRun`] per controller, in order.
#[pyfunction]
#[pyo3(signature = (name, options, controllers=Vec::new()))]
fn compare_runs(
    py: Python<'_>,
    name: &str,
    options: StudyOptions,
    controllers: Vec<String>,
) -> PyResult<Vec<ComparedRun>> {
    let (scenario, mut base) = options.request(name)?;
    // Every run's recorded columns come back as arrays.
    base.keep_recorded = true;
    let choices = compare::choices(&controllers).map_err(error)?;
    let runs = py
        .allow_threads(|| {
            choices
                .iter()
                .map(|choice| compare::fly(&base, choice, &mut Silent))
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(error)?;
    choices
        .iter()
        .zip(&runs)
        .map(|(choice, study)| {
            let label = choice.to_string();
            let warning = divergence(&format!("{label} on {}", scenario.name), &study.metrics);
            Ok((
                label,
                columns(py, &study.run.results)?,
                metrics_dict(py, &study.metrics, scenario)?,
                warning,
            ))
        })
        .collect()
}

/// Writes the whole study's report into `output_dir` like `orchestrator report`; returns
/// `{"index", "metrics", "runs", "figures", "jobs", "seconds", "diverged": [(key, why)]}`.
/// Runs that failed are an error after the report is written (as the command's).
#[pyfunction]
#[pyo3(signature = (output_dir, jobs=None, system_dirs=Vec::new()))]
fn write_report(
    py: Python<'_>,
    output_dir: PathBuf,
    jobs: Option<usize>,
    system_dirs: Vec<PathBuf>,
) -> PyResult<Py<PyDict>> {
    let jobs = ce150_study::jobs::worker_threads(jobs, "jobs").map_err(error)?;
    let tool = format!("ce150-orchestrator {} (Python)", env!("CARGO_PKG_VERSION"));
    let written = py
        .allow_threads(|| report::write(&output_dir, &system_dirs, jobs, tool, &|_, _| {}))
        .map_err(error)?;
    if let Some(failure) = written.failure() {
        return Err(error(failure));
    }
    let out = PyDict::new(py);
    out.set_item("index", &written.index)?;
    out.set_item("metrics", &written.metrics)?;
    out.set_item("runs", written.work.runs.len())?;
    out.set_item(
        "figures",
        written.work.runs.len() + written.work.overlays.len(),
    )?;
    out.set_item("jobs", written.jobs)?;
    out.set_item("seconds", written.elapsed.as_secs_f64())?;
    out.set_item("diverged", written.diverged())?;
    Ok(out.unbind())
}

/// Runs sweep spec `spec` (TOML text; `file` names it in messages and anchors relative paths),
/// or only `count` runs from `first`; returns the table as CSV bytes (with its header) and the
/// number of runs of the whole spec.
#[pyfunction]
#[pyo3(signature = (spec, file="<spec>".to_string(), first=None, count=None, jobs=None, system_dirs=Vec::new(), trajectories=false))]
#[allow(clippy::too_many_arguments)]
fn sweep_csv(
    py: Python<'_>,
    spec: &str,
    file: String,
    first: Option<usize>,
    count: Option<usize>,
    jobs: Option<usize>,
    system_dirs: Vec<PathBuf>,
    trajectories: bool,
) -> PyResult<(Py<PyBytes>, Option<Py<PyBytes>>, usize)> {
    // The command line's rule for --jobs (1 to ce150_study::jobs::MAX_JOBS).
    let jobs = match jobs {
        Some(n) => Some(ce150_study::jobs::worker_threads(Some(n), "jobs").map_err(error)?),
        None => None,
    };
    let (table, traj, runs) = py
        .allow_threads(|| {
            let prepared = prepared(spec, &file, system_dirs)?;
            let mut options = SweepOptions {
                jobs,
                ..SweepOptions::default()
            };
            let runs = prepared.runs();
            if first.is_some() || count.is_some() {
                let first = first.unwrap_or(0);
                options.range = Some((first, count.unwrap_or(runs.saturating_sub(first))));
            }
            let mut table = Vec::new();
            let mut traj = Vec::new();
            let want_traj = trajectories && !prepared.trajectory_columns.is_empty();
            prepared.run(
                &options,
                &mut table,
                want_traj.then_some(&mut traj as &mut dyn std::io::Write),
                &mut |_, _| {},
            )?;
            Ok::<_, ce150_study::StudyError>((table, want_traj.then_some(traj), runs))
        })
        .map_err(error)?;
    Ok((
        PyBytes::new(py, &table).unbind(),
        traj.map(|t| PyBytes::new(py, &t).unbind()),
        runs,
    ))
}

/// The number of runs of sweep spec `spec`, checked against its system (nothing runs).
#[pyfunction]
#[pyo3(signature = (spec, file="<spec>".to_string(), system_dirs=Vec::new()))]
fn sweep_runs(
    py: Python<'_>,
    spec: &str,
    file: String,
    system_dirs: Vec<PathBuf>,
) -> PyResult<usize> {
    py.allow_threads(|| prepared(spec, &file, system_dirs).map(|s| s.runs()))
        .map_err(error)
}

/// Linearizes an ME FMU or a system of them like `orchestrator linearize`; returns the JSON text
/// the command writes to `--output-file`, and draws the Bode figure into `bode` when given.
#[pyfunction]
#[pyo3(signature = (model, trim, guess, inputs, outputs, loops, fmus, fmu_dirs, no_check, bode_file=None))]
#[allow(clippy::too_many_arguments)]
fn linearize_json(
    py: Python<'_>,
    model: PathBuf,
    trim: Vec<(String, f64)>,
    guess: Vec<(String, f64)>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    loops: Vec<String>,
    fmus: Vec<String>,
    fmu_dirs: Vec<PathBuf>,
    no_check: bool,
    bode_file: Option<PathBuf>,
) -> PyResult<String> {
    py.allow_threads(|| {
        let options = FmuOptions {
            check_model_description: !no_check,
        };
        let open = linear::open_model(&model, &fmus, &fmu_dirs, options).map_err(error)?;
        let request = LinearizeRequest {
            inputs,
            outputs,
            trim,
            guess,
            loops,
            ..LinearizeRequest::default()
        };
        let result = linear::linearize(&open, &request).map_err(error)?;
        if let Some(path) = bode_file {
            let name = model
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned());
            bode::linearization_figure(&name, &result)
                .map_err(error)?
                .write(&path)
                .map_err(error)?;
        }
        serde_json::to_string_pretty(&result.to_json().map_err(error)?).map_err(error)
    })
}

/// The Ziegler-Nichols design of `orchestrator tune --method ziegler-nichols`; returns the JSON
/// text the command writes to `--output-file`.
#[pyfunction]
#[pyo3(signature = (plant, pairs, trim, guess, subsystems, fmus))]
fn ziegler_nichols_json(
    py: Python<'_>,
    plant: PathBuf,
    pairs: Vec<(String, String)>,
    trim: Vec<(String, f64)>,
    guess: Vec<(String, f64)>,
    subsystems: Vec<(String, Vec<String>)>,
    fmus: Vec<String>,
) -> PyResult<String> {
    py.allow_threads(|| {
        let open = linear::open_model(&plant, &fmus, &[], FmuOptions::default()).map_err(error)?;
        let request = ZieglerNicholsRequest {
            pairs,
            trim,
            guess,
            subsystems,
        };
        let design = linear::ziegler_nichols(&open, &request).map_err(error)?;
        serde_json::to_string_pretty(&design.to_json()).map_err(error)
    })
}

/// Runs tuning spec `spec` (a file) like `orchestrator tune SPEC`; returns `(table CSV, preset
/// .ssv text, summary, best values in the spec's order, parameter names, objective, violated
/// constraints)`.
#[pyfunction]
#[pyo3(signature = (spec, preset_name, jobs=None, max_evaluations=None, system_dirs=Vec::new(), fmus=Vec::new()))]
#[allow(clippy::type_complexity)]
fn tune_spec(
    py: Python<'_>,
    spec: PathBuf,
    preset_name: String,
    jobs: Option<usize>,
    max_evaluations: Option<usize>,
    system_dirs: Vec<PathBuf>,
    fmus: Vec<String>,
) -> PyResult<(
    String,
    String,
    String,
    Vec<f64>,
    Vec<String>,
    f64,
    Vec<String>,
)> {
    let jobs = ce150_study::jobs::worker_threads(jobs, "jobs").map_err(error)?;
    py.allow_threads(|| {
        let parsed = TuneSpec::read(&spec).map_err(error)?;
        let options = TuneOptions {
            sweep: SweepOptions {
                jobs: Some(jobs),
                search_dirs: system_dirs,
                fmu_overrides: fmus,
                ..SweepOptions::default()
            },
            max_evaluations,
        };
        let tuner = Tuner::prepare(parsed, &options.sweep).map_err(error)?;
        let result = tuner.run(&options, &mut |_, _| {}).map_err(error)?;
        let preset = tuner
            .best_preset_text(
                &result,
                &preset_name,
                &spec.display().to_string(),
                &options.sweep,
            )
            .map_err(error)?;
        let best = result.best();
        Ok((
            result.table_csv(&tuner.spec),
            preset,
            result.text(&tuner.spec),
            best.values.clone(),
            tuner
                .spec
                .parameters
                .iter()
                .map(|p| p.name.clone())
                .collect(),
            best.score.objective,
            best.score.violated.clone(),
        ))
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OrchestratorError", m.py().get_type::<OrchestratorError>())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(set_installed_dirs, m)?)?;
    m.add_function(wrap_pyfunction!(search_path, m)?)?;
    m.add_function(wrap_pyfunction!(find_system, m)?)?;
    m.add_function(wrap_pyfunction!(controllers, m)?)?;
    m.add_function(wrap_pyfunction!(run_system, m)?)?;
    m.add_function(wrap_pyfunction!(scenario, m)?)?;
    m.add_function(wrap_pyfunction!(compare_runs, m)?)?;
    m.add_function(wrap_pyfunction!(write_report, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_csv, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_runs, m)?)?;
    m.add_function(wrap_pyfunction!(linearize_json, m)?)?;
    m.add_function(wrap_pyfunction!(ziegler_nichols_json, m)?)?;
    m.add_function(wrap_pyfunction!(tune_spec, m)?)?;
    Ok(())
}
