"""``orchestrator simulate FMU`` against ``fmpy.simulate_fmu`` with the same input CSV.

The FMUs: our CE150 and FISC (target/fmu) and every pythonfmu-built FMU of the
``pythonfmu_dir`` fixture (a third-party C++ binary hosting Python; the orchestrator binary gets
the libpython of ``libpython.txt`` through LD_PRELOAD).

What FMPy 0.3.32 does for an FMI 2.0 Co-Simulation FMU (``fmpy.simulation.simulateCS``; fmusim
does the same), and what the orchestrator does:

* communication points t_k = start + k * output_interval; FMPy steps with
  ``communicationStepSize = t_{k+1} - t_k``, the orchestrator with the constant h (the two
  differ in the last bit for most k on a decimal grid such as 0.01 s, never on a binary grid);
* at each t_k the inputs are set with ``after_event=True``: linear interpolation of Real inputs,
  at a repeated time (a discontinuity) the value of the *last* row with that time, Integer and
  Boolean inputs hold the last row at or before t_k. FMPy writes the interpolation
  ``w0 v0 + w1 v1``, the orchestrator ``v0 + (v1 - v0) (t - t0) / (t1 - t0)``: the applied values
  can differ in the last bit between rows;
* FMPy reads the row of t_k right after ``doStep(t_{k-1})``, before the inputs of t_k are set;
  the orchestrator after setting them (a direct-feedthrough output differs, nothing else);
* a discontinuity between two output times is a communication point of its own in FMPy, not in
  the orchestrator; FMPy finds a discontinuity within ``isclose`` of a grid time, the orchestrator
  only at exactly that time.

So the tests compare every output column common to both tools at every output time:

* exactly on a binary grid (h = 2^-7 s) with rows at every output time (no interpolation
  arithmetic, identical step sizes): every output that does not feed through from the inputs;
* to 1e-12 (relative to the value, absolute below 1) on the decimal grid h = 0.01 s with inputs
  interpolated between rows;
* exactly, all outputs, against an FMPy ``FMU2Slave`` loop that follows the orchestrator's
  conventions (constant h, record after setting the inputs): that pins the differences above on
  those conventions and nothing else.

Where the orchestrator does not do what FMPy does, a strict ``xfail`` test says precisely what
differs (it fails, as XPASS, the day the orchestrator does the same as FMPy).
"""

from __future__ import annotations

import csv
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.simulation import Input
from fmpy.util import read_csv as fmpy_read_csv

STOP = 2.0
BINARY_DT = 2.0 ** -7  # every t_k and every t_{k+1} - t_k exact: both tools step with h
DECIMAL_DT = 0.01
RELATIVE_TOLERANCE = 1e-12
RECORDED_TYPES = ("Real", "Integer", "Boolean", "Enumeration")


# ---------------------------------------------------------------------------------------------
# The FMUs and how to run them


@dataclass(frozen=True)
class FmuUnderTest:
    name: str
    path: Path
    env: dict | None  # environment of the orchestrator process (None: inherited)
    # pythonfmu leaves initial="calculated" outputs out of ModelStructure/InitialUnknowns, which
    # FMI 2.0 requires: a model-description warning (FMPy and fmusim run such FMUs), so the
    # orchestrator runs them by default and says so in one line on stderr.
    warned: bool = False


REPO = Path(__file__).resolve().parent.parent
BUILT_PYTHONFMU_DIR = REPO / "target" / "pythonfmu"  # where `cargo xtask test` builds them


def pythonfmu_fmus(pythonfmu_dir: Path | None) -> list[FmuUnderTest]:
    """The pythonfmu FMUs of the fixture's folder; without the variable, those the test command
    built into target/pythonfmu (it sets the variable for `cargo test`, not for pytest)."""
    if pythonfmu_dir is None and (BUILT_PYTHONFMU_DIR / "libpython.txt").exists():
        pythonfmu_dir = BUILT_PYTHONFMU_DIR
    if pythonfmu_dir is None:
        pytest.skip("no pythonfmu FMUs: set ORCHESTRATOR_TEST_PYTHONFMU_DIR (build them with "
                    "orchestrator/import/tests/data/pythonfmu/build.sh tests/.venv/bin/python DIR)")
    fmus = sorted(Path(pythonfmu_dir).glob("*.fmu"))
    assert fmus, f"no .fmu in {pythonfmu_dir}"
    libpython = (Path(pythonfmu_dir) / "libpython.txt").read_text().strip()
    env = dict(os.environ, LD_PRELOAD=libpython)
    return [FmuUnderTest(f.stem, f, env, warned=True) for f in fmus]


