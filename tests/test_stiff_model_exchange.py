"""Stiff Model Exchange: the default solver (BDF) on the Reference FMUs VanDerPol (mu = 1e5,
0..20 s) and Dahlquist (k = 1e7, 0..10 s) at rtol 1e-6 with 500 output points, inside FMPy's
cross-check band (fmpy.util.validate_signal) of a converged FMPy CVode run (rtol 1e-10).

The Reference FMUs come from ../shared/fmus/Reference-FMUs-0.0.41 (skipped, saying why, when
absent). Nothing here measures time: README "Model Exchange" has the measured figures.
"""
from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest

REFERENCE_FMUS = (Path(__file__).resolve().parent.parent.parent / "shared" / "fmus"
                  / "Reference-FMUs-0.0.41" / "fmi2")

CASES = {
    # name: (parameter, value, stop time, states)
    "VanDerPol": ("mu", 1e5, 20.0, ["x0", "x1"]),
    "Dahlquist": ("k", 1e7, 10.0, ["x"]),
}


def reference_fmu(name: str) -> Path:
    path = REFERENCE_FMUS / f"{name}.fmu"
    if not path.is_file():
        pytest.skip(f"{path} is not there (the Reference FMUs of ../shared)")
    return path


@pytest.mark.parametrize("name", sorted(CASES))
def test_bdf_is_inside_fmpy_cvode_band_on_a_stiff_reference_fmu(orchestrator_bin, tmp_path,
                                                                name):
    from fmpy import simulate_fmu
    from fmpy.util import validate_signal

    fmu = reference_fmu(name)
    parameter, value, stop, states = CASES[name]
    out = tmp_path / f"{name}.csv"
    completed = subprocess.run(
        [str(orchestrator_bin), "simulate", str(fmu), "--interface-type", "me",
         "--start-value", f"{parameter}={value}", "--stop-time", str(stop),
         "--output-interval", str(stop / 500), "--relative-tolerance", "1e-6",
         "--output-file", str(out)],
        check=True, capture_output=True, text=True,
    )
    print(completed.stderr.strip())
    with out.open() as f:
        rows = list(csv.reader(f))
    names, values = rows[0], np.array(rows[1:], dtype=float)
    ours = {n: values[:, i] for i, n in enumerate(names)}
    assert len(ours["time"]) == 501 and ours["time"][-1] == stop
    # The default solver is the BDF, and it needs few steps where Dormand-Prince needed millions.
    assert "Jacobians" in completed.stderr
    steps = int(completed.stderr.split("model exchange: ")[1].split(" steps")[0])
    assert steps < 5000, completed.stderr

    reference = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode",
                             relative_tolerance=1e-10, output_interval=stop / 500,
                             stop_time=stop, start_values={parameter: value})
    for state in states:
        t_ref = np.array(reference["time"], dtype=float)
        y_ref = np.array(reference[state], dtype=float)
        # (validate_signal returns a mask of the samples outside the band.)
        _, _, _, outside = validate_signal(ours["time"], ours[state], t_ref, y_ref)
        outside = int(np.count_nonzero(outside))
        gap = np.max(np.abs(np.interp(t_ref, ours["time"], ours[state]) - y_ref))
        print(f"{name}.{state}: {outside} samples outside FMPy's band; "
              f"max |BDF rtol 1e-6 - CVode rtol 1e-10| = {gap:.3e} "
              f"(signal range {np.ptp(y_ref):.3e})")
        assert outside == 0
