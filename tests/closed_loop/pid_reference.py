"""An independent implementation of the CE150 under the decentralized Ziegler-Nichols PID.

Written from the design's section on the paper's comparison controller (``docs/model.md``)
alone; it shares no code or data with the Rust crates (``fmu-pid``). The plant is the NumPy
reference's (:class:`closed_loop.numpy_reference.Plant`: eq. (4.1) with Table 2, inputs clipped,
classical RK4 with the inputs held), and so are the scenarios.

* **Tuning.** Trim at psi* = 0.5 rad: u1* = the larger real root of
  ``a1 u^2 + b1 u - tau_g sin(psi*)``, u2* = the larger real root of ``a2 u^2 + b2 u - k_r u1*``
  (``numpy.roots``). Channels ``G(s) = k / D(s)`` with
  ``D_psi = (T1 s + 1)^2 (s^2 + (b_psi/I_psi) s + tau_g cos(psi*)/I_psi)``,
  ``k1 = (2 a1 u1* + b1)/I_psi`` and ``D_phi = (T2 s + 1)^2 (s^2 + (b_phi/I_phi) s)``,
  ``k2 = (2 a2 u2* + b2)/I_phi``. The phase crossover is found differently from the Rust code
  (which bisects the unwrapped phase): ``arg G(j w) = -pi`` means ``D(j w)`` is real and negative
  (k > 0), so ``w_u`` is the positive real root of the polynomial ``Im D(j w)`` at which
  ``Re D(j w) < 0`` (``numpy.roots`` again). ``Ku = |D(j w_u)| / k``, ``Tu = 2 pi / w_u``,
  ``Kp = 0.6 Ku``, ``Ti = Tu/2``, ``Td = Tu/8``.
* **Law**, per axis (psi = x1 <- u1 with rate x2, phi = x5 <- u2 with rate x6): ``e = ref -
  angle``, ``u_raw = Kp (e + I/Ti) - Kp Td w``, ``u = clip(u_raw, u_min, u_max)``; once per
  communication step ``I += h e`` with the inputs of t_k held, unless ``(u_raw > u_max and e > 0)``
  or ``(u_raw < u_min and e < 0)``; ``I(0) = 0``.
* **Co-simulation order** (as for the FISC): at t_k = k h read x(t_k), compute u_k from x_k,
  the references at t_k and I_k; apply u_k (and the disturbances at t_k) to the plant; advance
  both by h.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import numpy_reference as ref

TRIM_PSI = 0.5
"""The elevation the channels are linearized at (rad)."""


# ---------------------------------------------------------------------------------------------
# Tuning


def larger_real_root(coefficients) -> float:
    """The larger real root of a polynomial (highest power first)."""
    roots = np.roots(coefficients)
    real = [r.real for r in roots if abs(r.imag) <= 1e-12 * max(1.0, abs(r))]
    if not real:
        raise ValueError(f"{coefficients} has no real root")
    return float(max(real))


@dataclass(frozen=True)
class Channel:
    """``G(s) = gain / denominator(s)``, the denominator's coefficients highest power first."""

    gain: float
    denominator: tuple[float, ...]

    def denominator_at(self, w: float) -> complex:
        return complex(np.polyval(np.array(self.denominator, dtype=complex), 1j * w))

    def response(self, w: float) -> complex:
        return self.gain / self.denominator_at(w)


def channels(p: ref.PlantParameters, psi: float = TRIM_PSI) -> tuple[Channel, Channel, float, float]:
    """(G_psi, G_phi, u1*, u2*) at the trim ``psi``."""
    u1 = larger_real_root([p.a1, p.b1, -p.tau_g * math.sin(psi)])
    u2 = larger_real_root([p.a2, p.b2, -p.k_r * u1])
    lag1 = np.polymul([p.T1, 1.0], [p.T1, 1.0])
    lag2 = np.polymul([p.T2, 1.0], [p.T2, 1.0])
    d_psi = np.polymul(lag1, [1.0, p.b_psi / p.I_psi, p.tau_g * math.cos(psi) / p.I_psi])
    d_phi = np.polymul(lag2, [1.0, p.b_phi / p.I_phi, 0.0])
    g_psi = Channel((2.0 * p.a1 * u1 + p.b1) / p.I_psi, tuple(float(c) for c in d_psi))
    g_phi = Channel((2.0 * p.a2 * u2 + p.b2) / p.I_phi, tuple(float(c) for c in d_phi))
    return g_psi, g_phi, u1, u2


def imaginary_part_polynomial(denominator) -> np.ndarray:
    """The real polynomial ``q(w) = Im D(j w)`` (highest power first): a term ``a_n s^n``
    contributes ``a_n w^n Im(j^n)``, i.e. ``+a_n`` for n = 1 mod 4, ``-a_n`` for n = 3 mod 4."""
    degree = len(denominator) - 1
    q = np.zeros(degree + 1)
    for i, a in enumerate(denominator):
        n = degree - i
        q[i] = a * (0.0, 1.0, 0.0, -1.0)[n % 4]
    return q


@dataclass(frozen=True)
class UltimatePoint:
    frequency: float  # w_u (rad/s)
    gain: float  # Ku
    period: float  # Tu (s)


def ultimate_point(channel: Channel) -> UltimatePoint:
    """Where ``D(j w)`` is real and negative (``arg G = -pi`` for a positive gain)."""
    if channel.gain <= 0.0:
        raise ValueError("the channel gain must be positive")
    candidates = [
        r.real for r in np.roots(imaginary_part_polynomial(channel.denominator))
        if abs(r.imag) <= 1e-9 * max(1.0, abs(r)) and r.real > 0.0
    ]
    crossings = [w for w in candidates if channel.denominator_at(w).real < 0.0]
    if len(crossings) != 1:
        raise ValueError(f"expected one phase crossover, found {crossings}")
    w = float(crossings[0])
    return UltimatePoint(w, abs(channel.denominator_at(w)) / channel.gain, 2.0 * math.pi / w)


