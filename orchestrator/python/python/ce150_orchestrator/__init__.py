"""The CE150/FISC orchestrator from Python: the command line's study commands as functions.

==================================  ==================================================
command line                        Python
==================================  ==================================================
``orchestrator run SYSTEM``         ``run(system, start_values, stop_time, ...)``
``orchestrator scenario NAME``      ``scenario(name, controller=..., preset=..., ...)``
``orchestrator compare NAME``       ``compare(name, controllers=[...], ...)``
``orchestrator report``             ``report(output_dir, jobs=...)``
``orchestrator sweep SPEC``         ``sweep(spec)``; on a Dask cluster
                                    ``ce150_orchestrator.dask.sweep_on_dask(spec, client)``
``orchestrator linearize MODEL``    ``linearize(model, trim={...}, inputs=[...], ...)``
``orchestrator tune SPEC``          ``tune(spec)``
``orchestrator tune --method        ``ziegler_nichols(plant, pairs=[...], trim={...})``
ziegler-nichols``
``orchestrator simulate``, ``info``  command line only (one FMU: FMPy does it in Python)
==================================  ==================================================

A command the command line gains gets its function here the same way: a native function in
``src/lib.rs`` calling the library function the command calls, and a wrapper below with its
docstring, listed in ``__all__``.

**Systems and FMUs.** The package ships ``CE150.fmu``, ``FISC.fmu``, ``PID.fmu`` and the study
systems ``ce150-fisc.ssp`` and ``ce150-pid.ssp`` in :data:`DATA_DIR`. A controller ``NAME`` is
the system ``ce150-NAME.ssp`` (or ``.ssd``) on the search path: the folders given as
``system_dirs``, then :data:`DATA_DIR`, then the current folder (:func:`search_path`), so
``scenario("step")`` works from any folder with no path argument.

**Numbers** are the command line's, bit for bit: arrays are the master's doubles
(``numpy.frombuffer``), and tables are parsed from the CSV bytes the command writes (shortest
round-trip numbers, read back with ``float_precision="round_trip"``).

**Errors** raise :class:`OrchestratorError` (a ``ValueError``) with the command line's one-line
message. A run that diverged warns with :class:`DivergedWarning` (where the command line warns
and exits with code 3); its results are returned.

Runs release the GIL.
"""

from __future__ import annotations

import io
import numbers
import os
import warnings
from pathlib import Path
from typing import (TYPE_CHECKING, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple,
                    Union)

import numpy as np

if TYPE_CHECKING:
    from pandas import DataFrame

from . import _native

__all__ = [
    "run", "scenario", "compare", "report", "sweep", "sweep_runs",
    "linearize", "LinearModel", "tune", "Tuning", "ziegler_nichols",
    "search_path", "controllers", "system_file", "read_table", "spec_text",
    "OrchestratorError", "DivergedWarning", "Report", "DATA_DIR", "__version__",
]

__version__: str = _native.VERSION

PathLike = Union[str, "os.PathLike[str]"]
#: ``{"time": array, "component.variable": array, ...}``: one float64 array per recorded column.
Arrays = Dict[str, np.ndarray]
#: ``{axis: {metric: value}}`` (``psi``, ``phi``; the metric names of the sweep table, README
#: "Metrics"); ``None`` where a run has no value (e.g. a rise time never reached).
Metrics = Dict[str, Dict[str, Optional[float]]]

#: The folder of the FMUs and systems the package ships (searched after ``system_dirs``).
DATA_DIR: Path = Path(__file__).resolve().parent / "data"

OrchestratorError = _native.OrchestratorError
OrchestratorError.__doc__ = "A command that failed, with the command line's one-line message."


class DivergedWarning(RuntimeWarning):
    """A run diverged (a recorded value is not finite, or an axis' error passed a full turn):
    the command line's warning, where it exits with code 3. The results are still returned."""


# The search path in this process: system_dirs, the package's data, the current folder.
_native.set_installed_dirs([os.fspath(DATA_DIR)])


def _dirs(dirs: Sequence[PathLike]) -> List[str]:
    if isinstance(dirs, (str, os.PathLike)):
        raise TypeError("system_dirs/fmu_dirs is a list of folders, not one folder")
    return [os.fspath(d) for d in dirs]


def _arrays(columns: Mapping[str, bytes]) -> Arrays:
    return {name: np.frombuffer(data, dtype="<f8") for name, data in columns.items()}


def _warn(divergence: Optional[str]) -> None:
    if divergence is not None:
        warnings.warn(divergence, DivergedWarning, stacklevel=3)


