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

Solver: DOP853 (rtol 1e-10) unless the ODE is stiff (the body turns towards its joint faster
than the joint's motion changes: :math:`|\dot Q|/b` times the grid's spacing above
:data:`STIFF`, a joint close to the axle), then Radau. A stiff single hitch is integrated as
its deviation :math:`\delta = \theta - \arg(\pm\dot Q)` (:math:`\dot\delta = \pm|\dot Q|
\sin\delta / b - \dot\varphi_Q`), whose rate :math:`\pm|\dot Q|\sin\delta/b` stays exact
however small :math:`b` (the heading itself would lose :math:`1/b` of its accuracy there).
At most :data:`MAX_CALLS` right-hand-side evaluations in all, else refused with the reason.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from mecatrail.core.errors import MecatrailError

#: Above this :math:`\max|\dot Q|\,h / b` (``h`` the grid's spacing, the time scale of the
#: joint's motion) a run is stiff and integrated by the implicit Radau method.
STIFF = 0.5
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
class Piece:
    r"""The headings on ``[t0, t1]``: ``sol`` the dense output of the headings, or, where
    ``lead`` is not 0 (a stiff single hitch), of the deviation :math:`\delta = \theta -
    \arg(\text{lead}\,\dot Q)` from its joint's velocity (``joint`` the spline of
    :math:`\dot Q`, ``table`` the continued headings on the grid, for the branch; ``sol``
    holds :math:`\delta` over ``scale``, the hitch's :math:`b`)."""

    t0: float
    t1: float
    sol: Any
    lead: float = 0.0
    joint: Any = None
    table: tuple[np.ndarray, np.ndarray] | None = None
    scale: float = 1.0

    def theta(self, t: np.ndarray) -> np.ndarray:
        """Headings ``(links, N)``."""
        if not self.lead:
            return np.atleast_2d(self.sol(t))
        assert self.table is not None
        q = np.atleast_2d(self.joint(t))
        raw = np.arctan2(self.lead * q[:, 1], self.lead * q[:, 0]) + self.scale * self.sol(t)[0]
        near = np.interp(t, *self.table)
        return np.atleast_2d(near + _wrap(raw - near))

    def deviation(self, t: np.ndarray) -> np.ndarray | None:
        """The deviation (a stiff single hitch), else ``None``."""
        return np.asarray(self.scale * self.sol(t)[0]) if self.lead else None