def fmus_for(which: str, ce150_fmu, fisc_fmu, pythonfmu_dir) -> list[FmuUnderTest]:
    if which == "CE150":
        return [FmuUnderTest("CE150", Path(ce150_fmu), None)]
    if which == "FISC":
        return [FmuUnderTest("FISC", Path(fisc_fmu), None)]
    return pythonfmu_fmus(pythonfmu_dir)


def model_description(fmu: Path):
    return fmpy.read_model_description(str(fmu))


def inputs_of(md) -> list:
    return [v for v in md.modelVariables if v.causality == "input"]


def recorded_outputs(md) -> list[str]:
    return [v.name for v in md.modelVariables
            if v.causality == "output" and v.type in RECORDED_TYPES]


def feedthrough_outputs(md) -> set[str]:
    """Outputs whose ModelStructure declares a direct dependency on an input."""
    inputs = {v.name for v in inputs_of(md)}
    return {u.variable.name for u in md.outputs
            if u.dependencies and any(d.name in inputs for d in u.dependencies)}


def orchestrator_simulate(binary: Path, fmu: FmuUnderTest, out: Path, *, dt: float,
                          stop: float = STOP, input_file: Path | None = None,
                          start_values: dict | None = None) -> dict[str, np.ndarray]:
    command = [str(binary), "simulate", str(fmu.path), "--stop-time", repr(stop),
               "--output-interval", repr(dt), "--output-file", str(out)]
    if input_file is not None:
        command += ["--input-file", str(input_file)]
    for name, value in (start_values or {}).items():
        command += ["--start-value", f"{name}={value}"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, env=fmu.env)
    assert done.returncode == 0, f"{' '.join(command)}: exit {done.returncode}\n{done.stderr}"
    warning_lines = [line for line in done.stderr.splitlines()
                     if "model-description warning" in line]
    if fmu.warned:
        assert len(warning_lines) == 1, done.stderr
        assert "InitialUnknowns" in warning_lines[0], warning_lines[0]
        assert "; orchestrator info lists " in warning_lines[0], warning_lines[0]
    else:
        assert warning_lines == [], done.stderr
    with open(out, newline="") as f:
        header = [n.strip() for n in next(csv.reader(f))]
    data = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    assert header[0] == "time" and data.shape[1] == len(header)
    return {name: data[:, i] for i, name in enumerate(header)}


def fmpy_simulate(fmu: FmuUnderTest, *, dt: float, stop: float = STOP,
                  input_file: Path | None = None, start_values: dict | None = None):
    md = model_description(fmu.path)
    signals = fmpy_read_csv(str(input_file)) if input_file is not None else None
    return fmpy.simulate_fmu(str(fmu.path), start_time=0.0, stop_time=stop,
                             output_interval=dt, input=signals,
                             output=recorded_outputs(md), start_values=start_values or {})


def constant_step_loop(fmu: FmuUnderTest, unzip_dir: Path, applied: dict[str, np.ndarray],
                       time: np.ndarray, dt: float) -> dict[str, np.ndarray]:
    """An FMPy FMU2Slave master with the orchestrator's conventions: at each t_k set the inputs
    (the values in `applied`), read the outputs, then doStep(t_k, dt) with the constant dt."""
    md = model_description(fmu.path)
    variables = {v.name: v for v in md.modelVariables}
    outputs = recorded_outputs(md)
    inputs = [v.name for v in inputs_of(md) if v.name in applied]
    slave = FMU2Slave(guid=md.guid, unzipDirectory=fmpy.extract(str(fmu.path), str(unzip_dir)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=fmu.name)

    def set_inputs(k: int) -> None:
        for name in inputs:
            v, value = variables[name], applied[name][k]
            if v.type == "Real":
                slave.setReal([v.valueReference], [float(value)])
            elif v.type == "Boolean":
                slave.setBoolean([v.valueReference], [bool(value)])
            else:
                slave.setInteger([v.valueReference], [int(value)])

    def get(name: str):
        v = variables[name]
        getter = {"Real": slave.getReal, "Boolean": slave.getBoolean}.get(v.type, slave.getInteger)
        return getter([v.valueReference])[0]

    slave.instantiate()
    slave.setupExperiment(startTime=float(time[0]), stopTime=float(time[-1]))
    slave.enterInitializationMode()
    set_inputs(0)
    slave.exitInitializationMode()
    rows = []
    for k in range(time.size):
        set_inputs(k)
        rows.append([float(get(n)) for n in outputs])
        if k + 1 < time.size:
            slave.doStep(currentCommunicationPoint=float(time[k]), communicationStepSize=dt)
    slave.terminate()
    slave.freeInstance()
    table = np.array(rows)
    return {"time": time} | {name: table[:, i] for i, name in enumerate(outputs)}


def worst_differences(got: dict[str, np.ndarray], expected, names) -> dict[str, float]:
    """max |got - expected| / max(1, |expected|) per column."""
    worst = {}
    for name in names:
        a = np.asarray(got[name], dtype=float)
        b = np.asarray(expected[name], dtype=float)
        worst[name] = float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))
    return worst