@dataclass(frozen=True)
class Gains:
    kp: float
    ti: float
    td: float

    @staticmethod
    def ziegler_nichols(u: UltimatePoint) -> "Gains":
        return Gains(0.6 * u.gain, u.period / 2.0, u.period / 8.0)


@dataclass(frozen=True)
class Tuning:
    u1_trim: float
    u2_trim: float
    g_psi: Channel
    g_phi: Channel
    psi: UltimatePoint
    phi: UltimatePoint

    @property
    def gains_psi(self) -> Gains:
        return Gains.ziegler_nichols(self.psi)

    @property
    def gains_phi(self) -> Gains:
        return Gains.ziegler_nichols(self.phi)


def tune(p: ref.PlantParameters | None = None, psi: float = TRIM_PSI) -> Tuning:
    p = p if p is not None else ref.PlantParameters()
    g_psi, g_phi, u1, u2 = channels(p, psi)
    return Tuning(u1, u2, g_psi, g_phi, ultimate_point(g_psi), ultimate_point(g_phi))


# ---------------------------------------------------------------------------------------------
# The controller


@dataclass(frozen=True)
class PidParameters:
    """The PID FMU's parameters, named as there."""

    Kp_psi: float
    Ti_psi: float
    Td_psi: float
    Kp_phi: float
    Ti_phi: float
    Td_phi: float
    u1_min: float = -1.0
    u1_max: float = 1.0
    u2_min: float = -1.0
    u2_max: float = 1.0


def default_parameters() -> PidParameters:
    """The Ziegler-Nichols gains of Table 2 at psi = 0.5 rad, outputs limited to [-1, 1]."""
    t = tune()
    gp, gf = t.gains_psi, t.gains_phi
    return PidParameters(gp.kp, gp.ti, gp.td, gf.kp, gf.ti, gf.td)


PRESETS: dict[str, dict[str, float]] = {
    "paper": {"u1_min": -1.0, "u1_max": 1.0, "u2_min": -1.0, "u2_max": 1.0},
    "robust": {"u2_min": -0.4455},
}
"""The PID presets, as overrides of the defaults."""


def preset(name: str, **overrides) -> PidParameters:
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; one of {sorted(PRESETS)}")
    return replace(default_parameters(), **PRESETS[name], **overrides)


class AxisPid:
    def __init__(self, kp: float, ti: float, td: float, u_min: float, u_max: float):
        self.kp, self.ti, self.td, self.u_min, self.u_max = kp, ti, td, u_min, u_max
        self.integral = 0.0
        self._error = 0.0
        self._raw = 0.0

    def output(self, reference: float, angle: float, rate: float) -> tuple[float, float, float]:
        """(u, e, u_raw) for the current inputs and integral (remembered for the step)."""
        e = reference - angle
        raw = self.kp * (e + self.integral / self.ti) - self.kp * self.td * rate
        u = ref._clip(raw, self.u_min, self.u_max)
        self._error, self._raw = e, raw
        return u, e, raw

    def step(self, h: float) -> None:
        e, raw = self._error, self._raw
        if (raw > self.u_max and e > 0.0) or (raw < self.u_min and e < 0.0):
            return
        self.integral += h * e


CONTROLLER_OUTPUTS = ("u1", "u2", "e_psi", "e_phi", "u1_raw", "u2_raw", "int_e_psi", "int_e_phi")


class Controller:
    def __init__(self, c: PidParameters):
        self.psi = AxisPid(c.Kp_psi, c.Ti_psi, c.Td_psi, c.u1_min, c.u1_max)
        self.phi = AxisPid(c.Kp_phi, c.Ti_phi, c.Td_phi, c.u2_min, c.u2_max)

    def outputs(self, x, s: ref.Signals) -> dict[str, float]:
        u1, e_psi, raw1 = self.psi.output(s.psi_ref, x[0], x[1])
        u2, e_phi, raw2 = self.phi.output(s.phi_ref, x[4], x[5])
        return {"u1": u1, "u2": u2, "e_psi": e_psi, "e_phi": e_phi, "u1_raw": raw1,
                "u2_raw": raw2, "int_e_psi": self.psi.integral, "int_e_phi": self.phi.integral}

    def step(self, h: float) -> None:
        self.psi.step(h)
        self.phi.step(h)


def simulate(scenario: str = "step", controller: PidParameters | None = None, h: float = 1e-3,
             stop_time: float = 50.0) -> ref.Trajectory:
    """A scenario of the FISC's set, with the PID as the controller, in the same order."""
    signals_at = ref.SCENARIOS[scenario]
    c = controller if controller is not None else preset("paper")
    n_steps = round(stop_time / h)
    if abs(n_steps * h - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError("stop_time must be a multiple of h")
    plant = ref.Plant(ref.PlantParameters())
    pid = Controller(c)
    xs = np.empty((n_steps + 1, 9))
    outs = {name: np.empty(n_steps + 1) for name in CONTROLLER_OUTPUTS}
    for k in range(n_steps + 1):
        s = signals_at(k * h)
        x = plant.x
        y = pid.outputs(x, s)
        xs[k] = x
        for name in CONTROLLER_OUTPUTS:
            outs[name][k] = y[name]
        if k == n_steps:
            break
        plant.step(h, y["u1"], y["u2"], s.d_psi, s.d_phi)
        pid.step(h)
    return ref.Trajectory(time=np.arange(n_steps + 1) * h, x=xs, controller=outs)
