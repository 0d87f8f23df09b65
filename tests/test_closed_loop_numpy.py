"""The closed loop against an independent NumPy implementation of the scheme of docs/model.md section 6.

``closed_loop/numpy_reference.py`` implements plant, identifier, FISC, the co-simulation order and
the scenarios from docs/model.md alone. Here it is compared with

* the FMPy master (``closed_loop/fmpy_master.py``, Gauss-Seidel of section 6) over our FMUs:
  the ``step`` scenario with the paper preset to 1e-6 rad on psi and phi (the issue's criterion),
  and, as further evidence, the other scenarios, the robust preset and the Mamdani law;
* the orchestrator's ``scenario step`` run (the issue's criterion, 1e-6 rad);

and the paper's qualitative results (docs/model.md section 9) are asserted on the reference.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from closed_loop import numpy_reference as ref
from closed_loop import runs

ANGLE_TOLERANCE = 1e-6  # rad, the criterion
STEP = 0.5  # rad, the step scenario's reference on both axes


def max_abs_difference(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def total_variation_per_second(u: np.ndarray, duration: float) -> float:
    """Chattering metric of section 9: sum |u_{k+1} - u_k| / T."""
    return float(np.sum(np.abs(np.diff(u))) / duration)


def settling_time(time: np.ndarray, y: np.ndarray, target: float, step: float) -> float:
    """Last entry into the 2 % band of the step."""
    outside = np.nonzero(np.abs(y - target) > 0.02 * abs(step))[0]
    return 0.0 if outside.size == 0 else float(time[min(outside[-1] + 1, time.size - 1)])


# ---------------------------------------------------------------------------------------------
# The reference against the FMUs (FMPy master) and the orchestrator


def test_step_fmpy_master_matches_numpy_reference(ce150_fmu, fisc_fmu):
    """The issue's criterion, on the FMPy master: step, paper preset, h = 1 ms, 0..50 s."""
    expected = runs.reference("step", "paper")
    got = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper")
    np.testing.assert_array_equal(got.time, expected.time)
    psi_error = max_abs_difference(got.x[:, 0], expected.psi)
    phi_error = max_abs_difference(got.x[:, 4], expected.phi)
    print(f"FMPy master vs NumPy: max |dpsi| = {psi_error:.3e} rad, max |dphi| = {phi_error:.3e} rad")
    assert psi_error <= ANGLE_TOLERANCE
    assert phi_error <= ANGLE_TOLERANCE
    # The rest of the loop agrees as well: every state, the controls, sigma and the estimates
    # (relative to their size: a_v25 is about -240).
    for i in range(9):
        assert max_abs_difference(got.x[:, i], expected.x[:, i]) <= 1e-6, f"x[{i + 1}]"
    for name in ref.CONTROLLER_OUTPUTS:
        a, b = got.controller[name], expected.controller[name]
        scale = max(1.0, float(np.max(np.abs(b))))
        assert max_abs_difference(a, b) <= 1e-6 * scale, name
    # The run is not trivial: both angles travel to the reference.
    assert abs(expected.psi[-1] - STEP) < 1e-2 and abs(expected.phi[-1] - STEP) < 1e-2


@pytest.mark.parametrize(
    "scenario, preset",
    [
        ("step", "robust"),
        ("track-sine", "paper"),
        ("track-square", "paper"),  # phi runs away (section 5): the FMU must run away the same way
        ("track-square", "robust"),
        ("disturbance-step", "paper"),
        ("disturbance-sine", "paper"),
    ],
)
def test_other_scenarios_fmpy_master_match_numpy_reference(ce150_fmu, fisc_fmu, scenario, preset):
    expected = runs.reference(scenario, preset)
    got = runs.fmpy(ce150_fmu, fisc_fmu, scenario, preset)
    psi_error = max_abs_difference(got.x[:, 0], expected.psi)
    phi_error = max_abs_difference(got.x[:, 4], expected.phi)
    print(f"{scenario}/{preset}: max |dpsi| = {psi_error:.3e}, max |dphi| = {phi_error:.3e} rad")
    assert psi_error <= ANGLE_TOLERANCE
    assert phi_error <= ANGLE_TOLERANCE
    for name in ("u1", "u2"):
        assert max_abs_difference(got.controller[name], expected.controller[name]) <= 1e-6, name


def test_mamdani_law_fmpy_master_matches_numpy_reference(ce150_fmu, fisc_fmu):
    """The Mamdani law (exact centroid in the reference) selected through the Enumeration."""
    expected = runs.reference("step", "paper", "mamdani")
    got = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper", switching="mamdani")
    assert max_abs_difference(got.x[:, 0], expected.psi) <= ANGLE_TOLERANCE
    assert max_abs_difference(got.x[:, 4], expected.phi) <= ANGLE_TOLERANCE
    assert max_abs_difference(got.controller["ufs_h"], expected.controller["ufs_h"]) <= 1e-6
    # And it is not the Takagi-Sugeno run under another name.
    ts = runs.reference("step", "paper")
    assert max_abs_difference(expected.controller["ufs_h"], ts.controller["ufs_h"]) > 1e-3


