//! The orchestrator from Python: `run` (an SSP system), `scenario` (a CE150 experiment flown by
//! a controller) and `sweep` (a sweep spec, or a chunk of its runs). The thin Python package
//! `ce150_orchestrator` wraps these into NumPy arrays and a pandas DataFrame.
//!
//! Results cross as raw little-endian f64 bytes per column (read back with `numpy.frombuffer`,
//! bit for bit) and the sweep table as the CSV bytes the command writes (the same writer), so
//! Python sees exactly what the command line writes. Runs release the GIL.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use ce150_study::run::{self, ControllerChoice, StudyRequest, SystemChoice};
use ce150_study::scenarios;
use ce150_study::sweep::{self, Sweep, SweepOptions, SweepSpec};
use cosim_master::session::{self, OpenSystem, Silent};
use cosim_master::{Results, Signals};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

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

fn error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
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
/// {metric: value}})`.
#[pyfunction]
#[pyo3(signature = (name, controller=None, preset=None, start_values=Vec::new(), stop_time=None, step_size=None, system=None, system_dirs=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn scenario(
    py: Python<'_>,
    name: &str,
    controller: Option<String>,
    preset: Option<String>,
    start_values: Vec<String>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    system: Option<PathBuf>,
    system_dirs: Vec<PathBuf>,
) -> PyResult<(Py<PyDict>, Py<PyDict>)> {
    let scenario = scenarios::scenario(name).ok_or_else(|| {
        error(format!(
            "no scenario \"{name}\" (choose one of {})",
            scenarios::names().join(", ")
        ))
    })?;
    let mut request = StudyRequest::new(scenario);
    if let Some(controller) = controller {
        let choice: ControllerChoice = controller.parse().map_err(error)?;
        request = request.with_controller(&choice);
    }
    if let Some(system) = system {
        request.system = SystemChoice::File(system);
    }
    if let Some(preset) = preset {
        request.preset = preset;
    }
    request.start_values = start_values;
    request.stop_time = stop_time;
    request.step_size = step_size;
    request.search_dirs = system_dirs;
    let study = py
        .allow_threads(|| run::run(&request, &mut Silent))
        .map_err(error)?;
    let metrics = PyDict::new(py);
    for axis in &study.metrics {
        let values = PyDict::new(py);
        for (metric, value) in sweep::axis_metric_values(axis, Some(scenario.measures)) {
            values.set_item(metric, value)?;
        }
        metrics.set_item(&axis.axis, values)?;
    }
    Ok((columns(py, &study.run.results)?, metrics.unbind()))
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

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_system, m)?)?;
    m.add_function(wrap_pyfunction!(scenario, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_csv, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_runs, m)?)?;
    Ok(())
}