def _text(value: object) -> str:
    """A start value as the command line's text: floats (also NumPy's) round-trip exactly."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    return str(value)


def _assignments(start_values: Optional[Mapping[str, object]]) -> List[str]:
    if not start_values:
        return []
    return [f"{name}={_text(value)}" for name, value in start_values.items()]


def _study_options(preset: Optional[str], start_values: Optional[Mapping[str, object]],
                   stop_time: Optional[float], step_size: Optional[float],
                   system_dirs: Sequence[PathLike]) -> dict:
    """The options :func:`scenario` and :func:`compare` share, for the native functions."""
    return {"preset": preset, "start_values": _assignments(start_values),
            "stop_time": stop_time, "step_size": step_size, "system_dirs": _dirs(system_dirs)}


def search_path(system_dirs: Sequence[PathLike] = ()) -> List[Path]:
    """The folders searched for systems and FMUs, in order: ``system_dirs``, :data:`DATA_DIR`,
    the current folder (``.``)."""
    return [Path(p) for p in _native.search_path(_dirs(system_dirs))]


def controllers(system_dirs: Sequence[PathLike] = ()) -> List[str]:
    """The controllers whose systems (``ce150-NAME.ssp`` or ``.ssd``) are on the search path,
    sorted: ``["fisc", "pid"]`` with the package's own data."""
    return _native.controllers(_dirs(system_dirs))


def system_file(controller: str = "fisc", system_dirs: Sequence[PathLike] = ()) -> Path:
    """The system file of ``controller`` (``NAME``) that :func:`scenario` would fly: the first
    ``ce150-NAME.ssp`` (else ``.ssd``) on the search path, e.g. the package's own
    ``ce150-fisc.ssp``. Raises :class:`OrchestratorError` when there is none."""
    return Path(_native.find_system(controller, _dirs(system_dirs)))


def run(system: PathLike, start_values: Optional[Mapping[str, object]] = None,
        stop_time: Optional[float] = None, step_size: Optional[float] = None,
        fmu_dirs: Sequence[PathLike] = (), input_file: Optional[PathLike] = None) -> Arrays:
    """Runs an SSP system (``.ssd`` or ``.ssp``), like ``orchestrator run SYSTEM``.

    ``start_values`` maps ``component.variable`` to a value (``--start-value``); ``stop_time``
    and ``step_size`` default to the system's; FMUs that the system does not carry are looked
    for in ``fmu_dirs`` (``--fmu-dir``); ``input_file`` is a CSV of inputs (``--input-file``).
    :func:`system_file` gives the package's own systems.

    Returns ``{"time": array, "component.variable": array, ...}``: every recorded column.
    """
    columns = _native.run_system(
        os.fspath(system), _assignments(start_values), stop_time, step_size, _dirs(fmu_dirs),
        None if input_file is None else os.fspath(input_file))
    return _arrays(columns)


_SWITCHING = {"takagi-sugeno": "takagi-sugeno", "takagi_sugeno": "takagi-sugeno",
              "mamdani": "mamdani", "sign": "sign"}


def scenario(name: str, controller: Optional[str] = None, preset: Optional[str] = None,
             switching: Optional[str] = None, start_values: Optional[Mapping[str, object]] = None,
             stop_time: Optional[float] = None, step_size: Optional[float] = None,
             system: Optional[PathLike] = None,
             system_dirs: Sequence[PathLike] = ()) -> Tuple[Arrays, Metrics]:
    """Flies scenario ``name`` (``step``, ``track-sine``, ``track-square``,
    ``disturbance-step``, ``disturbance-sine``), like ``orchestrator scenario NAME``.

    ``controller`` is ``NAME[:VARIANT]`` (default the FISC with its default law; ``pid``, or
    ``fisc:sign``), the system ``ce150-NAME.ssp`` on the search path; ``system`` names a system
    file instead. ``preset`` is a parameter set the controller's FMU ships (default ``paper``;
    ``robust``); ``switching`` is the FISC's law (the same as ``controller="fisc:LAW"``).
    ``start_values``, ``stop_time`` (default the scenario's) and ``step_size`` as for
    :func:`run`; ``system_dirs`` are searched before the package's own data (``--system-dir``).

    Returns ``(arrays, metrics)``: the recorded columns (those the figure and metrics read) and
    ``{axis: {metric: value}}``. Warns :class:`DivergedWarning` when the run diverged.
    """
    if switching is not None:
        law = _SWITCHING.get(switching)
        if law is None:
            raise ValueError(f"switching={switching!r}: expected one of takagi-sugeno, mamdani, sign")
        if controller is not None and ":" in controller:
            raise ValueError("give the switching law either as switching= or in controller='NAME:VARIANT'")
        controller = f"{controller or 'fisc'}:{law}"
    columns, metrics, divergence = _native.scenario(
        name, _study_options(preset, start_values, stop_time, step_size, system_dirs),
        controller, None if system is None else os.fspath(system))
    _warn(divergence)
    return _arrays(columns), metrics