def compare(got: dict[str, np.ndarray], expected, md, *, exact: bool,
            skip: set[str] = frozenset(), label: str = "") -> list[str]:
    """Compares the time column and every common output column; returns the compared names."""
    assert got["time"].shape == expected["time"].shape, (
        f"{label}: {got['time'].size} rows from the orchestrator, {expected['time'].size} from "
        f"the reference")
    np.testing.assert_array_equal(got["time"], expected["time"])
    names = [n for n in recorded_outputs(md) if n in got and n not in skip]
    assert names, f"{label}: no common output columns"
    worst = worst_differences(got, expected, names)
    print(f"{label}: {len(names)} outputs x {got['time'].size} rows, worst relative difference "
          f"{max(worst.values()):.2e} ({max(worst, key=worst.get)})")
    for name in names:
        if exact:
            np.testing.assert_array_equal(np.asarray(got[name], dtype=float),
                                          np.asarray(expected[name], dtype=float),
                                          err_msg=f"{label}: {name}")
        else:
            assert worst[name] <= RELATIVE_TOLERANCE, (
                f"{label}: {name} differs by {worst[name]:.3e}")
    return names


# ---------------------------------------------------------------------------------------------
# Input files: steps and ramps on the output grid


@dataclass
class Piecewise:
    """A piecewise-linear input: (k, value) corners on the output grid; a repeated k is a step."""
    corners: list[tuple[int, float]]

    def value(self, k: int, after: bool) -> float:
        """The value at grid index k; at a step, the value after it if `after`."""
        at = [v for kk, v in self.corners if kk == k]
        if at:
            return at[-1] if after else at[0]
        for (k0, v0), (k1, v1) in zip(self.corners, self.corners[1:]):
            if k0 < k < k1:
                return v0 + (v1 - v0) * (k - k0) / (k1 - k0)
        raise ValueError(f"{k} is outside the corners")


def input_plan(md, n: int) -> dict[str, Piecewise]:
    """A different ramp-step-ramp for each input over the grid 0..n, corners on the grid.

    Real inputs: a ramp from 0 to a, a step to b (a repeated row), a ramp to c at the end.
    Boolean inputs: true, a step to false and back. Integer inputs: a staircase."""
    plan = {}
    for i, v in enumerate(inputs_of(md)):
        spread = (0.618034 * i) % 1.0  # spreads the corners of the inputs over the run
        k_ramp = round(n * (0.1 + 0.25 * spread))
        k_step = round(n * (0.45 + 0.3 * spread))
        k_back = round(n * 0.9)
        if v.type == "Real":
            a, b, c = 0.6 - 0.09 * (i % 7), -0.4 + 0.07 * (i % 5), 0.3 + 0.05 * (i % 3)
            plan[v.name] = Piecewise([(0, 0.0), (k_ramp, a), (k_step, a), (k_step, b), (n, c)])
        elif v.type == "Boolean":
            plan[v.name] = Piecewise([(0, 1.0), (k_step, 1.0), (k_step, 0.0), (k_back, 0.0),
                                      (k_back, 1.0), (n, 1.0)])
        else:  # Integer, Enumeration
            plan[v.name] = Piecewise([(0, 1.0), (k_step, 1.0), (k_step, 3.0), (n, 3.0)])
    return plan


