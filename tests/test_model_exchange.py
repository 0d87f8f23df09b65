"""Model Exchange in the orchestrator, against SciPy and FMPy.

The test FMUs are the real FMI 2.0 Reference FMUs (Dahlquist, VanDerPol, BouncingBall, Stair) of
`../shared/fmus/Reference-FMUs-0.0.41/fmi2/` beside the repository; without them the tests skip,
saying so.
"""
from __future__ import annotations

import csv
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

REFERENCE_FMUS = (Path(__file__).resolve().parent.parent.parent / "shared" / "fmus"
                  / "Reference-FMUs-0.0.41" / "fmi2")
MODELS = ("Dahlquist", "VanDerPol", "BouncingBall", "Stair")


@pytest.fixture(scope="module")
def me_fmus() -> dict[str, Path]:
    fmus = {name: REFERENCE_FMUS / f"{name}.fmu" for name in MODELS}
    missing = [str(path) for path in fmus.values() if not path.is_file()]
    if missing:
        pytest.skip(f"the Reference FMUs are missing: {', '.join(missing)}")
    return fmus


def simulate_me(orchestrator_bin: Path, fmu: Path, tmp_path: Path, *options: str) -> dict:
    out = tmp_path / f"{fmu.stem}.csv"
    subprocess.run(
        [str(orchestrator_bin), "simulate", str(fmu), "--interface-type", "me",
         "--output-file", str(out), *options],
        check=True,
    )
    with out.open() as f:
        rows = list(csv.reader(f))
    names, values = rows[0], np.array(rows[1:], dtype=float)
    return {name: values[:, i] for i, name in enumerate(names)}


def test_van_der_pol_matches_scipy_dop853_at_rtol_1e_12(orchestrator_bin, me_fmus, tmp_path):
    result = simulate_me(orchestrator_bin, me_fmus["VanDerPol"], tmp_path, "--solver", "dopri5",
                         "--relative-tolerance", "1e-12", "--output-interval", "0.1",
                         "--stop-time", "20")
    t = result["time"]
    assert len(t) == 201 and t[-1] == 20.0

    def van_der_pol(_, x, mu=1.0):
        return [x[1], mu * (1 - x[0] ** 2) * x[1] - x[0]]

    reference = solve_ivp(van_der_pol, (0, 20), [2.0, 0.0], method="DOP853",
                          rtol=1e-12, atol=1e-12, t_eval=t)
    error = max(np.max(np.abs(result["x0"] - reference.y[0])),
                np.max(np.abs(result["x1"] - reference.y[1])))
    print(f"VanDerPol, 20 s, rtol 1e-12: max |orchestrator - DOP853| = {error:.3e}")
    # Two solvers, each with a global error of some 1e-11 over 20 s of a limit cycle.
    assert error < 1e-10


def test_dahlquist_matches_the_exact_solution(orchestrator_bin, me_fmus, tmp_path):
    result = simulate_me(orchestrator_bin, me_fmus["Dahlquist"], tmp_path,
                         "--relative-tolerance", "1e-10")
    error = np.max(np.abs(result["x"] - np.exp(-result["time"])))
    print(f"Dahlquist, rtol 1e-10: max error {error:.3e}")
    assert error < 1e-9


def bounce_times(time: np.ndarray, v: np.ndarray) -> list[float]:
    """Events are two rows at one instant: falling before, rising (or at rest) after."""
    return [time[i] for i in range(1, len(time))
            if time[i] == time[i - 1] and v[i - 1] < 0 <= v[i]]


def test_bouncing_ball_agrees_with_fmpy_cvode_and_the_analytic_bounces(
        orchestrator_bin, me_fmus, tmp_path):
    from fmpy import simulate_fmu

    result = simulate_me(orchestrator_bin, me_fmus["BouncingBall"], tmp_path,
                         "--relative-tolerance", "1e-8")
    ours = bounce_times(result["time"], result["v"])
    g, e, t, speed, analytic = 9.81, 0.7, math.sqrt(2 / 9.81), 0.0, []
    speed = g * t
    while t <= 3.0:
        analytic.append(t)
        speed *= e
        if speed < 0.1:
            break
        t += 2 * speed / g
    assert len(ours) == len(analytic)
    assert max(abs(a - b) for a, b in zip(ours, analytic)) < 1e-6

    # FMPy integrates the same FMU with CVode: the test FMU behaves there as here.
    fmpy_result = simulate_fmu(str(me_fmus["BouncingBall"]), fmi_type="ModelExchange",
                               solver="CVode", relative_tolerance=1e-8, output_interval=0.01,
                               stop_time=3.0)
    theirs = bounce_times(fmpy_result["time"], fmpy_result["v"])
    print(f"bounces: analytic {analytic[:3]}..., orchestrator {ours[:3]}..., FMPy {theirs[:3]}...")
    assert len(theirs) >= 8
    assert max(abs(a - b) for a, b in zip(theirs[:8], analytic[:8])) < 1e-4


def test_stair_counts_at_its_time_events_and_ends_like_fmpy(orchestrator_bin, me_fmus, tmp_path):
    """The Reference Stair counts up at every second and asks to terminate at t = 9: the last
    row is the one before that event, as FMPy writes it (issue 15 item 5)."""
    from fmpy import simulate_fmu

    result = simulate_me(orchestrator_bin, me_fmus["Stair"], tmp_path,
                         "--output-interval", "0.2", "--stop-time", "10")
    steps = [result["time"][i] for i in range(1, len(result["time"]))
             if result["counter"][i] == result["counter"][i - 1] + 1]
    assert steps == [float(k) for k in range(1, 9)]
    fmpy_result = simulate_fmu(str(me_fmus["Stair"]), fmi_type="ModelExchange",
                               output_interval=0.2, stop_time=10.0)
    fmpy_steps = [fmpy_result["time"][i] for i in range(1, len(fmpy_result))
                  if fmpy_result["counter"][i] == fmpy_result["counter"][i - 1] + 1]
    assert fmpy_steps == steps
    # The same last rows: t = 9 once, with the counter before the event.
    assert result["time"][-1] == fmpy_result["time"][-1] == 9.0
    assert result["counter"][-1] == fmpy_result["counter"][-1] == 9
    assert list(result["time"]).count(9.0) == list(fmpy_result["time"]).count(9.0) == 1