def compare(name: str, controllers: Optional[Sequence[str]] = None,
            preset: Optional[str] = None, start_values: Optional[Mapping[str, object]] = None,
            stop_time: Optional[float] = None, step_size: Optional[float] = None,
            system_dirs: Sequence[PathLike] = ()) -> Tuple[Dict[str, Arrays], Dict[str, Metrics]]:
    """Flies scenario ``name`` with each controller, like ``orchestrator compare NAME
    --controller ...``: the same options for every run (as :func:`scenario`).

    ``controllers`` are ``NAME[:VARIANT]`` texts (default ``["fisc", "pid"]``: the FISC with its
    default law against the PID), each at most once.

    Returns ``(runs, metrics)``, both keyed by the controller's text in the given order:
    ``runs[c]`` every recorded column of that run (the command's ``--output-file`` holds them
    side by side as ``c.column``), ``metrics[c]`` its ``{axis: {metric: value}}``. Warns
    :class:`DivergedWarning` for each run that diverged.
    """
    if isinstance(controllers, str):
        raise TypeError("controllers is a list of NAME[:VARIANT] texts, e.g. ['fisc', 'pid']")
    compared = _native.compare_runs(
        name, _study_options(preset, start_values, stop_time, step_size, system_dirs),
        list(controllers or ()))
    runs: Dict[str, Arrays] = {}
    metrics: Dict[str, Metrics] = {}
    for label, columns, axes, divergence in compared:
        _warn(divergence)
        runs[label] = _arrays(columns)
        metrics[label] = axes
    return runs, metrics


class Report(NamedTuple):
    """A written report (:func:`report`)."""

    #: ``OUTPUT_DIR/index.html``: the self-contained page.
    index: Path
    #: ``OUTPUT_DIR/metrics.json``: every run's metrics.
    metrics: Path
    #: How many runs, and how many figures (also in ``OUTPUT_DIR/figures/``).
    runs: int
    figures: int
    jobs: int
    seconds: float
    #: The runs that diverged, ``(key, why)`` (``key``: ``SCENARIO CONTROLLER PRESET``);
    #: findings of the study, shown on the page.
    diverged: List[Tuple[str, str]]


def report(output_dir: PathLike = "report", jobs: Optional[int] = None,
           system_dirs: Sequence[PathLike] = ()) -> Report:
    """Runs the whole study, like ``orchestrator report --output-dir OUTPUT_DIR``: every
    scenario flown by every controller on the search path, with each of its variants and
    presets, on ``jobs`` threads (default every core), into ``OUTPUT_DIR/index.html`` (one
    self-contained page with the claims of the paper and their verdicts), ``metrics.json`` and
    ``figures/``.

    Returns a :class:`Report`. Raises :class:`OrchestratorError` when runs failed (after the
    report, which lists them, is written).
    """
    written = _native.write_report(os.fspath(output_dir), jobs, _dirs(system_dirs))
    return Report(index=Path(written["index"]), metrics=Path(written["metrics"]),
                  runs=written["runs"], figures=written["figures"], jobs=written["jobs"],
                  seconds=written["seconds"], diverged=list(written["diverged"]))


def spec_text(spec: PathLike) -> Tuple[str, str]:
    """``(text, file)`` of a sweep spec given as a path or as TOML text (text has a newline)."""
    if isinstance(spec, str) and "\n" in spec:
        return spec, "<spec>"
    path = Path(spec)
    return path.read_text(), str(path)


def read_table(csv: bytes) -> DataFrame:
    """The sweep table (CSV bytes) as a pandas DataFrame, numbers exactly as written."""
    import pandas as pd

    # Empty cells (a metric a run does not have) and "NaN" are NaN; the message stays text.
    table = pd.read_csv(io.BytesIO(csv), float_precision="round_trip", dtype={"message": str})
    table["message"] = table["message"].fillna("")
    return table


def sweep_runs(spec: PathLike, system_dirs: Sequence[PathLike] = ()) -> int:
    """The number of runs of sweep spec ``spec`` (a path, or TOML text), checked against its
    system (nothing runs)."""
    text, file = spec_text(spec)
    return _native.sweep_runs(text, file, _dirs(system_dirs))