def write_input_csv(path: Path, plan: dict[str, Piecewise], n: int, dt: float,
                    dense: bool) -> Path:
    """`dense`: a row at every output time (the ramps sampled, two rows at each step), so no
    tool interpolates; otherwise only the corners (the tools interpolate the ramps). Times are
    written as the doubles k * dt that both tools compute for t_k."""
    names = list(plan)
    corners = sorted({k for p in plan.values() for k, _ in p.corners})
    with open(path, "w", newline="") as f:
        f.write(",".join(["time"] + names) + "\n")
        for k in (range(n + 1) if dense else corners):
            stepping = any(sum(1 for kk, _ in p.corners if kk == k) > 1 for p in plan.values())
            for after in ((False, True) if stepping else (False,)):
                values = [plan[name].value(k, after) for name in names]
                f.write(",".join([repr(k * dt)] + [repr(float(v)) for v in values]) + "\n")
    return path


def applied_values(plan: dict[str, Piecewise], n: int) -> dict[str, np.ndarray]:
    """What a master sets from t_k on: the ramps' samples and, at a step, the value after it."""
    return {name: np.array([p.value(k, after=True) for k in range(n + 1)])
            for name, p in plan.items()}


# ---------------------------------------------------------------------------------------------
# The comparisons with fmpy.simulate_fmu


@pytest.mark.parametrize("which", ["CE150", "FISC", "pythonfmu"])
def test_simulate_matches_fmpy_exactly_on_a_binary_grid(
        orchestrator_bin, ce150_fmu, fisc_fmu, pythonfmu_dir, tmp_path, which):
    """h = 2^-7 s, rows at every output time (ramps sampled, steps as repeated rows): both tools
    set the same doubles and step with the same h, so every output that does not feed through
    from the inputs is identical. (Direct-feedthrough outputs are recorded at another moment:
    see the xfail test below.)"""
    n = round(STOP / BINARY_DT)
    for fmu in fmus_for(which, ce150_fmu, fisc_fmu, pythonfmu_dir):
        md = model_description(fmu.path)
        plan = input_plan(md, n)
        csv_path = write_input_csv(tmp_path / f"{fmu.name}.csv", plan, n, BINARY_DT, dense=True)
        got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / f"{fmu.name}-out.csv",
                                    dt=BINARY_DT, input_file=csv_path)
        expected = fmpy_simulate(fmu, dt=BINARY_DT, input_file=csv_path)
        compared = compare(got, expected, md, exact=True, skip=feedthrough_outputs(md),
                           label=f"{fmu.name} (h = 2^-7 s, inputs on the grid)")
        # Not a trivial agreement: the inputs move the outputs.
        assert any(np.ptp(np.asarray(got[n_], dtype=float)) > 1e-3 for n_ in compared), fmu.name
        # The orchestrator's input columns show what it applied from t_k on (the value after a
        # step at the step's time).
        for name, values in applied_values(plan, n).items():
            np.testing.assert_array_equal(got[name], values, err_msg=f"{fmu.name}.{name}")


@pytest.mark.parametrize("which", ["CE150", "FISC", "pythonfmu"])
def test_simulate_matches_fmpy_to_rounding_on_a_decimal_grid_with_interpolated_inputs(
        orchestrator_bin, ce150_fmu, fisc_fmu, pythonfmu_dir, tmp_path, which):
    """h = 0.01 s, rows only at the corners: both tools interpolate the ramps and take the value
    after a step at its time; they agree to 1e-12 (step sizes and interpolation differ in the
    last bit)."""
    n = round(STOP / DECIMAL_DT)
    for fmu in fmus_for(which, ce150_fmu, fisc_fmu, pythonfmu_dir):
        md = model_description(fmu.path)
        plan = input_plan(md, n)
        csv_path = write_input_csv(tmp_path / f"{fmu.name}.csv", plan, n, DECIMAL_DT, dense=False)
        got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / f"{fmu.name}-out.csv",
                                    dt=DECIMAL_DT, input_file=csv_path)
        expected = fmpy_simulate(fmu, dt=DECIMAL_DT, input_file=csv_path)
        compare(got, expected, md, exact=False, skip=feedthrough_outputs(md),
                label=f"{fmu.name} (h = 0.01 s, interpolated inputs)")
        # The applied inputs against FMPy's own interpolation (fmpy.simulation.Input) at each
        # t_k: equal but for the last bit or two.
        signals = fmpy_read_csv(str(csv_path))
        differing, total = 0, 0
        for v in inputs_of(md):
            table = np.asarray(signals[v.name], dtype=float)[np.newaxis, :]
            fmpy_values = np.array([
                Input.interpolate(time=t, t=signals["time"], table=table,
                                  discrete=v.type != "Real", after_event=True)[0][0]
                for t in got["time"]])
            gap = np.abs(got[v.name] - fmpy_values)
            assert np.all(gap <= 4 * np.spacing(np.maximum(1.0, np.abs(fmpy_values)))), v.name
            differing += int(np.count_nonzero(gap))
            total += gap.size
        print(f"{fmu.name}: {differing} of {total} applied input values differ from FMPy's "
              f"interpolation, in the last bits")


