r"""Headings of the bodies in front of off-axle hitches: the hitch ODE, segment by segment.

Behind a body that cannot move sideways, an off-axle joint :math:`Q` (:math:`b > 0` behind
its axle) drives the body's heading by

.. math:: \dot\theta = -e^\perp(\theta)\cdot\dot Q/b,\qquad
          \frac{\partial\dot\theta}{\partial\theta} = \frac{|\dot Q|}{b}\cos(\theta - \arg\dot Q),

unstable forwards in time while the body leads the joint (the train drives forwards, the body
pulls), stable while it trails it (the train reverses, the body pushes). The horizon is cut
where the followed point's travel changes sense against its trailer's heading
(:math:`\dot S\cdot e(\chi)` changes sign: a cusp or a stop and return), and each run of
segments is integrated in its own stable direction: backwards in time from its end where the
train drives forwards, forwards from its start where it reverses. A run starts aligned with
:math:`\pm\dot Q` at the ends of the horizon and straight (every hitch angle 0) where a
forward run meets a reverse one or where :math:`\dot Q` points more than 45 deg off the rear
body's axle (at a cusp it is across it); :math:`\theta` is continuous at every joining time.

Where a reverse run meets a forward one, both runs end at the joining time with their own
heading; if they differ (by more than 1e-9 rad) the forward run is integrated forwards from
the heading the reversing left, its unstable direction: a lead that has backed its trailer up
cannot drive forwards along an arbitrary path exactly, and over a few hitch lengths that run
folds (the hitch limit refuses it, naming the time; ``conflicts`` lists where).

Solver: DOP853 (rtol 1e-10) unless the ODE is stiff (:math:`\max|\dot Q|/b` times the run's
length above :data:`STIFF`, a joint close to the axle), then Radau; at most :data:`MAX_CALLS`
right-hand-side evaluations in all, else refused with the reason.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from mecatrail.core.errors import MecatrailError

#: Above this :math:`\max|\dot Q| T / b` a run is integrated by the implicit Radau method.
STIFF = 2000.0
#: Right-hand-side evaluations allowed for all runs together.
MAX_CALLS = 400_000
#: Largest heading mismatch [rad] accepted where a reverse run meets a forward one.
MATCH = 1e-9


def _wrap(x: np.ndarray | float) -> np.ndarray:
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class Run:
    """Times ``[t0, t1]`` of one run of segments; ``forward``: the train drives forwards."""

    t0: float
    t1: float
    forward: bool


@dataclass(frozen=True, eq=False)
class Headings:
    """The integrated headings: ``pieces`` ``(t0, t1, dense solution)`` in time order,
    ``runs``, and ``conflicts``: ``(time, mismatch [rad])`` where a reverse run met a forward
    one and the forward run was integrated in its unstable direction."""

    pieces: tuple[tuple[float, float, object], ...]
    runs: tuple[Run, ...]
    conflicts: tuple[tuple[float, float], ...] = field(default=())

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Headings ``(links, N)`` at the times ``t``, rearmost link first."""
        t = np.asarray(t, dtype=float)
        out: np.ndarray | None = None
        for t0, t1, sol in self.pieces:
            inside = (t >= t0) & (t <= t1)
            if not inside.any():
                continue
            values = np.atleast_2d(sol(t[inside]))  # type: ignore[operator]
            if out is None:
                out = np.full((values.shape[0], t.size), np.nan)
            out[:, inside] = values
        assert out is not None and not np.isnan(out).any(), "a time outside the horizon"
        return out


def runs_of(
    grid: np.ndarray, along: np.ndarray, along_at: Callable[[float], float], top: float
) -> tuple[Run, ...]:
    """The runs of the horizon: ``along`` (:math:`\\dot S\\cdot e(\\chi)` on ``grid``)
    positive driving forwards; sign changes located by ``along_at`` (Brent's method)."""
    still = np.abs(along) <= 1e-9 * max(top, 1e-300)
    sign = np.where(still, 0.0, np.sign(along))
    moving = np.flatnonzero(sign != 0)
    if moving.size == 0:
        return (Run(0.0, float(grid[-1]), True),)
    cuts: list[float] = []
    for i, j in pairwise(moving):
        if sign[i] == sign[j]:
            continue
        if j == i + 1:
            cuts.append(float(brentq(along_at, grid[i], grid[j], xtol=1e-14, rtol=1e-15)))
        else:  # a stop in between: the headings stand still there
            cuts.append(float(grid[i + 1]))
    edges = [0.0, *cuts, float(grid[-1])]
    first = bool(sign[moving[0]] > 0)
    return tuple(
        Run(edges[k], edges[k + 1], first if k % 2 == 0 else not first)
        for k in range(len(cuts) + 1)
    )


