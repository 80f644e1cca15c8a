r"""Trailer poses behind a lead body whose motion is known: from the hitch angles, or by
integrating the train's kinematics with the lead's motion as the input.

* **Hitch angles logged.** Each trailer's heading is :math:`\chi_k = \psi + \sum_{j\le k}
  \alpha_j` (eq. 24) and its axle centre follows from the hitch closure (eq. 23),
  :math:`\overrightarrow{OS} = \overrightarrow{OC} - b_C\,e(\psi) - b_S\,e(\chi)`, as derived
  by :attr:`~mecatrail.constraints.derive.Constraints.hitched_positions`.
* **No hitch angles.** The train's kinematics :math:`\dot q = G(q)\,u` (the equations
  ``simulate`` integrates, :func:`~mecatrail.analysis.kinematics.solve`) with independent
  velocities :math:`u` of the lead body -- its wheel rates and heading rate, which are
  constant over a sample interval when its twist is -- are integrated by the classical
  Runge-Kutta scheme (fourth order, ``substeps`` steps per interval), compiled with numba.

Trailer wheel angles follow from each trailer's rolling rows
(:mod:`mecatrail.analysis.body`) and its constant-twist increments
(:func:`~mecatrail.estimation.se2.relative`):
:math:`\Delta\theta_i = -a_i\cdot d / c_i`.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numba
import numpy as np
import sympy as sp

from mecatrail.analysis.body import BodyMap
from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.constraints.derive import derived
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.geometry import Train
from mecatrail.numeric.evaluate import compiled
from mecatrail.numeric.printer import run


@lru_cache(maxsize=32)
def closure_function(train: Train) -> Callable[..., list[np.ndarray]]:
    """Vectorised trailer positions ``[x_S, y_S, x_S2, ...]`` from the other coordinates
    (passed by keyword), at the train's parameter values."""
    constraints = derived(train)
    values = {symbol(p.name): p.value for p in train.parameters}
    exprs = [sp.sympify(e).subs(values) for e in constraints.hitched_positions.values()]
    names = sorted({str(s) for e in exprs for s in e.free_symbols})
    function = sp.lambdify([symbol(n) for n in names], exprs, modules="numpy")

    def positions(**coordinates: np.ndarray) -> list[np.ndarray]:
        shape = np.shape(next(iter(coordinates.values())))
        out = function(*(coordinates[n] for n in names))
        return [np.broadcast_to(np.asarray(v, dtype=float), shape) for v in out]

    return positions


def rolling_rates(bmap: BodyMap, increments: np.ndarray) -> np.ndarray:
    r"""Wheel-angle increments ``(N, n_wheels)`` of a body from its body-frame increments
    ``(N, 3)``: :math:`-a_i\cdot d / c_i` over the rolling rows (the body's wheels in order)."""
    out = np.zeros((increments.shape[0], len(bmap.wheels)))
    rolling = bmap.c != 0
    along = np.einsum("nj,ij->ni", increments, bmap.A[rolling])
    out[:, bmap.wheel_of_row[rolling]] = -along / bmap.c[rolling]
    return out


def lead_inputs(train: Train, scenario_independent: tuple[str, ...]) -> Kinematics:
    """The kinematics with independent velocities of the lead body only (wheel rates,
    heading rate, position rates), preferring the scenario's choice."""
    lead = train.bodies[0]
    allowed = {n + DOT for n in (*lead.position, lead.heading, *(w.name for w in lead.wheels))}
    if scenario_independent and set(scenario_independent) <= allowed:
        return solve(train, scenario_independent)
    kinematics = solve(train)
    chosen = tuple(str(s) for s in kinematics.independent)
    if not set(chosen) <= allowed:
        raise MecatrailError(
            f"odometry: the motion of train {train.name!r} is not determined by its lead body "
            f"(its independent velocities are {', '.join(chosen)}); log the hitch angles",
            field="independent",
            value=chosen,
            allowed="independent velocities of the lead body",
        )
    return kinematics


@lru_cache(maxsize=32)
def _compiled_rhs(kinematics: Kinematics) -> Any:
    nk = compiled(kinematics)
    return numba.njit(run(nk.source, f"odometry G of {kinematics.train.name}")["rhs"])


