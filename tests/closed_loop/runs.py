"""Closed-loop runs shared by the test modules and the benchmark.

Each run is computed once per process (``functools.lru_cache``), so several test modules can
compare against the same NumPy reference or FMPy-master trajectory without re-running it.
The orchestrator is run as a subprocess through its command line.
"""

from __future__ import annotations

import csv
import functools
import subprocess
from pathlib import Path

import numpy as np

from . import fmpy_master
from . import numpy_reference as ref

REPO = Path(__file__).resolve().parents[2]
ORCHESTRATOR = REPO / "target" / "release" / "orchestrator"
H = 1e-3
STOP_TIME = 50.0
STATE_COLUMNS = tuple(f"plant.x[{i}]" for i in range(1, 10))


@functools.lru_cache(maxsize=None)
def reference(scenario: str = "step", preset: str = "paper",
              switching: str = "takagi_sugeno") -> ref.Trajectory:
    """The NumPy reference at h = 1 ms over 0..50 s."""
    return ref.simulate(scenario, h=H, stop_time=STOP_TIME,
                        controller=ref.preset(preset, switching=switching))


@functools.lru_cache(maxsize=None)
def fmpy(ce150_fmu: str, fisc_fmu: str, scenario: str = "step", preset: str = "paper",
         algorithm: str = "gauss-seidel",
         switching: str = "takagi_sugeno") -> fmpy_master.MasterRun:
    """The FMPy master over our FMUs at h = 1 ms over 0..50 s."""
    return fmpy_master.run_closed_loop(
        ce150_fmu, fisc_fmu, scenario=scenario, preset=preset, h=H, stop_time=STOP_TIME,
        algorithm=algorithm, switching=switching)


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """A results CSV (first row the column names, then numbers) as columns by name."""
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    names = [n.strip() for n in header]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {len(names)} column names but {data.shape[1]} columns")
    return {name: data[:, i] for i, name in enumerate(names)}


def orchestrator_command(output: Path, scenario: str = "step", preset: str = "paper",
                         algorithm: str | None = None, switching: str | None = None,
                         quiet: bool = True, binary: Path = ORCHESTRATOR) -> list[str]:
    """``orchestrator scenario NAME --preset P --step-size 0.001 --output-file X.csv
    --output-variables '*'`` (every column: the scenario's default CSV has only the study's)."""
    command = [str(binary), "scenario", scenario, "--preset", preset, "--step-size", str(H),
               "--output-file", str(output), "--output-variables", "*"]
    if algorithm is not None:
        command += ["--algorithm", algorithm]
    if switching is not None:
        command += ["--switching", switching]
    if quiet:
        command.append("--quiet")
    return command


def run_orchestrator(out_dir: Path, scenario: str = "step", preset: str = "paper",
                     algorithm: str | None = None, switching: str | None = None,
                     binary: Path = ORCHESTRATOR) -> dict[str, np.ndarray]:
    """Runs a built-in scenario with the orchestrator CLI; returns its result columns."""
    name = f"{scenario}-{preset}-{algorithm or 'default'}-{switching or 'default'}.csv"
    output = Path(out_dir) / name
    command = orchestrator_command(output, scenario, preset, algorithm, switching,
                                   binary=binary)
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise AssertionError(
            f"{' '.join(command)} exited with {done.returncode}:\n{done.stderr}{done.stdout}")
    return read_csv(output)


def on_grid(time: np.ndarray, h: float = H, stop_time: float = STOP_TIME) -> np.ndarray:
    """The step indices k of result rows at t_k = k h; checks the rows span 0..stop_time on
    that grid (an output interval that is a multiple of h is fine)."""
    k = np.rint(time / h).astype(int)
    off = np.abs(time - k * h)
    if off.max() > 1e-9:
        raise AssertionError(f"result time {time[off.argmax()]!r} is not on the {h} s grid")
    if k[0] != 0 or k[-1] != round(stop_time / h):
        raise AssertionError(f"results span {time[0]}..{time[-1]} s, expected 0..{stop_time} s")
    if np.any(np.diff(k) <= 0):
        raise AssertionError("result times are not strictly increasing")
    return k
