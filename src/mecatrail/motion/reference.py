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
:math:`\alpha = 0`). All of this is evaluated on jets (exact derivatives). Where the followed
point stops (:math:`|\dot S| \le 10^{-9}` of its top speed) its heading is held at its last
value and its rates are zero, never a division by zero; the heading is continued modulo
:math:`\pi` (the axle's line, not the direction of travel), so a path that stops and comes
back (``x_S = sin(t)``) keeps the trailer's heading and switches between forwards and reverse
there.

An off-axle hitch behind a body that cannot move sideways makes its heading obey
:math:`\dot\theta = -e^\perp(\theta)\cdot\dot Q/b`, with :math:`e^\perp = (-\sin, \cos)`.
That ODE is stable in the direction the body is *pulled*: backwards in time when the train
drives forwards, forwards in time when it reverses. It is integrated that way (DOP853,
rtol 1e-10), starting aligned with :math:`\dot Q`; the result is a feasible reference (every
constraint holds at every sample), not a flat one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline

from mecatrail.core.errors import MecatrailError
from mecatrail.motion.flatness import Structure
from mecatrail.motion.jet import Jet, atan2, sincos
from mecatrail.motion.path import Path

_STOP = 1e-9


@dataclass(frozen=True, eq=False)
class States:
    """Positions ``P`` and velocities ``V`` ``(bodies, N, 2)`` of every body's reference
    point, headings ``theta`` and their rates ``omega`` ``(bodies, N)``, at times ``t``."""

    t: np.ndarray
    P: np.ndarray
    V: np.ndarray
    theta: np.ndarray
    omega: np.ndarray


def _heading(px: Jet, py: Jet, sign: float, where: str) -> Jet:
    """Heading of the velocity of ``(px, py)``, held where the point stops."""
    vx, vy = px.d(), py.d()
    speed = np.hypot(vx.c[0], vy.c[0])
    moving = speed > _STOP * max(float(speed.max(initial=0.0)), 1e-300)
    if not moving.any():
        raise MecatrailError(
            f"path: {where} does not move, so its heading is undefined",
            field="path",
            value=where,
            allowed="a path along which the point moves",
        )
    cx, cy = vx.c.copy(), vy.c.copy()
    cx[:, ~moving], cy[:, ~moving] = 0.0, 0.0
    cx[0, ~moving] = 1.0
    theta = atan2(Jet(sign * cy), Jet(sign * cx))
    c = theta.c.copy()
    last = np.maximum.accumulate(np.where(moving, np.arange(moving.size), -1))
    last = np.where(last < 0, int(np.argmax(moving)), last)
    c[0] = np.unwrap(c[0][last], period=np.pi)  # the axle's line is continuous through a stop
    c[1:, ~moving] = 0.0
    return Jet(c)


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
        The horizon [s] (needed to integrate off-axle headings).
    reverse
        Whether the trailer leads.
    """

    structure: Structure
    path: Path
    t_end: float
    reverse: bool = False
    _ode: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.structure.flat:
            object.__setattr__(self, "_ode", self._integrate())

    @property
    def sign(self) -> float:
        """+1 forwards, -1 in reverse."""
        return -1.0 if self.reverse else 1.0

    # -- the flat tail: jets -------------------------------------------------------------
    def _first_ode(self) -> int:
        """Index of the rearmost off-axle link, -1 if none."""
        off = [k.index for k in self.structure.links if k.kind == "off-axle"]
        return max(off) if off else -1

    def _tail(self, t: np.ndarray) -> tuple[dict[int, tuple[Jet, Jet, Jet]], int]:
        """Jets ``(x, y, theta)`` of the bodies behind the rearmost off-axle link."""
        links = self.structure.links
        stop = self._first_ode()
        n = len(links)
        levels = 1 + sum(1 for k in links[stop + 1 :] if k.kind == "on-axle")
        names = self.structure.followed
        jets = self.path.jets(t, levels + 1)
        x, y = jets[names[0]], jets[names[1]]
        theta = _heading(x, y, self.sign, f"{names[0]}, {names[1]}")
        bodies = {n: (x, y, theta)}
        for link in reversed(links[stop + 1 :]):
            px, py, th = bodies[link.index + 1]
            s, c = sincos(th)
            qx, qy = px + c * link.b_rear, py + s * link.b_rear
            if link.kind == "on-axle":
                bodies[link.index] = (qx, qy, _heading(qx, qy, self.sign, "the hitch joint"))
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

    # -- off-axle links: the ODE ----------------------------------------------------------
    def _integrate(self) -> Any:
        stop = self._first_ode()
        grid = np.linspace(0.0, self.t_end, max(2001, int(self.t_end / 0.005) + 1))
        bodies, _ = self._tail(grid)
        px, py, th = bodies[stop + 1]
        link = self.structure.links[stop]
        w = th.derivative(1)
        qdot = np.stack([px.derivative(1), py.derivative(1)], axis=-1)
        qdot = qdot + link.b_rear * w[:, None] * _perp(th.c[0])
        spline = make_interp_spline(grid, qdot, k=5)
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

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            q = spline(t)
            out = np.empty_like(y)
            for i, k in enumerate(reversed(ode_links)):
                e = np.array([-np.sin(y[i]), np.cos(y[i])])
                out[i] = -(e @ q) / k.b_front
                q = q + k.b_front * out[i] * e
                if i + 1 < len(ode_links):
                    q = q + ode_links[-(i + 2)].b_rear * out[i] * e
            return out

        start = self.t_end if not self.reverse else 0.0
        q0 = spline(start)
        y0 = np.full(len(ode_links), np.arctan2(self.sign * q0[1], self.sign * q0[0]))
        solution = solve_ivp(
            rhs,
            (start, self.t_end - start),
            y0,
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
            dense_output=True,
        )
        if solution.status != 0:  # pragma: no cover - smooth right-hand side
            raise MecatrailError(f"reference: the hitch ODE failed: {solution.message}")
        return solution.sol, ode_links

    # -- evaluation ---------------------------------------------------------------------
    def at(self, t: np.ndarray) -> States:
        """Every body's state at the times ``t`` (increasing)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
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
            sol, ode_links = self._ode
            headings = np.atleast_2d(sol(t))
            for i, link in enumerate(reversed(ode_links)):
                rear, front = link.index + 1, link.index
                q = P[rear] + link.b_rear * _unit(theta[rear])
                qdot = V[rear] + link.b_rear * omega[rear][:, None] * _perp(theta[rear])
                th = np.unwrap(headings[i])
                e = _perp(th)
                w = -np.sum(e * qdot, axis=-1) / link.b_front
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
