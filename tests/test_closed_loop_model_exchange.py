"""The continuous closed loop: CE150 ME + FISC ME integrated together by the orchestrator
(`run ce150-fisc.ssp --interface-type me`), against an independent SciPy solve_ivp (DOP853) of
the same continuous-time system.

The SciPy system is assembled here from the repository's independent Python references: the
plant's right-hand side of test_ce150_scipy.py and the FISC law of closed_loop/numpy_reference.py
(its forward-Euler step turned into rates: dz = E, dXhat = A_m Xhat + (Ahat - A_m) X + B u,
dAhat = gamma e X^T on the adapted entries). 68 states: x (9), z, Xhat, Ahat of both axes.
"""
from __future__ import annotations

import csv
import subprocess
import time

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from closed_loop import numpy_reference as ref
from test_ce150_scipy import TABLE_2, plant_rhs

STOP = 50.0
INTERVAL = 0.01


def subsystem_layout(sub):
    n = sub.n
    return n, n + n + n * n


def set_subsystem(sub, y):
    n = sub.n
    sub.z = list(y[:n])
    sub.Xhat = list(y[n:2 * n])
    sub.A = [list(y[2 * n + i * n: 2 * n + (i + 1) * n]) for i in range(n)]


def subsystem_rates(sub, X, Xd, dXd):
    n = sub.n
    u, _, _ = sub.outputs(X, Xd, dXd)
    E = [X[i] - Xd[i] for i in range(n)]
    lam, A, Xhat = sub.lam, sub.A, sub.Xhat
    dXhat = [-lam * Xhat[i] + sum(A[i][j] * X[j] for j in range(n)) + lam * X[i] + sub.B[i] * u
             for i in range(n)]
    e = [X[i] - Xhat[i] for i in range(n)]
    dA = [[0.0] * n for _ in range(n)]
    for i, j in sub.adapted:
        dA[i][j] = sub.gamma * e[i] * X[j]
    return u, E + dXhat + [v for row in dA for v in row]


def closed_loop(psi_ref=0.5, phi_ref=0.5):
    controller = ref.Controller(ref.preset("paper"))
    h, v = controller.h, controller.v
    _, len_h = subsystem_layout(h)
    _, len_v = subsystem_layout(v)

    def rhs(_, y):
        x = y[:9]
        set_subsystem(h, y[9:9 + len_h])
        set_subsystem(v, y[9 + len_h:])
        u1, rates_h = subsystem_rates(h, list(x[0:4]), [psi_ref, 0, 0, 0], [0, 0, 0, 0])
        u2, rates_v = subsystem_rates(v, list(x[4:9]), [phi_ref, 0, 0, 0, 0], [0] * 5)
        return list(plant_rhs(x, u1, u2, 0.0, 0.0, TABLE_2)) + rates_h + rates_v

    def initial(sub):
        n = sub.n
        return [0.0] * n + [0.0] * n + [a for row in sub.A for a in row]

    y0 = [0.0] * 9 + initial(h) + initial(v)
    return rhs, np.array(y0)


def test_plant_and_fisc_as_me_match_scipy_dop853_on_step(orchestrator_bin, repo_root, tmp_path):
    refs = tmp_path / "refs.csv"
    refs.write_text(f"time,controller.psi_ref,controller.phi_ref\n0,0.5,0.5\n{STOP},0.5,0.5\n")
    out = tmp_path / "me.csv"
    started = time.perf_counter()
    subprocess.run(
        [str(orchestrator_bin), "run", str(repo_root / "target" / "fmu" / "ce150-fisc.ssp"),
         "--interface-type", "me", "--relative-tolerance", "1e-10", "--stop-time", str(STOP),
         "--step-size", str(INTERVAL), "--input-file", str(refs), "--output-file", str(out),
         "--quiet"],
        check=True,
    )
    wall = time.perf_counter() - started
    with out.open() as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["time"]) for r in rows])
    psi = np.array([float(r["plant.psi"]) for r in rows])
    phi = np.array([float(r["plant.phi"]) for r in rows])
    assert len(t) == round(STOP / INTERVAL) + 1 and t[-1] == STOP

    rhs, y0 = closed_loop()
    started = time.perf_counter()
    solution = solve_ivp(rhs, (0.0, STOP), y0, method="DOP853", rtol=1e-10, atol=1e-10,
                         t_eval=t)
    scipy_wall = time.perf_counter() - started
    assert solution.success, solution.message
    error_psi = np.max(np.abs(psi - solution.y[0]))
    error_phi = np.max(np.abs(phi - solution.y[4]))
    print(f"closed loop ME, step, 50 s: |psi - DOP853| = {error_psi:.2e} rad, "
          f"|phi - DOP853| = {error_phi:.2e} rad; orchestrator {wall:.2f} s (process), "
          f"SciPy {scipy_wall:.1f} s, {solution.nfev} RHS evaluations")
    assert error_psi <= 1e-6
    assert error_phi <= 1e-6
    # The loop settles: the paper's step reaches its references.
    assert abs(psi[-1] - 0.5) < 1e-3 and abs(phi[-1] - 0.5) < 1e-3


def test_the_sign_law_is_refused_under_me_with_a_clear_message(orchestrator_bin, repo_root,
                                                              tmp_path):
    result = subprocess.run(
        [str(orchestrator_bin), "run", str(repo_root / "target" / "fmu" / "ce150-fisc.ssp"),
         "--interface-type", "me", "--stop-time", "1", "--start-value",
         "controller.switching=3", "--quiet"],
        capture_output=True, text=True,
    )
    assert result.returncode != 0
    assert "use Co-Simulation" in result.stderr, result.stderr