def sweep(spec: PathLike, jobs: Optional[int] = None, system_dirs: Sequence[PathLike] = (),
          first: Optional[int] = None, count: Optional[int] = None,
          raw: bool = False) -> Union[DataFrame, bytes]:
    """Runs a sweep spec (a path, or TOML text; README "Sweeps and Monte Carlo"), like
    ``orchestrator sweep SPEC --output-file FILE``, on ``jobs`` threads (default every core).

    A spec's ``controller = "NAME"`` is found on the search path (``system_dirs``, then the
    package's data); its ``system = "FILE"`` is relative to the spec's folder.
    ``first``/``count`` run only those runs (a chunk, as :mod:`ce150_orchestrator.dask` does).

    Returns the table as a pandas DataFrame, one row per run (``raw=True``: the CSV bytes, equal
    to the command's file).
    """
    text, file = spec_text(spec)
    table, _, _ = _native.sweep_csv(text, file, first, count, jobs, _dirs(system_dirs), False)
    return table if raw else read_table(table)


def _pairs(values: Optional[Mapping[str, float]], option: str) -> List[Tuple[str, float]]:
    if values is None:
        return []
    if not isinstance(values, Mapping):
        raise TypeError(f"{option} maps names to numbers, e.g. {{'psi': 0.5}}")
    return [(str(name), float(value)) for name, value in values.items()]


def _names(names: Optional[Sequence[str]], option: str) -> List[str]:
    if names is None:
        return []
    if isinstance(names, str):
        raise TypeError(f"{option} is a list of names, not one text")
    return [str(n) for n in names]


def _fmu_overrides(fmus: Optional[Mapping[str, PathLike]]) -> List[str]:
    """``{component: path}`` as the command line's ``--fmu COMPONENT=PATH`` texts."""
    return [f"{c}={os.fspath(p)}" for c, p in (fmus or {}).items()]


def _matrix(rows: List[List[float]], shape: Tuple[int, int]) -> np.ndarray:
    return np.array(rows, dtype=np.float64).reshape(shape)


class LinearModel(NamedTuple):
    """A linear model ``dx = A x + B u, y = C x + D u`` at an operating point
    (:func:`linearize`); the matrices are float64 arrays, row-major as in the JSON."""

    states: List[str]
    inputs: List[str]
    outputs: List[str]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    #: The eigenvalues of ``A`` (complex).
    eigenvalues: np.ndarray
    #: ``{"kind", "x", "u", "all_inputs", "y", "max_abs_derivative"}`` as in the JSON.
    operating_point: dict
    #: How the Jacobians were obtained: ``directional derivatives`` or ``central differences``.
    jacobian: str
    #: The loops broken at ``loops`` inputs: ``{"input", "output", "margins"}`` each.
    loops: List[dict]
    #: The whole JSON document, as ``orchestrator linearize --output-file`` writes it.
    json: dict


def linearize(model: PathLike, trim: Optional[Mapping[str, float]] = None,
              guess: Optional[Mapping[str, float]] = None,
              inputs: Optional[Sequence[str]] = None, outputs: Optional[Sequence[str]] = None,
              loops: Optional[Sequence[str]] = None, bode: Optional[PathLike] = None,
              fmus: Optional[Mapping[str, PathLike]] = None,
              fmu_dirs: Sequence[PathLike] = (), no_check: bool = False) -> LinearModel:
    """Linearizes an ME FMU or a system of them, like ``orchestrator linearize MODEL``.

    ``trim`` maps names (states or outputs, held; inputs, fixed) to values of the steady state
    ``der(x) = 0`` (``--trim``), found by Newton from the start values and ``guess``
    (``--guess``); without it the model is linearized at its start point. ``inputs`` and
    ``outputs`` choose the model's columns and rows (default every Real open input and
    output); ``loops`` breaks the loop at these control inputs (``component.input``) and
    reports their margins (``--loop``); ``bode`` writes the Bode figure (PNG, or SVG).
    ``fmus`` maps components to FMU files and ``fmu_dirs`` are searched for a system's FMUs.

    Returns a :class:`LinearModel`, the same numbers as the command's ``--output-file``.
    """
    import json

    text = _native.linearize_json(
        os.fspath(model), _pairs(trim, "trim"), _pairs(guess, "guess"),
        _names(inputs, "inputs"), _names(outputs, "outputs"), _names(loops, "loops"),
        _fmu_overrides(fmus), _dirs(fmu_dirs), no_check,
        None if bode is None else os.fspath(bode))
    doc = json.loads(text)
    n, m, p = len(doc["states"]), len(doc["inputs"]), len(doc["outputs"])
    eig = np.array([complex(re, im) for re, im in doc["eigenvalues"]], dtype=np.complex128)
    return LinearModel(states=doc["states"], inputs=doc["inputs"], outputs=doc["outputs"],
                       A=_matrix(doc["A"], (n, n)), B=_matrix(doc["B"], (n, m)),
                       C=_matrix(doc["C"], (p, n)), D=_matrix(doc["D"], (p, m)),
                       eigenvalues=eig, operating_point=doc["operating_point"],
                       jacobian=doc["jacobian"], loops=doc.get("loops", []), json=doc)


