"""The CE150 + FISC loop run by ecos (the C++ co-simulation engine, PyPI ``ecospy``).

What ecos does, read from its sources (github.com/Ecos-platform/ecos, ``src/ecos/simulation.cpp``
and ``src/ecos/algorithm/fixed_step_algorithm.cpp``) and confirmed here against the Jacobi
variant of our FMPy master to the last bit:

* ``init``: enter initialization mode on every instance (applying the chosen parameter set),
  then as many rounds as there are instances of {set cached inputs, read outputs, transfer all
  connections}; exit initialization mode, read, transfer, set, read.
* each ``step``: the fixed-step algorithm sets every instance's pending inputs, steps it from
  t_k and reads its outputs, for all instances in parallel (TBB); then every connection copies
  its source's freshly read value to its sink, and the new inputs are set at once (and the
  outputs read once more, which is what a listener or ``get_real`` sees).

That is a fixed-step **Jacobi** scheme: over [t_k, t_{k+1}) the plant holds the controller output
read right after the controller's previous step (computed from c_k and x_{k-1}). The orchestrator's
``--algorithm jacobi`` is meant to be the same exchange (orchestrator/src/master/jacobi.rs);
``test_ecospy.py`` checks that it is. ecos passes t_k accumulated (t += h), which our FMUs ignore
(they are time-invariant), so that difference does not show in the results. (In ecospy 0.7.2
``step_until(t)`` stops one step short of t at h = 1 ms, so runs here call ``step(N)``.)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import fmpy_master
from .fmpy_master import CONTROLLER_OUTPUTS, STATES, MasterRun

CONTROLLER_INPUTS_FROM_PLANT = STATES
CONTROLLER_TO_PLANT = ("u1", "u2")


def _ecospy():
    import ecospy  # imported lazily: it loads a native library that needs libtbb12

    ecospy.EcosLib.set_log_level("warn")
    return ecospy


def step_scenario_start_values(preset: str) -> dict[str, float]:
    """The ``step`` scenario as constant start values: references 0.5 rad (derivatives 0),
    disturbances 0, plus the preset's controller parameters."""
    values = {"controller::psi_ref": 0.5, "controller::phi_ref": 0.5}
    for name in ("dpsi_ref", "ddpsi_ref", "dphi_ref", "ddphi_ref"):
        values[f"controller::{name}"] = 0.0
    values["plant::d_psi"] = 0.0
    values["plant::d_phi"] = 0.0
    for name, value in fmpy_master.preset_values(preset).items():
        values[f"controller::{name}"] = value
    return values


def structure(ce150_fmu: str, fisc_fmu: str):
    """The system built with ecospy's Python API: plant x -> controller x, controller u -> plant u."""
    ecospy = _ecospy()
    s = ecospy.EcosSimulationStructure()
    s.add_model("plant", str(ce150_fmu))
    s.add_model("controller", str(fisc_fmu))
    for name in CONTROLLER_INPUTS_FROM_PLANT:
        s.make_real_connection(f"plant::{name}", f"controller::{name}")
    for name in CONTROLLER_TO_PLANT:
        s.make_real_connection(f"controller::{name}", f"plant::{name}")
    return s


def run_step(ce150_fmu: str | None = None, fisc_fmu: str | None = None, preset: str = "paper",
             h: float = 1e-3, stop_time: float = 50.0, ssp: Path | None = None) -> MasterRun:
    """Runs the ``step`` scenario in ecos, from our FMUs (Python API) or from an .ssp archive.

    Rows at t_k: the plant state, the controller outputs as ecos reports them after the
    exchange, and the inputs the plant holds over [t_k, t_{k+1}).
    """
    ecospy = _ecospy()
    start_values = step_scenario_start_values(preset)
    if ssp is not None:
        sim = ecospy.EcosSimulation(step_size=h, ssp_path=str(ssp))
    else:
        sim = ecospy.EcosSimulation(step_size=h, structure=structure(ce150_fmu, fisc_fmu))
    try:
        for name, value in start_values.items():
            sim.set_real(name, value)  # cached; applied in initialization mode
        if not sim.init():
            raise RuntimeError(f"ecos init failed: {ecospy.EcosLib.get_last_error()}")
        n_steps = round(stop_time / h)
        x_names = [f"plant::{n}" for n in STATES]
        y_names = [f"controller::{n}" for n in CONTROLLER_OUTPUTS]
        u_names = ["plant::u1", "plant::u2"]
        get = sim.get_real
        rows_t, rows_x, rows_y, rows_u = [], [], [], []
        for k in range(n_steps + 1):
            if k > 0:
                sim.step()
            rows_t.append(sim.get_time())
            rows_x.append([get(n) for n in x_names])
            rows_y.append([get(n) for n in y_names])
            rows_u.append([get(n) for n in u_names])
        sim.terminate()
    finally:
        sim.free()
    y, u = np.array(rows_y), np.array(rows_u)
    return MasterRun(
        time=np.array(rows_t),
        x=np.array(rows_x),
        controller={name: y[:, i] for i, name in enumerate(CONTROLLER_OUTPUTS)},
        plant_inputs={"u1": u[:, 0], "u2": u[:, 1]},
    )


def run_step_with_csv(ce150_fmu: str, fisc_fmu: str, csv_path: Path, preset: str = "paper",
                      h: float = 1e-3, stop_time: float = 50.0) -> None:
    """The ``step`` scenario in ecos at full speed: N native steps with ecos's own CSV writer
    recording the plant states and the controller outputs (for the benchmark)."""
    ecospy = _ecospy()
    sim = ecospy.EcosSimulation(step_size=h, structure=structure(ce150_fmu, fisc_fmu))
    try:
        for name, value in step_scenario_start_values(preset).items():
            sim.set_real(name, value)
        identifiers = [f"plant::{n}" for n in STATES]
        identifiers += [f"controller::{n}" for n in CONTROLLER_OUTPUTS]
        sim.add_csv_writer(str(csv_path), identifiers=identifiers)
        if not sim.init():
            raise RuntimeError(f"ecos init failed: {ecospy.EcosLib.get_last_error()}")
        sim.step(round(stop_time / h))  # N native steps (step_until stops one short here)
        if abs(sim.get_time() - stop_time) > 1e-6:
            raise RuntimeError(f"ecos stopped at t = {sim.get_time()}, not {stop_time}")
        sim.terminate()
    finally:
        sim.free()