@numba.njit(cache=True)
def _rk4(rhs: Any, q0: np.ndarray, u: np.ndarray, dt: np.ndarray, p: np.ndarray, sub: int) -> Any:
    n = q0.size
    out = np.empty((u.shape[0] + 1, n))
    q, y = q0.copy(), np.empty(n)
    out[0] = q
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    for i in range(u.shape[0]):
        h = dt[i] / sub
        ui = u[i]
        for _ in range(sub):
            rhs(q, ui, p, k1)
            for j in range(n):
                y[j] = q[j] + 0.5 * h * k1[j]
            rhs(y, ui, p, k2)
            for j in range(n):
                y[j] = q[j] + 0.5 * h * k2[j]
            rhs(y, ui, p, k3)
            for j in range(n):
                y[j] = q[j] + h * k3[j]
            rhs(y, ui, p, k4)
            for j in range(n):
                q[j] += (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        out[i + 1] = q
    return out


def integrate_train(
    kinematics: Kinematics, q0: np.ndarray, u: np.ndarray, dt: np.ndarray, substeps: int = 1
) -> np.ndarray:
    r"""Coordinates ``(N + 1, n)`` from ``q0`` under inputs ``u`` ``(N, m)`` held over the
    intervals ``dt`` ``(N,)``: fourth-order Runge-Kutta on :math:`\dot q = G(q)\,u`."""
    if not isinstance(substeps, int) or substeps < 1:
        raise MecatrailError(
            f"substeps: {substeps!r} must be a positive whole number", field="substeps"
        )
    train = kinematics.train
    p = np.array([train.parameter_values[str(s)] for s in kinematics.constraints.parameter_symbols])
    rhs = _compiled_rhs(kinematics)
    q = _rk4(rhs, np.asarray(q0, float), np.ascontiguousarray(u, float), dt, p, substeps)
    if not np.all(np.isfinite(q)):
        k = int(np.argmax(~np.all(np.isfinite(q), axis=1)))
        raise MecatrailError(
            f"odometry: the trailers' kinematics stopped being finite at sample {k}; "
            "the train reached a singular configuration"
        )
    return np.asarray(q)


@numba.njit(cache=True)
def _gradient(t: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    n, m = q.shape
    if n == 2:
        for j in range(m):
            out[0, j] = out[1, j] = (q[1, j] - q[0, j]) / (t[1] - t[0])
        return
    for i in range(1, n - 1):
        h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
        a, b, c = -h1 / (h0 * (h0 + h1)), (h1 - h0) / (h0 * h1), h0 / (h1 * (h0 + h1))
        for j in range(m):
            out[i, j] = a * q[i - 1, j] + b * q[i, j] + c * q[i + 1, j]
    h0, h1 = t[1] - t[0], t[2] - t[1]
    a, b, c = -(2 * h0 + h1) / (h0 * (h0 + h1)), (h0 + h1) / (h0 * h1), -h0 / (h1 * (h0 + h1))
    for j in range(m):
        out[0, j] = a * q[0, j] + b * q[1, j] + c * q[2, j]
    h0, h1 = t[n - 2] - t[n - 3], t[n - 1] - t[n - 2]
    a, b, c = h1 / (h0 * (h0 + h1)), -(h0 + h1) / (h0 * h1), (2 * h1 + h0) / (h1 * (h0 + h1))
    for j in range(m):
        out[n - 1, j] = a * q[n - 3, j] + b * q[n - 2, j] + c * q[n - 1, j]


def gradient(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    r"""Rates ``(N, n)`` of samples ``q`` ``(N, n)`` at times ``t``: second-order finite
    differences on the uneven grid (those of ``numpy.gradient(q, t, axis=0, edge_order=2)``),
    compiled; first order for two samples.

    .. math:: \dot q_i \approx -\frac{h_1}{h_0(h_0+h_1)} q_{i-1}
              + \frac{h_1-h_0}{h_0h_1} q_i + \frac{h_0}{h_1(h_0+h_1)} q_{i+1}
    """
    out = np.empty_like(q)
    _gradient(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(q, dtype=float), out)
    return out
