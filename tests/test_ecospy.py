"""A second, independent master: ecos (C++, PyPI ``ecospy``) runs our two FMUs.

ecos's only stepping algorithm is a fixed-step Jacobi scheme (see ``closed_loop/ecos_master.py``
for what its sources do). It is compared, on the ``step`` scenario (references 0.5 rad as
start values, no disturbance), with

* the Jacobi variant of our FMPy master (same exchange as ecos), to 1e-12;
* the orchestrator's ``--algorithm jacobi`` run, to 1e-12;
* itself loading the shipped ``target/fmu/ce150-fisc.ssp``, unchanged.

Each master only copies doubles between the FMUs, so when the exchange is the same the results
are the same to the last bit; 1e-12 leaves room for nothing but a different exchange.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from closed_loop import ecos_master, runs

TOLERANCE = 1e-12


@functools.lru_cache(maxsize=None)
def ecos_step(ce150_fmu: str, fisc_fmu: str, preset: str) -> ecos_master.MasterRun:
    return ecos_master.run_step(ce150_fmu, fisc_fmu, preset=preset, h=runs.H,
                                stop_time=runs.STOP_TIME)


def max_difference(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def assert_same_run(got, expected, label: str) -> None:
    worst = {
        "x": max_difference(got.x, expected.x),
        "plant.u1": max_difference(got.plant_inputs["u1"], expected.plant_inputs["u1"]),
        "plant.u2": max_difference(got.plant_inputs["u2"], expected.plant_inputs["u2"]),
    }
    for name in expected.controller:
        worst[f"controller.{name}"] = max_difference(got.controller[name], expected.controller[name])
    print(f"{label}: " + ", ".join(f"{n} {v:.2e}" for n, v in worst.items()))
    for name, value in worst.items():
        assert value <= TOLERANCE, f"{label}: {name} differs by {value:.3e}"


@pytest.mark.parametrize("preset", ["paper", "robust"])
def test_ecos_matches_the_jacobi_fmpy_master(ce150_fmu, fisc_fmu, preset):
    got = ecos_step(ce150_fmu, fisc_fmu, preset)
    n = round(runs.STOP_TIME / runs.H)
    assert got.x.shape == (n + 1, 9)
    # ecos accumulates t += h; it stays on the grid to rounding.
    np.testing.assert_allclose(got.time, np.arange(n + 1) * runs.H, rtol=0, atol=1e-9)
    expected = runs.fmpy(ce150_fmu, fisc_fmu, "step", preset, algorithm="jacobi")
    assert_same_run(got, expected, f"ecos vs FMPy Jacobi ({preset})")
    # It is a closed loop that does its job.
    assert abs(got.x[-1, 0] - 0.5) < 1e-2 and abs(got.x[-1, 4] - 0.5) < 1e-2


def test_ecos_steps_jacobi_not_gauss_seidel(ce150_fmu, fisc_fmu):
    """The plant lags one controller update behind (Jacobi), visibly unlike Gauss-Seidel."""
    got = ecos_step(ce150_fmu, fisc_fmu, "paper")
    gauss_seidel = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper")
    assert max_difference(got.x[:, 0], gauss_seidel.x[:, 0]) > 1e-6
    # ecos reports the controller's output after the exchange, i.e. from the new x: the plant
    # holds the one from before.
    assert max_difference(got.plant_inputs["u1"][1:], got.controller["u1"][1:]) > 1e-6


def test_ecos_matches_the_orchestrator_jacobi_run(orchestrator_bin, ce150_fmu, fisc_fmu, tmp_path):
    """``orchestrator scenario step --algorithm jacobi``: the orchestrator records, at t_k, the
    values its buffer holds for the step from t_k, so its ``controller.u1`` is what the plant
    holds over [t_k, t_{k+1}): ecos's ``plant::u1``."""
    got = ecos_step(ce150_fmu, fisc_fmu, "paper")
    columns = runs.run_orchestrator(tmp_path, "step", "paper", algorithm="jacobi",
                                    binary=orchestrator_bin)
    k = runs.on_grid(columns["time"])
    worst = {}
    for i, name in enumerate(runs.STATE_COLUMNS):
        worst[name] = max_difference(columns[name], got.x[k, i])
    for name in ("u1", "u2"):
        worst[f"controller.{name}"] = max_difference(columns[f"controller.{name}"],
                                                     got.plant_inputs[name][k])
    print("orchestrator Jacobi vs ecos: " + ", ".join(f"{n} {v:.2e}" for n, v in worst.items()))
    for name, value in worst.items():
        assert value <= TOLERANCE, f"{name} differs by {value:.3e}"


def test_ecos_runs_our_shipped_ssp(ce150_fmu, fisc_fmu):
    """The shipped ``target/fmu/ce150-fisc.ssp``, as ``cargo xtask fmus`` packs it, loads in ecos
    unchanged and gives the same run as the system built through ecospy's API."""
    archive = runs.REPO / "target" / "fmu" / "ce150-fisc.ssp"
    assert archive.exists(), f"{archive} is missing: run `cargo xtask fmus` first"
    got = ecos_master.run_step(preset="paper", h=runs.H, stop_time=runs.STOP_TIME, ssp=archive)
    assert_same_run(got, ecos_step(ce150_fmu, fisc_fmu, "paper"), "ecos from the shipped .ssp vs API")
