"""The PID FMU (the paper's comparison controller) across tools.

* its own Ziegler-Nichols tuning, computed again in Python by another method
  (:mod:`closed_loop.pid_reference`: polynomial roots of ``Im D(j w)`` instead of the Rust
  code's bisection on the phase), against the design's printed figures and against the FMU's
  start values;
* ``orchestrator run systems/ce150-pid.ssd`` on the ``step`` scenario (psi_ref = phi_ref =
  0.5 rad from t = 0, 50 s, h = 1 ms), against the independent NumPy closed loop, to 1e-9 rad
  on psi and phi, with the paper and the robust preset;
* an FMPy ``FMU2Slave`` master over CE150.fmu and PID.fmu on the same scenario, and
  ``fmpy.simulate_fmu`` of PID.fmu alone against the law written out;
* the design's expectation on ``step``: it settles, with far more phi overshoot than the FISC
  (around 100 %).
"""

from __future__ import annotations

import math
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from closed_loop import numpy_reference as ref
from closed_loop import pid_reference as pid
from closed_loop import runs

H = 1e-3
STOP_TIME = 50.0
STEP = 0.5
ANGLE_TOLERANCE = 1e-9  # rad, on psi and phi
SSD = runs.REPO / "systems" / "ce150-pid.ssd"
# The system's open inputs (no connection feeds them), fed by an input file.
SYSTEM_INPUTS = tuple(f"controller.{n}" for n in ("psi_ref", "dpsi_ref", "ddpsi_ref", "phi_ref",
                                                  "dphi_ref", "ddphi_ref")) + (
    "plant.d_psi", "plant.d_phi")
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"


