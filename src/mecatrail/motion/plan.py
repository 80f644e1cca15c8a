r"""The exact plan: every coordinate and rate of the train along a reference.

From each body's state (:mod:`mecatrail.motion.reference`) its twist
:math:`\nu_k = (R(\theta_k)^T\dot P_k,\ \dot\theta_k)` gives its wheel rates through the
derived wheel rows (:func:`mecatrail.analysis.body.body_map`, which also refuses a twist a
conventional axle cannot have). Hitch angles are :math:`\alpha_k = \theta_k - \theta_{k-1}`
(eq. 24), continuous in time, the multiple of :math:`2\pi` chosen so that
:math:`\alpha_k(0) \in (-\pi, \pi]`. Wheel angles are the integrals of their rates,
:math:`\varphi(\tau) = \int_0^\tau \dot\varphi\,d\tau'`, summed over the reference's internal
grid (:mod:`mecatrail.motion.grid`) by 8-point Gauss-Legendre quadrature per interval, the
last partial interval by the integral of the degree-7 interpolant through its Gauss nodes:
independent of the output samples, exact to about 1e-12 relative on the grid's intervals.

:func:`retime` keeps the path and slows the reference where the wheels are too fast:
with :math:`r(\tau) = \max_i|\dot\varphi_i(\tau)|/\dot\varphi_{max}` along the original time
:math:`\tau`, the new time runs :math:`d\tau/dt = 1/s(\tau)`, :math:`s = \max(1, r/0.98)`
(linear between the points of the grid split in four); :math:`t(\tau) = \int_0^\tau s`, a
piecewise quadratic inverted in closed form. Every configuration is the same function of
:math:`\tau`, every rate is multiplied by :math:`d\tau/dt` (the kinematics is linear in the
velocities), so the path is unchanged; the wheel angles are :math:`\varphi(\tau(t))`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from mecatrail.analysis.body import body_map
from mecatrail.analysis.kinematics import default_independent, solve
from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train
from mecatrail.motion.grid import check_samples, split
from mecatrail.motion.reference import Reference, States
from mecatrail.simulation.trajectory import Trajectory

_MARGIN = 0.98
_GAUSS = 8
_CHUNK = 40_000


def independent_of(train: Train, chosen: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The independent velocities a plan reports (the scenario's, else the default)."""
    return chosen or default_independent(solve(train).constraints)


def wheel_rates(train: Train, states: States, base: Train | None = None) -> list[np.ndarray]:
    """Per body, the wheel rates ``(N, wheels)`` of ``states``."""
    values_of = train.parameter_values
    out = []
    for k in range(len(train.bodies)):
        th = states.theta[k]
        c, s = np.cos(th), np.sin(th)
        vx, vy = states.V[k, :, 0], states.V[k, :, 1]
        twist = np.stack([c * vx + s * vy, -s * vx + c * vy, states.omega[k]], axis=-1)
        out.append(body_map(base or train, k, values_of).wheel_rates(twist))
    return out


@lru_cache(maxsize=1)
def _gauss() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1], and the coefficients ``(nodes, 9)`` of
    :math:`P_j(u) = \\int_{-1}^u L_j`, ``L_j`` the Lagrange basis on the nodes."""
    x, w = np.polynomial.legendre.leggauss(_GAUSS)
    P = np.zeros((_GAUSS, _GAUSS + 1))
    for j in range(_GAUSS):
        others = np.delete(x, j)
        basis = np.polynomial.polynomial.polyfromroots(others) / np.prod(x[j] - others)
        P[j] = np.polynomial.polynomial.polyint(basis, lbnd=-1.0)
    return x, w, P


def _node_rates(
    reference: Reference, train: Train, t: np.ndarray, base: Train | None
) -> np.ndarray:
    """Every wheel's rate ``(N, wheels)`` at the times ``t``, in chunks."""
    rows = []
    for k in range(0, t.size, _CHUNK):
        rates = wheel_rates(train, reference.at(t[k : k + _CHUNK]), base)
        rows.append(np.concatenate(rates, axis=1))
    return np.concatenate(rows, axis=0)


def wheel_angles(
    reference: Reference, train: Train, tau: np.ndarray, base: Train | None = None
) -> np.ndarray:
    """Every wheel's angle ``(N, wheels)`` at the reference times ``tau``:
    :math:`\\int_0^\\tau\\dot\\varphi` (see the module doc)."""
    x, w, P = _gauss()
    grid = reference.grid
    h = np.diff(grid)
    mid = 0.5 * (grid[1:] + grid[:-1])
    nodes = (mid[:, None] + 0.5 * h[:, None] * x[None, :]).ravel()
    rates = _node_rates(reference, train, nodes, base).reshape(h.size, _GAUSS, -1)
    full = 0.5 * h[:, None] * np.einsum("j,ijw->iw", w, rates)
    cumulative = np.vstack([np.zeros((1, full.shape[1])), np.cumsum(full, axis=0)])
    tau = np.asarray(tau, dtype=float)
    i = np.clip(np.searchsorted(grid, tau, side="right") - 1, 0, h.size - 1)
    u = np.clip(2.0 * (tau - grid[i]) / h[i] - 1.0, -1.0, 1.0)
    basis = np.polynomial.polynomial.polyval(u, P.T)  # (nodes, N)
    partial = 0.5 * h[i][:, None] * np.einsum("jn,njw->nw", basis, rates[i])
    return np.asarray(cumulative[i] + partial)


def _offsets(reference: Reference) -> np.ndarray:
    """Multiples of 2 pi that put every hitch angle at t = 0 in (-pi, pi]."""
    theta = reference.at(np.zeros(1)).theta[:, 0]
    alpha = np.diff(theta)
    return np.asarray(alpha - ((alpha + np.pi) % (2 * np.pi) - np.pi))


