r"""A plan with pivots as one reference in time: runs of curves and pivots, one after the
other, each from rest to rest.

A run of steering curves (:mod:`mecatrail.planning.steer`) between two pivots is driven as
``follow``'s :class:`~mecatrail.motion.reference.Reference` (the flat map, exact
derivatives); a pivot (:mod:`mecatrail.planning.pivot`) by the rigid rotation about the
followed point in closed form. :class:`Pieces` has what the exact plan
(:func:`mecatrail.motion.plan.trajectory`, :func:`~mecatrail.motion.plan.retime`,
:func:`~mecatrail.motion.dense.dense`) reads of a reference: the states at any times
(:meth:`Pieces.at`), an internal grid holding every piece's grid and every boundary (so the
wheel angles' quadrature never spans a joint), and the horizon. Headings are continued
across the joints: each piece's are shifted by the multiple of :math:`2\pi` nearest the
previous piece's end, so every coordinate is continuous; at every joint every body is at
rest (both sides' rates vanish).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mecatrail.motion.flatness import Structure
from mecatrail.motion.reference import Reference, States
from mecatrail.planning.crab import Crab, Swing, swing
from mecatrail.planning.pivot import Pivot, rotated

#: Largest turn [rad] over one interval of a pivot's internal grid (the plan's fine grid
#: halves it: an outline point 0.6 m from the axle moves under 3 mm between samples).
PIVOT_STEP = 0.01


@dataclass(frozen=True, eq=False)
class Turning:
    """A pivot driven over ``duration`` [s] from the straight train's poses ``base``
    ``(bodies, 3)``."""

    pivot: Pivot
    base: np.ndarray
    duration: float

    @property
    def grid(self) -> np.ndarray:
        """Its internal grid [s]."""
        n = max(16, math.ceil(abs(self.pivot.turn) / PIVOT_STEP))
        return np.linspace(0.0, self.duration, n + 1)

    def at(self, t: np.ndarray) -> States:
        r""":math:`\phi = \Delta(3\tau^2 - 2\tau^3)`, :math:`\tau = t/D` (module doc of
        :mod:`mecatrail.planning.pivot`)."""
        tau = np.clip(np.asarray(t, dtype=float) / self.duration, 0.0, 1.0)
        phi = self.pivot.turn * (3 * tau**2 - 2 * tau**3)
        rate = self.pivot.turn * (6 * tau - 6 * tau**2) / self.duration
        P, V, theta, omega = rotated(self.base, self.pivot.a[:2], phi, rate)
        return States(np.asarray(t, dtype=float), P, V, theta, omega)


def turned(
    run: Pivot, st: Structure, base: np.ndarray, turn_rate: float
) -> tuple[Turning | Swing, np.ndarray]:
    """The pivot ``run`` driven: the rigid rotation of the straight train's poses ``base``
    or, a crab turn, its :class:`~mecatrail.planning.crab.Swing`; and its stops [s, local]."""
    if isinstance(run, Crab):
        swung = swing(run, st, turn_rate)
        return swung, swung.starts
    return Turning(run, base, run.duration(turn_rate)), np.zeros(1)


@dataclass(frozen=True)
class _Label:
    """What the exact plan reads of a reference's path: its end (no kink) and its text."""

    t_end: float
    text: str


@dataclass(frozen=True, eq=False)
class Pieces:
    """The pieces (:class:`~mecatrail.motion.reference.Reference`, :class:`Turning` or a crab
    turn's :class:`~mecatrail.planning.crab.Swing`) and
    their start times ``starts`` [s]; ``t_end`` the horizon."""

    pieces: tuple[Reference | Turning | Swing, ...]
    starts: np.ndarray
    t_end: float
    text: str
    _shifts: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        nb = self._first(0).theta.shape[0]
        shifts = np.zeros((len(self.pieces), nb))
        for k in range(1, len(self.pieces)):
            end = self._local(k - 1, np.array([self._span(k - 1)])).theta[:, 0] + shifts[k - 1]
            begin = self._first(k).theta[:, 0]
            shifts[k] = 2 * np.pi * np.round((end - begin) / (2 * np.pi))
        object.__setattr__(self, "_shifts", shifts)

    def _span(self, k: int) -> float:
        piece = self.pieces[k]
        return piece.duration if isinstance(piece, Turning | Swing) else piece.t_end

    def _local(self, k: int, t: np.ndarray) -> States:
        return self.pieces[k].at(t)

    def _first(self, k: int) -> States:
        return self._local(k, np.zeros(1))

    @property
    def path(self) -> _Label:
        """The horizon and the text, as ``follow``'s plan reads them of a path."""
        return _Label(0.0, self.text)

    @property
    def grid(self) -> np.ndarray:
        """Every piece's internal grid, shifted to its start, the joints included."""
        parts = [np.asarray(p.grid) + s for p, s in zip(self.pieces, self.starts, strict=True)]
        grid = np.unique(np.concatenate(parts))
        return np.asarray(grid[grid <= self.t_end])

    def at(self, t: np.ndarray) -> States:
        """Every body's state at the times ``t`` (in ``[0, t_end]``)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        first = self._first(0)
        nb = first.theta.shape[0]
        P, V = np.zeros((nb, t.size, 2)), np.zeros((nb, t.size, 2))
        theta, omega = np.zeros((nb, t.size)), np.zeros((nb, t.size))
        for j in np.unique(k):
            here = k == j
            local = np.clip(t[here] - self.starts[j], 0.0, self._span(j))
            s = self._local(int(j), local)
            P[:, here], V[:, here] = s.P, s.V
            theta[:, here] = s.theta + self._shifts[j][:, None]
            omega[:, here] = s.omega
        return States(t, P, V, theta, omega)
