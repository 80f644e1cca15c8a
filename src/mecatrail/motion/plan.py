r"""The exact plan: every coordinate and rate of the train along a reference, and its limits.

From each body's state (:mod:`mecatrail.motion.reference`) its twist
:math:`\nu_k = (R(\theta_k)^T\dot P_k,\ \dot\theta_k)` gives its wheel rates through the
derived wheel rows (:func:`mecatrail.analysis.body.body_map`, which also refuses a twist a
conventional axle cannot have). Hitch angles are :math:`\alpha_k = \theta_k - \theta_{k-1}`
(eq. 24); wheel angles are the integrals of their rates (quintic spline antiderivative).

Limits: :math:`|\alpha_k| \le \alpha_{max}` for every hitch, and
:math:`|\dot\varphi_i| \le \dot\varphi_{max}` for the lead body's (driven) wheels.
:func:`retime` keeps the path and slows the reference where the wheels are too fast:
with :math:`r(\tau) = \max_i|\dot\varphi_i(\tau)|/\dot\varphi_{max}` along the original time
:math:`\tau`, the new time runs :math:`d\tau/dt = 1/\max(1, r(\tau)/0.98)`; every
configuration is the same function of :math:`\tau`, every rate is multiplied by
:math:`d\tau/dt` (the kinematics is linear in the velocities), so the path is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline

from mecatrail.analysis.body import body_map
from mecatrail.analysis.kinematics import default_independent, solve
from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train
from mecatrail.motion.reference import Reference, States
from mecatrail.simulation.trajectory import Trajectory

_MARGIN = 0.98


def independent_of(train: Train, chosen: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The independent velocities a plan reports (the scenario's, else the default)."""
    return chosen or default_independent(solve(train).constraints)


def trajectory(
    train: Train,
    states: States,
    independent: tuple[str, ...],
    info: dict[str, Any] | None = None,
    rate_scale: np.ndarray | None = None,
    times: np.ndarray | None = None,
    base: Train | None = None,
) -> Trajectory:
    """The :class:`Trajectory` of ``states``; for a retimed reference ``times`` are the new
    sample times and ``rate_scale`` (per sample) multiplies every rate; ``base``: the geometry
    whose derivation to reuse (``train`` with other parameter values)."""
    t = states.t if times is None else times
    scale = np.ones(t.size) if rate_scale is None else rate_scale
    values_of = train.parameter_values
    values: dict[str, np.ndarray] = {}
    rates: dict[str, np.ndarray] = {}
    for k, body in enumerate(train.bodies):
        th = states.theta[k]
        c, s = np.cos(th), np.sin(th)
        vx, vy = states.V[k, :, 0], states.V[k, :, 1]
        twist = np.stack([c * vx + s * vy, -s * vx + c * vy, states.omega[k]], axis=-1)
        wheels = body_map(base or train, k, values_of).wheel_rates(twist * scale[:, None])
        for (x, y), p, v in [(body.position, states.P[k], states.V[k])]:
            values[x], values[y] = p[:, 0], p[:, 1]
            rates[x], rates[y] = v[:, 0] * scale, v[:, 1] * scale
        if k == 0:
            values[body.heading], rates[body.heading] = th, states.omega[0] * scale
        else:
            angle = train.hitches[k - 1].angle
            alpha = np.unwrap((th - states.theta[k - 1] + np.pi) % (2 * np.pi) - np.pi)
            values[angle] = alpha
            rates[angle] = (states.omega[k] - states.omega[k - 1]) * scale
        angles = _integral(t, wheels)
        for j, wheel in enumerate(body.wheels):
            rates[wheel.name] = wheels[:, j]
            values[wheel.name] = angles[:, j]
    q = np.column_stack([values[n] for n in train.coordinates])
    qdot = np.column_stack([rates[n] for n in train.coordinates])
    return Trajectory(train, t, q, qdot, independent, dict(info or {}))


def _integral(t: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Integrals from 0 of the columns of ``rate`` ``(N, m)`` at the times ``t``."""
    if t.size < 6:
        steps = 0.5 * (rate[1:] + rate[:-1]) * np.diff(t)[:, None]
        return np.vstack([np.zeros((1, rate.shape[1])), np.cumsum(steps, axis=0)])
    return np.asarray(make_interp_spline(t, rate, k=5).antiderivative()(t))


def check_hitch(traj: Trajectory, limit: float | None) -> None:
    """Refuse a plan where a hitch angle leaves ``[-limit, limit]``, naming the first time."""
    if limit is None:
        return
    for hitch in traj.train.hitches:
        alpha = traj[hitch.angle]
        bad = np.abs(alpha) > limit
        if bad.any():
            k = int(np.argmax(bad))
            raise MecatrailError(
                f"hitch limit: {hitch.angle} = {alpha[k]:.4g} rad at t = {traj.t[k]:.4g} s "
                f"exceeds {limit:.4g} rad (jackknife); choose a wider path or a longer hitch",
                field="hitch_limit",
                value=float(alpha[k]),
                allowed=f"|{hitch.angle}| <= {limit:g} rad",
            )


def check_wheels(traj: Trajectory, limit: float | None) -> None:
    """Refuse a plan where a lead wheel turns faster than ``limit``, naming the first time."""
    if limit is None:
        return
    lead = np.column_stack([traj[w.name + "_dot"] for w in traj.train.bodies[0].wheels])
    bad = np.abs(lead) > limit * (1 + 1e-9)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        name = traj.train.bodies[0].wheels[j].name + "_dot"
        raise MecatrailError(
            f"wheel limit: {name} = {lead[k, j]:.4g} rad/s at t = {traj.t[k]:.4g} s exceeds "
            f"{limit:.4g} rad/s; drive slower or use --slow-down",
            field="wheel_limit",
            value=float(lead[k, j]),
            allowed=f"|{name}| <= {limit:g} rad/s",
        )


@dataclass(frozen=True)
class Timing:
    """A retiming :math:`\\tau(t)`: original times ``tau`` and :math:`d\\tau/dt` at the new
    sample times ``t``."""

    t: np.ndarray
    tau: np.ndarray
    rate: np.ndarray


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
    grid = np.linspace(0.0, t_end, max(4001, int(t_end / min(dt, 0.005)) + 1))
    probe = trajectory(train, reference.at(grid), (), base=base)
    lead = np.column_stack([probe[w.name + "_dot"] for w in train.bodies[0].wheels])
    slow = np.maximum(1.0, np.abs(lead).max(axis=1) / (limit * _MARGIN))
    spline = make_interp_spline(grid, slow, k=1)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([1.0 / float(spline(min(max(y[0], 0.0), t_end)))])

    def done(t: float, y: np.ndarray) -> float:
        return float(y[0] - t_end)

    done.terminal = True  # type: ignore[attr-defined]
    horizon = float(np.trapezoid(slow, grid)) * 1.01 + dt
    solution = solve_ivp(
        rhs, (0.0, horizon), [0.0], method="DOP853", rtol=1e-12, atol=1e-12,
        dense_output=True, events=done,
    )  # fmt: skip
    end = float(solution.t_events[0][0]) if solution.t_events[0].size else float(solution.t[-1])
    n = math.floor(end / dt + 1e-9)
    t = dt * np.arange(n + 1)
    if end - t[-1] > 1e-9 * dt:
        t = np.append(t, end)
    tau = np.minimum(solution.sol(t)[0], t_end)
    rate = 1.0 / spline(tau)
    return Timing(t, tau, np.asarray(rate, dtype=float))
