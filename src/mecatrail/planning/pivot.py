r"""The pivot: the last trailer turning about its axle centre, the whole train rotating
rigidly about it, a manoeuvre only a lead that can carry the hitch point in any direction
at any heading can make.

A conventional axle at the followed point :math:`S` forbids only the sideways velocity of
:math:`S`; turning about :math:`S` (:math:`\dot S = 0`, :math:`\dot\chi = \omega`) keeps it.
The trailer's hitch point :math:`Q = S + b_{rear}\,e(\chi)` then moves on the circle about
:math:`S`, :math:`\dot Q = \omega\,b_{rear}\,e^\perp(\chi)`, at right angles to the trailer,
whatever the lead's heading: a lead can carry it only when it admits every twist
(:attr:`~mecatrail.motion.flatness.Structure.omnidirectional`, read from its derived wheel
rows) and the hitch is on that lead (the last trailer's link is the lead's, ``"given"``).
:func:`can_pivot` decides it from the structure, never from a name.

The pivot used turns the straight train (every hitch at its vertex value) rigidly about
:math:`S` by :math:`\Delta`: every body's reference point :math:`P_k = S + R(\phi)(P_k^0 - S)`,
heading :math:`\theta_k = \theta_k^0 + \phi`, velocity :math:`\dot P_k = \dot\phi\,
(R(\phi)(P_k^0 - S))^\perp`, turning rate :math:`\dot\phi`, with
:math:`\phi = \Delta\,(3\tau^2 - 2\tau^3)`, :math:`\tau = t/D`: from rest to rest, the hitch
angles constant, every constraint exact (a rigid motion with the followed axle's centre at
rest). Its duration :math:`D = 1.5\,|\Delta|/\omega_{max}` keeps every body's turning rate
below :math:`\omega_{max}`. A pivot moves the followed point nowhere: it is not a direction
switch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mecatrail.motion.flatness import Structure

Pose = tuple[float, float, float]


def can_pivot(structure: Structure) -> bool:
    """Whether the train can turn its last trailer about its axle centre (module doc): the
    last trailer's hitch on a lead that admits every twist."""
    return bool(structure.omnidirectional and structure.links
                and structure.links[-1].kind == "given")  # fmt: skip


@dataclass(frozen=True, eq=False)
class Pivot:
    """The turn of the followed heading from ``a[2]`` by ``turn`` [rad] about ``(a[0],
    a[1])``; ``b`` is the end pose. ``sign`` is 0: it drives neither way."""

    a: Pose
    b: Pose
    turn: float
    sign: float = 0.0

    def length(self) -> float:
        """The followed point's path length: 0."""
        return 0.0

    def duration(self, turn_rate: float) -> float:
        """:math:`D = 1.5|\\Delta|/\\omega_{max}` [s] (the module doc)."""
        return 1.5 * abs(self.turn) / turn_rate


def pivot(a: Pose, b: Pose) -> Pivot:
    """The pivot from ``a`` to ``b`` (same position), the shorter way round."""
    turn = math.remainder(b[2] - a[2], 2 * math.pi)
    return Pivot((float(a[0]), float(a[1]), float(a[2])), (float(b[0]), float(b[1]),
                 float(a[2] + turn)), turn)  # fmt: skip


def rotated(
    base: np.ndarray, centre: tuple[float, float], phi: np.ndarray, rate: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""The straight train's poses ``base`` ``(bodies, 3)`` turned about ``centre`` by the
    angles ``phi`` ``(N,)`` at the rates ``rate``: positions and velocities ``(bodies, N,
    2)``, headings and turning rates ``(bodies, N)`` (the module doc's formulas)."""
    phi = np.asarray(phi, dtype=float)
    w = np.zeros_like(phi) if rate is None else np.asarray(rate, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    rx = base[:, 0:1] - centre[0]
    ry = base[:, 1:2] - centre[1]
    x, y = c * rx - s * ry, s * rx + c * ry
    P = np.stack([centre[0] + x, centre[1] + y], axis=-1)
    V = np.stack([-w * y, w * x], axis=-1)
    theta = base[:, 2:3] + phi[None, :]
    omega = np.broadcast_to(w, theta.shape).copy()
    return P, V, theta, omega
