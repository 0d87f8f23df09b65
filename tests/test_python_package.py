"""The Python package (orchestrator/python, installed into the venv by `cargo xtask test`)
against the command line: run, scenario, compare and sweep give the CLI's numbers bit for bit;
a sweep split into chunks on a Dask LocalCluster of two worker processes gives the local table;
the package finds its own FMUs and systems with no path argument; report, errors, warnings and
help() as a Python user expects them; every command of the CLI has its function (or is listed
as command-line only). tests/test_python_wheel.py runs the README's snippets from the wheel in a
fresh venv."""
from __future__ import annotations

import json
import pydoc
import re
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

ce150 = pytest.importorskip("ce150_orchestrator")

REPO = Path(__file__).resolve().parent.parent
FMU_DIR = REPO / "target" / "fmu"

# 2 x 2 grid points x 3 samples = 12 runs of 0.5 s.
SPEC = """
scenario = "step"
controller = "fisc"
stop_time = 0.5
[grid]
"controller.W_h" = [0.5, 1.0]
step_size = [0.001, 0.002]
[monte_carlo]
samples = 3
seed = 5
[monte_carlo.vary."plant.a1"]
distribution = "uniform"
low = -0.2
high = 0.2
relative = true
"""


def _csv(path: Path) -> dict:
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=float)
    return {name: data[name] for name in data.dtype.names}


def test_run_equals_the_cli(orchestrator_bin, tmp_path):
    system = FMU_DIR / "ce150-fisc.ssp"
    cli = tmp_path / "cli.csv"
    subprocess.run([orchestrator_bin, "run", system, "--stop-time", "0.3",
                    "--start-value", "plant.a1=0.2", "--start-value", "controller.W_h=0.7",
                    "--output-file", cli, "-q"], check=True)
    # A NumPy float is passed exactly like a Python float.
    mine = ce150.run(system, {"plant.a1": np.float64(0.2), "controller.W_h": 0.7}, stop_time=0.3)
    theirs = _csv(cli)
    assert set(theirs) <= set(mine)
    for name, values in theirs.items():
        assert mine[name].dtype == np.float64
        np.testing.assert_array_equal(mine[name], values, err_msg=name)


def test_scenario_equals_the_cli(orchestrator_bin, tmp_path):
    cli = tmp_path / "cli.csv"
    subprocess.run([orchestrator_bin, "scenario", "step", "--switching", "sign",
                    "--system-dir", FMU_DIR, "--stop-time", "0.4", "--step-size", "0.002",
                    "--output-file", cli, "-q"], check=True)
    arrays, metrics = ce150.scenario("step", switching="sign", stop_time=0.4, step_size=0.002,
                                     system_dirs=[FMU_DIR])
    for name, values in _csv(cli).items():
        np.testing.assert_array_equal(arrays[name], values, err_msg=name)
    assert set(metrics) == {"psi", "phi"}
    assert metrics["psi"]["iae"] > 0
    with pytest.raises(ValueError, match="no scenario"):
        ce150.scenario("nope", system_dirs=[FMU_DIR])


def test_the_package_finds_its_own_systems_and_equals_the_cli_without_a_path(
        orchestrator_bin, tmp_path):
    assert ce150.search_path() == [ce150.DATA_DIR, Path(".")]
    assert ce150.search_path([tmp_path]) == [tmp_path, ce150.DATA_DIR, Path(".")]
    assert ce150.controllers() == ["fisc", "pid"]
    assert ce150.system_file("pid") == ce150.DATA_DIR / "ce150-pid.ssp"
    # The package's copy is the packaged system.
    assert ce150.system_file().read_bytes() == (FMU_DIR / "ce150-fisc.ssp").read_bytes()
    cli = tmp_path / "cli.csv"
    subprocess.run([orchestrator_bin, "scenario", "step", "--controller", "pid", "--preset",
                    "robust", "--stop-time", "0.3", "--output-file", cli, "-q"],
                   check=True, cwd=tmp_path)
    arrays, _ = ce150.scenario("step", controller="pid", preset="robust", stop_time=0.3)
    for name, values in _csv(cli).items():
        np.testing.assert_array_equal(arrays[name], values, err_msg=name)


