"""An independent implementation of the CE150 + FISC closed loop of docs/model.md.

Written from ``docs/model.md`` alone (sections 2-6 and 8); it shares no code
or data with the Rust crates. It is the yardstick the FMUs and the masters are measured against,
so it favours clarity over generality:

* **Plant** (section 2): eq. (4.1) with Table 2, inputs clipped to ``[u_min, u_max]``; classical
  RK4 with the inputs held over the communication step, in ``n = ceil(h / max_step)`` equal
  sub-steps.
* **Identifier** (section 4), one per subsystem: ``dXhat = A_m Xhat + (Ahat - A_m) X + B u`` and
  ``dAhat = gamma (e X^T) .* M`` with ``A_m = -lambda I``, ``e = X - Xhat``, ``u`` the applied
  (clipped) control, ``Ahat(0)`` the analytic Jacobian of section 3 from the controller's nominal
  parameters, ``Xhat(0)`` the first measured ``X``.
* **FISC** (section 5): PI sliding surface ``sigma = alpha1.E + alpha2.z``, control law (3.10),
  switching term ``u_fs`` by one of three laws (Takagi-Sugeno = ``-W sat(sigma/Phi)``; Mamdani
  with an exact centroid; sign), output limits.
* **Controller time stepping** (section 6): forward Euler of ``c = (z, Xhat, Ahat)`` over the
  communication step with ``x_k`` and ``u_k`` held.
* **Co-simulation order** (section 6): at ``t_k = k h`` read ``x(t_k)``, compute ``u_k`` from
  ``x_k``, the references at ``t_k`` and ``c_k``; apply ``u_k`` (and the disturbances at
  ``t_k``) to the plant; advance both by ``h``.

The hot loop works on Python floats and tuples: for 9-element vectors that is several times
faster than NumPy (whose per-call overhead dominates at this size). A 50 s run at h = 1 ms takes
a few seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

# ---------------------------------------------------------------------------------------------
# Parameters


@dataclass(frozen=True)
class PlantParameters:
    """Table 2 of the paper plus the actuator range and the integrator's largest internal step."""

    tau_g: float = 0.0383
    a1: float = 0.186
    b1: float = -0.0445
    a2: float = 0.033
    b2: float = 0.0294
    b_psi: float = 0.005
    I_psi: float = 0.00437
    b_phi: float = 0.00869
    I_phi: float = 0.00414
    T1: float = 0.1
    T2: float = 0.25
    k_r: float = -0.00891
    t_or: float = 2.7
    t_pr: float = 0.75
    k_gyro: float = 0.015
    u_min: float = -1.0
    u_max: float = 1.0
    max_step: float = 1e-3


SWITCHING_LAWS = ("takagi_sugeno", "mamdani", "sign")
"""The switching laws, in the order of the FMU's Enumeration items (takagi_sugeno = 1, ...)."""


@dataclass(frozen=True)
class ControllerParameters:
    """The FISC parameters (docs/model.md sections 4-5), named as in the FMU."""

    alpha1_h: tuple[float, ...] = (0.7, 0.14, 1.0, 1.8)
    alpha2_h: tuple[float, ...] = (0.7, 0.1, 0.0, 0.0)
    alpha1_v: tuple[float, ...] = (0.05, 0.4, 0.1, 0.8, 1.0)
    alpha2_v: tuple[float, ...] = (0.85, 1.2, 0.0, 0.0, 0.0)
    W_h: float = 1.0
    Phi_h: float = 0.09
    W_v: float = 1.0
    Phi_v: float = 0.09
    gamma_h: float = 20.0
    gamma_v: float = 20.0
    lambda_h: float = 5.0
    lambda_v: float = 5.0
    u1_min: float = -1.0
    u1_max: float = 1.0
    u2_min: float = -1.0
    u2_max: float = 1.0
    switching: str = "takagi_sugeno"
    adapt: bool = True
    adapt_full_matrix: bool = False
    velocity_reference: bool = False
    # Nominal plant parameters the identifier starts from (and B's time constants).
    T1: float = 0.1
    T2: float = 0.25
    tau_g: float = 0.0383
    I_psi: float = 0.00437
    b_psi: float = 0.005
    b1: float = -0.0445
    b_phi: float = 0.00869
    I_phi: float = 0.00414
    b2: float = 0.0294
    t_pr: float = 0.75

    def __post_init__(self) -> None:
        if self.switching not in SWITCHING_LAWS:
            raise ValueError(f"unknown switching law {self.switching!r}; one of {SWITCHING_LAWS}")


