r"""The motion of every body of a train whose last trailer follows a reference path.

Going forward along the train from the last trailer's axle centre :math:`S(t)` (see
:mod:`mecatrail.motion.flatness` for the three kinds of hitch):

.. math::
    \chi = \operatorname{atan2}(\sigma\dot y_S, \sigma\dot x_S),\quad
    Q = S + b_S\,e(\chi),\quad
    C = Q + b_C\,e(\psi)

with :math:`\sigma = +1` forwards and :math:`-1` in reverse (the trailer leads, its heading
against its travel). On-axle hitches repeat the first step with :math:`Q` for :math:`S`;
the omnidirectional lead takes :math:`\psi(t)` (or :math:`\psi = \chi - \alpha(t)`, default
:math:`\alpha = 0`). All of this is evaluated on jets (exact derivatives).

Headings are continued modulo :math:`\pi` (the axle's line, not the direction of travel) on
the internal grid (:mod:`mecatrail.motion.grid`, independent of the output samples); at any
time the branch of :math:`\operatorname{atan2}` nearest the grid's continued heading is
taken, so a plan does not depend on which times were asked for. A path that stops and comes
back (``x_S = sin(t)``) keeps the trailer's heading and switches between forwards and
reverse there. Where the followed point stops (:math:`|\dot S| \le 10^{-9}` of its top
speed) its heading is the line of its acceleration (the path's tangent there), or, where
that vanishes too (past the end of waypoints), held; its rates are zero, never a division by
zero.

An off-axle hitch behind a body that cannot move sideways makes its heading obey an ODE,
integrated in its stable direction segment by segment (:mod:`mecatrail.motion.hitchode`);
the result is a feasible reference (every constraint holds at every sample), not a flat one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.motion import grid as grids
from mecatrail.motion.flatness import Structure
from mecatrail.motion.hitchode import Headings, integrate, runs_of
from mecatrail.motion.jet import Jet, atan2, sincos
from mecatrail.motion.path import Path

_STOP = 1e-9
#: Largest relative error of the hitch ODE's spline of the joint velocity.
_SPLINE = 1e-9
#: Samples evaluated at once (bounds the memory of the jets).
_CHUNK = 50_000


@dataclass(frozen=True, eq=False)
class States:
    """Positions ``P`` and velocities ``V`` ``(bodies, N, 2)`` of every body's reference
    point, headings ``theta`` and their rates ``omega`` ``(bodies, N)``, at times ``t``."""

    t: np.ndarray
    P: np.ndarray
    V: np.ndarray
    theta: np.ndarray
    omega: np.ndarray


@dataclass(frozen=True, eq=False)
class Guide:
    """The internal grid ``t`` with the continued heading ``theta[k]`` and the top speed
    ``top[k]`` of each body ``k`` whose heading is that of its velocity."""

    t: np.ndarray
    theta: dict[int, np.ndarray]
    top: dict[int, float]


def _continue(raw: np.ndarray) -> np.ndarray:
    """Headings continued modulo pi along the samples; NaN (a stop) holds the last value."""
    valid = ~np.isnan(raw)
    index = np.where(valid, np.arange(raw.size), -1)
    last = np.maximum.accumulate(index)
    last = np.where(last < 0, int(np.argmax(valid)), last)
    return np.asarray(np.unwrap(raw[last], period=np.pi))


def _wrap(x: np.ndarray) -> np.ndarray:
    return np.asarray((x + np.pi) % (2 * np.pi) - np.pi)


def _perp(theta: np.ndarray) -> np.ndarray:
    return np.stack([-np.sin(theta), np.cos(theta)], axis=-1)


def _unit(theta: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


@dataclass(frozen=True, eq=False)
class Reference:
    """The motion of every body along a path (see the module doc).

    Attributes
    ----------
    structure
        The train's :class:`~mecatrail.motion.flatness.Structure`.
    path
        The followed point's coordinates, and optionally ``psi`` or the first hitch angle.
    t_end
        The horizon [s] (> 0).
    reverse
        Whether the trailer leads.
    """

    structure: Structure
    path: Path
    t_end: float
    reverse: bool = False
    _guide: Any = field(default=None, init=False, repr=False)
    _ode: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.t_end) and self.t_end > 0):
            raise MecatrailError(
                f"t_end: {self.t_end!r} s must be a positive time",
                field="t_end",
                value=self.t_end,
                allowed="> 0 s",
            )
        self._build()

    @property
    def sign(self) -> float:
        """+1 forwards, -1 in reverse."""
        return -1.0 if self.reverse else 1.0

    @property
    def grid(self) -> np.ndarray:
        """The internal grid (see :mod:`mecatrail.motion.grid`)."""
        return np.asarray(self._guide.t)

    @property
    def headings(self) -> Headings | None:
        """The integrated hitch ODE (``None`` for a flat train)."""
        return self._ode[0] if self._ode is not None else None

    # -- the flat tail: jets -------------------------------------------------------------
    def _first_ode(self) -> int:
        """Index of the rearmost off-axle link, -1 if none."""
        off = [k.index for k in self.structure.links if k.kind == "off-axle"]
        return max(off) if off else -1

    def _heading(
        self, px: Jet, py: Jet, key: int, where: str, t: np.ndarray, record: dict | None
    ) -> Jet:
        r"""Heading of the velocity of ``(px, py)`` (body ``key``), two orders below them:
        continued along ``t`` (``record`` given: building the grid) or on the grid's branch.
        At a stop, :math:`v(t_0 + s) \approx s\,a(s)`: the heading is that of the shifted
        jet :math:`a`, the path's tangent there, with its rates (the limits of the moving
        ones); where that vanishes too, the heading is held with zero rates."""
        vx, vy = px.d(), py.d()
        m = vx.order - 1
        speed = np.hypot(vx.c[0], vy.c[0])
        guide = self._guide if record is None else None
        top = guide.top[key] if guide is not None else float(speed.max(initial=0.0))
        moving = speed > _STOP * max(top, 1e-300)
        if guide is None and not moving.any():
            raise MecatrailError(
                f"path: {where} does not move, so its heading is undefined",
                field="path",
                value=where,
                allowed="a path along which the point moves",
            )
        cx, cy = vx.c[: m + 1].copy(), vy.c[: m + 1].copy()
        still = ~moving
        held = np.zeros_like(still)
        if still.any():
            ax, ay = vx.c[1 : m + 2][:, still], vy.c[1 : m + 2][:, still]
            turn = np.hypot(ax[0], ay[0]) * self.t_end > 1e-6 * top
            cx[:, still] = np.where(turn, ax, 0.0)
            cy[:, still] = np.where(turn, ay, 0.0)
            held[still] = ~turn
            cx[0, held] = 1.0
        sign = self.sign
        theta = atan2(Jet(sign * cy), Jet(sign * cx))
        raw = theta.c[0].copy()
        raw[held] = np.nan
        if guide is None:
            value = _continue(raw)
            assert record is not None
            record[key] = (value, top)
        else:
            g = np.interp(t, guide.t, guide.theta[key])
            value = np.where(np.isnan(raw), g, raw + np.pi * np.round((g - raw) / np.pi))
        c = theta.c.copy()
        c[0] = value
        c[1:, held] = 0.0
        return Jet(c)

    def _tail(
        self, t: np.ndarray, record: dict | None = None
    ) -> tuple[dict[int, tuple[Jet, Jet, Jet]], int]:
        """Jets ``(x, y, theta)`` of the bodies behind the rearmost off-axle link."""
        links = self.structure.links
        stop = self._first_ode()
        n = len(links)
        levels = 1 + sum(1 for k in links[stop + 1 :] if k.kind == "on-axle")
        names = self.structure.followed
        jets = self.path.jets(t, 2 * levels + 1)
        x, y = jets[names[0]], jets[names[1]]
        theta = self._heading(x, y, n, f"{names[0]}, {names[1]}", t, record)
        bodies = {n: (x, y, theta)}
        for link in reversed(links[stop + 1 :]):
            px, py, th = bodies[link.index + 1]
            s, c = sincos(th)
            qx, qy = px + c * link.b_rear, py + s * link.b_rear
            if link.kind == "on-axle":
                heading = self._heading(qx, qy, link.index, "the hitch joint", t, record)
                bodies[link.index] = (qx, qy, heading)
            else:  # given: the omnidirectional lead
                lead = self._lead_heading(t, th)
                s0, c0 = sincos(lead)
                bodies[0] = (qx + c0 * link.b_front, qy + s0 * link.b_front, lead)
        return bodies, stop

    def _lead_heading(self, t: np.ndarray, behind: Jet) -> Jet:
        train = self.structure.train
        extra = [n for n in self.path.names if n not in self.structure.followed]
        if extra and extra[0] == train.bodies[0].heading:
            return self.path.jets(t, 1)[extra[0]]
        if extra:
            return behind.truncate(1) - self.path.jets(t, 1)[extra[0]]
        return behind.truncate(1)

    def _joint(self, bodies: dict[int, tuple[Jet, Jet, Jet]], stop: int) -> np.ndarray:
        """Velocity ``(N, 2)`` of the rearmost off-axle joint."""
        px, py, th = bodies[stop + 1]
        w = th.derivative(1)
        qdot = np.stack([px.derivative(1), py.derivative(1)], axis=-1)
        return qdot + self.structure.links[stop].b_rear * w[:, None] * _perp(th.c[0])

    # -- the internal grid and the hitch ODE ----------------------------------------------
    def _build(self) -> None:
        stop = self._first_ode()
        flat = stop < 0
        last: dict[str, Any] = {}
        marks = (self.path.t_end,) if self.path.t_end else ()

        def need(points: np.ndarray) -> tuple[np.ndarray, float]:
            record: dict[int, tuple[np.ndarray, float]] = {}
            bodies, _ = self._tail(points, record)
            followed = bodies[len(self.structure.links)]
            vx, vy = followed[0].d(), followed[1].d()
            top = max(float(np.hypot(vx.c[0], vy.c[0]).max()), 1e-300)
            rate = np.hypot(vx.derivative(1), vy.derivative(1)) / top
            for _, _, th in bodies.values():
                rate = rate + np.abs(th.derivative(1))
            widths = np.diff(points[0::2])
            parts = grids.parts_for(grids.interval_max(rate), widths)
            if not flat:
                qdot = self._joint(bodies, stop)
                scale = max(float(np.hypot(qdot[:, 0], qdot[:, 1]).max()), 1e-300)
                spline = grids.Spline(points[0::2], qdot[0::2], marks)
                error = np.abs(spline(points[1::2]) - qdot[1::2]).max(axis=1) / scale
                more = np.ceil((error / _SPLINE) ** (1 / 6)).astype(int)
                parts = np.maximum(parts, np.minimum(more, 16))
                last["qdot"] = qdot
            last["record"], last["bodies"] = record, bodies
            return parts, float(np.max(rate))

        points = grids.refine(self.t_end, marks, need)
        record = last["record"]
        guide = Guide(
            points, {k: v[0] for k, v in record.items()}, {k: v[1] for k, v in record.items()}
        )
        object.__setattr__(self, "_guide", guide)
        if not flat:
            object.__setattr__(self, "_ode", self._integrate(points, last["bodies"], last["qdot"]))

    def _integrate(
        self, points: np.ndarray, bodies: dict[int, tuple[Jet, Jet, Jet]], qdot: np.ndarray
    ) -> tuple[Headings, list[Any]]:
        stop = self._first_ode()
        ode_links = [k for k in self.structure.links[: stop + 1] if k.kind != "given"]
        for k in ode_links:
            if k.kind == "on-axle":
                angle = self.structure.train.hitches[k.index].angle
                raise MecatrailError(
                    f"hitch {angle}: an on-axle hitch in front of an off-axle one is not "
                    "supported (its heading would need the ODE's derivatives)",
                    field=f"hitches[{k.index}]",
                    value=angle,
                    allowed="off-axle hitches in front of an off-axle one",
                )
        n = len(self.structure.links)
        sx, sy, chi = bodies[n]
        along = self._along(sx, sy, chi)
        top = float(np.hypot(sx.derivative(1), sy.derivative(1)).max())

        def along_at(t: float) -> float:
            b, _ = self._tail(np.array([t]))
            return float(self._along(*b[n])[0])

        runs = runs_of(points, along, along_at, top)
        rear = bodies[stop + 1][2].c[0]
        links = list(reversed(ode_links))
        b_rear = (*(links[i + 1].b_rear for i in range(len(links) - 1)), 0.0)
        spline = grids.Spline(points, qdot, (self.path.t_end,) if self.path.t_end else ())
        headings = integrate(points, spline, rear, runs, tuple(k.b_front for k in links), b_rear)
        return headings, ode_links

    @staticmethod
    def _along(sx: Jet, sy: Jet, chi: Jet) -> np.ndarray:
        """:math:`\\dot S\\cdot e(\\chi)`: positive while the train drives forwards."""
        return sx.derivative(1) * np.cos(chi.c[0]) + sy.derivative(1) * np.sin(chi.c[0])

    # -- evaluation ---------------------------------------------------------------------
    def at(self, t: np.ndarray) -> States:
        """Every body's state at the times ``t`` (in ``[0, t_end]``, any order)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.size > _CHUNK:
            parts = [self.at(t[k : k + _CHUNK]) for k in range(0, t.size, _CHUNK)]
            return States(
                t,
                np.concatenate([p.P for p in parts], axis=1),
                np.concatenate([p.V for p in parts], axis=1),
                np.concatenate([p.theta for p in parts], axis=1),
                np.concatenate([p.omega for p in parts], axis=1),
            )
        nb = len(self.structure.train.bodies)
        P = np.zeros((nb, t.size, 2))
        V = np.zeros_like(P)
        theta = np.zeros((nb, t.size))
        omega = np.zeros_like(theta)
        bodies, _ = self._tail(t)
        for k, (px, py, th) in bodies.items():
            P[k] = np.stack([px.c[0], py.c[0]], axis=-1)
            V[k] = np.stack([px.derivative(1), py.derivative(1)], axis=-1)
            theta[k], omega[k] = th.c[0], th.derivative(1)
        if self._ode is not None:
            headings, ode_links = self._ode
            values = headings(t)
            delta, lead = headings.deviation(t)
            stiff = ~np.isnan(delta)
            for i, link in enumerate(reversed(ode_links)):
                rear, front = link.index + 1, link.index
                q = P[rear] + link.b_rear * _unit(theta[rear])
                qdot = V[rear] + link.b_rear * omega[rear][:, None] * _perp(theta[rear])
                th = values[i]
                e = _perp(th)
                w = -np.sum(e * qdot, axis=-1) / link.b_front
                if i == 0 and stiff.any():  # from the exact joint velocity: no 1/b loss
                    s, d = lead[stiff], delta[stiff]
                    exact = np.arctan2(s * qdot[stiff, 1], s * qdot[stiff, 0]) + d
                    th[stiff] = th[stiff] + _wrap(exact - th[stiff])
                    speed = np.hypot(qdot[stiff, 0], qdot[stiff, 1])
                    w[stiff] = s * speed * np.sin(d) / link.b_front
                    e = _perp(th)
                P[front] = q + link.b_front * _unit(th)
                V[front] = qdot + link.b_front * w[:, None] * e
                theta[front], omega[front] = th, w
            first = self.structure.links[0]
            if first.kind == "given":
                jets = self._lead_heading(t, Jet(np.stack([theta[1], omega[1]])))
                q = P[1] + first.b_rear * _unit(theta[1])
                qdot = V[1] + first.b_rear * omega[1][:, None] * _perp(theta[1])
                th, w = jets.c[0], jets.derivative(1)
                P[0] = q + first.b_front * _unit(th)
                V[0] = qdot + first.b_front * w[:, None] * _perp(th)
                theta[0], omega[0] = th, w
        return States(t, P, V, theta, omega)
