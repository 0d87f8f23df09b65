"""The Python package as a user gets it: the wheel `cargo xtask test` built, installed into a
fresh venv (only the wheel and its declared dependencies, at the versions of
tests/requirements.txt) and run from an empty folder outside the repository.

The README's Python snippets (sections "From Python" and "On a Dask cluster") are taken from
README.md and run as they are written there; every call they make of the package is recorded,
made again with the command line in the same folder, and the results compared bit for bit.

pip's HTTP cache does not help on every machine (an index may answer uncacheably), so the
dependencies are downloaded once into target/python-wheelhouse/ (again when
tests/requirements.txt or the wheel's declared dependencies change) and installed from there.
"""
from __future__ import annotations

import csv
import json
import math
import os
import pickle
import re
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
FMU_DIR = REPO / "target" / "fmu"
REQUIREMENTS = REPO / "tests" / "requirements.txt"
WHEELHOUSE = REPO / "target" / "python-wheelhouse"
# What the wheel must carry, beside whatever else the packaging step writes.
SHIPPED = ["CE150.fmu", "FISC.fmu", "PID.fmu", "ce150-fisc.ssp", "ce150-pid.ssp"]
README_SECTIONS = ["### From Python", "### On a Dask cluster"]


@pytest.fixture(scope="session")
def wheel() -> Path:
    value = os.environ.get("ORCHESTRATOR_TEST_WHEEL")
    if value:
        return Path(value)
    wheels = sorted((REPO / "target" / "wheels").glob("ce150_orchestrator-*.whl"))
    if not wheels:
        pytest.skip("no wheel in target/wheels/: run `cargo xtask wheel` (cargo xtask test "
                    "builds it and sets ORCHESTRATOR_TEST_WHEEL)")
    return wheels[-1]


def _pip(*args: str, python: Path | None = None) -> subprocess.CompletedProcess:
    """This venv's pip, acting on `python`'s environment when given (the fresh venv has no pip
    of its own)."""
    command = [sys.executable, "-m", "pip", "--disable-pip-version-check"]
    if python is not None:
        command += ["--python", str(python)]
    return subprocess.run(command + list(args), check=True, capture_output=True, text=True)


def _requires(wheel: Path) -> list:
    with zipfile.ZipFile(wheel) as archive:
        metadata = next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))
        text = archive.read(metadata).decode()
    return [line for line in text.splitlines() if line.startswith("Requires-Dist:")]


def _wheelhouse(wheel: Path) -> Path:
    """The wheel's dependencies (with the dask extra) downloaded once; see the module docs."""
    stamp = "\n".join([REQUIREMENTS.read_text(), *_requires(wheel), sys.version,
                       sys.platform]) + "\n"
    stamp_file = WHEELHOUSE / ".stamp"
    if stamp_file.exists() and stamp_file.read_text() == stamp:
        return WHEELHOUSE
    if WHEELHOUSE.exists():
        for old in WHEELHOUSE.iterdir():
            old.unlink()
    WHEELHOUSE.mkdir(parents=True, exist_ok=True)
    _pip("download", "--quiet", "--dest", str(WHEELHOUSE), "--constraint", str(REQUIREMENTS),
         f"{wheel}[dask]")
    for own in WHEELHOUSE.glob("ce150_orchestrator-*"):
        own.unlink()
    stamp_file.write_text(stamp)
    return WHEELHOUSE


@pytest.fixture(scope="session")
def fresh_venv(wheel, tmp_path_factory) -> Path:
    """A venv with nothing but the wheel and its declared dependencies; returns its python."""
    wheelhouse = _wheelhouse(wheel)
    started = time.monotonic()
    venv = tmp_path_factory.mktemp("fresh-venv")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--clear", str(venv)],
                   check=True)
    python = venv / "bin" / "python"
    # --no-compile: Python compiles what it imports; compiling all of pandas and dask up front
    # took most of the install's time.
    _pip("install", "--quiet", "--no-compile", "--no-index", "--find-links", str(wheelhouse),
         "--constraint", str(REQUIREMENTS), f"{wheel}[dask]", python=python)
    print(f"fresh venv with the wheel and its dependencies in {time.monotonic() - started:.1f} s")
    return python