def test_compare_equals_the_cli(orchestrator_bin, tmp_path):
    cli = tmp_path / "cli.csv"
    metrics_file = tmp_path / "cli.json"
    subprocess.run([orchestrator_bin, "compare", "disturbance-step", "--controller", "pid",
                    "--controller", "fisc:mamdani", "--stop-time", "0.4", "--start-value",
                    "plant.a1=0.1", "--output-file", cli, "--metrics", metrics_file, "-q"],
                   check=True)
    runs, metrics = ce150.compare("disturbance-step", controllers=["pid", "fisc:mamdani"],
                                  stop_time=0.4, start_values={"plant.a1": 0.1})
    assert list(runs) == list(metrics) == ["pid", "fisc:mamdani"]
    for name, values in _csv(cli).items():
        label, _, column = name.partition("/")
        mine = runs["pid"]["time"] if name == "time" else runs[label][column]
        np.testing.assert_array_equal(mine, values, err_msg=name)
    cli_runs = json.loads(metrics_file.read_text())["runs"]
    for run in cli_runs:
        assert metrics[run["controller"]]["psi"]["iae"] == run["axes"]["psi"]["iae_rad_s"]
        # 0.4 s end before the disturbance: no value on either side.
        disturbance = run["axes"]["phi"]["disturbance"]
        assert metrics[run["controller"]]["phi"]["disturbance_max_deviation"] is None
        assert disturbance is None
    default, _ = ce150.compare("step", stop_time=0.05)
    assert list(default) == ["fisc", "pid"]


def _cli_error(orchestrator_bin, *args) -> str:
    done = subprocess.run([orchestrator_bin, *args], capture_output=True, text=True)
    assert done.returncode == 1, done
    return done.stderr.strip().removeprefix("orchestrator: error: ")


def test_errors_carry_the_cli_message_and_a_divergence_warns(orchestrator_bin):
    cases = [
        (lambda: ce150.scenario("nope"), ["scenario", "nope"]),
        (lambda: ce150.scenario("step", controller="fisc:nope"),
         ["scenario", "step", "--controller", "fisc:nope"]),
        (lambda: ce150.compare("step", controllers=["pid", "pid"]),
         ["compare", "step", "--controller", "pid", "--controller", "pid"]),
        (lambda: ce150.scenario("step", start_values={"plant.nope": 1.0}),
         ["scenario", "step", "--start-value", "plant.nope=1.0"]),
        (lambda: ce150.run(FMU_DIR / "missing.ssp"), ["run", FMU_DIR / "missing.ssp"]),
    ]
    for call, args in cases:
        with pytest.raises(ce150.OrchestratorError) as raised:
            call()
        assert isinstance(raised.value, ValueError)
        assert str(raised.value) == _cli_error(orchestrator_bin, *args)
        assert "\n" not in str(raised.value)
    # An initial error beyond a full turn: the CLI warns and exits 3, Python warns.
    with pytest.warns(ce150.DivergedWarning, match=r"FISC takagi-sugeno on step diverged \(psi"):
        arrays, metrics = ce150.scenario("step", start_values={"plant.x[1]": 10.0},
                                         stop_time=0.01)
    assert metrics["psi"]["diverged"] == 1.0 and len(arrays["time"]) == 11
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ce150.scenario("step", stop_time=0.01)


def test_report_writes_the_study(tmp_path):
    written = ce150.report(tmp_path / "report", jobs=2)
    assert written.index == tmp_path / "report" / "index.html"
    page = written.index.read_text()
    study = json.loads(written.metrics.read_text())
    assert written.runs == len(study["runs"]) > 0
    assert len(list((tmp_path / "report" / "figures").glob("*.png"))) == written.figures
    for run in study["runs"]:
        assert run["controller"] in page
    assert sorted(key for key, _ in written.diverged) == \
        sorted(run["controller"] for run in study["runs"] if run["diverged"])