def max_abs_difference(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def overshoot_percent(y: np.ndarray) -> float:
    return float((np.max(y) - STEP) / STEP * 100.0)


def shipped_preset(fmu: str, name: str) -> dict[str, float]:
    """The parameter values of ``resources/<name>.ssv`` inside the FMU."""
    with zipfile.ZipFile(fmu) as archive:
        root = ElementTree.fromstring(archive.read(f"resources/{name}.ssv"))
    return {p.get("name"): float(p.find(f"{SSV}Real").get("value"))
            for p in root.iter(f"{SSV}Parameter")}


_REFERENCE_CACHE: dict[str, ref.Trajectory] = {}


def reference(preset: str) -> ref.Trajectory:
    if preset not in _REFERENCE_CACHE:
        _REFERENCE_CACHE[preset] = pid.simulate("step", pid.preset(preset), h=H,
                                                stop_time=STOP_TIME)
    return _REFERENCE_CACHE[preset]


# ---------------------------------------------------------------------------------------------
# Tuning


def test_python_tuning_gives_the_design_figures():
    t = pid.tune()
    # psi Ku ~ 0.254, Tu ~ 1.764 s; phi Ku ~ 1.400 (1.3995: 1.40 to three figures), Tu ~ 3.445 s.
    assert round(t.psi.gain, 3) == 0.254
    assert round(t.psi.period, 3) == 1.764
    assert round(t.phi.gain, 2) == 1.40 and abs(t.phi.gain - 1.3995) < 5e-5
    assert round(t.phi.period, 3) == 3.445
    # The trim balances the torques (the larger roots, on the rising branches).
    p = ref.PlantParameters()
    assert p.a1 * t.u1_trim**2 + p.b1 * t.u1_trim == pytest.approx(
        p.tau_g * math.sin(0.5), abs=1e-15)
    assert p.a2 * t.u2_trim**2 + p.b2 * t.u2_trim == pytest.approx(p.k_r * t.u1_trim, abs=1e-15)
    assert t.u1_trim > -p.b1 / (2 * p.a1) and t.u2_trim > -p.b2 / (2 * p.a2)


@pytest.mark.parametrize("axis", ["psi", "phi"])
def test_the_crossover_is_at_minus_pi_and_ku_inverts_the_gain_there(axis):
    t = pid.tune()
    channel, point = (t.g_psi, t.psi) if axis == "psi" else (t.g_phi, t.phi)
    g = channel.response(point.frequency)
    assert abs(g) * point.gain == pytest.approx(1.0, abs=1e-12)
    # The unwrapped phase of G on a fine grid crosses -pi once, at w_u.
    w = np.linspace(1e-3, 20.0, 200_001)
    phase = np.unwrap(np.angle([channel.response(v) for v in w]))
    crossings = np.nonzero(np.diff(np.sign(phase + math.pi)))[0]
    assert len(crossings) == 1
    assert abs(w[crossings[0]] - point.frequency) < 2e-4
    assert abs(np.interp(point.frequency, w, phase) + math.pi) < 1e-6


def test_fmu_start_values_are_the_python_tuning(pid_fmu):
    md = read_model_description(pid_fmu)
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    t = pid.tune()
    expected = {
        "Kp_psi": t.gains_psi.kp, "Ti_psi": t.gains_psi.ti, "Td_psi": t.gains_psi.td,
        "Kp_phi": t.gains_phi.kp, "Ti_phi": t.gains_phi.ti, "Td_phi": t.gains_phi.td,
        "u1_min": -1.0, "u1_max": 1.0, "u2_min": -1.0, "u2_max": 1.0,
    }
    assert set(start) == set(expected)
    for name, value in expected.items():
        print(f"{name}: FMU {start[name]!r}, Python {value!r}")
        assert start[name] == pytest.approx(value, rel=1e-12, abs=0.0), name


# ---------------------------------------------------------------------------------------------
# The orchestrator on systems/ce150-pid.ssd against the NumPy closed loop


def run_orchestrator_step(tmp_path: Path, binary: Path, start_values: dict[str, float]):
    """``orchestrator run systems/ce150-pid.ssd`` with the step scenario as an input file."""
    inputs = tmp_path / "step-inputs.csv"
    values = {name: 0.0 for name in SYSTEM_INPUTS} | {"controller.psi_ref": STEP,
                                                      "controller.phi_ref": STEP}
    rows = [",".join(["time", *SYSTEM_INPUTS])]
    for t in (0.0, STOP_TIME):
        rows.append(",".join([repr(t), *(repr(values[n]) for n in SYSTEM_INPUTS)]))
    inputs.write_text("\n".join(rows) + "\n")
    output = tmp_path / "ce150-pid-step.csv"
    command = [str(binary), "run", str(SSD), "--fmu-dir", str(runs.REPO / "target" / "fmu"),
               "--input-file", str(inputs), "--output-file", str(output),
               "--step-size", repr(H), "--stop-time", repr(STOP_TIME), "--quiet"]
    for name, value in start_values.items():
        command += ["--start-value", f"controller.{name}={value!r}"]
    done = subprocess.run(command, cwd=runs.REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(command)}: exit {done.returncode}\n{done.stderr}"
    assert done.stdout == "" and done.stderr == "", done.stdout + done.stderr
    return runs.read_csv(output)


@pytest.mark.parametrize("preset", ["paper", "robust"])
def test_orchestrator_ce150_pid_step_matches_numpy(orchestrator_bin, pid_fmu, tmp_path, preset):
    expected = reference(preset)
    columns = run_orchestrator_step(tmp_path, orchestrator_bin, shipped_preset(pid_fmu, preset))
    k = runs.on_grid(columns["time"])
    assert len(k) == round(STOP_TIME / H) + 1
    assert np.all(columns["controller.psi_ref"] == STEP) and np.all(columns["controller.phi_ref"] == STEP)
    psi_error = max_abs_difference(columns["plant.x[1]"], expected.psi[k])
    phi_error = max_abs_difference(columns["plant.x[5]"], expected.phi[k])
    print(f"{preset}: orchestrator vs NumPy max |dpsi| = {psi_error:.3e} rad, "
          f"max |dphi| = {phi_error:.3e} rad; phi overshoot {overshoot_percent(expected.phi):.1f} %")
    assert psi_error <= ANGLE_TOLERANCE
    assert phi_error <= ANGLE_TOLERANCE
    for name in pid.CONTROLLER_OUTPUTS:
        a, b = columns[f"controller.{name}"], expected.controller[name][k]
        assert max_abs_difference(a, b) <= 1e-9 * max(1.0, float(np.max(np.abs(b)))), name
    # The run is not trivial: both angles travel to the reference.
    assert abs(expected.psi[-1] - STEP) < 1e-3 and abs(expected.phi[-1] - STEP) < 1e-3
    if preset == "robust":
        assert np.min(columns["controller.u2"]) == -0.4455


# ---------------------------------------------------------------------------------------------
# What the design expects on step


def test_step_settles_with_about_100_percent_phi_overshoot():
    tr = reference("paper")
    last = tr.time >= tr.time[-1] - 5.0
    for name, y in (("psi", tr.psi), ("phi", tr.phi)):
        steady_state_error = float(np.mean(np.abs(y[last] - STEP)))
        outside = np.nonzero(np.abs(y - STEP) > 0.02 * STEP)[0]
        settling = tr.time[outside[-1] + 1]
        print(f"{name}: overshoot {overshoot_percent(y):.1f} %, settling {settling:.2f} s, "
              f"steady-state error {steady_state_error:.2e} rad")
        assert steady_state_error < 1e-3, name
        assert settling < 45.0, name
    # Far more than the FISC's few percent: the design says around 100 %.
    assert 50.0 < overshoot_percent(tr.phi) < 200.0
    # On the paper preset the tail command goes below the turning point -b2/(2 a2); the robust
    # preset is what stops it there.
    assert np.min(tr.controller["u2"]) < -0.4455


# ---------------------------------------------------------------------------------------------
# FMPy


def test_fmpy_master_over_ce150_and_pid_matches_numpy(ce150_fmu, pid_fmu):
    """Gauss-Seidel, controller first, with FMPy's FMU2Slave, addressed by name only."""
    expected = reference("paper")
    instances = []
    try:
        for path, name in ((ce150_fmu, "plant"), (pid_fmu, "controller")):
            md = read_model_description(path)
            unzipdir = extract(path)
            slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                              modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName=name)
            instances.append((slave, {v.name: v.valueReference for v in md.modelVariables},
                              unzipdir))
            slave.instantiate()
        (plant, pvr, _), (controller, cvr, _) = instances
        states = [f"x[{i}]" for i in range(1, 10)]
        vr_x = [pvr[n] for n in states]
        vr_plant_in = [pvr[n] for n in ("u1", "u2", "d_psi", "d_phi")]
        vr_ctrl_in = [cvr[n] for n in states + ["psi_ref", "phi_ref"]]
        vr_u = [cvr["u1"], cvr["u2"]]
        for slave, _, _ in instances:
            slave.setupExperiment(startTime=0.0, stopTime=STOP_TIME)
            slave.enterInitializationMode()
            slave.exitInitializationMode()
        n = round(STOP_TIME / H)
        psi, phi = np.empty(n + 1), np.empty(n + 1)
        for k in range(n + 1):
            x = plant.getReal(vr_x)
            psi[k], phi[k] = x[0], x[4]
            if k == n:
                break
            controller.setReal(vr_ctrl_in, list(x) + [STEP, STEP])
            u1, u2 = controller.getReal(vr_u)
            plant.setReal(vr_plant_in, [u1, u2, 0.0, 0.0])
            controller.doStep(k * H, H)
            plant.doStep(k * H, H)
        psi_error = max_abs_difference(psi, expected.psi)
        phi_error = max_abs_difference(phi, expected.phi)
        print(f"FMPy master vs NumPy: max |dpsi| = {psi_error:.3e}, max |dphi| = {phi_error:.3e}")
        assert psi_error <= ANGLE_TOLERANCE and phi_error <= ANGLE_TOLERANCE
    finally:
        for slave, _, unzipdir in instances:
            try:
                slave.terminate()
            finally:
                slave.freeInstance()
                shutil.rmtree(unzipdir, ignore_errors=True)