def trajectory(
    train: Train,
    reference: Reference,
    tau: np.ndarray,
    independent: tuple[str, ...],
    info: dict[str, Any] | None = None,
    rate_scale: np.ndarray | None = None,
    times: np.ndarray | None = None,
    base: Train | None = None,
) -> Trajectory:
    """The :class:`Trajectory` of ``reference`` at its times ``tau``; for a retimed
    reference ``times`` are the new sample times and ``rate_scale`` (per sample)
    multiplies every rate; ``base``: the geometry whose derivation to reuse (``train`` with
    other parameter values)."""
    states = reference.at(tau)
    t = states.t if times is None else times
    scale = np.ones(t.size) if rate_scale is None else rate_scale
    values: dict[str, np.ndarray] = {}
    rates: dict[str, np.ndarray] = {}
    wheels = wheel_rates(train, states, base)
    angles = wheel_angles(reference, train, states.t, base)
    offsets = _offsets(reference)
    column = 0
    for k, body in enumerate(train.bodies):
        th = states.theta[k]
        x, y = body.position
        values[x], values[y] = states.P[k, :, 0], states.P[k, :, 1]
        rates[x], rates[y] = states.V[k, :, 0] * scale, states.V[k, :, 1] * scale
        if k == 0:
            values[body.heading], rates[body.heading] = th, states.omega[0] * scale
        else:
            angle = train.hitches[k - 1].angle
            values[angle] = th - states.theta[k - 1] - offsets[k - 1]
            rates[angle] = (states.omega[k] - states.omega[k - 1]) * scale
        for j, wheel in enumerate(body.wheels):
            rates[wheel.name] = wheels[k][:, j] * scale
            values[wheel.name] = angles[:, column + j]
        column += len(body.wheels)
    q = np.column_stack([values[n] for n in train.coordinates])
    qdot = np.column_stack([rates[n] for n in train.coordinates])
    return Trajectory(train, t, q, qdot, independent, dict(info or {}))


@dataclass(frozen=True, eq=False)
class Timing:
    """A retiming :math:`\\tau(t)`: original times ``tau`` and :math:`d\\tau/dt` at the new
    sample times ``t``; the slow-down :math:`s` ``slow`` on the original times ``grid`` and
    the new times ``elapsed`` there (:func:`tau_of` and :func:`t_of` evaluate the map in
    closed form at any time)."""

    t: np.ndarray
    tau: np.ndarray
    rate: np.ndarray
    grid: np.ndarray
    slow: np.ndarray
    elapsed: np.ndarray

    def tau_of(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """:math:`\\tau(t)` and :math:`d\\tau/dt` at the new times ``t``."""
        return _tau_of(np.asarray(t, dtype=float), self.grid, self.slow, self.elapsed)

    def t_of(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:math:`t(\\tau) = \\int_0^\\tau s` and :math:`d\\tau/dt` at the original times."""
        grid, slow, elapsed = self.grid, self.slow, self.elapsed
        tau = np.asarray(tau, dtype=float)
        i = np.clip(np.searchsorted(grid, tau, side="right") - 1, 0, grid.size - 2)
        x = tau - grid[i]
        slope = (slow[i + 1] - slow[i]) / (grid[i + 1] - grid[i])
        return elapsed[i] + slow[i] * x + 0.5 * slope * x**2, 1.0 / (slow[i] + slope * x)


def _tau_of(
    t: np.ndarray, grid: np.ndarray, slow: np.ndarray, elapsed: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The piecewise quadratic :math:`t(\\tau)` inverted in closed form (see module doc)."""
    t = np.minimum(t, elapsed[-1])
    i = np.clip(np.searchsorted(elapsed, t, side="right") - 1, 0, grid.size - 2)
    h = grid[i + 1] - grid[i]
    d = t - elapsed[i]  # t - t_i = s_i x + (s_{i+1} - s_i) x^2 / (2 h), solved for x >= 0
    slope = (slow[i + 1] - slow[i]) / h
    x = 2.0 * d / (slow[i] + np.sqrt(np.maximum(slow[i] ** 2 + 2.0 * slope * d, 0.0)))
    tau = np.minimum(grid[i] + np.minimum(x, h), grid[-1])
    rate = 1.0 / (slow[i] + slope * (tau - grid[i]))
    return tau, np.asarray(rate, dtype=float)


def retime(
    reference: Reference,
    train: Train,
    limit: float,
    dt: float,
    t_end: float,
    base: Train | None = None,
) -> Timing:
    """The slowest-needed retiming of ``reference`` over ``[0, t_end]`` (see module doc)."""
    if not (math.isfinite(limit) and limit > 0):
        raise MecatrailError(
            f"wheel limit: {limit!r} rad/s must be positive", field="wheel_limit", value=limit
        )
    grid = split(reference.grid, np.full(reference.grid.size - 1, 4))
    grid = grid[grid <= t_end]
    lead = wheel_rates(train, reference.at(grid), base)[0]
    slow = np.maximum(1.0, np.abs(lead).max(axis=1) / (limit * _MARGIN))
    h = np.diff(grid)
    elapsed = np.concatenate([[0.0], np.cumsum(0.5 * h * (slow[1:] + slow[:-1]))])
    end = float(elapsed[-1])
    n = math.floor(end / dt + 1e-9)
    check_samples(n + 2, end, dt)
    t = dt * np.arange(n + 1)
    if end - t[-1] > 1e-9 * dt:
        t = np.append(t, end)
    t = np.minimum(t, end)
    tau, rate = _tau_of(t, grid, slow, elapsed)
    return Timing(t, tau, rate, grid, slow, elapsed)