def test_linearize_equals_the_cli(orchestrator_bin, tmp_path):
    plant = FMU_DIR / "CE150.fmu"
    cli = tmp_path / "lin.json"
    # The README's command.
    subprocess.run([orchestrator_bin, "linearize", plant, "--trim", "x[1]=0.5", "--trim", "x[5]=0",
                    "--inputs", "u1,u2", "--outputs", "x[1],x[5]", "--guess", "u1=0.5",
                    "--guess", "x[3]=0.5", "--guess", "x[4]=0.5", "--output-file", cli, "-q"],
                   check=True)
    theirs = json.loads(cli.read_text())
    mine = ce150.linearize(plant, trim={"x[1]": 0.5, "x[5]": 0.0}, inputs=["u1", "u2"],
                           outputs=["x[1]", "x[5]"], guess={"u1": 0.5, "x[3]": 0.5, "x[4]": 0.5},
                           bode=tmp_path / "bode.svg")
    assert mine.json == theirs
    assert mine.A.shape == (len(mine.states), len(mine.states)) == (9, 9)
    assert mine.B.shape == (9, 2) and mine.C.shape == (2, 9) and mine.D.shape == (2, 2)
    assert np.array_equal(mine.A, np.array(theirs["A"])) and mine.A.dtype == np.float64
    assert np.array_equal(mine.eigenvalues.real, [re for re, _ in theirs["eigenvalues"]])
    assert mine.operating_point["kind"] == "trim"
    assert (tmp_path / "bode.svg").read_text().lstrip().startswith("<svg")
    with pytest.raises(ce150.OrchestratorError, match="no open input"):
        ce150.linearize(plant, trim={"x[1]": 0.5, "x[5]": 0.0}, inputs=["nonsense"])
    with pytest.raises(ce150.OrchestratorError, match="finite"):
        ce150.linearize(plant, trim={"x[1]": float("nan")})


def test_ziegler_nichols_equals_the_cli(orchestrator_bin, tmp_path):
    plant = FMU_DIR / "CE150.fmu"
    cli = tmp_path / "zn.json"
    subprocess.run([orchestrator_bin, "tune", "--method", "ziegler-nichols", "--plant", plant,
                    "--trim", "x[1]=0.5", "--trim", "x[5]=0", "--pairs", "u1:x[1],u2:x[5]",
                    "--guess", "u1=0.5", "--guess", "x[3]=0.5", "--guess", "x[4]=0.5",
                    "--output-file", cli, "-q"], check=True)
    mine = ce150.ziegler_nichols(plant, pairs=[("u1", "x[1]"), ("u2", "x[5]")],
                                 trim={"x[1]": 0.5, "x[5]": 0},
                                 guess={"u1": 0.5, "x[3]": 0.5, "x[4]": 0.5})
    assert mine == json.loads(cli.read_text())
    # The PID's shipped defaults (docs/model.md): psi Ku 0.25383, phi Ku 1.39948.
    ku = [c["ultimate"]["gain"] for c in mine["channels"]]
    assert abs(ku[0] / 0.25383 - 1) < 1e-4 and abs(ku[1] / 1.39948 - 1) < 1e-4


TUNE_SPEC = """
controller = "fisc"
preset = "paper"
scenarios = ["step"]
stop_time = 1.0
[parameters."controller.W_h"]
low = 0.5
high = 3.0
[objective]
iae = 1.0
[optimizer]
max_evaluations = 3
initial_step = 0.2
"""


