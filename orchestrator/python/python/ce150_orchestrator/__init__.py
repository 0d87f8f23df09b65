"""The CE150/FISC orchestrator from Python.

- ``run(system, start_values, stop_time, step_size, ...)``: an SSP system, like
  ``orchestrator run``; a dict of NumPy arrays (``time`` and one per recorded column);
- ``scenario(name, controller=..., preset=..., switching=...)``: a CE150 experiment, like
  ``orchestrator scenario``; the arrays and the metrics of each axis;
- ``sweep(spec)``: a sweep spec (a TOML file or text), like ``orchestrator sweep``; a pandas
  DataFrame with one row per run;
- ``ce150_orchestrator.dask.sweep_on_dask(spec, client)``: the same sweep, in chunks on a Dask
  cluster.

The values are the command line's, bit for bit: arrays are the master's doubles, and the sweep
table is parsed from the CSV bytes the command writes (shortest round-trip numbers, read back
with ``float_precision="round_trip"``).
"""

from __future__ import annotations

import io
import numbers
import os
from pathlib import Path
from typing import Mapping, Optional, Sequence, Union

import numpy as np

from . import _native

__all__ = ["run", "scenario", "sweep", "sweep_runs", "read_table", "spec_text"]

PathLike = Union[str, os.PathLike]


def _arrays(columns: Mapping[str, bytes]) -> dict:
    return {name: np.frombuffer(data, dtype="<f8") for name, data in columns.items()}


def _text(value: object) -> str:
    """A start value as the command line's text: floats (also NumPy's) round-trip exactly."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    return str(value)


def _assignments(start_values: Optional[Mapping[str, object]]) -> list:
    if not start_values:
        return []
    return [f"{name}={_text(value)}" for name, value in start_values.items()]


def run(system: PathLike, start_values: Optional[Mapping[str, object]] = None,
        stop_time: Optional[float] = None, step_size: Optional[float] = None,
        fmu_dirs: Sequence[PathLike] = (), input_file: Optional[PathLike] = None) -> dict:
    """Runs an SSP system (.ssd/.ssp); ``start_values`` maps ``component.variable`` to a value.

    Returns ``{"time": array, "component.variable": array, ...}``.
    """
    columns = _native.run_system(
        os.fspath(system), _assignments(start_values), stop_time, step_size,
        [os.fspath(d) for d in fmu_dirs], None if input_file is None else os.fspath(input_file))
    return _arrays(columns)


_SWITCHING = {"takagi-sugeno": "takagi-sugeno", "takagi_sugeno": "takagi-sugeno",
              "mamdani": "mamdani", "sign": "sign"}


def scenario(name: str, controller: Optional[str] = None, preset: Optional[str] = None,
             switching: Optional[str] = None, start_values: Optional[Mapping[str, object]] = None,
             stop_time: Optional[float] = None, step_size: Optional[float] = None,
             system: Optional[PathLike] = None, system_dirs: Sequence[PathLike] = ()):
    """Flies scenario ``name`` (step, track-sine, ...) with ``controller`` (``NAME[:VARIANT]``,
    default the FISC) and ``preset`` (default ``paper``); ``switching`` is the FISC's law (the
    same as ``controller="fisc:LAW"``).

    Returns ``(arrays, metrics)``: the columns as NumPy arrays, and ``{axis: {metric: value}}``.
    """
    if switching is not None:
        law = _SWITCHING.get(switching)
        if law is None:
            raise ValueError(f"switching={switching!r}: expected one of takagi-sugeno, mamdani, sign")
        if controller is not None and ":" in controller:
            raise ValueError("give the switching law either as switching= or in controller='NAME:VARIANT'")
        controller = f"{controller or 'fisc'}:{law}"
    columns, metrics = _native.scenario(
        name, controller, preset, _assignments(start_values), stop_time, step_size,
        None if system is None else os.fspath(system), [os.fspath(d) for d in system_dirs])
    return _arrays(columns), metrics


def spec_text(spec: Union[PathLike, str]) -> tuple:
    """``(text, file)`` of a spec given as a path or as TOML text (text has a newline)."""
    if isinstance(spec, str) and "\n" in spec:
        return spec, "<spec>"
    path = Path(spec)
    return path.read_text(), str(path)


def read_table(csv: bytes):
    """The sweep table (CSV bytes) as a DataFrame, numbers exactly as written."""
    import pandas as pd

    # Empty cells (a metric a run does not have) and "NaN" are NaN; the message stays text.
    table = pd.read_csv(io.BytesIO(csv), float_precision="round_trip", dtype={"message": str})
    table["message"] = table["message"].fillna("")
    return table


def sweep_runs(spec: Union[PathLike, str], system_dirs: Sequence[PathLike] = ()) -> int:
    """The number of runs of ``spec``, checked against its system (nothing runs)."""
    text, file = spec_text(spec)
    return _native.sweep_runs(text, file, [os.fspath(d) for d in system_dirs])


def sweep(spec: Union[PathLike, str], jobs: Optional[int] = None,
          system_dirs: Sequence[PathLike] = (), first: Optional[int] = None,
          count: Optional[int] = None, raw: bool = False):
    """Runs a sweep spec (a path, or TOML text) on ``jobs`` threads (default every core).

    Returns the table as a pandas DataFrame (``raw=True``: the CSV bytes, as
    ``orchestrator sweep`` writes them). ``first``/``count`` run only those runs (a chunk).
    """
    text, file = spec_text(spec)
    table, _, _ = _native.sweep_csv(text, file, first, count, jobs,
                                    [os.fspath(d) for d in system_dirs], False)
    return table if raw else read_table(table)
