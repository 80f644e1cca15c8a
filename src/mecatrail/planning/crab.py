r"""The crab turn: the last trailer turning about its axle centre :math:`S` while the lead
chooses its own heading, so the lead's outline keeps out of the walls a rigid pivot
(:mod:`mecatrail.planning.pivot`) would sweep.

With :math:`S` at rest the trailer's axle allows exactly one motion, the turn about
:math:`S` (:math:`\dot S = 0` holds its constraint; the trailer's heading :math:`\chi` is
free). The hitch point then moves on its circle, :math:`Q = S + b_{rear}\,e(\chi)`,
:math:`\dot Q = b_{rear}\dot\chi\,e^\perp(\chi)`, and a lead that admits every twist
(:func:`~mecatrail.planning.pivot.can_pivot`) carries :math:`Q` at any heading
:math:`\psi = \chi - \alpha` (:math:`\alpha` the hitch angle, free):

.. math::
    C = Q + b_{front}\,e(\psi),\qquad
    \dot C = b_{rear}\dot\chi\,e^\perp(\chi) + b_{front}\dot\psi\,e^\perp(\psi),

so every path of :math:`(\chi, \alpha)` keeps :math:`S` at rest and every constraint
exact; :math:`b_{front}`, :math:`b_{rear}` are the derived link's
(:class:`~mecatrail.motion.flatness.Link`), nothing per robot. A fold (:math:`\chi` held,
:math:`\alpha` changing) turns the lead about the hitch point with the trailer at rest; a
rigid pivot holds :math:`\alpha`. A crab turn is a polyline of waypoints
:math:`(\chi_i, \alpha_i)`, every :math:`|\alpha_i|` within the hitch limit (so every
point between), each leg driven from rest to rest with :math:`h = 3\tau^2 - 2\tau^3`,
:math:`\tau = t/D_j`, :math:`D_j = 1.5\max(|\Delta\chi|, |\Delta\psi|)/\omega_{max}` (no
body turns faster than :math:`\omega_{max}`). :func:`candidates` offers, for a turn by
:math:`\Delta` (either way round), the rigid pivot the long way round and, for a fold
:math:`\alpha_f`: *fold* (fold, pivot folded, unfold), *lag* (the lead holds its heading
while the trailer turns to :math:`\alpha_f`, pivot, the lead catches up with the trailer at
rest) and *lead first* (the reverse order). The checker takes the first that is clear.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from mecatrail.motion.flatness import Structure
from mecatrail.motion.reference import States
from mecatrail.planning.pivot import Pivot
from mecatrail.planning.poses import Poses

#: Largest change of either angle [rad] over one interval of a leg's internal grid.
STEP = 0.01
#: The folds tried, as fractions of the hitch limit (each sign).
FOLDS = (1.0,)


@dataclass(frozen=True, eq=False)
class Crab(Pivot):
    """A pivot with the hitch angle along ``waypoints`` ``((chi, alpha), ...)`` (module
    doc); ``a``, ``b`` are the followed point's end poses, ``turn`` the trailer's turn."""

    waypoints: tuple[tuple[float, float], ...] = ()


def _link(st: Structure) -> tuple[float, float]:
    link = st.links[-1]
    return link.b_front, link.b_rear


def bodies(
    st: Structure, centre: tuple[float, float], chi: np.ndarray, alpha: np.ndarray,
    chi_dot: np.ndarray | None = None, alpha_dot: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    r"""Positions, velocities ``(2, N, 2)``, headings and turning rates ``(2, N)`` of the
    lead and the last trailer with :math:`S` at ``centre`` (the module doc's formulas)."""
    front, rear = _link(st)
    chi = np.asarray(chi, dtype=float)
    psi = chi - np.asarray(alpha, dtype=float)
    wc = np.zeros_like(chi) if chi_dot is None else np.asarray(chi_dot, dtype=float)
    wp = wc - (np.zeros_like(chi) if alpha_dot is None else np.asarray(alpha_dot, dtype=float))
    s = np.array(centre, dtype=float)
    ec = np.stack([np.cos(chi), np.sin(chi)], axis=-1)
    ep = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    perp = np.array([-1.0, 1.0])
    lead = s + rear * ec + front * ep
    v_lead = rear * wc[:, None] * ec[:, ::-1] * perp + front * wp[:, None] * ep[:, ::-1] * perp
    P = np.stack([lead, np.broadcast_to(s, lead.shape)])
    V = np.stack([v_lead, np.zeros_like(lead)])
    return P, V, np.stack([psi, chi]), np.stack([wp, wc])


@dataclass(frozen=True, eq=False)
class Swing:
    """A crab turn driven in time: its legs' start times and durations [s]."""

    crab: Crab
    structure: Structure
    starts: np.ndarray
    durations: np.ndarray

    @property
    def duration(self) -> float:
        """Its duration [s]."""
        return float(self.starts[-1] + self.durations[-1])

    @property
    def grid(self) -> np.ndarray:
        """Its internal grid [s], every leg's boundary included."""
        w = np.array(self.crab.waypoints)
        parts = []
        for j, (t0, d) in enumerate(zip(self.starts, self.durations, strict=True)):
            n = max(16, math.ceil(float(np.abs(w[j + 1] - w[j]).max()) / STEP))
            parts.append(t0 + np.linspace(0.0, d, n + 1))
        return np.unique(np.concatenate(parts))

    def at(self, t: np.ndarray) -> States:
        """Every body's state at the times ``t`` (in ``[0, duration]``)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = np.array(self.crab.waypoints)
        j = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.starts) - 1)
        tau = np.clip((t - self.starts[j]) / self.durations[j], 0.0, 1.0)
        h, dh = 3 * tau**2 - 2 * tau**3, (6 * tau - 6 * tau**2) / self.durations[j]
        step = w[j + 1] - w[j]
        angles = w[j] + h[:, None] * step
        rates = dh[:, None] * step
        P, V, theta, omega = bodies(self.structure, self.crab.a[:2], angles[:, 0],
                                    angles[:, 1], rates[:, 0], rates[:, 1])  # fmt: skip
        return States(t, P, V, theta, omega)


def swing(crab: Crab, st: Structure, turn_rate: float) -> Swing:
    """``crab`` timed (module doc: no body turns faster than ``turn_rate``)."""
    w = np.array(crab.waypoints)
    step = np.diff(w, axis=0)
    psi = step[:, 0] - step[:, 1]
    d = 1.5 * np.maximum(np.maximum(np.abs(step[:, 0]), np.abs(psi)), 1e-6) / turn_rate
    return Swing(crab, st, np.concatenate([[0.0], np.cumsum(d)[:-1]]), d)


def sampled(crab: Crab, st: Structure, radii: np.ndarray, spacing: float) -> Poses:
    r"""The train along ``crab``, no outline point moving more than ``spacing`` between
    samples: a point of the lead at :math:`r` from :math:`C` moves at most
    :math:`(b_{rear} + b_{front} + r)|\Delta\chi| + (b_{front} + r)|\Delta\alpha|`."""
    front, rear = _link(st)
    far = rear + front + float(np.max(radii))
    angles = []
    w = np.array(crab.waypoints)
    for a, b in itertools.pairwise(w):
        n = max(2, math.ceil(far * float(np.abs(b - a).sum()) / spacing))
        angles.append(a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a))
    both = np.concatenate(angles)
    P, _, theta, _ = bodies(st, crab.a[:2], both[:, 0], both[:, 1])
    return Poses(np.concatenate([P, theta[:, :, None]], axis=-1), both[None, :, 1], 0.0)


def first_look(crabs: list[Crab], st: Structure, n: int) -> tuple[Poses, np.ndarray]:
    """``n + 1`` samples of every leg of every crab turn in ``crabs`` (all at the same
    centre), in one :class:`Poses`, and the index of the crab turn of each sample."""
    angles, owner = [], []
    for k, crab in enumerate(crabs):
        w = np.array(crab.waypoints)
        for a, b in itertools.pairwise(w):
            angles.append(a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a))
            owner.append(np.full(n + 1, k))
    both = np.concatenate(angles)
    P, _, theta, _ = bodies(st, crabs[0].a[:2], both[:, 0], both[:, 1])
    poses = Poses(np.concatenate([P, theta[:, :, None]], axis=-1), both[None, :, 1], 0.0)
    return poses, np.concatenate(owner)


def candidates(p: Pivot, alpha0: float, limit: float) -> list[Crab]:
    """The crab turns for the pivot ``p`` with the hitch held at ``alpha0`` at its ends,
    every hitch angle within ``limit`` (module doc), the rigid long way round first."""
    c0 = float(p.a[2])
    out: list[Crab] = []
    for turn in (p.turn, p.turn - math.copysign(2 * math.pi, p.turn)):
        c1 = c0 + turn
        b = (p.b[0], p.b[1], c1)
        if turn != p.turn:
            out.append(Crab(p.a, b, turn, 0.0, ((c0, alpha0), (c1, alpha0))))
        for fraction in FOLDS:
            for sign in (1.0, -1.0):
                af = sign * fraction * limit
                dv = af - alpha0
                out.append(Crab(p.a, b, turn, 0.0, ((c0, alpha0), (c0, af), (c1, af),
                                                    (c1, alpha0))))  # fmt: skip
                if dv * turn > 0 and abs(dv) <= abs(turn):  # lag: the lead holds its heading
                    out.append(Crab(p.a, b, turn, 0.0, ((c0, alpha0), (c0 + dv, af), (c1, af),
                                                        (c1, alpha0))))  # fmt: skip
                if -dv * turn > 0 and abs(dv) <= abs(turn):  # lead first, the trailer follows
                    out.append(Crab(p.a, b, turn, 0.0, ((c0, alpha0), (c0, af), (c1 + dv, af),
                                                        (c1, alpha0))))  # fmt: skip
    return out