@pytest.mark.parametrize("which", ["CE150", "FISC", "pythonfmu"])
def test_simulate_equals_an_fmpy_loop_with_the_orchestrators_conventions(
        orchestrator_bin, ce150_fmu, fisc_fmu, pythonfmu_dir, tmp_path, which):
    """h = 0.01 s, inputs on the grid: an FMU2Slave loop that sets the inputs of t_k, reads the
    outputs, then steps with the constant h gives the orchestrator's results exactly, every
    output, direct feedthrough included. So the orchestrator moves the same doubles FMPy does;
    what differs from fmpy.simulate_fmu is only the step-size and recording conventions."""
    n = round(STOP / DECIMAL_DT)
    for fmu in fmus_for(which, ce150_fmu, fisc_fmu, pythonfmu_dir):
        md = model_description(fmu.path)
        plan = input_plan(md, n)
        csv_path = write_input_csv(tmp_path / f"{fmu.name}.csv", plan, n, DECIMAL_DT, dense=True)
        got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / f"{fmu.name}-out.csv",
                                    dt=DECIMAL_DT, input_file=csv_path)
        expected = constant_step_loop(fmu, tmp_path / fmu.name, applied_values(plan, n),
                                      np.arange(n + 1) * DECIMAL_DT, DECIMAL_DT)
        compare(got, expected, md, exact=True,
                label=f"{fmu.name} vs FMU2Slave loop (constant h, record after the inputs)")


@pytest.mark.xfail(strict=True, reason=(
    "step size: FMPy (and fmusim) call doStep(t_k, t_(k+1) - t_k); the orchestrator calls "
    "doStep(t_k, h). On the 0.01 s grid the two differ in the last bit at 198 of 200 steps, and "
    "the states drift apart by about 1e-16 relative"))
def test_simulate_matches_fmpy_exactly_on_a_decimal_grid(orchestrator_bin, ce150_fmu, tmp_path):
    n = round(STOP / DECIMAL_DT)
    fmu = FmuUnderTest("CE150", Path(ce150_fmu), None)
    md = model_description(fmu.path)
    csv_path = write_input_csv(tmp_path / "in.csv", input_plan(md, n), n, DECIMAL_DT, dense=True)
    got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "out.csv", dt=DECIMAL_DT,
                                input_file=csv_path)
    expected = fmpy_simulate(fmu, dt=DECIMAL_DT, input_file=csv_path)
    grid = np.arange(n + 1) * DECIMAL_DT
    print(f"{np.count_nonzero(np.diff(grid) != DECIMAL_DT)} of {n} FMPy step sizes differ from "
          f"{DECIMAL_DT}")
    compare(got, expected, md, exact=True, label="CE150 (h = 0.01 s, inputs on the grid)")


@pytest.mark.xfail(strict=True, reason=(
    "recording: FMPy (and fmusim) read the row of t_k right after doStep, before the inputs of "
    "t_k are set, so a direct-feedthrough output shows the inputs of t_(k-1); the orchestrator "
    "records it after setting the inputs of t_k (the FMU2Slave-loop test checks that exactly)"))
def test_fisc_feedthrough_outputs_match_fmpy(orchestrator_bin, fisc_fmu, tmp_path):
    n = round(STOP / BINARY_DT)
    fmu = FmuUnderTest("FISC", Path(fisc_fmu), None)
    md = model_description(fmu.path)
    assert feedthrough_outputs(md) >= {"u1", "u2", "sigma_h", "sigma_v"}
    csv_path = write_input_csv(tmp_path / "fisc.csv", input_plan(md, n), n, BINARY_DT, dense=True)
    got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "out.csv", dt=BINARY_DT,
                                input_file=csv_path)
    expected = fmpy_simulate(fmu, dt=BINARY_DT, input_file=csv_path)
    worst = worst_differences(got, expected, sorted(feedthrough_outputs(md)))
    print("FISC feedthrough outputs, orchestrator vs FMPy: " +
          ", ".join(f"{name} {value:.2e}" for name, value in worst.items()))
    compare(got, expected, md, exact=False, label="FISC, all outputs")


