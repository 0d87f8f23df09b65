"""The paper's qualitative results (docs/model.md section 9), asserted on orchestrator runs.

Each run is ``orchestrator scenario NAME [--preset P] [--switching S] --output-file X.csv
--metrics X.json --quiet`` (h = 1 ms, 0..50 s, about 0.1 s of simulation each). The assertions use
both the metrics JSON the orchestrator writes and the result columns, and check that the two
agree, so a wrong metric cannot hide a wrong trajectory (or the reverse).

* ``step``: both axes settle with no steady-state error (steady_state_error_rad < 1e-3, settling
  times finite);
* chattering: TV(u)/s of ``--switching sign`` is at least 100x that of Takagi-Sugeno, on u1 and u2;
* ``disturbance-step``: both errors return within 2 % of the step (|e| <= 0.01 rad) after the
  pulse, by t = 40 s, and stay there;
* ``track-square``: the robust preset survives (small errors at the end of each half period, phi
  bounded), the paper preset runs away (docs/model.md section 5);
* the outputs: the plot is a PNG, the CSV header is ``time`` then ``component.variable``.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

STOP_TIME = 50.0
H = 1e-3
STEP = 0.5  # rad: the step scenario's reference on both axes
BAND = 0.02 * STEP  # the 2 % band of section 9
AXES = {  # axis: (output column, reference column, control column)
    "psi": ("plant.x[1]", "controller.psi_ref", "controller.u1"),
    "phi": ("plant.x[5]", "controller.phi_ref", "controller.u2"),
}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@dataclass
class ScenarioRun:
    columns: dict[str, np.ndarray]
    header: list[str]
    metrics: dict
    csv_path: Path
    plot_path: Path | None

    @property
    def time(self) -> np.ndarray:
        return self.columns["time"]

    def error(self, axis: str) -> np.ndarray:
        output, reference, _ = AXES[axis]
        return self.columns[output] - self.columns[reference]

    def axis_metrics(self, axis: str) -> dict:
        return self.metrics["axes"][axis]


def read_results(path: Path) -> tuple[list[str], dict[str, np.ndarray]]:
    with open(path, newline="") as f:
        header = [name.strip() for name in next(csv.reader(f))]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    assert data.shape[1] == len(header), f"{path}: {len(header)} names, {data.shape[1]} columns"
    return header, {name: data[:, i] for i, name in enumerate(header)}


@pytest.fixture(scope="session")
def scenario_run(orchestrator_bin, repo_root, tmp_path_factory):
    """``scenario_run(name, preset, switching, plot)``: one orchestrator run per argument set."""
    cache: dict[tuple, ScenarioRun] = {}
    out_dir = tmp_path_factory.mktemp("paper")

    def run(name: str, preset: str = "paper", switching: str | None = None,
            plot: bool = False) -> ScenarioRun:
        key = (name, preset, switching, plot)
        if key in cache:
            return cache[key]
        stem = f"{name}-{preset}-{switching or 'default'}{'-plot' if plot else ''}"
        csv_path, metrics_path = out_dir / f"{stem}.csv", out_dir / f"{stem}.json"
        command = [str(orchestrator_bin), "scenario", name, "--preset", preset,
                   "--step-size", str(H), "--output-file", str(csv_path),
                   "--output-variables", "*",
                   "--metrics", str(metrics_path), "--quiet"]
        if switching is not None:
            command += ["--switching", switching]
        plot_path = None
        if plot:
            plot_path = out_dir / f"{stem}.png"
            command += ["--plot", str(plot_path)]
        done = subprocess.run(command, cwd=repo_root, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, f"{' '.join(command)}: exit {done.returncode}\n{done.stderr}"
        assert done.stdout == "", f"--quiet printed: {done.stdout!r}"
        header, columns = read_results(csv_path)
        metrics = json.loads(metrics_path.read_text())
        cache[key] = ScenarioRun(columns, header, metrics, csv_path, plot_path)
        return cache[key]

    return run


def total_variation_per_second(u: np.ndarray) -> float:
    return float(np.sum(np.abs(np.diff(u))) / STOP_TIME)


# ---------------------------------------------------------------------------------------------
# The run itself: grid, settings, outputs


def test_step_run_covers_the_grid_and_reports_its_settings(scenario_run):
    run = scenario_run("step")
    n = round(STOP_TIME / H)
    np.testing.assert_allclose(run.time, np.arange(n + 1) * H, rtol=0, atol=1e-12)
    assert run.time[-1] == STOP_TIME
    assert run.metrics["scenario"] == "step"
    assert run.metrics["preset"] == "paper"
    assert float(run.metrics["step_size"]) == H
    # The references are the scenario's.
    for axis in AXES:
        assert np.all(run.columns[AXES[axis][1]] == STEP)


def test_results_header_and_plot_file(scenario_run):
    run = scenario_run("step", plot=True)
    assert run.header[0] == "time"
    pattern = re.compile(r"^(plant|controller)\.[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])?$")
    bad = [name for name in run.header[1:] if not pattern.match(name)]
    assert not bad, f"columns not named component.variable: {bad}"
    assert len(set(run.header)) == len(run.header), "duplicate column names"
    # The contract of docs/model.md section 7: every plant state, both controls, the references.
    for name in [f"plant.x[{i}]" for i in range(1, 10)] + [
            "controller.u1", "controller.u2", "controller.psi_ref", "controller.phi_ref",
            "controller.sigma_h", "controller.sigma_v"]:
        assert name in run.header, name
    data = run.plot_path.read_bytes()
    assert data[:8] == PNG_MAGIC, f"{run.plot_path} is not a PNG: {data[:8]!r}"
    # An IHDR chunk follows the signature; the figure has a sensible size.
    assert data[12:16] == b"IHDR"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    print(f"plot: {width} x {height} px, {len(data)} bytes")
    assert width >= 640 and height >= 480
    # The plot run is the same run as without the plot.
    plain = scenario_run("step")
    np.testing.assert_array_equal(run.columns["plant.x[1]"], plain.columns["plant.x[1]"])


# ---------------------------------------------------------------------------------------------
# step: settles on both axes without steady-state error


def test_step_settles_without_steady_state_error(scenario_run):
    run = scenario_run("step")
    last = run.time >= STOP_TIME - 5.0
    for axis in AXES:
        m = run.axis_metrics(axis)
        e = run.error(axis)
        mean_abs_last_5s = float(np.mean(np.abs(e[last])))
        print(f"step {axis}: steady-state error {m['steady_state_error_rad']:.3e} rad "
              f"(from the CSV {mean_abs_last_5s:.3e}), settling {m['settling_time_s']} s, "
              f"overshoot {m['overshoot_percent']:.3f} %, rise {m['rise_time_s']} s")
        assert m["steady_state_error_rad"] < 1e-3, axis
        assert m["steady_state_error_rad"] == pytest.approx(mean_abs_last_5s, rel=1e-9, abs=1e-15)
        settling = m["settling_time_s"]
        assert settling is not None and np.isfinite(settling) and 0.0 < settling < STOP_TIME, axis
        # The settling time is the last entry into the band, as the CSV shows it.
        outside = np.nonzero(np.abs(e) > BAND)[0]
        assert settling == pytest.approx(run.time[outside[-1] + 1], abs=1.5 * H)
        assert np.all(np.abs(e[run.time >= settling]) <= BAND)
    # Design note section 9: psi settles in roughly 10 s, phi overshoots a few percent.
    assert 5.0 < run.axis_metrics("psi")["settling_time_s"] < 15.0
    assert 1.0 < run.axis_metrics("phi")["overshoot_percent"] < 10.0


# ---------------------------------------------------------------------------------------------
# Chattering: the sign law against the fuzzy law


def test_sign_law_chatters_at_least_100x_more_than_takagi_sugeno(scenario_run):
    fuzzy = scenario_run("step", switching="takagi-sugeno")
    sign = scenario_run("step", switching="sign")
    assert fuzzy.metrics["variant"] == "takagi-sugeno"
    assert sign.metrics["variant"] == "sign"
    # The explicit takagi-sugeno is the FMU's default law.
    np.testing.assert_array_equal(fuzzy.columns["controller.u1"],
                                  scenario_run("step").columns["controller.u1"])
    for axis, (_, _, control) in AXES.items():
        tv_fuzzy = fuzzy.axis_metrics(axis)["control_tv_per_s"]
        tv_sign = sign.axis_metrics(axis)["control_tv_per_s"]
        # The JSON's metric is the one of section 9, computed from the recorded control.
        assert tv_fuzzy == pytest.approx(total_variation_per_second(fuzzy.columns[control]),
                                         rel=1e-9)
        assert tv_sign == pytest.approx(total_variation_per_second(sign.columns[control]),
                                        rel=1e-9)
        print(f"{control}: TV/s takagi-sugeno {tv_fuzzy:.4g}, sign {tv_sign:.4g}, "
              f"ratio {tv_sign / tv_fuzzy:.0f}")
        assert tv_sign >= 100.0 * tv_fuzzy, control
    # The sign law switches between +-W only.
    assert set(np.unique(np.abs(sign.columns["controller.ufs_h"]))) <= {0.0, 1.0}


# ---------------------------------------------------------------------------------------------
# disturbance-step: back within 2 % after the pulse


@pytest.mark.parametrize("preset", ["paper", "robust"])
def test_disturbance_step_errors_return_within_2_percent_by_40_s(scenario_run, preset):
    run = scenario_run("disturbance-step", preset)
    d_psi, d_phi = run.columns["plant.d_psi"], run.columns["plant.d_phi"]
    pulse = (run.time >= 20.0) & (run.time <= 30.0)
    # The pulse is the scenario's: 0.4 rad/s^2 on both axes for 20 <= t <= 30 s, 0 elsewhere.
    assert np.all(d_psi[pulse] == 0.4) and np.all(d_phi[pulse] == 0.4)
    assert np.all(d_psi[~pulse] == 0.0) and np.all(d_phi[~pulse] == 0.0)
    after = run.time >= 40.0
    for axis in AXES:
        e = np.abs(run.error(axis))
        worst_in_pulse = float(e[pulse].max())
        worst_after = float(e[after].max())
        print(f"disturbance-step/{preset} {axis}: max |e| in the pulse {worst_in_pulse:.4f} rad, "
              f"after 40 s {worst_after:.2e} rad")
        assert worst_in_pulse > BAND, f"{axis}: the pulse does not show"
        assert worst_after <= BAND, f"{axis}: |e| = {worst_after} rad after 40 s"
        # Before the pulse the step had settled too.
        assert np.all(e[(run.time >= 15.0) & (run.time < 20.0)] <= BAND), axis


# ---------------------------------------------------------------------------------------------
# track-square: the robust preset survives, the paper preset runs away


def half_period_ends(time: np.ndarray) -> np.ndarray:
    """Indices of the last sample of each 10 s half period: t = 9.999, 19.999, ..., 49.999 s
    (at t = 50 s the reference has jumped to the next half period's value)."""
    return np.array([int(np.nonzero(time < 10.0 * k)[0][-1]) for k in range(1, 6)])


def test_robust_preset_survives_track_square(scenario_run):
    run = scenario_run("track-square", "robust")
    phi = run.columns["plant.x[5]"]
    print(f"track-square/robust: max |phi| = {np.max(np.abs(phi)):.3f} rad")
    assert np.max(np.abs(phi)) < 1.0
    for k in half_period_ends(run.time):
        e_psi, e_phi = run.error("psi")[k], run.error("phi")[k]
        print(f"  t = {run.time[k]:.3f} s: e_psi = {e_psi:+.2e}, e_phi = {e_phi:+.2e} rad")
        assert abs(e_psi) < 0.02 and abs(e_phi) < 0.02, run.time[k]
    # The references really are the square wave (0.5 / 0.25 and 0.5 / -0.5).
    psi_ref, phi_ref = run.columns["controller.psi_ref"], run.columns["controller.phi_ref"]
    assert set(np.unique(psi_ref)) == {0.25, 0.5} and set(np.unique(phi_ref)) == {-0.5, 0.5}
    # The robust preset's tail-rotor limit holds.
    assert np.min(run.columns["controller.u2"]) >= -0.4455


def test_paper_preset_runs_away_on_track_square(scenario_run):
    run = scenario_run("track-square", "paper")
    phi = run.columns["plant.x[5]"]
    worst = float(np.max(np.abs(phi)))
    print(f"track-square/paper: max |phi| = {worst:.3f} rad, phi(50 s) = {phi[-1]:.3f} rad")
    assert worst > 5.0  # far beyond the +-0.5 rad the reference asks for
    # It tracked until the first negative phi step at 10 s; the run-away comes after.
    first = run.time < 10.0
    assert np.max(np.abs(phi[first])) < 1.0