@dataclass(frozen=True, eq=False)
class Headings:
    """The integrated headings: ``pieces`` in time order, ``runs``, and ``conflicts``:
    ``(time, mismatch [rad])`` where a reverse run met a forward one and the forward run
    was integrated in its unstable direction."""

    pieces: tuple[Piece, ...]
    runs: tuple[Run, ...]
    conflicts: tuple[tuple[float, float], ...] = field(default=())

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Headings ``(links, N)`` at the times ``t``, rearmost link first."""
        t = np.asarray(t, dtype=float)
        out: np.ndarray | None = None
        for piece in self.pieces:
            inside = (t >= piece.t0) & (t <= piece.t1)
            if not inside.any():
                continue
            values = piece.theta(t[inside])
            if out is None:
                out = np.full((values.shape[0], t.size), np.nan)
            out[:, inside] = values
        assert out is not None and not np.isnan(out).any(), "a time outside the horizon"
        return out

    def deviation(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r"""Where a stiff single hitch was integrated as the deviation :math:`\delta`:
        ``(delta, lead)`` (NaN and 0 elsewhere). Its rate is then
        :math:`\dot\theta = \text{lead}\,|\dot Q|\sin\delta/b`, exact however small b."""
        t = np.asarray(t, dtype=float)
        delta, lead = np.full(t.size, np.nan), np.zeros(t.size)
        for piece in self.pieces:
            inside = (t >= piece.t0) & (t <= piece.t1)
            if piece.lead and inside.any():
                delta[inside] = piece.deviation(t[inside])
                lead[inside] = piece.lead
        return delta, lead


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
    step = float(np.diff(grid).max())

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
        """Along sign * Q' and on its slow manifold: theta' = phi' to first order in b,
        sin(theta - phi) = sign b phi' / |Q'|, so no transient at the horizon's end."""
        q, dq = spline(t), spline(t, 1)
        speed2 = float(q @ q)
        base = float(np.interp(t, grid, rear))
        off = float(_wrap(np.arctan2(sign * q[1], sign * q[0]) - base))
        if np.sqrt(speed2) <= 1e-9 * max(top, 1e-300) or abs(off) > np.pi / 4:
            return straight(t)  # the joint stands or moves across its body (a cusp)
        turn = (q[0] * dq[1] - q[1] * dq[0]) / speed2
        lag = np.arcsin(np.clip(sign * np.array(b_front) * turn / np.sqrt(speed2), -0.5, 0.5))
        return np.asarray(base + off + lag)

    b = b_front[0]

    def deviation(t: float, y: np.ndarray, lead: float) -> np.ndarray:
        """The rate of y = delta / b (of order 1 however small b is)."""
        calls[0] += 1
        if calls[0] > MAX_CALLS:
            rhs(t, y)  # raises
        q, dq = spline(t), spline(t, 1)
        speed2 = float(q @ q)
        turn = (q[0] * dq[1] - q[1] * dq[0]) / speed2
        return np.array([(lead * np.sqrt(speed2) * np.sin(b * y[0]) / b - turn) / b])

    def slope(t: float, y: np.ndarray, lead: float) -> np.ndarray:
        q = spline(t)
        return np.array([[lead * np.sqrt(float(q @ q)) * np.cos(b * y[0]) / b]])

    def solve(t0: float, t1: float, y0: np.ndarray, stable: bool) -> Piece:
        inside = (grid >= min(t0, t1)) & (grid <= max(t0, t1))
        rate = float(speed[inside].max(initial=0.0)) / min(b_front)
        spacing = float(np.median(np.diff(grid[inside]))) if inside.sum() > 1 else abs(t1 - t0)
        stiff = rate * spacing > STIFF
        slow = float(speed[inside].min(initial=np.inf)) < 1e-3 * max(top, 1e-300)
        if not stiff:
            solution = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                                 dense_output=True)  # fmt: skip
            return Piece(min(t0, t1), max(t0, t1), solution.sol)
        if n > 1 or slow or not stable:  # the headings themselves, Radau
            solution = solve_ivp(rhs, (t0, t1), y0, method="Radau", rtol=1e-10, atol=1e-12,
                                 max_step=4 * step, dense_output=True)  # fmt: skip
            return Piece(min(t0, t1), max(t0, t1), solution.sol)
        # stiff single hitch: its deviation from the joint's velocity, whose rate
        # lead |Q'| sin(delta) / b stays exact however small b is
        lead = 1.0 if t1 < t0 else -1.0  # integrated backwards: the body leads its joint
        q0 = spline(t0)
        start = float(_wrap(y0[0] - np.arctan2(lead * q0[1], lead * q0[0]))) / b
        solution = solve_ivp(deviation, (t0, t1), [start], method="Radau", rtol=1e-10,
                             atol=1e-10, dense_output=True, args=(lead,), jac=slope)  # fmt: skip
        times = np.unique(np.concatenate([grid[inside], [t0, t1]]))
        q = spline(times)
        raw = np.unwrap(np.arctan2(lead * q[:, 1], lead * q[:, 0]) + b * solution.sol(times)[0])
        at = 0 if t1 > t0 else -1
        raw = raw + 2 * np.pi * np.round((y0[0] - raw[at]) / (2 * np.pi))
        return Piece(min(t0, t1), max(t0, t1), solution.sol, lead, spline, (times, raw), b)

    t_end = float(grid[-1])
    pieces: list[Piece] = []
    conflicts: list[tuple[float, float]] = []
    carry: np.ndarray | None = None  # the headings a reverse run left at its end
    for run in runs:
        if run.t1 <= run.t0:
            continue
        if not run.forward:
            y0 = carry if carry is not None else (
                aligned(0.0, -1.0) if run.t0 == 0.0 else straight(run.t0)
            )  # fmt: skip
            piece = solve(run.t0, run.t1, y0, True)
        else:
            y1 = aligned(t_end, 1.0) if run.t1 == t_end else straight(run.t1)
            piece = solve(run.t1, run.t0, y1, True)
            if carry is not None:
                mismatch = float(np.abs(piece.theta(np.array([run.t0]))[:, 0] - carry).max())
                if mismatch > MATCH:
                    conflicts.append((run.t0, mismatch))
                    piece = solve(run.t0, run.t1, carry, False)
        carry = piece.theta(np.array([run.t1]))[:, 0]
        pieces.append(piece)
    return Headings(tuple(pieces), runs, tuple(conflicts))
