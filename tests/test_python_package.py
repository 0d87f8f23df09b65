"""The Python package (orchestrator/python, installed into the venv by `cargo xtask test`)
against the command line: run, scenario and sweep give the CLI's numbers bit for bit; a sweep
split into chunks on a Dask LocalCluster of two worker processes gives the local table."""
from __future__ import annotations

import subprocess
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