def test_fmpy_simulate_fmu_of_the_pid_alone_follows_the_law(pid_fmu):
    """A constant 0.5 rad elevation error and a 0.2 rad/s azimuth rate for 2 s: nothing
    saturates, so I_psi = 0.5 t, u1 = Kp (0.5 + I/Ti), u2 = Kp (0 + 0) - Kp Td 0.2."""
    t = pid.tune()
    md = read_model_description(pid_fmu)
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    values = [0.5 if n == "psi_ref" else 0.2 if n == "x[6]" else 0.0 for n in names]
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    signals = np.array([(0.0, *values), (2.0, *values)], dtype=dtype)
    result = simulate_fmu(pid_fmu, stop_time=2.0, output_interval=H, input=signals,
                          output=["u1", "u2", "int_e_psi", "e_psi"])
    time = result["time"]
    assert len(time) == 2001 and time[-1] == pytest.approx(2.0)
    # FMPy records a row right after the step that ends there; forward Euler integrates the
    # constant error exactly, so I_psi = 0.5 t at every row (the first rows aside, which FMPy
    # reads before it has set any input).
    later = time >= 0.01
    np.testing.assert_allclose(result["e_psi"][later], 0.5, rtol=0, atol=1e-15)
    np.testing.assert_allclose(result["int_e_psi"][later], 0.5 * time[later], rtol=1e-9)
    g = t.gains_psi
    np.testing.assert_allclose(result["u1"][later],
                               g.kp * (0.5 + 0.5 * time[later] / g.ti), rtol=1e-9)
    f = t.gains_phi
    np.testing.assert_allclose(result["u2"][later], -f.kp * f.td * 0.2, rtol=1e-12)
