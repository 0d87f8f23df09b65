"""CE150.fmu simulated by FMPy against an independent SciPy integration of eq. (4.1).

The reference here is written from docs/model.md (section 2) alone: it shares no code or data
with the Rust model. Both sides integrate the same zero-order-hold input signal:

* FMPy's co-simulation loop calls ``Input.apply(t_k)`` and then ``doStep(t_k, h)`` at every
  communication point ``t_k = k h`` (h = the output interval, 1 ms here). ``apply`` interpolates
  the input table linearly at ``t_k`` and, at a repeated time row, takes the value after the
  discontinuity. The FMU then holds that value over ``[t_k, t_k + h)``.
* So the plant sees, on ``[t_k, t_{k+1})``, the signal's right-hand value at ``t_k``. Every
  discontinuity of our signals sits on the 1 ms grid, ramps are linear between grid points, and
  the reference integrates (4.1) with exactly those held values, piecewise between the points
  where the held value changes (each 1 ms during a ramp), with tight tolerances.

The plant integrates with RK4 at max_step = 1 ms, whose global error here is about 1e-10 rad,
well inside the 1e-6 rad the test demands (a one-step lag of the inputs would miss it by 2e-3).
FMPy's ``step_size`` only concerns Model Exchange; for Co-Simulation the communication step is
the output interval.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

H = 1e-3  # communication step and output interval [s]

# Table 2 (Morbidi 2006/2007) and docs/model.md's actuator range.
TABLE_2 = {
    "tau_g": 0.0383,
    "a1": 0.186,
    "b1": -0.0445,
    "a2": 0.033,
    "b2": 0.0294,
    "b_psi": 0.005,
    "I_psi": 0.00437,
    "b_phi": 0.00869,
    "I_phi": 0.00414,
    "T1": 0.1,
    "T2": 0.25,
    "k_r": -0.00891,
    "t_or": 2.7,
    "t_pr": 0.75,
    "k_gyro": 0.015,
    "u_min": -1.0,
    "u_max": 1.0,
}

INPUTS = ("u1", "u2", "d_psi", "d_phi")


def plant_rhs(x, u1, u2, d_psi, d_phi, p):
    """dx/dt of (4.1); u1, u2 are clipped to [u_min, u_max] first and used clipped everywhere."""
    u1 = min(max(u1, p["u_min"]), p["u_max"])
    u2 = min(max(u2, p["u_min"]), p["u_max"])
    x1, x2, x3, x4, x5, x6, x7, x8, x9 = x
    dx2 = (
        -p["tau_g"] * math.sin(x1)
        - p["b_psi"] * x2
        + p["a1"] * x3**2
        + p["b1"] * x3
        - p["k_gyro"] * math.cos(x1) * x6 * u1
    ) / p["I_psi"] + d_psi
    dx6 = (
        -p["b_phi"] * x6
        + p["a2"] * x7**2
        + p["b2"] * x7
        - x9
        - p["k_r"] * p["t_or"] / p["t_pr"] * u1
    ) / p["I_phi"] + d_phi
    dx9 = -x9 / p["t_pr"] + (p["k_r"] / p["t_pr"] - p["k_r"] * p["t_or"] / p["t_pr"] ** 2) * u1
    return np.array(
        [
            x2,
            dx2,
            (x4 - x3) / p["T1"],
            (u1 - x4) / p["T1"],
            x6,
            dx6,
            (x8 - x7) / p["T2"],
            (u2 - x8) / p["T2"],
            dx9,
        ]
    )


# --------------------------------------------------------------------------------------------
# Input signals: per input, segments (k_start, k_end, v_start, v_end) in communication-step
# indices, covering [0, K) without gaps; the value is linear inside a segment (a step where two
# segments meet with different values). No discontinuity at t = 0: FMPy holds the first row there.


def scenario_signals(n_steps):
    """Steps, ramps, clipped pulses and disturbance pulses over n_steps (20000 = 20 s)."""
    assert n_steps == 20000
    return {
        "u1": [
            (0, 500, 0.0, 0.0),
            (500, 4000, 0.45, 0.45),  # step at 0.5 s
            (4000, 5500, 0.45, 0.3),  # ramp down
            (5500, 9000, 0.3, 0.3),
            (9000, 9200, 1.6, 1.6),  # pulse above the actuator range: clipped to 1
            (9200, 13000, 0.5, 0.5),
            (13000, 14500, 0.5, 0.08),  # ramp onto the falling branch of the main torque
            (14500, 16000, 0.08, 0.08),
            (16000, 20000, 0.4, 0.4),
        ],
        "u2": [
            (0, 1000, 0.0, 0.0),
            (1000, 3000, -0.2, -0.2),  # step at 1 s
            (3000, 4500, -0.2, 0.3),  # ramp up
            (4500, 10000, 0.3, 0.3),
            (10000, 10300, -1.8, -1.8),  # clipped to -1
            (10300, 16000, -0.15, -0.15),
            (16000, 17500, -0.15, -0.6),  # ramp below -b2/(2 a2) = -0.4455
            (17500, 20000, -0.6, -0.6),
        ],
        "d_psi": [
            (0, 6000, 0.0, 0.0),
            (6000, 6500, 0.4, 0.4),  # disturbance pulse
            (6500, 20000, 0.0, 0.0),
        ],
        "d_phi": [
            (0, 11000, 0.0, 0.0),
            (11000, 12000, -0.3, -0.3),
            (12000, 20000, 0.0, 0.0),
        ],
    }


def value_at_step(segments, k):
    """The value FMPy applies at communication point k (right-hand limit at k h)."""
    for k0, k1, v0, v1 in segments:
        if k0 <= k < k1:
            return v0 + (v1 - v0) * (k - k0) / (k1 - k0)
    return segments[-1][3]  # past the table: FMPy holds the last value


def left_value(segments, k):
    """The limit from the left at k h (the end of the segment that ends at k)."""
    for k0, k1, v0, v1 in segments:
        if k0 < k <= k1:
            return v0 + (v1 - v0) * (k - k0) / (k1 - k0)
    return segments[0][2]


def input_table(signals, n_steps):
    """The FMPy input: a structured array with a repeated time row at every discontinuity."""
    breakpoints = sorted({k for segs in signals.values() for seg in segs for k in seg[:2]})
    rows = []
    for k in breakpoints:
        left = tuple(left_value(signals[name], k) for name in INPUTS)
        right = tuple(value_at_step(signals[name], k) for name in INPUTS)
        t = k / 1000.0
        if k > 0 and left != right:
            rows.append((t,) + left)
        rows.append((t,) + right)
    dtype = [("time", np.float64)] + [(name, np.float64) for name in INPUTS]
    table = np.array(rows, dtype=dtype)
    assert table["time"][-1] == n_steps / 1000.0
    return table


def held_inputs(signals, n_steps):
    """(n_steps, 4): the input held over each communication step."""
    return np.array(
        [[value_at_step(signals[name], k) for name in INPUTS] for k in range(n_steps)]
    )


def reference_solution(x0, held, p):
    """(n_steps + 1, 9) states on the communication grid, by DOP853 (rtol 1e-10, atol 1e-12),
    integrated piecewise between the points where the held input changes."""
    n_steps = len(held)
    out = np.empty((n_steps + 1, 9))
    out[0] = x0
    x = np.array(x0, dtype=float)
    k0 = 0
    while k0 < n_steps:
        k1 = k0 + 1
        while k1 < n_steps and np.array_equal(held[k1], held[k0]):
            k1 += 1
        u = tuple(held[k0])
        grid = np.arange(k0, k1 + 1) * H
        sol = solve_ivp(
            lambda t, y: plant_rhs(y, *u, p),
            (grid[0], grid[-1]),
            x,
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
            t_eval=grid,
            max_step=0.05,
        )
        assert sol.success, sol.message
        out[k0 + 1 : k1 + 1] = sol.y[:, 1:].T
        x = sol.y[:, -1]
        k0 = k1
    return out


def rk4_solution(x0, held, p, substeps=1):
    """The same signal with classical RK4 (an independent check of the reference)."""
    out = np.empty((len(held) + 1, 9))
    out[0] = x = np.array(x0, dtype=float)
    dt = H / substeps
    for k, u in enumerate(held):
        for _ in range(substeps):
            k1 = plant_rhs(x, *u, p)
            k2 = plant_rhs(x + 0.5 * dt * k1, *u, p)
            k3 = plant_rhs(x + 0.5 * dt * k2, *u, p)
            k4 = plant_rhs(x + dt * k3, *u, p)
            x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = x
    return out


N_STEPS = 20000
X0 = [0.05, 0.0, 0.0, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0]  # psi(0) = 0.05 rad, dphi/dt(0) = -0.1 rad/s

# Parameter sets: the defaults, and a modified set that checks the parameters reach the FMU
# (a narrower actuator range, so the clipping bound itself is exercised, and a smaller max_step).
CASES = {
    "defaults": {},
    "modified": {"u_max": 0.8, "u_min": -0.9, "k_gyro": 0.03, "b_phi": 0.012, "max_step": 2.5e-4},
}


@pytest.fixture(scope="module")
def signals():
    return scenario_signals(N_STEPS)


@pytest.fixture(scope="module")
def held(signals):
    return held_inputs(signals, N_STEPS)


@pytest.fixture(scope="module")
def reference(held):
    return reference_solution(X0, held, TABLE_2)


@pytest.mark.parametrize("case", list(CASES))
def test_fmpy_matches_scipy_reference(ce150_fmu, signals, held, reference, case):
    import fmpy

    overrides = CASES[case]
    p = dict(TABLE_2, **{k: v for k, v in overrides.items() if k != "max_step"})
    expected = reference if not overrides else reference_solution(X0, held, p)
    if overrides:
        # The modified parameters change the trajectory far beyond the tolerance, so this case
        # fails if the FMU ignores its start values.
        assert np.max(np.abs(expected[:, [0, 4]] - reference[:, [0, 4]])) > 1e-2

    start_values = {"x[1]": X0[0], "x[6]": X0[5], **overrides}
    result = fmpy.simulate_fmu(
        ce150_fmu,
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=N_STEPS * H,
        output_interval=H,
        start_values=start_values,
        input=input_table(signals, N_STEPS),
        output=["psi", "phi"] + [f"x[{i}]" for i in range(1, 10)],
    )

    assert len(result) == N_STEPS + 1
    np.testing.assert_allclose(result["time"], np.arange(N_STEPS + 1) * H, rtol=0, atol=1e-9)

    psi_error = np.max(np.abs(result["psi"] - expected[:, 0]))
    phi_error = np.max(np.abs(result["phi"] - expected[:, 4]))
    print(f"{case}: max |psi error| = {psi_error:.3e} rad, max |phi error| = {phi_error:.3e} rad")
    assert psi_error <= 1e-6
    assert phi_error <= 1e-6
    # psi and phi are copies of x[1], x[5]; every other state agrees as well.
    np.testing.assert_array_equal(result["psi"], result["x[1]"])
    np.testing.assert_array_equal(result["phi"], result["x[5]"])
    for i in range(9):
        error = np.max(np.abs(result[f"x[{i + 1}]"] - expected[:, i]))
        assert error <= 1e-6, f"x[{i + 1}]: max error {error:.3e}"

    # The run exercises the model: psi and phi move far, the clipped pulses saturate the motors.
    assert np.ptp(expected[:, 0]) > 0.3 and np.ptp(expected[:, 4]) > 1.0
    u_max, u_min = p["u_max"], p["u_min"]
    assert np.max(held[:, 0]) > u_max and np.min(held[:, 1]) < u_min


# --------------------------------------------------------------------------------------------
# Checks of the reference itself (they need no FMU).


def test_input_table_reproduces_the_held_signal(signals, held):
    """FMPy's own interpolation (what ``Input.apply`` sets before each ``doStep``: linear between
    rows, the value after a repeated time row) gives, at every grid point, the held signal the
    reference integrates."""
    from fmpy.simulation import Input

    table = input_table(signals, N_STEPS)
    t = table["time"]
    columns = np.stack([table[name] for name in INPUTS])
    for k in range(N_STEPS + 1):
        time = k * H  # FMPy's communication points are start_time + n * output_interval
        values, _ = Input.interpolate(time=time, t=t, table=columns, after_event=True)
        expected = held[k] if k < N_STEPS else [value_at_step(signals[n], k) for n in INPUTS]
        np.testing.assert_allclose(values, expected, rtol=0, atol=1e-14, err_msg=f"k = {k}")


def test_reference_agrees_with_an_independent_rk4(held, reference):
    """Fine-step RK4 in plain Python over the same held signal converges to the reference."""
    rk4 = rk4_solution(X0, held, TABLE_2, substeps=2)
    assert np.max(np.abs(rk4 - reference)) < 1e-8


def test_reference_steady_state_satisfies_the_gravity_balance():
    """At constant u1 (u2 balancing the reaction torque, so phi comes to rest):
    sin x1 = (a1 u1^2 + b1 u1) / tau_g."""
    p = TABLE_2
    for u1 in (0.1, 0.3, 0.5):
        c = p["k_r"] * u1
        u2 = (-p["b2"] + math.sqrt(p["b2"] ** 2 + 4 * p["a2"] * c)) / (2 * p["a2"])
        sol = solve_ivp(
            lambda t, y: plant_rhs(y, u1, u2, 0.0, 0.0, p),
            (0.0, 120.0),
            np.zeros(9),
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
        )
        x = sol.y[:, -1]
        expected = (p["a1"] * u1**2 + p["b1"] * u1) / p["tau_g"]
        assert abs(math.sin(x[0]) - expected) < 1e-8, (u1, math.sin(x[0]), expected)
        assert abs(x[5]) < 1e-8 and abs(x[1]) < 1e-8