def _clean_env(python: Path) -> dict:
    """The environment of a user of the fresh venv: its bin/ first, nothing of this venv's."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME")}
    ours = str(Path(sys.executable).parent)
    path = [p for p in env.get("PATH", "").split(os.pathsep) if p and p != ours]
    env["PATH"] = os.pathsep.join([str(python.parent), *path])
    env["VIRTUAL_ENV"] = str(python.parent.parent)
    return env


def test_the_wheel_lists_the_fmus_and_systems_it_ships(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        data = {n[len("ce150_orchestrator/data/"):]: archive.read(n) for n in names
                if n.startswith("ce150_orchestrator/data/") and not n.endswith("/")}
    for name in SHIPPED:
        assert name in data, f"{wheel.name} has no ce150_orchestrator/data/{name}: {names}"
    # Each is what the packaging step wrote into target/fmu/ (the FMI 3.0 ones, when the
    # packaging step writes them, at the same path below data/).
    for name, content in data.items():
        packaged = FMU_DIR / name
        assert packaged.is_file(), f"data/{name} is not in target/fmu/"
        assert content == packaged.read_bytes(), f"data/{name} differs from target/fmu/{name}"


def test_the_fresh_venv_holds_only_the_wheel_and_its_dependencies_and_pip_show_informs(
        fresh_venv):
    listed = set(json.loads(subprocess.run(
        [str(fresh_venv), "-c", "import importlib.metadata as m, json; print(json.dumps("
         "[d.metadata['Name'].lower().replace('_', '-') for d in m.distributions()]))"],
        check=True, capture_output=True, text=True).stdout))
    assert {"ce150-orchestrator", "numpy", "pandas", "dask", "distributed"} <= listed
    # None of the test environment's own packages came along.
    assert not listed & {"pytest", "fmpy", "scipy", "maturin", "pip"}, listed
    _pip("check", python=fresh_venv)
    show = _pip("show", "--verbose", "ce150-orchestrator", python=fresh_venv).stdout
    fields = dict(line.split(": ", 1) for line in show.splitlines() if ": " in line)
    assert "CE150" in fields["Summary"] and "FISC" in fields["Summary"], show
    assert fields["License"] == "MIT OR Apache-2.0", show
    assert fields["Requires"] == "numpy, pandas", show
    assert fields["Home-page"].startswith("https://"), show
    assert "Repository, " in show and "Documentation, " in show, show


def _readme_snippets() -> list:
    """The ```python blocks of README_SECTIONS, in order, as written."""
    sections: dict = {}
    heading, fence, block = None, None, []
    for line in (REPO / "README.md").read_text().splitlines(keepends=True):
        if fence is None and line.startswith("#"):
            heading = line.strip()
        elif fence is None and line.startswith("```"):
            fence, block = line.strip(), []
        elif fence is not None and line.startswith("```"):
            if fence == "```python":
                sections.setdefault(heading, []).append("".join(block))
            fence = None
        elif fence is not None:
            block.append(line)
    snippets = []
    for wanted in README_SECTIONS:
        assert sections.get(wanted), f"README.md: no ```python block under {wanted}"
        snippets += sections[wanted]
    return snippets


# Runs in the fresh venv: records every call of the package the snippets make, then runs them
# in one namespace, in order (the Dask snippet uses the spec the first one wrote).
DRIVER = r'''
import functools, inspect, json, pickle, sys
import ce150_orchestrator as ce150
import ce150_orchestrator.dask as ce150_dask

CALLS = []

def record(module, name):
    original = getattr(module, name)
    signature = inspect.signature(original)
    @functools.wraps(original)
    def wrapped(*args, **kwargs):
        result = original(*args, **kwargs)
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        arguments = {k: v for k, v in bound.arguments.items() if k != "client"}
        CALLS.append((name, arguments, result))
        return result
    setattr(module, name, wrapped)

for name in ("run", "scenario", "compare", "report", "sweep"):
    record(ce150, name)
record(ce150_dask, "sweep_on_dask")

if __name__ == "__main__":
    with open(sys.argv[1]) as f:
        snippets = json.load(f)
    namespace = {"__name__": "__main__"}
    for i, code in enumerate(snippets):
        exec(compile(code, f"README.md python snippet {i + 1}", "exec"), namespace)
    facts = {"data_dir": str(ce150.DATA_DIR), "module": ce150.__file__,
             "search_path": [str(p) for p in ce150.search_path()],
             "executable": sys.executable}
    with open("calls.pkl", "wb") as f:
        pickle.dump((CALLS, facts), f)
'''