# ---------------------------------------------------------------------------------------------
# Discontinuities and the ends of the run


def step_input_csv(path: Path, names: list[str], t_step: str, before: float, after: float,
                   stop: float) -> Path:
    """Every input steps from `before` to `after` at the time written `t_step`."""
    rows = [("0", before), (t_step, before), (t_step, after), (repr(stop), after)]
    with open(path, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for t, value in rows:
            f.write(",".join([t] + [repr(value)] * len(names)) + "\n")
    return path


def ce150_inputs(ce150_fmu) -> tuple[FmuUnderTest, object, list[str]]:
    fmu = FmuUnderTest("CE150", Path(ce150_fmu), None)
    md = model_description(fmu.path)
    return fmu, md, [v.name for v in inputs_of(md)]


@pytest.mark.xfail(strict=True, reason=(
    "FMPy (and fmusim) make the time of an input discontinuity a communication point of its own "
    "(an extra result row, for an FMU that can handle variable steps); the orchestrator keeps "
    "its fixed grid, holds the interpolation towards the value before the step over the step "
    "that contains it, and applies the value after it from the next grid point on"))
def test_a_step_between_output_times_is_a_communication_point(orchestrator_bin, ce150_fmu,
                                                              tmp_path):
    fmu, md, names = ce150_inputs(ce150_fmu)
    csv_path = step_input_csv(tmp_path / "step.csv", names, "0.505", 0.0, 0.5, STOP)
    expected = fmpy_simulate(fmu, dt=DECIMAL_DT, input_file=csv_path)
    got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "out.csv", dt=DECIMAL_DT,
                                input_file=csv_path)
    print(f"rows: FMPy {expected['time'].size} (t = 0.505 s among them), orchestrator "
          f"{got['time'].size}")
    compare(got, expected, md, exact=False, label="CE150, a step at 0.505 s")


def test_a_step_at_a_grid_time_that_rounds_below_it(orchestrator_bin, ce150_fmu, tmp_path):
    """Times within a relative 1e-9 are the same instant, as FMPy's isclose says: the grid point
    3 * 0.6 = 1.7999999999999998 is the step written at 1.8, and the value after it applies from
    there (not a whole step later)."""
    fmu, md, names = ce150_inputs(ce150_fmu)
    assert 3 * 0.6 < 1.8  # the premise
    csv_path = step_input_csv(tmp_path / "step.csv", names, "1.8", 0.0, 0.5, 3.0)
    got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "out.csv", dt=0.6, stop=3.0,
                                input_file=csv_path)
    expected = fmpy_simulate(fmu, dt=0.6, stop=3.0, input_file=csv_path)
    print("u1 applied by the orchestrator from each t_k:", list(got["u1"]))
    compare(got, expected, md, exact=False, label="CE150, a step at 1.8 s, h = 0.6 s")


def test_a_step_at_the_start_time_applies_the_value_after_it(orchestrator_bin, ce150_fmu,
                                                            tmp_path):
    """Rows `0,a` then `0,b`: the orchestrator applies b from t = 0 (its rule: at a repeated
    time the last row; fmusim does the same). FMPy 0.3.32 differs here: its interpolation
    returns the first row for any t <= t[0], so it holds a over the first step."""
    fmu, md, names = ce150_inputs(ce150_fmu)
    csv_path = step_input_csv(tmp_path / "start.csv", names, "0", 0.0, 0.5, STOP)
    got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "out.csv", dt=BINARY_DT,
                                input_file=csv_path)
    for name in names:
        assert np.all(got[name] == 0.5), name
    assert got["x[4]"][1] > 0.0  # x4 follows u1 through a lag: it moved over the first step
    # The same run as from a file without the step.
    plain = tmp_path / "plain.csv"
    plain.write_text(",".join(["time"] + names) + "\n" +
                     ",".join(["0"] + ["0.5"] * len(names)) + "\n")
    no_step = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "plain-out.csv",
                                    dt=BINARY_DT, input_file=plain)
    for name in recorded_outputs(md):
        np.testing.assert_array_equal(got[name], no_step[name], err_msg=name)