PRESETS: dict[str, dict[str, float]] = {
    "paper": {},  # the defaults are the paper's values
    "robust": {"W_h": 2.0, "W_v": 2.0, "u2_min": -0.4455},
}
"""The controller presets of docs/model.md section 5, as overrides of the defaults."""


def preset(name: str, **overrides) -> ControllerParameters:
    """The controller parameters of preset ``name`` (``paper`` or ``robust``), then ``overrides``."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; one of {sorted(PRESETS)}")
    return replace(ControllerParameters(), **PRESETS[name], **overrides)


# ---------------------------------------------------------------------------------------------
# Scenarios (section 8): the references, their derivatives and the disturbances at time t.


@dataclass(frozen=True)
class Signals:
    """What a scenario feeds the loop at one instant."""

    psi_ref: float
    dpsi_ref: float
    ddpsi_ref: float
    phi_ref: float
    dphi_ref: float
    ddphi_ref: float
    d_psi: float = 0.0
    d_phi: float = 0.0


def _step(t: float) -> Signals:
    return Signals(0.5, 0.0, 0.0, 0.5, 0.0, 0.0)


_W20 = 2.0 * math.pi / 20.0  # angular frequency of the 20 s sinusoids


def _track_sine(t: float) -> Signals:
    s, c = math.sin(_W20 * t), math.cos(_W20 * t)
    return Signals(
        0.4 + 0.2 * s,
        0.2 * _W20 * c,
        -0.2 * _W20 * _W20 * s,
        0.5 * s,
        0.5 * _W20 * c,
        -0.5 * _W20 * _W20 * s,
    )


def _track_square(t: float) -> Signals:
    # Half periods of 10 s, first value first; a switching instant takes the new value. The
    # 1e-9 s guard keeps t_k = k h (rounded) on the right side of the switch.
    first = math.floor((t + 1e-9) / 10.0) % 2 == 0
    return Signals(0.5 if first else 0.25, 0.0, 0.0, 0.5 if first else -0.5, 0.0, 0.0)


def _pulse_window(t: float) -> bool:
    return 20.0 <= t <= 30.0


def _disturbance_step(t: float) -> Signals:
    d = 0.4 if _pulse_window(t) else 0.0
    return replace(_step(t), d_psi=d, d_phi=d)


def _disturbance_sine(t: float) -> Signals:
    d = 0.4 * math.sin(6.0 * t) if _pulse_window(t) else 0.0
    return replace(_step(t), d_psi=d, d_phi=d)


SCENARIOS: dict[str, Callable[[float], Signals]] = {
    "step": _step,
    "track-sine": _track_sine,
    "track-square": _track_square,
    "disturbance-step": _disturbance_step,
    "disturbance-sine": _disturbance_sine,
}
"""The five scenarios of docs/model.md section 8, 0..50 s, as functions of time."""


# ---------------------------------------------------------------------------------------------
# Plant


def _clip(value: float, low: float, high: float) -> float:
    return low if value < low else high if value > high else value


class Plant:
    """The CE150 of eq. (4.1), integrated by classical RK4 with the inputs held."""

    def __init__(self, p: PlantParameters, x0=None):
        self.p = p
        self.x = tuple(float(v) for v in (x0 if x0 is not None else [0.0] * 9))
        if len(self.x) != 9:
            raise ValueError("the plant has 9 states")
        # Constants of the right-hand side, folded once.
        self._c_reaction = p.k_r * p.t_or / p.t_pr
        self._c_x9 = p.k_r / p.t_pr - p.k_r * p.t_or / p.t_pr**2

    def rhs(self, x, u1: float, u2: float, d_psi: float, d_phi: float):
        """dx/dt of (4.1) for already clipped u1, u2."""
        p = self.p
        x1, x2, x3, x4, x5, x6, x7, x8, x9 = x
        return (
            x2,
            (-p.tau_g * math.sin(x1) - p.b_psi * x2 + p.a1 * x3 * x3 + p.b1 * x3
             - p.k_gyro * math.cos(x1) * x6 * u1) / p.I_psi + d_psi,
            (x4 - x3) / p.T1,
            (u1 - x4) / p.T1,
            x6,
            (-p.b_phi * x6 + p.a2 * x7 * x7 + p.b2 * x7 - x9 - self._c_reaction * u1) / p.I_phi
            + d_phi,
            (x8 - x7) / p.T2,
            (u2 - x8) / p.T2,
            -x9 / p.t_pr + self._c_x9 * u1,
        )

    def substeps(self, h: float) -> int:
        """n = ceil(h / max_step); a ratio within 1e-9 of an integer counts as that integer."""
        ratio = h / self.p.max_step
        return max(1, math.ceil(ratio - 1e-9 * max(1.0, ratio)))

    def step(self, h: float, u1: float, u2: float, d_psi: float, d_phi: float) -> None:
        """Advances the state by h with the inputs held (u clipped to the actuator range)."""
        p = self.p
        u1 = _clip(u1, p.u_min, p.u_max)
        u2 = _clip(u2, p.u_min, p.u_max)
        n = self.substeps(h)
        dt = h / n
        f = self.rhs
        x = self.x
        for _ in range(n):
            k1 = f(x, u1, u2, d_psi, d_phi)
            k2 = f(tuple(a + 0.5 * dt * b for a, b in zip(x, k1)), u1, u2, d_psi, d_phi)
            k3 = f(tuple(a + 0.5 * dt * b for a, b in zip(x, k2)), u1, u2, d_psi, d_phi)
            k4 = f(tuple(a + dt * b for a, b in zip(x, k3)), u1, u2, d_psi, d_phi)
            x = tuple(
                a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)
            )
        self.x = x


# ---------------------------------------------------------------------------------------------
# Switching laws (section 5)


def switching_takagi_sugeno(sigma: float, W: float, Phi: float) -> float:
    """The rule base N->P, ZE->ZE, P->N with singletons and weighted-average defuzzification,
    which reduces exactly to ``-W sat(sigma / Phi)``."""
    return -W * _clip(sigma / Phi, -1.0, 1.0)


def input_memberships(sigma: float, Phi: float) -> tuple[float, float, float]:
    """Degrees of sigma in N (left shoulder), ZE (triangle -Phi, 0, Phi), P (right shoulder)."""
    mu_n = _clip(-sigma / Phi, 0.0, 1.0)
    mu_p = _clip(sigma / Phi, 0.0, 1.0)
    mu_ze = max(0.0, 1.0 - abs(sigma) / Phi)
    return mu_n, mu_ze, mu_p


def _triangle(u: float, left: float, peak: float, right: float) -> float:
    if u <= left or u >= right:
        return 0.0
    return (u - left) / (peak - left) if u <= peak else (right - u) / (right - peak)


def switching_mamdani(sigma: float, W: float, Phi: float) -> float:
    """Mamdani inference: min implication, max aggregation, centroid, output triangles
    N (-2W, -W, 0), ZE (-W, 0, W), P (0, W, 2W); rules N->P, ZE->ZE, P->N.

    The aggregated set is piecewise linear; its centroid is computed exactly by integrating it
    between all of its breakpoints: the triangle vertices, the points where a triangle edge
    crosses a firing level, and the points where two edges cross.
    """
    mu_n, mu_ze, mu_p = input_memberships(sigma, Phi)
    # (firing level, output triangle) per rule; sigma N fires output P and vice versa.
    rules = [
        (mu_n, (0.0, W, 2.0 * W)),
        (mu_ze, (-W, 0.0, W)),
        (mu_p, (-2.0 * W, -W, 0.0)),
    ]
    rules = [(level, tri) for level, tri in rules if level > 0.0]

    def aggregated(u: float) -> float:
        return max(min(level, _triangle(u, *tri)) for level, tri in rules)

    # Edges as lines mu = a u + b on their intervals.
    edges = []
    for _, (left, peak, right) in rules:
        edges.append((1.0 / (peak - left), -left / (peak - left), left, peak))
        edges.append((-1.0 / (right - peak), right / (right - peak), peak, right))
    points = {-2.0 * W, -W, 0.0, W, 2.0 * W}
    levels = [level for level, _ in rules]
    for a, b, lo, hi in edges:
        for level in levels:
            u = (level - b) / a
            if lo <= u <= hi:
                points.add(u)
    for i, (a1, b1, lo1, hi1) in enumerate(edges):
        for a2, b2, lo2, hi2 in edges[i + 1:]:
            if a1 != a2:
                u = (b2 - b1) / (a1 - a2)
                if max(lo1, lo2) <= u <= min(hi1, hi2):
                    points.add(u)
    grid = sorted(points)
    area = moment = 0.0
    for u0, u1 in zip(grid, grid[1:]):
        f0, f1 = aggregated(u0), aggregated(u1)
        width = u1 - u0
        area += 0.5 * width * (f0 + f1)
        moment += width / 6.0 * (u0 * (2.0 * f0 + f1) + u1 * (f0 + 2.0 * f1))
    return moment / area


def switching_sign(sigma: float, W: float, Phi: float) -> float:
    """The plain sliding-mode term of (3.7): ``-W sgn(sigma)`` (0 at sigma = 0)."""
    if sigma > 0.0:
        return -W
    if sigma < 0.0:
        return W
    return 0.0


SWITCHING = {
    "takagi_sugeno": switching_takagi_sugeno,
    "mamdani": switching_mamdani,
    "sign": switching_sign,
}


# ---------------------------------------------------------------------------------------------
# Controller


def jacobian_h(c: ControllerParameters) -> list[list[float]]:
    """A_h of (4.2): the elevation subsystem linearised at rest."""
    return [
        [0.0, 1.0, 0.0, 0.0],
        [-c.tau_g / c.I_psi, -c.b_psi / c.I_psi, c.b1 / c.I_psi, 0.0],
        [0.0, 0.0, -1.0 / c.T1, 1.0 / c.T1],
        [0.0, 0.0, 0.0, -1.0 / c.T1],
    ]


def jacobian_v(c: ControllerParameters) -> list[list[float]]:
    """A_v of (4.2) as corrected in section 3 (5x5, row 5 = [0 0 0 0 -1/t_pr])."""
    return [
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, -c.b_phi / c.I_phi, c.b2 / c.I_phi, 0.0, -1.0 / c.I_phi],
        [0.0, 0.0, -1.0 / c.T2, 1.0 / c.T2, 0.0],
        [0.0, 0.0, 0.0, -1.0 / c.T2, 0.0],
        [0.0, 0.0, 0.0, 0.0, -1.0 / c.t_pr],
    ]


MASK_H = ((1, 0), (1, 1), (1, 2))
"""Adapted entries of Ahat_h (0-based): a_h21, a_h22, a_h23."""
MASK_V = ((1, 1), (1, 2), (1, 4), (4, 4))
"""Adapted entries of Ahat_v (0-based): a_v22, a_v23, a_v25, a_v55."""


class Subsystem:
    """One decentralised FISC loop (elevation h or azimuth v) with its identifier."""

    def __init__(self, alpha1, alpha2, A0, B, mask, gamma, lam, W, Phi, u_min, u_max, law,
                 adapt: bool, adapt_full_matrix: bool):
        n = len(alpha1)
        self.n = n
        self.alpha1 = tuple(alpha1)
        self.alpha2 = tuple(alpha2)
        self.B = tuple(B)
        self.alpha1_B = sum(a * b for a, b in zip(alpha1, B))
        if self.alpha1_B == 0.0:
            raise ValueError("alpha1 . B must be non-zero")
        self.gamma, self.lam = gamma, lam
        self.W, self.Phi = W, Phi
        self.u_min, self.u_max = u_min, u_max
        self.law = SWITCHING[law]
        if not adapt:
            self.adapted = ()
        elif adapt_full_matrix:
            self.adapted = tuple((i, j) for i in range(n) for j in range(n))
        else:
            self.adapted = tuple(mask)
        # State c = (z, Xhat, Ahat).
        self.z = [0.0] * n
        self.Xhat = None  # set from the first measured X
        self.A = [list(row) for row in A0]
        # Held between outputs() and step(): the last inputs and the applied control.
        self._X = None
        self._E = None
        self._u = 0.0

    def outputs(self, X, Xd, dXd) -> tuple[float, float, float]:
        """(u, sigma, u_fs) from the measured X, the desired Xd, dXd and the current state."""
        n = self.n
        a1, a2, A = self.alpha1, self.alpha2, self.A
        E = [X[i] - Xd[i] for i in range(n)]
        sigma = sum(a1[i] * E[i] for i in range(n)) + sum(a2[i] * self.z[i] for i in range(n))
        u_fs = self.law(sigma, self.W, self.Phi)
        # alpha1 Ahat, a row vector.
        a1A = [sum(a1[i] * A[i][j] for i in range(n)) for j in range(n)]
        bracket = (
            sum(a1A[j] * E[j] for j in range(n))
            + sum(a2[j] * E[j] for j in range(n))
            - sum(a1[j] * dXd[j] for j in range(n))
            + sum(a1A[j] * Xd[j] for j in range(n))
            - u_fs
        )
        u = _clip(-bracket / self.alpha1_B, self.u_min, self.u_max)
        if self.Xhat is None:
            self.Xhat = list(X)
        self._X, self._E, self._u = list(X), E, u
        return u, sigma, u_fs

    def step(self, h: float) -> None:
        """One forward-Euler step of (z, Xhat, Ahat) with the last X and u held."""
        n, X, u, A, Xhat = self.n, self._X, self._u, self.A, self.Xhat
        lam = self.lam
        # dXhat = -lam Xhat + (Ahat + lam I) X + B u
        dXhat = [
            -lam * Xhat[i] + sum(A[i][j] * X[j] for j in range(n)) + lam * X[i] + self.B[i] * u
            for i in range(n)
        ]
        e = [X[i] - Xhat[i] for i in range(n)]
        g = self.gamma * h
        for i, j in self.adapted:
            A[i][j] += g * e[i] * X[j]
        for i in range(n):
            Xhat[i] += h * dXhat[i]
            self.z[i] += h * self._E[i]


class Controller:
    """The FISC of sections 4-5: two decentralised subsystems."""

    def __init__(self, c: ControllerParameters):
        self.c = c
        common = dict(law=c.switching, adapt=c.adapt, adapt_full_matrix=c.adapt_full_matrix)
        self.h = Subsystem(
            c.alpha1_h, c.alpha2_h, jacobian_h(c), (0.0, 0.0, 0.0, 1.0 / c.T1), MASK_H,
            c.gamma_h, c.lambda_h, c.W_h, c.Phi_h, c.u1_min, c.u1_max, **common)
        self.v = Subsystem(
            c.alpha1_v, c.alpha2_v, jacobian_v(c), (0.0, 0.0, 0.0, 1.0 / c.T2, 0.0), MASK_V,
            c.gamma_v, c.lambda_v, c.W_v, c.Phi_v, c.u2_min, c.u2_max, **common)

    def _desired(self, n: int, r: float, dr: float, ddr: float):
        Xd, dXd = [0.0] * n, [0.0] * n
        Xd[0], dXd[0] = r, dr
        if self.c.velocity_reference:
            Xd[1], dXd[1] = dr, ddr
        return Xd, dXd

    def outputs(self, x, s: Signals) -> dict[str, float]:
        """The controller's outputs at the current instant (direct feedthrough from x, s)."""
        Xd_h, dXd_h = self._desired(4, s.psi_ref, s.dpsi_ref, s.ddpsi_ref)
        Xd_v, dXd_v = self._desired(5, s.phi_ref, s.dphi_ref, s.ddphi_ref)
        u1, sigma_h, ufs_h = self.h.outputs(x[0:4], Xd_h, dXd_h)
        u2, sigma_v, ufs_v = self.v.outputs(x[4:9], Xd_v, dXd_v)
        Ah, Av = self.h.A, self.v.A
        return {
            "u1": u1, "u2": u2, "sigma_h": sigma_h, "sigma_v": sigma_v,
            "ufs_h": ufs_h, "ufs_v": ufs_v,
            "a_h21": Ah[1][0], "a_h22": Ah[1][1], "a_h23": Ah[1][2],
            "a_v22": Av[1][1], "a_v23": Av[1][2], "a_v25": Av[1][4], "a_v55": Av[4][4],
        }

    def step(self, h: float) -> None:
        self.h.step(h)
        self.v.step(h)