def _cli(orchestrator_bin, cwd: Path, *args) -> None:
    done = subprocess.run([str(orchestrator_bin), *map(str, args), "-q"], cwd=cwd,
                          capture_output=True, text=True)
    # 3: a study run diverged (the Python side warns); anything else is a failure.
    assert done.returncode in (0, 3), f"{args}: {done.stderr}"


def _csv_columns(path: Path) -> dict:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def _same_bits(mine: np.ndarray, theirs: np.ndarray, what: str) -> None:
    assert mine.dtype == np.float64 and mine.shape == theirs.shape, what
    if mine.tobytes() != theirs.tobytes():
        i = int(np.flatnonzero(mine.view(np.uint64) != theirs.view(np.uint64))[0])
        pytest.fail(f"{what}: row {i}: {mine[i]!r} (Python) != {theirs[i]!r} (CLI)")


def _same_arrays(mine: dict, cli: dict, what: str) -> None:
    assert set(cli) <= set(mine), f"{what}: the CLI has {sorted(set(cli) - set(mine))}"
    for name, values in cli.items():
        _same_bits(mine[name], values, f"{what} {name}")


# The JSON names of the metrics the Python package (and the sweep table) names.
JSON_METRICS = {
    "overshoot_percent": ("overshoot_percent",), "rise_time": ("rise_time_s",),
    "settling_time": ("settling_time_s",), "steady_state_error": ("steady_state_error_rad",),
    "iae": ("iae_rad_s",), "control_tv_per_second": ("control_tv_per_s",),
    "max_abs_error": ("max_abs_error_rad",), "diverged": ("diverged",),
    "at_lower_limit_fraction": ("at_lower_limit_fraction",),
    "at_upper_limit_fraction": ("at_upper_limit_fraction",),
    "at_limit_fraction": ("at_limit_fraction",),
    "disturbance_max_deviation": ("disturbance", "max_deviation"),
    "disturbance_recovery_time": ("disturbance", "recovery_time"),
    "tracking_rms_error": ("tracking", "rms_error_rad"),
    "tracking_max_abs_error": ("tracking", "max_abs_error_rad"),
}


def _same_metrics(mine: dict, cli_axes: dict, what: str) -> None:
    assert set(mine) == set(cli_axes), what
    for axis, values in mine.items():
        for metric, value in values.items():
            assert metric in JSON_METRICS, f"{metric}: add its JSON name to JSON_METRICS"
            theirs = cli_axes[axis]
            for key in JSON_METRICS[metric]:
                theirs = None if theirs is None else theirs[key]
            if isinstance(theirs, bool):
                theirs = float(theirs)
            # JSON writes a non-finite number as null.
            if value is None or not math.isfinite(value):
                assert theirs is None, f"{what} {axis}.{metric}: {value} != {theirs}"
            else:
                assert float(value).hex() == float(theirs).hex(), \
                    f"{what} {axis}.{metric}: {value!r} (Python) != {theirs!r} (CLI)"


def _options(arguments: dict, flags: dict) -> list:
    """The command line options of a call's keyword arguments (`flags`: name -> option)."""
    import ce150_orchestrator as ce150

    out = []
    for name, option in flags.items():
        value = arguments.get(name)
        if value is None or value == () or value == []:
            continue
        if name == "start_values":
            for assignment in ce150._assignments(value):
                out += [option, assignment]
        elif name == "switching":
            out += [option, ce150._SWITCHING[value]]
        elif isinstance(value, (list, tuple)):
            for item in value:
                out += [option, item]
        else:
            out += [option, value]
    return out


STUDY_FLAGS = {"preset": "--preset", "start_values": "--start-value",
               "stop_time": "--stop-time", "step_size": "--step-size",
               "system_dirs": "--system-dir"}