def test_a_stop_time_off_the_grid_ends_with_a_shorter_step_like_fmpy(orchestrator_bin, ce150_fmu,
                                                                    tmp_path):
    fmu, md, _ = ce150_inputs(ce150_fmu)
    n = round(STOP / BINARY_DT)
    stop = 1.0 + BINARY_DT / 2  # 128.5 steps
    csv_path = write_input_csv(tmp_path / "in.csv", input_plan(md, n), n, BINARY_DT, dense=True)
    got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / "out.csv", dt=BINARY_DT,
                                stop=stop, input_file=csv_path)
    expected = fmpy_simulate(fmu, dt=BINARY_DT, stop=stop, input_file=csv_path)
    assert got["time"][-1] == stop and got["time"][-2] == 1.0
    compare(got, expected, md, exact=True, label=f"CE150 to {stop} s")


# ---------------------------------------------------------------------------------------------
# Start values


def start_value_cases(ce150_fmu, fisc_fmu, pythonfmu_dir):
    """(FMU, orchestrator --start-value texts, FMPy start_values, a check of the effect)."""
    cases = [
        # An initial state (an output with initial="exact") and two parameters.
        (FmuUnderTest("CE150", Path(ce150_fmu), None),
         {"x[1]": "0.2", "x[6]": "-0.1", "tau_g": "0.05", "T1": "0.15"},
         {"x[1]": 0.2, "x[6]": -0.1, "tau_g": 0.05, "T1": 0.15},
         lambda r: r["x[1]"][0] == 0.2 and r["x[6]"][0] == -0.1),
        # switching: the orchestrator takes the Enumeration item's name, FMPy its value (3).
        (FmuUnderTest("FISC", Path(fisc_fmu), None),
         {"W_h": "2", "Phi_v": "0.05", "switching": "sign", "u2_min": "-0.4455"},
         {"W_h": 2.0, "Phi_v": 0.05, "switching": 3, "u2_min": -0.4455},
         lambda r: set(np.unique(np.abs(r["ufs_h"]))) <= {0.0, 2.0} and r["u2"].min() >= -0.4455),
    ]
    if pythonfmu_dir is not None or (BUILT_PYTHONFMU_DIR / "libpython.txt").exists():
        for fmu in pythonfmu_fmus(pythonfmu_dir):
            if fmu.name == "ImporterProbe":
                # A fixed Real, a tunable Integer, a String and a tunable Real.
                cases.append((fmu, {"gain": "3", "increment": "2", "label": "abc", "limit": "0.3"},
                              {"gain": 3.0, "increment": 2, "label": "abc", "limit": 0.3},
                              lambda r: r["steps"][-1] == 2 * (r["time"].size - 1)
                              and r["above"].max() == 1))
    else:
        print("note: no pythonfmu FMU in the start-value test (ORCHESTRATOR_TEST_PYTHONFMU_DIR)")
    return cases


def test_start_values_match_fmpy_start_values(orchestrator_bin, ce150_fmu, fisc_fmu,
                                              pythonfmu_dir, tmp_path):
    n = round(STOP / BINARY_DT)
    for fmu, texts, values, took_effect in start_value_cases(ce150_fmu, fisc_fmu, pythonfmu_dir):
        md = model_description(fmu.path)
        csv_path = write_input_csv(tmp_path / f"{fmu.name}.csv", input_plan(md, n), n, BINARY_DT,
                                   dense=True)
        got = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / f"{fmu.name}-sv.csv",
                                    dt=BINARY_DT, input_file=csv_path, start_values=texts)
        expected = fmpy_simulate(fmu, dt=BINARY_DT, input_file=csv_path, start_values=values)
        compare(got, expected, md, exact=True, skip=feedthrough_outputs(md),
                label=f"{fmu.name} with start values {texts}")
        assert took_effect(got), f"{fmu.name}: the start values show no effect"
        # And they change the run (compared with the defaults).
        default = orchestrator_simulate(orchestrator_bin, fmu, tmp_path / f"{fmu.name}-d.csv",
                                        dt=BINARY_DT, input_file=csv_path)
        changed = [name for name in recorded_outputs(md)
                   if name in got and not np.array_equal(got[name], default[name])]
        assert changed, f"{fmu.name}: the start values changed nothing"