def test_sign_law_fmpy_master_follows_numpy_reference(ce150_fmu, fisc_fmu):
    """The sign law switches on the sign of sigma, which chatters about 0: rounding-level
    differences flip single samples of u, so the trajectories agree only to the chattering
    amplitude (about 4e-5 rad seen), not to 1e-6. The chattering itself must agree."""
    expected = runs.reference("step", "paper", "sign")
    got = runs.fmpy(ce150_fmu, fisc_fmu, "step", "paper", switching="sign")
    assert max_abs_difference(got.x[:, 0], expected.psi) <= 1e-3
    assert max_abs_difference(got.x[:, 4], expected.phi) <= 1e-3
    for name in ("u1", "u2"):
        tv_got = total_variation_per_second(got.controller[name], runs.STOP_TIME)
        tv_expected = total_variation_per_second(expected.controller[name], runs.STOP_TIME)
        assert tv_got == pytest.approx(tv_expected, rel=0.01), name


def test_step_orchestrator_matches_numpy_reference(orchestrator_bin, tmp_path):
    """The issue's criterion: ``orchestrator scenario step --preset paper --step-size 0.001``."""
    expected = runs.reference("step", "paper")
    columns = runs.run_orchestrator(tmp_path, "step", "paper", binary=orchestrator_bin)
    k = runs.on_grid(columns["time"])
    psi_error = max_abs_difference(columns["plant.x[1]"], expected.psi[k])
    phi_error = max_abs_difference(columns["plant.x[5]"], expected.phi[k])
    print(f"orchestrator vs NumPy: max |dpsi| = {psi_error:.3e} rad, max |dphi| = {phi_error:.3e} rad")
    assert psi_error <= ANGLE_TOLERANCE
    assert phi_error <= ANGLE_TOLERANCE


# ---------------------------------------------------------------------------------------------
# The paper's qualitative results (docs/model.md section 9), on the reference


def test_step_settles_without_steady_state_error():
    tr = runs.reference("step", "paper")
    last = tr.time >= tr.time[-1] - 5.0
    for name, y in (("psi", tr.psi), ("phi", tr.phi)):
        steady_state_error = float(np.mean(np.abs(y[last] - STEP)))
        assert steady_state_error < 1e-3, f"{name}: mean |e| over the last 5 s = {steady_state_error}"
    # psi settles in roughly 10 s; phi overshoots a few percent.
    assert 5.0 < settling_time(tr.time, tr.psi, STEP, STEP) < 15.0
    overshoot = (tr.phi.max() - STEP) / STEP * 100.0
    assert 1.0 < overshoot < 10.0, overshoot


def test_step_psi_first_dips_slightly_negative():
    """b1 < 0: the main rotor's torque first falls as u1 rises, so psi first moves down."""
    tr = runs.reference("step", "paper")
    first_rise = int(np.argmax(tr.psi > 0.05))  # psi is on its way up from here
    dip = tr.psi[:first_rise]
    assert dip.min() < -0.01, "psi does not dip"
    assert dip.min() > -0.2, "the dip is not slight"
    assert tr.time[int(dip.argmin())] < 3.0
    # psi starts down at once (the first move is downwards).
    assert tr.psi[50] < 0.0


def test_sign_law_chatters_far_more_than_the_fuzzy_law():
    """TV(u)/s of sign is at least 100x that of Takagi-Sugeno (docs/model.md: thousands)."""
    fuzzy = runs.reference("step", "paper")
    sign = runs.reference("step", "paper", "sign")
    for name in ("u1", "u2"):
        tv_fuzzy = total_variation_per_second(fuzzy.controller[name], runs.STOP_TIME)
        tv_sign = total_variation_per_second(sign.controller[name], runs.STOP_TIME)
        print(f"{name}: TV/s fuzzy {tv_fuzzy:.4g}, sign {tv_sign:.4g}, ratio {tv_sign / tv_fuzzy:.0f}")
        assert tv_sign >= 100.0 * tv_fuzzy


@pytest.mark.parametrize("preset", ["paper", "robust"])
def test_disturbance_step_errors_return_to_the_band(preset):
    """Under the 0.4 rad/s^2 pulse (20..30 s) both errors leave the 2 % band and come back."""
    tr = runs.reference("disturbance-step", preset)
    band = 0.02 * STEP
    pulse = (tr.time >= 20.0) & (tr.time <= 30.0)
    for name, y in (("psi", tr.psi), ("phi", tr.phi)):
        e = np.abs(y - STEP)
        assert e[pulse].max() > band, f"{name}: the pulse does not show"
        outside_after = np.nonzero((e > band) & (tr.time > 20.0))[0]
        back_at = tr.time[outside_after[-1]]
        assert back_at < 40.0, f"{name} is still out of the band at {back_at} s"