def integrate(
    grid: np.ndarray,
    spline: Callable[..., np.ndarray],
    rear: np.ndarray,
    runs: tuple[Run, ...],
    b_front: tuple[float, ...],
    b_rear: tuple[float, ...],
) -> Headings:
    r"""Integrate the headings of the links (rearmost first: ``b_front[i]`` the joint's
    distance behind link ``i``'s front body, ``b_rear[i]`` the next link's joint ahead of that
    body) driven by the joint velocity ``spline(t)`` (interpolated on ``grid``), the rear
    body's heading ``rear`` (continued, on ``grid``) giving the straight start."""
    qdot = np.asarray(spline(grid))
    n = len(b_front)
    calls = [0]
    speed = np.hypot(qdot[:, 0], qdot[:, 1])
    top = float(speed.max(initial=0.0))

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > MAX_CALLS:
            raise MecatrailError(
                f"reference: the hitch ODE needs more than {MAX_CALLS:,} steps (at t = "
                f"{t:.6g} s); a joint {min(b_front):.3g} m behind an axle turns that body "
                f"{top / min(b_front):.3g} times per second per m/s: shorten t_end, or put "
                "the joint on the axle",
                field="t_end",
                value=t,
                allowed="a reference the hitch ODE can follow in bounded work",
            )
        q = spline(t)
        out = np.empty_like(y)
        for i in range(n):
            e = np.array([-np.sin(y[i]), np.cos(y[i])])
            out[i] = -(e @ q) / b_front[i]
            q = q + b_front[i] * out[i] * e
            if i + 1 < n:
                q = q + b_rear[i] * out[i] * e
        return out

    def straight(t: float) -> np.ndarray:
        return np.full(n, float(np.interp(t, grid, rear)))

    def aligned(t: float, sign: float) -> np.ndarray:
        q = spline(t)
        base = float(np.interp(t, grid, rear))
        off = float(_wrap(np.arctan2(sign * q[1], sign * q[0]) - base))
        if np.hypot(*q) <= 1e-9 * max(top, 1e-300) or abs(off) > np.pi / 4:
            return straight(t)  # the joint stands or moves across its body (a cusp)
        return np.full(n, base + off)

    def solve(t0: float, t1: float, y0: np.ndarray) -> object:
        inside = (grid >= min(t0, t1)) & (grid <= max(t0, t1))
        rate = float(speed[inside].max(initial=0.0)) / min(b_front)
        method = "Radau" if rate * abs(t1 - t0) > STIFF else "DOP853"
        solution = solve_ivp(
            rhs, (t0, t1), y0, method=method, rtol=1e-10, atol=1e-12, dense_output=True
        )
        if solution.status != 0:  # pragma: no cover - smooth right-hand side
            raise MecatrailError(f"reference: the hitch ODE failed: {solution.message}")
        return solution.sol

    t_end = float(grid[-1])
    pieces: list[tuple[float, float, object]] = []
    conflicts: list[tuple[float, float]] = []
    carry: np.ndarray | None = None  # the headings a reverse run left at its end
    for run in runs:
        if run.t1 <= run.t0:
            continue
        if not run.forward:
            y0 = carry if carry is not None else (
                aligned(0.0, -1.0) if run.t0 == 0.0 else straight(run.t0)
            )  # fmt: skip
            sol = solve(run.t0, run.t1, y0)
            carry = np.asarray(sol(run.t1))  # type: ignore[operator]
        else:
            y1 = aligned(t_end, 1.0) if run.t1 == t_end else straight(run.t1)
            sol = solve(run.t1, run.t0, y1)
            if carry is not None:
                mismatch = float(np.abs(np.asarray(sol(run.t0)) - carry).max())  # type: ignore[operator]
                if mismatch > MATCH:
                    conflicts.append((run.t0, mismatch))
                    sol = solve(run.t0, run.t1, carry)
            carry = np.asarray(sol(run.t1))  # type: ignore[operator]
        pieces.append((run.t0, run.t1, sol))
    return Headings(tuple(pieces), runs, tuple(conflicts))