CONTROLLER_OUTPUTS = (
    "u1", "u2", "sigma_h", "sigma_v", "ufs_h", "ufs_v",
    "a_h21", "a_h22", "a_h23", "a_v22", "a_v23", "a_v25", "a_v55",
)


# ---------------------------------------------------------------------------------------------
# The closed loop


@dataclass
class Trajectory:
    """A closed-loop run on the communication grid t_k = k h, k = 0..N.

    ``x[k]`` is the plant state at t_k; the controller columns hold the outputs at t_k (computed
    from x_k, the signals at t_k and c_k), i.e. ``u1[k]`` is what the plant holds on
    [t_k, t_{k+1}). ``signals`` holds the scenario's references and disturbances at t_k.
    """

    time: np.ndarray
    x: np.ndarray
    controller: dict[str, np.ndarray]
    signals: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def psi(self) -> np.ndarray:
        return self.x[:, 0]

    @property
    def phi(self) -> np.ndarray:
        return self.x[:, 4]


def simulate(
    scenario: str = "step",
    preset_name: str = "paper",
    h: float = 1e-3,
    stop_time: float = 50.0,
    plant: PlantParameters | None = None,
    controller: ControllerParameters | None = None,
    x0=None,
) -> Trajectory:
    """Runs a scenario of section 8 in the co-simulation order of section 6.

    ``controller`` overrides ``preset_name`` when given. The run has N = round(stop_time / h)
    steps; t_k = k h is computed from k, not accumulated.
    """
    signals_at = SCENARIOS[scenario]
    c = controller if controller is not None else preset(preset_name)
    p = plant if plant is not None else PlantParameters()
    n_steps = round(stop_time / h)
    if abs(n_steps * h - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError("stop_time must be a multiple of h")
    the_plant = Plant(p, x0)
    the_controller = Controller(c)

    xs = np.empty((n_steps + 1, 9))
    outs = {name: np.empty(n_steps + 1) for name in CONTROLLER_OUTPUTS}
    sig_names = ("psi_ref", "dpsi_ref", "ddpsi_ref", "phi_ref", "dphi_ref", "ddphi_ref",
                 "d_psi", "d_phi")
    sigs = {name: np.empty(n_steps + 1) for name in sig_names}
    for k in range(n_steps + 1):
        t = k * h
        x = the_plant.x
        s = signals_at(t)
        y = the_controller.outputs(x, s)
        xs[k] = x
        for name in CONTROLLER_OUTPUTS:
            outs[name][k] = y[name]
        for name in sig_names:
            sigs[name][k] = getattr(s, name)
        if k == n_steps:
            break
        the_plant.step(h, y["u1"], y["u2"], s.d_psi, s.d_phi)
        the_controller.step(h)
    return Trajectory(time=np.arange(n_steps + 1) * h, x=xs, controller=outs, signals=sigs)