def test_tune_equals_the_cli(orchestrator_bin, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(TUNE_SPEC)
    table, preset = tmp_path / "tune.csv", tmp_path / "tuned.ssv"
    subprocess.run([orchestrator_bin, "tune", spec, "--output-file", table, "--preset-file",
                    preset, "--system-dir", FMU_DIR, "--jobs", "2", "-q"], check=True)
    mine = ce150.tune(spec, jobs=1, system_dirs=[FMU_DIR])
    assert mine.preset == preset.read_text()
    import pandas as pd
    theirs = pd.read_csv(table, float_precision="round_trip")
    pd.testing.assert_frame_equal(mine.table, theirs, check_exact=True)
    assert list(mine.best) == ["controller.W_h"] and mine.violated == []
    row = theirs[theirs["controller.W_h"] == mine.best["controller.W_h"]]
    assert len(row) >= 1 and row["objective"].iloc[0] == mine.objective
    with pytest.raises(ce150.OrchestratorError):
        ce150.tune(tmp_path / "missing.toml")


# The CLI's commands that are not Python functions, and why.
COMMAND_LINE_ONLY = {
    "simulate": "one FMU, as fmusim: FMPy does it in Python",
    "info": "one FMU's model description, as `fmpy info`",
}


def test_every_command_has_its_function_with_help(orchestrator_bin):
    text = subprocess.run([orchestrator_bin, "--help"], capture_output=True, text=True,
                          check=True).stdout
    commands = re.findall(r"^  ([a-z][a-z-]*)  ", text.split("Commands:")[1].split("Options:")[0],
                          re.M)
    assert {"run", "scenario", "compare", "report", "sweep"} <= set(commands), text
    for command in commands:
        if command == "help" or command in COMMAND_LINE_ONLY:
            continue
        function = getattr(ce150, command.replace("-", "_"), None)
        assert callable(function) and command.replace("-", "_") in ce150.__all__, (
            f"`orchestrator {command}` has no Python function: add it to orchestrator/python "
            "(a #[pyfunction] in src/lib.rs calling the study function the command calls, a "
            "wrapper with docstring and type hints in ce150_orchestrator/__init__.py), or list "
            "it in COMMAND_LINE_ONLY with the reason")
        shown = pydoc.render_doc(function, renderer=pydoc.plaintext)
        assert f"orchestrator {command}" in shown, f"help({command}) does not name the command"
        assert "->" in shown, f"help({command}) shows no return type"
    from ce150_orchestrator.dask import sweep_on_dask
    assert "orchestrator sweep" in pydoc.render_doc(sweep_on_dask, renderer=pydoc.plaintext)


def test_sweep_equals_the_cli(orchestrator_bin, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    cli = tmp_path / "runs.csv"
    subprocess.run([orchestrator_bin, "sweep", spec, "--system-dir", FMU_DIR,
                    "--output-file", cli, "--no-figures", "-q"], check=True)
    raw = ce150.sweep(spec, system_dirs=[FMU_DIR], raw=True)
    assert raw == cli.read_bytes()
    table = ce150.sweep(SPEC, system_dirs=[FMU_DIR], jobs=1)
    assert len(table) == 12
    assert list(table["run"]) == list(range(12))
    assert (table["status"] == "ok").all()
    # The DataFrame holds the CSV's numbers exactly.
    first = cli.read_text().splitlines()[1].split(",")
    header = cli.read_text().splitlines()[0].split(",")
    assert table["psi.iae"][0] == float(first[header.index("psi.iae")])
    with pytest.raises(ValueError, match="monte_carlo.samples"):
        ce150.sweep(SPEC.replace("samples = 3", "samples = 0"), system_dirs=[FMU_DIR])


def test_a_sweep_on_a_dask_local_cluster_equals_the_local_sweep():
    distributed = pytest.importorskip("dask.distributed")
    from ce150_orchestrator.dask import chunks, sweep_on_dask

    assert chunks(10, 4) == [(0, 4), (4, 4), (8, 2)]
    local = ce150.sweep(SPEC, system_dirs=[FMU_DIR], raw=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = sweep_on_dask(SPEC, client, chunk_size=5, system_dirs=[str(FMU_DIR)], raw=True)
        table = sweep_on_dask(SPEC, client, chunk_size=3, system_dirs=[str(FMU_DIR)])
    assert remote == local
    assert table.equals(ce150.read_table(local))