def ziegler_nichols(plant: PathLike, pairs: Sequence[Tuple[str, str]],
                    trim: Optional[Mapping[str, float]] = None,
                    guess: Optional[Mapping[str, float]] = None,
                    subsystems: Optional[Mapping[str, Sequence[str]]] = None,
                    fmus: Optional[Mapping[str, PathLike]] = None) -> dict:
    """The classic Ziegler-Nichols PID gains of each channel of a plant FMU's linearization at
    a trim, like ``orchestrator tune --method ziegler-nichols --plant PLANT --pairs ...``.

    ``pairs`` are ``(input, output)`` channels of the decentralized design, e.g.
    ``[("u1", "psi"), ("u2", "phi")]``; ``trim`` and ``guess`` as for :func:`linearize`;
    ``subsystems`` maps each pair's output to the states of its subsystem (default the
    nearest-output rule, docs/model.md section 10).

    Returns the command's ``--output-file`` JSON as a dict: ``channels`` (``input``,
    ``output``, ``states``, ``ultimate`` with ``frequency``, ``gain``, ``period``, and
    ``gains`` with ``kp``, ``ti``, ``td``), ``operating_point``, ``jacobian``, ``rule``.
    """
    import json

    if isinstance(pairs, str):
        raise TypeError("pairs is a list of (input, output) tuples, e.g. [('u1', 'psi')]")
    pair_list = [(str(i), str(o)) for i, o in pairs]
    subs = [(str(o), _names(states, "subsystems")) for o, states in (subsystems or {}).items()]
    text = _native.ziegler_nichols_json(
        os.fspath(plant), pair_list, _pairs(trim, "trim"), _pairs(guess, "guess"), subs,
        _fmu_overrides(fmus))
    return json.loads(text)


class Tuning(NamedTuple):
    """What :func:`tune` found."""

    #: One row per evaluation (the command's ``--output-file``), numbers exactly as written.
    table: "DataFrame"
    #: The best parameters as ``.ssv`` text (the command's ``--preset-file``).
    preset: str
    #: ``{parameter: value}`` of the best candidate, in the spec's order.
    best: Dict[str, float]
    objective: float
    #: The constraints the best candidate violates (empty: feasible).
    violated: List[str]
    #: The command's summary, as it prints it.
    summary: str


def tune(spec: PathLike, jobs: Optional[int] = None, max_evaluations: Optional[int] = None,
         preset_name: Optional[str] = None, system_dirs: Sequence[PathLike] = (),
         fmus: Optional[Mapping[str, PathLike]] = None) -> Tuning:
    """Robust tuning from a spec file (TOML; README "Tuning" and ``tuning/``), like
    ``orchestrator tune SPEC``: argmin's Nelder-Mead over the spec's parameters, each candidate
    scored on its scenarios and Monte Carlo sample on ``jobs`` threads (default every core).

    ``max_evaluations`` overrides the spec's budget; ``preset_name`` names the preset (default
    ``tuned``); ``system_dirs`` and ``fmus`` (component to FMU file) as for the command.

    Returns a :class:`Tuning`; ``Tuning.preset`` is the ``.ssv`` text the command writes
    (save it into a file to use it as a preset).
    """
    table, preset, summary, values, names, objective, violated = _native.tune_spec(
        os.fspath(spec), preset_name or "tuned", jobs, max_evaluations, _dirs(system_dirs),
        _fmu_overrides(fmus))
    return Tuning(table=read_tune_table(table), preset=preset,
                  best=dict(zip(names, values)), objective=objective, violated=list(violated),
                  summary=summary)


def read_tune_table(csv: str) -> "DataFrame":
    """The tuning table (CSV text) as a pandas DataFrame, numbers exactly as written."""
    import pandas as pd

    return pd.read_csv(io.StringIO(csv), float_precision="round_trip")