def _check_call(orchestrator_bin, cwd: Path, index: int, name: str, arguments: dict,
                result) -> None:
    import ce150_orchestrator as ce150

    out = cwd / f"cli-{index}"
    out.mkdir()
    what = f"README call {index + 1}, {name}"
    if name == "run":
        _cli(orchestrator_bin, cwd, "run", arguments["system"],
             *_options(arguments, {"start_values": "--start-value", "stop_time": "--stop-time",
                                   "step_size": "--step-size", "fmu_dirs": "--fmu-dir",
                                   "input_file": "--input-file"}),
             "--output-file", out / "run.csv")
        _same_arrays(result, _csv_columns(out / "run.csv"), what)
    elif name == "scenario":
        _cli(orchestrator_bin, cwd, "scenario", arguments["name"],
             *_options(arguments, {"controller": "--controller", "switching": "--switching",
                                   "system": "--system", **STUDY_FLAGS}),
             "--output-file", out / "scenario.csv", "--metrics", out / "scenario.json")
        arrays, metrics = result
        _same_arrays(arrays, _csv_columns(out / "scenario.csv"), what)
        _same_metrics(metrics, json.loads((out / "scenario.json").read_text())["axes"], what)
    elif name == "compare":
        _cli(orchestrator_bin, cwd, "compare", arguments["name"],
             *_options(arguments, {"controllers": "--controller", **STUDY_FLAGS}),
             "--output-file", out / "compare.csv", "--metrics", out / "compare.json")
        runs, metrics = result
        columns = _csv_columns(out / "compare.csv")
        cli_runs = json.loads((out / "compare.json").read_text())["runs"]
        assert [r["controller"] for r in cli_runs] == list(runs) == list(metrics), what
        for label, arrays in runs.items():
            mine = {"time": arrays["time"]}
            mine.update({f"{label}/{n}": v for n, v in arrays.items() if n != "time"})
            theirs = {n: v for n, v in columns.items()
                      if n == "time" or n.startswith(label + "/")}
            assert set(mine) == set(theirs), what
            _same_arrays(mine, theirs, f"{what} {label}")
        for run in cli_runs:
            _same_metrics(metrics[run["controller"]], run["axes"], f"{what} {run['controller']}")
    elif name in ("sweep", "sweep_on_dask"):
        assert arguments.get("first") is None and arguments.get("count") is None, \
            f"{what}: a chunk has no command line equivalent here"
        _cli(orchestrator_bin, cwd, "sweep", arguments["spec"],
             *_options(arguments, {"system_dirs": "--system-dir"}),
             "--output-file", out / "sweep.csv", "--no-figures")
        theirs = (out / "sweep.csv").read_bytes()
        if arguments.get("raw"):
            assert result == theirs, what
        else:
            expected = ce150.read_table(theirs)
            assert list(result.columns) == list(expected.columns), what
            assert result.equals(expected), what
            for column in expected.columns:
                if expected[column].dtype == np.float64:
                    _same_bits(result[column].to_numpy(), expected[column].to_numpy(),
                               f"{what} {column}")
    else:
        pytest.fail(f"{what}: the test has no command line equivalent of {name}")


def test_the_readme_python_snippets_run_in_a_fresh_venv_and_give_the_cli_numbers(
        fresh_venv, orchestrator_bin, tmp_path):
    pytest.importorskip("ce150_orchestrator")  # this venv's copy reads the recorded results
    work = tmp_path / "user"
    work.mkdir()
    assert REPO not in work.resolve().parents
    snippets = tmp_path / "snippets.json"
    snippets.write_text(json.dumps(_readme_snippets()))
    driver = tmp_path / "driver.py"
    driver.write_text(DRIVER)
    done = subprocess.run([str(fresh_venv), str(driver), str(snippets)], cwd=work,
                          env=_clean_env(fresh_venv), capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, done.stderr[-4000:]
    with open(work / "calls.pkl", "rb") as f:
        calls, facts = pickle.load(f)
    # The package ran from the fresh venv and found its own data, not the repository's files
    # and not the interpreter's folder.
    venv = fresh_venv.parent.parent
    assert Path(facts["module"]).is_relative_to(venv), facts
    assert facts["search_path"] == [facts["data_dir"], "."], facts
    assert Path(facts["data_dir"]).is_relative_to(venv), facts
    called = [name for name, _, _ in calls]
    for needed in ("scenario", "compare", "run", "sweep", "sweep_on_dask"):
        assert needed in called, f"the README's snippets call no {needed}: {called}"
    for index, (name, arguments, result) in enumerate(calls):
        _check_call(orchestrator_bin, work, index, name, arguments, result)