def test_robust_preset_survives_track_square_and_paper_preset_does_not():
    robust = runs.reference("track-square", "robust")
    assert np.max(np.abs(robust.phi)) < 1.0
    # It tracks: at the end of every half period both errors are small.
    for k in range(9999, robust.time.size, 10000):
        assert abs(robust.psi[k] - robust.signals["psi_ref"][k]) < 0.02
        assert abs(robust.phi[k] - robust.signals["phi_ref"][k]) < 0.02
    assert np.min(robust.controller["u2"]) >= -0.4455
    paper = runs.reference("track-square", "paper")
    assert np.max(np.abs(paper.phi)) > 5.0  # the paper preset runs away (docs/model.md section 5)


# ---------------------------------------------------------------------------------------------
# The reference's own building blocks


def test_takagi_sugeno_rule_base_equals_saturation():
    """Rules N->P, ZE->ZE, P->N with singletons +-W, 0 and weighted-average defuzzification are
    -W sat(sigma/Phi), the form the reference uses."""
    W, Phi = 1.3, 0.09
    for sigma in np.linspace(-0.3, 0.3, 601):
        mu_n, mu_ze, mu_p = ref.input_memberships(sigma, Phi)
        weighted = (mu_n * W + mu_ze * 0.0 + mu_p * -W) / (mu_n + mu_ze + mu_p)
        assert weighted == pytest.approx(ref.switching_takagi_sugeno(sigma, W, Phi), abs=1e-15)


def test_mamdani_law_is_odd_saturating_and_near_takagi_sugeno():
    W, Phi = 1.0, 0.09
    sigmas = np.linspace(-0.3, 0.3, 1201)
    mamdani = np.array([ref.switching_mamdani(s, W, Phi) for s in sigmas])
    ts = np.array([ref.switching_takagi_sugeno(s, W, Phi) for s in sigmas])
    np.testing.assert_allclose(mamdani, -mamdani[::-1], atol=1e-14)
    assert ref.switching_mamdani(-Phi, W, Phi) == pytest.approx(W)
    assert ref.switching_mamdani(0.25, W, Phi) == pytest.approx(-W)
    assert np.max(np.abs(mamdani - ts)) < 0.05 * W
    assert np.max(np.abs(mamdani - ts)) > 1e-3  # a different law, not the TS one
    # Centroid of a half-fired pair, worked by hand: sigma = -Phi/2 fires N and ZE at 1/2; the
    # aggregate is a trapezoid of height 1/2 from -W/2 to 3W/2 plus the ramps to 0 at -W, 2W.
    u = np.linspace(-2 * W, 2 * W, 400001)
    tri = lambda x, a, b, c: np.clip(np.minimum((x - a) / (b - a), (c - x) / (c - b)), 0, None)
    agg = np.maximum(np.minimum(0.5, tri(u, 0, W, 2 * W)), np.minimum(0.5, tri(u, -W, 0, W)))
    numeric = np.sum(u * agg) / np.sum(agg)
    assert ref.switching_mamdani(-Phi / 2, W, Phi) == pytest.approx(numeric, abs=1e-6)


def test_plant_rk4_substeps_and_clipping():
    p = ref.PlantParameters()
    plant = ref.Plant(p)
    assert plant.substeps(1e-3) == 1
    assert plant.substeps(2.5e-3) == 3
    assert plant.substeps(1e-2) == 10
    # Inputs beyond the actuator range act like the range's bound.
    a, b = ref.Plant(p), ref.Plant(p)
    a.step(0.1, 3.0, -7.0, 0.0, 0.0)
    b.step(0.1, 1.0, -1.0, 0.0, 0.0)
    assert a.x == b.x
    # One RK4 step against a tight DOP853 integration of the same held input.
    from scipy.integrate import solve_ivp

    c = ref.Plant(p, [0.1, 0.0, 0.3, 0.4, 0.0, 0.2, -0.1, 0.2, 0.001])
    x0 = c.x
    c.step(1e-3, 0.4, -0.2, 0.1, 0.0)
    sol = solve_ivp(lambda t, x: c.rhs(x, 0.4, -0.2, 0.1, 0.0), (0.0, 1e-3), x0,
                    method="DOP853", rtol=1e-13, atol=1e-15)
    assert max(abs(u - v) for u, v in zip(c.x, sol.y[:, -1])) < 1e-12


def test_identifier_starts_at_the_jacobian():
    c = ref.preset("paper")
    Ah, Av = ref.jacobian_h(c), ref.jacobian_v(c)
    # The values quoted in docs/model.md section 3.
    assert Ah[1][0] == pytest.approx(-8.764, abs=1e-3)
    assert Ah[1][1] == pytest.approx(-1.144, abs=1e-3)
    assert Ah[1][2] == pytest.approx(-10.18, abs=1e-2)
    assert Av[1][1] == pytest.approx(-2.099, abs=1e-3)
    assert Av[1][2] == pytest.approx(7.101, abs=1e-3)
    assert Av[1][4] == pytest.approx(-241.5, abs=0.1)
    assert Av[4][4] == pytest.approx(-1.333, abs=1e-3)
    tr = runs.reference("step", "paper")
    assert tr.controller["a_h21"][0] == Ah[1][0] and tr.controller["a_v55"][0] == Av[4][4]
    assert not math.isclose(tr.controller["a_h21"][-1], Ah[1][0])  # it adapts
