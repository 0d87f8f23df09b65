"""The FMPy master (``closed_loop/fmpy_master.py``) against the orchestrator.

Both masters drive the same two FMUs in the same Gauss-Seidel order (docs/model.md section 6) and
do no arithmetic of their own on the exchanged values, so the trajectories must agree to
rounding (1e-12), whatever the switching law: even the chattering sign law is reproduced
exactly when both sides feed the FMUs the same doubles.
"""

from __future__ import annotations

import numpy as np
import pytest

from closed_loop import fmpy_master, runs

TOLERANCE = 1e-12
COMPARED = runs.STATE_COLUMNS + ("controller.u1", "controller.u2")


def total_variation_per_second(u: np.ndarray) -> float:
    return float(np.sum(np.abs(np.diff(u))) / runs.STOP_TIME)


@pytest.mark.parametrize(
    "scenario, preset, switching",
    [
        ("step", "paper", None),  # the criterion
        ("step", "robust", None),  # --preset reaches the controller
        ("step", "paper", "sign"),  # --switching reaches the controller
        ("disturbance-sine", "paper", None),  # time-varying plant inputs
    ],
)
def test_orchestrator_matches_fmpy_master(orchestrator_bin, ce150_fmu, fisc_fmu, tmp_path,
                                          scenario, preset, switching):
    expected = runs.fmpy(ce150_fmu, fisc_fmu, scenario, preset,
                         switching=switching or "takagi_sugeno")
    columns = runs.run_orchestrator(tmp_path, scenario, preset, switching=switching,
                                    binary=orchestrator_bin)
    k = runs.on_grid(columns["time"])
    worst = {}
    for name in COMPARED:
        assert name in columns, f"the orchestrator's results have no column {name}"
        worst[name] = float(np.max(np.abs(columns[name] - expected.column(name)[k])))
    print(f"{scenario}/{preset}/{switching}: max differences " +
          ", ".join(f"{n} {v:.2e}" for n, v in worst.items()))
    for name, value in worst.items():
        assert value <= TOLERANCE, f"{name}: max difference {value:.3e}"


# ---------------------------------------------------------------------------------------------
# The FMPy master itself: what it sets reaches the FMUs.


def test_master_time_grid_and_exchange(ce150_fmu, fisc_fmu):
    run = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper")
    n = round(runs.STOP_TIME / runs.H)
    assert run.x.shape == (n + 1, 9)
    np.testing.assert_array_equal(run.time, np.arange(n + 1) * runs.H)
    # Gauss-Seidel: the plant holds the controller output of the same instant.
    np.testing.assert_array_equal(run.plant_inputs["u1"], run.controller["u1"])
    # From rest, with the controller acting at t = 0 (direct feedthrough of the references).
    assert np.all(run.x[0] == 0.0)
    assert run.controller["u1"][0] != 0.0 and run.controller["sigma_h"][0] == pytest.approx(-0.35)


def test_robust_preset_reaches_the_controller(ce150_fmu, fisc_fmu):
    """u2_min = -0.4455 in the robust preset: the limit is active on track-square and holds;
    the paper preset goes below it on the same scenario."""
    robust = runs.fmpy(ce150_fmu, fisc_fmu, "track-square", "robust")
    paper = runs.fmpy(ce150_fmu, fisc_fmu, "track-square", "paper")
    u2_min = fmpy_master.preset_values("robust")["u2_min"]
    assert u2_min == -0.4455
    assert np.min(robust.controller["u2"]) == u2_min
    assert np.min(paper.controller["u2"]) < u2_min - 0.1
    # W = 2: the switching term reaches +-2 (the paper's saturates at +-1).
    assert np.max(np.abs(robust.controller["ufs_v"])) == pytest.approx(2.0)
    assert np.max(np.abs(paper.controller["ufs_v"])) == pytest.approx(1.0)


def test_switching_enumeration_reaches_the_controller(ce150_fmu, fisc_fmu):
    """switching = sign (set by name through the SwitchingLaw Enumeration): u_fs is +-W only
    and TV(u)/s is at least 100x that of the default Takagi-Sugeno law."""
    fuzzy = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper")
    sign = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper", switching="sign")
    values = np.unique(np.abs(sign.controller["ufs_h"]))
    assert set(values) <= {0.0, 1.0}
    assert len(np.unique(np.abs(fuzzy.controller["ufs_h"]))) > 100
    for name in ("u1", "u2"):
        assert total_variation_per_second(sign.controller[name]) >= 100.0 * \
            total_variation_per_second(fuzzy.controller[name])


def test_jacobi_variant_lags_one_step(ce150_fmu, fisc_fmu):
    """In the Jacobi variant the plant holds a controller output computed before the
    controller saw the newest state; the loop still settles, close to Gauss-Seidel."""
    jacobi = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper", algorithm="jacobi")
    gauss_seidel = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper")
    lag = np.max(np.abs(jacobi.plant_inputs["u1"][1:] - jacobi.controller["u1"][1:]))
    assert lag > 1e-6  # the one-step delay shows
    difference = np.max(np.abs(jacobi.x[:, [0, 4]] - gauss_seidel.x[:, [0, 4]]))
    assert 1e-6 < difference < 1e-2
    assert abs(jacobi.x[-1, 0] - 0.5) < 1e-2 and abs(jacobi.x[-1, 4] - 0.5) < 1e-2
