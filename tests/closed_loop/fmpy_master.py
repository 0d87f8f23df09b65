"""A co-simulation master for the CE150 + FISC loop, written with FMPy's ``FMU2Slave`` API (and
``FMU3Slave`` for FMI 3.0 FMUs, behind the same calls: ``_Fmi3Slave``).

It is an independent second master next to the Rust orchestrator: same two FMUs, same exchange
order, addressed by name only (value references are read from each FMU's modelDescription).

Two algorithms:

* ``gauss-seidel`` (docs/model.md section 6, the orchestrator's default): at each t_k = k h, read
  the plant's x(t_k); set it and the references at t_k on the controller; read the controller's
  outputs (direct feedthrough: they follow at once from x_k and the controller state c_k); set
  u1, u2 and the disturbances at t_k on the plant; ``doStep(t_k, h)`` on the controller, then on
  the plant.
* ``jacobi``, the exchange of ecos's fixed-step algorithm (read from Ecos-platform/ecos,
  ``simulation.cpp`` and ``fixed_step_algorithm.cpp``): every instance steps from the inputs it
  holds, then all outputs are read and transferred at once. So over [t_k, t_{k+1}) the plant
  holds the controller output read right after the controller's previous step, i.e. computed
  from c_k and x_{k-1} (the controller's inputs of the previous step). Before the first step,
  like ecos, the values are exchanged in initialization mode (as many rounds as there are
  instances) and once more after leaving it, so both start from consistent initial values.

Rows are on the grid t_k = k h, k = 0..N (t_k computed from k, not accumulated). Row k holds the
plant state x(t_k), the controller outputs as read at t_k after the exchange, and the inputs the
plant holds over [t_k, t_{k+1}) (columns ``plant.u1``, ``plant.u2``). In Gauss-Seidel the
controller's u1 at t_k equals the plant's u1; in Jacobi it does not.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from . import numpy_reference as ref

STATES = tuple(f"x[{i}]" for i in range(1, 10))
REFERENCES = ("psi_ref", "dpsi_ref", "ddpsi_ref", "phi_ref", "dphi_ref", "ddphi_ref")
CONTROLLER_OUTPUTS = ref.CONTROLLER_OUTPUTS
ALGORITHMS = ("gauss-seidel", "jacobi")

# The controller parameters a preset sets explicitly (every one, also where it equals the
# default, so that the names are checked against the FMU and a preset is complete on its own).
PRESET_PARAMETERS = ("W_h", "Phi_h", "W_v", "Phi_v", "u1_min", "u1_max", "u2_min", "u2_max")


def preset_values(name: str) -> dict[str, float]:
    """The FISC parameter values of preset ``name`` (docs/model.md section 5)."""
    params = ref.preset(name)
    return {p: float(getattr(params, p)) for p in PRESET_PARAMETERS}


@dataclass
class MasterRun:
    """The recorded trajectory of one closed-loop run (see the module docs for the timing)."""

    time: np.ndarray
    x: np.ndarray  # (N+1, 9) plant states
    controller: dict[str, np.ndarray]  # controller outputs by name
    plant_inputs: dict[str, np.ndarray] = field(default_factory=dict)  # u1, u2 the plant holds

    def column(self, name: str) -> np.ndarray:
        """A column by its system name, e.g. ``plant.x[1]``, ``controller.u1``, ``plant.u1``."""
        component, variable = name.split(".", 1)
        if component == "plant":
            if variable in STATES:
                return self.x[:, STATES.index(variable)]
            return self.plant_inputs[variable]
        if component == "controller":
            return self.controller[variable]
        raise KeyError(name)


class _Fmi3Slave:
    """An FMI 3.0 Co-Simulation instance behind the FMI 2.0 calls this master makes: FMI 3.0
    sets up the experiment in ``fmi3EnterInitializationMode``, calls Reals Float64 and reads
    Enumerations as Int64; ``fmi3DoStep``'s out-flags must be false (our FMUs neither return
    early nor ask for event handling or the end)."""

    def __init__(self, slave: FMU3Slave):
        self.slave = slave
        self.start_time, self.stop_time = 0.0, None

    def instantiate(self):
        self.slave.instantiate()

    def setupExperiment(self, startTime=0.0, stopTime=None):
        self.start_time, self.stop_time = startTime, stopTime

    def enterInitializationMode(self):
        self.slave.enterInitializationMode(startTime=self.start_time, stopTime=self.stop_time)

    def exitInitializationMode(self):
        self.slave.exitInitializationMode()

    def getReal(self, vr):
        return self.slave.getFloat64(vr)

    def setReal(self, vr, values):
        self.slave.setFloat64(vr, values)

    def setBoolean(self, vr, values):
        self.slave.setBoolean(vr, values)

    def setEnumeration(self, vr, values):
        self.slave.setInt64(vr, values)

    def setInteger(self, vr, values):
        self.slave.setInt32(vr, values)

    def doStep(self, t, h):
        event, terminate, early, last = self.slave.doStep(t, h)
        if event or terminate or early or last != t + h:
            raise RuntimeError(f"fmi3DoStep({t}, {h}): event {event}, terminate {terminate}, "
                               f"early return {early}, last successful time {last}")

    def terminate(self):
        self.slave.terminate()

    def freeInstance(self):
        self.slave.freeInstance()


class _Instance:
    """An extracted and instantiated FMU plus its name -> value reference table."""

    def __init__(self, path: str, instance_name: str):
        self.md = read_model_description(path)
        if self.md.coSimulation is None:
            raise ValueError(f"{path} is not a Co-Simulation FMU")
        self.unzipdir = extract(path)
        self.by_name = {v.name: v for v in self.md.modelVariables}
        arguments = dict(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        if self.md.fmiVersion.startswith("3"):
            self.slave = _Fmi3Slave(FMU3Slave(**arguments))
        else:
            self.slave = FMU2Slave(**arguments)
        self.slave.instantiate()

    def vrs(self, names) -> list[int]:
        missing = [n for n in names if n not in self.by_name]
        if missing:
            raise KeyError(f"{self.md.modelName} has no variable(s) {missing}")
        return [self.by_name[n].valueReference for n in names]

    def set_start_values(self, values: dict) -> None:
        """Sets values by name with the setter of each variable's type (before initialization)."""
        for name, value in values.items():
            v = self.by_name.get(name)
            if v is None:
                raise KeyError(f"{self.md.modelName} has no variable {name!r}")
            vr = [v.valueReference]
            if v.type in ("Real", "Float64"):
                self.slave.setReal(vr, [float(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean(vr, [bool(value)])
            elif v.type == "Enumeration" and isinstance(self.slave, _Fmi3Slave):
                self.slave.setEnumeration(vr, [self.enumeration_value(v, value)])
            elif v.type == "Enumeration":
                self.slave.setInteger(vr, [self.enumeration_value(v, value)])
            elif v.type in ("Integer", "Int32"):
                self.slave.setInteger(vr, [int(value)])
            else:
                raise TypeError(f"{name}: unsupported type {v.type}")

    @staticmethod
    def enumeration_value(variable, value) -> int:
        if isinstance(value, int):
            return value
        for item in variable.declaredType.items:
            if item.name == value:
                return int(item.value)
        raise ValueError(f"{variable.name}: no item {value!r} in {variable.declaredType.name}")

    def close(self) -> None:
        try:
            self.slave.terminate()
        finally:
            self.slave.freeInstance()
            shutil.rmtree(self.unzipdir, ignore_errors=True)


def run_closed_loop(
    ce150_fmu: str,
    fisc_fmu: str,
    scenario: str = "step",
    preset: str = "paper",
    h: float = 1e-3,
    stop_time: float = 50.0,
    algorithm: str = "gauss-seidel",
    switching: str | None = None,
    controller_start_values: dict | None = None,
    plant_start_values: dict | None = None,
) -> MasterRun:
    """Runs one scenario of docs/model.md section 8 over our two FMUs.

    ``preset`` (``paper``/``robust``) is applied by setReal before initialization, then
    ``switching`` (an item name of the FMU's ``SwitchingLaw`` enumeration) and the optional
    extra start values.
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algorithm!r}; one of {ALGORITHMS}")
    signals_at = ref.SCENARIOS[scenario]
    n_steps = round(stop_time / h)
    if abs(n_steps * h - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError("stop_time must be a multiple of h")

    plant = _Instance(ce150_fmu, "plant")
    try:
        controller = _Instance(fisc_fmu, "controller")
    except BaseException:
        plant.close()
        raise
    try:
        return _run(plant, controller, signals_at, preset, h, n_steps, algorithm, switching,
                    controller_start_values or {}, plant_start_values or {})
    finally:
        controller.close()
        plant.close()


def _signal_values(s: ref.Signals) -> tuple[list[float], list[float]]:
    """(references for the controller, disturbances for the plant)."""
    return [getattr(s, n) for n in REFERENCES], [s.d_psi, s.d_phi]


def _run(plant, controller, signals_at, preset, h, n_steps, algorithm, switching,
         controller_start_values, plant_start_values) -> MasterRun:
    p, c = plant.slave, controller.slave
    vr_x = plant.vrs(STATES)
    vr_plant_in = plant.vrs(("u1", "u2", "d_psi", "d_phi"))
    vr_ctrl_in = controller.vrs(STATES + REFERENCES)
    vr_ctrl_out = controller.vrs(CONTROLLER_OUTPUTS)
    stop_time = n_steps * h

    for inst in (plant, controller):
        inst.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
    controller.set_start_values(preset_values(preset))
    if switching is not None:
        controller.set_start_values({"switching": switching})
    controller.set_start_values(controller_start_values)
    plant.set_start_values(plant_start_values)

    p.enterInitializationMode()
    c.enterInitializationMode()
    refs0, dist0 = _signal_values(signals_at(0.0))
    # Propagate the initial values in initialization mode, so that the controller already sees
    # x(0) and the references at t = 0 (for Jacobi as ecos does it: one round per instance).
    for _ in range(2):
        x = p.getReal(vr_x)
        c.setReal(vr_ctrl_in, x + refs0)
        y = c.getReal(vr_ctrl_out)
        p.setReal(vr_plant_in, y[:2] + dist0)
    p.exitInitializationMode()
    c.exitInitializationMode()

    rows_x, rows_y, rows_u = [], [], []
    if algorithm == "gauss-seidel":
        for k in range(n_steps + 1):
            t = k * h
            refs, dist = _signal_values(signals_at(t))
            x = p.getReal(vr_x)
            c.setReal(vr_ctrl_in, x + refs)
            y = c.getReal(vr_ctrl_out)
            u = y[:2]
            p.setReal(vr_plant_in, u + dist)
            rows_x.append(x)
            rows_y.append(y)
            rows_u.append(u)
            if k < n_steps:
                c.doStep(t, h)
                p.doStep(t, h)
    else:
        # After initialization: read everything, transfer, read again (ecos's post-init order).
        refs, dist = _signal_values(signals_at(0.0))
        x = p.getReal(vr_x)
        u = c.getReal(vr_ctrl_out)[:2]
        p.setReal(vr_plant_in, u + dist)
        c.setReal(vr_ctrl_in, x + refs)
        for k in range(n_steps + 1):
            t = k * h
            rows_x.append(x)
            rows_y.append(c.getReal(vr_ctrl_out))  # what a listener sees at t_k
            rows_u.append(u)
            if k == n_steps:
                break
            p.doStep(t, h)
            c.doStep(t, h)
            x = p.getReal(vr_x)  # x_{k+1}
            u = c.getReal(vr_ctrl_out)[:2]  # from c_{k+1} and the inputs it stepped with
            refs, dist = _signal_values(signals_at((k + 1) * h))
            p.setReal(vr_plant_in, u + dist)
            c.setReal(vr_ctrl_in, x + refs)

    y = np.array(rows_y)
    u = np.array(rows_u)
    return MasterRun(
        time=np.arange(n_steps + 1) * h,
        x=np.array(rows_x),
        controller={name: y[:, i] for i, name in enumerate(CONTROLLER_OUTPUTS)},
        plant_inputs={"u1": u[:, 0], "u2": u[:, 1]},
    )

