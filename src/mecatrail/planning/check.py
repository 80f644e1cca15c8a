r"""What the search holds a pose and an edge to: every outline clear of the map by the
clearance (through the conservative field, :mod:`mecatrail.planning.field`), every hitch
within its limit, the followed point moving along the whole edge.

An edge (:mod:`mecatrail.planning.steer`) is sampled in its parameter so densely that no
outline point moves more than the field's sample spacing :math:`\delta` between samples
(:math:`|\Delta P_k| + r_k|\Delta\theta_k| \le \delta`, :math:`r_k` the largest distance of
body :math:`k`'s outline from its reference point), refined until it holds.

A train that can pivot (:func:`~mecatrail.planning.pivot.can_pivot`) has a second way from
:math:`a` to :math:`b` where the curve fails: pivot at :math:`a` to the chord's heading (or
its opposite, in reverse), drive the straight chord, pivot at :math:`b` to its heading
(:meth:`Checker.route`); into the goal also along its own line: pivot, straight to a point
at a distance :data:`APPROACH` before the goal on the line of its heading, pivot onto that
line, straight to the goal (a bay is entered along its axis), or along the line across it,
then a pivot onto the goal's heading (a dock parallel to the aisle). Each pivot is held clear by
the same field, sampled so that no outline point moves more than :math:`\delta` (its
distance from the centre times the turn).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely

from mecatrail.motion.flatness import Structure
from mecatrail.planning.crab import candidates, first_look, sampled
from mecatrail.planning.field import Field
from mecatrail.planning.pivot import Pivot, pivot, rotated
from mecatrail.planning.poses import Poses, along, order_for
from mecatrail.planning.steer import Edge, edge, sign_of
from mecatrail.world.maps import WorldMap

#: An edge's followed point must keep this fraction of its chord as speed ``|P'|``.
_SLOWEST = 0.2
#: Most samples of one edge: an edge that needs more turns a body on the spot (refused).
MAX_SAMPLES = 4000
#: Distances [m] of the approach points before the goal on the line of its heading.
APPROACH = tuple(0.1 * k for k in range(2, 41))


@dataclass(eq=False)
class Checker:
    """The tests of poses and edges for one problem (counts how many it ran).

    Attributes
    ----------
    structure
        The train's flatness structure.
    points
        Per body (front to back), its outline's boundary samples ``(n, 2)`` (body frame).
    field
        The map's distance field.
    clearance
        The clearance every outline keeps [m].
    hitch_limit
        The largest |hitch angle| [rad] the search allows.
    direction
        ``"both"``, ``"forward"`` or ``"reverse"``.
    m
        The order of the end conditions of the steering curves.
    alpha0
        The omnidirectional lead's hitch angle.
    pivots
        Whether the train may pivot about the followed point (see the module doc).
    goal
        The goal pose, approached along its own line too (train that pivots).
    """

    structure: Structure
    points: tuple[np.ndarray, ...]
    field: Field
    clearance: float
    hitch_limit: float
    direction: str
    m: int
    alpha0: float = 0.0
    world: WorldMap | None = None
    shapes: tuple[shapely.Polygon, ...] = ()
    edges: int = 0
    exact: int = 0
    poses: int = 0
    pivots: bool = False
    goal: tuple[float, float, float] | None = None
    radii: np.ndarray = dataclasses.field(init=False)
    _routes: dict = dataclasses.field(init=False, repr=False)
    _approach: dict = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.radii = np.array([float(np.hypot(p[:, 0], p[:, 1]).max()) for p in self.points])
        self._routes = {}
        self._approach = {}

    def spacing(self) -> float:
        """:math:`\\delta`, the spacing of the outline samples."""
        return self.field.margin - math.sqrt(2) * self.field.h

    def straight(self, pose: tuple[float, float, float]) -> Poses:
        """The train standing straight (every hitch at zero) with its followed point at
        ``pose``: the state at every vertex of a plan."""
        x, y, chi = pose
        derivatives = [np.array([[x, y]]), np.array([[math.cos(chi), math.sin(chi)]])]
        derivatives += [np.zeros((1, 2))] * order_for(self.structure)
        return along(self.structure, derivatives, 1.0, chi, self.alpha0)

    def margin(self, poses: Poses) -> np.ndarray:
        """The field's lower bound on every body's clearance at every sample ``(N,)``: the
        smallest over the bodies (the motion between samples included)."""
        return self._field(poses)[0]

    def _field(self, poses: Poses) -> tuple[np.ndarray, np.ndarray]:
        """Per sample, the field's lower bound (between samples included) and its upper
        bound at the sample points themselves."""
        worst = np.full(poses.poses.shape[1], np.inf)
        for k, pts in enumerate(self.points):
            x, y, th = poses.poses[k, :, 0:1], poses.poses[k, :, 1:2], poses.poses[k, :, 2:3]
            c, s = np.cos(th), np.sin(th)
            world = np.stack([x + c * pts[:, 0] - s * pts[:, 1],
                              y + s * pts[:, 0] + c * pts[:, 1]], axis=-1)  # fmt: skip
            worst = np.minimum(worst, self.field.at(world).min(axis=1))
        return worst, worst + self.field.margin + math.sqrt(2) * self.field.h

    def clear(self, poses: Poses, motion: bool = True) -> bool:
        r"""Every body clear by the clearance at every sample (and, ``motion``, between
        them): sure from the field where its bounds decide, else Shapely's exact distance
        of the placed outlines, less :math:`\delta/2` for the motion between samples."""
        lower, upper = self._field(poses)
        if (upper < self.clearance).any():
            return False
        unsure = np.flatnonzero(lower < self.clearance)
        if unsure.size == 0:
            return True
        if self.world is None:
            return False
        self.exact += int(unsure.size)
        need = self.clearance + (0.5 * self.spacing() if motion else 0.0)
        for k, shape in enumerate(self.shapes):
            ring = np.asarray(shape.exterior.coords)[:-1]
            x, y, th = (poses.poses[k, unsure, i][:, None] for i in range(3))
            c, s = np.cos(th), np.sin(th)
            corners = np.stack([x + c * ring[:, 0] - s * ring[:, 1],
                                y + s * ring[:, 0] + c * ring[:, 1]], axis=-1)  # fmt: skip
            if (self.world.clearances(shapely.polygons(corners)) < need).any():
                return False
        return True

    def pose_ok(self, pose: tuple[float, float, float]) -> bool:
        """The straight train at ``pose`` is clear."""
        self.poses += 1
        return self.clear(self.straight(pose), motion=False)

    def curve(self, a: tuple[float, ...], b: tuple[float, ...]) -> Edge | None:
        """The steering curve from ``a`` to ``b``, ``None`` if the direction is not allowed
        or the followed point would have to turn on the spot."""
        sign = sign_of(a, b, "both")
        if (self.direction == "forward" and sign < 0) or (self.direction == "reverse" and sign > 0):
            return None
        if math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-9:
            return None
        return edge(a, b, sign, self.m)

    def sampled(self, e: Edge, n: int, refine: bool = True) -> Poses:
        """The train along ``e`` at ``n + 1`` parameters, refined (``refine``) until no
        outline point moves more than :math:`\\delta` between samples.

        An edge that would need more than :data:`MAX_SAMPLES` samples (or more than six
        refinements) is refused as a stop (``slowest`` 0), at nine samples, before the
        samples are made: a heading that turns on the spot asks for millions.
        """
        order = order_for(self.structure) + 1
        for _ in range(6):
            if n > MAX_SAMPLES:
                break
            s = np.linspace(0.0, 1.0, n + 1)
            poses = along(self.structure, e.derivatives(s, order), e.sign, e.a[2], self.alpha0)
            if not refine:
                return poses
            step = np.hypot(*np.diff(poses.poses[:, :, :2], axis=1).transpose(2, 0, 1))
            turn = np.abs(np.diff(poses.poses[:, :, 2], axis=1))
            moved = float((step + self.radii[:, None] * turn).max(initial=0.0))
            if moved <= self.spacing():
                return poses
            n = math.ceil(n * moved / self.spacing()) + 1
        s = np.linspace(0.0, 1.0, 9)
        poses = along(self.structure, e.derivatives(s, order), e.sign, e.a[2], self.alpha0)
        return dataclasses.replace(poses, slowest=0.0)

    def _fails(self, poses: Poses, chord: float, coarse: bool = False) -> bool:
        """Whether the sampled edge fails; ``coarse``: only what surely fails (the followed
        point stopping, a hitch beyond its limit, a sample point too close)."""
        if poses.slowest < _SLOWEST * chord:
            return True
        if np.abs(poses.alpha).max(initial=0.0) > self.hitch_limit:
            return True
        if coarse:
            return bool((self._field(poses)[1] < self.clearance).any())
        return not self.clear(poses)

    def edge_ok(self, a: tuple[float, ...], b: tuple[float, ...]) -> bool:
        """The motion from ``a`` to ``b`` (:meth:`route`) is admissible and clear."""
        self.edges += 1
        return self.route(a, b) is not None

    def route(self, a: tuple[float, ...], b: tuple[float, ...]) -> list[Edge | Pivot] | None:
        """The motions from ``a`` to ``b``: the steering curve if it is admissible and clear
        (a coarse look first: most edges a search tries fail there), else, for a train
        that pivots, pivot, straight chord, pivot (module doc); ``None`` if neither is.
        Remembered, so the path returned is driven as it was checked."""
        key = (tuple(map(float, a)), tuple(map(float, b)))
        if key not in self._routes:
            self._routes[key] = self._route(a, b)
        return self._routes[key]

    def _route(self, a: tuple[float, ...], b: tuple[float, ...]) -> list[Edge | Pivot] | None:
        chord = math.hypot(b[0] - a[0], b[1] - a[1])
        if chord < 1e-9:
            turn = abs(math.remainder(b[2] - a[2], 2 * math.pi))
            if turn < 1e-9:
                return []
            p = pivot(tuple(a), tuple(b))  # type: ignore[arg-type]
            done = self._turn(p) if self.pivots else None
            return [done] if done is not None else None
        e = self.curve(a, b)
        if e is not None and self._edge_ok(e, chord):
            return [e]
        if not self.pivots:
            return None
        direct = self._turned(a, b)
        if direct is not None or self.goal is None or not _same(b, self.goal):
            return direct
        for line in (0.0, 0.5 * math.pi, -0.5 * math.pi):
            for sign in self._signs():
                for d in APPROACH:
                    last = self._last(b, line, sign, d)
                    if last is None:
                        continue
                    first = self._turned(a, last[0].a)
                    if first is not None:
                        return [*first, *last]
        return None

    def _last(
        self, b: tuple[float, ...], line: float, sign: float, d: float
    ) -> list[Edge | Pivot] | None:
        """The straight leg into ``b`` along the line at ``line`` to its heading, ``d``
        long, driven with ``sign`` (and the pivot onto ``b``'s heading at its end, off the
        goal's own line), if clear; remembered."""
        key = (line, sign, d)
        if key not in self._approach:
            h = float(b[2]) + line
            end = (float(b[0]), float(b[1]), h)
            near = (b[0] - d * sign * math.cos(h), b[1] - d * sign * math.sin(h), h)
            parts: list[Edge | Pivot] = [edge(near, end, sign, self.m)]
            if line:
                parts.append(pivot(end, tuple(b)))  # type: ignore[arg-type]
            fine = self._edge_ok(parts[0], d)  # type: ignore[arg-type]
            if fine and line:
                done = self._turn(parts[1])  # type: ignore[arg-type]
                fine, parts[1] = done is not None, done or parts[1]
            self._approach[key] = parts if fine else None
        return self._approach[key]

    def _signs(self) -> tuple[float, ...]:
        """The directions allowed, forwards first."""
        return {"forward": (1.0,), "reverse": (-1.0,)}.get(self.direction, (1.0, -1.0))

    def _turned(self, a: tuple[float, ...], b: tuple[float, ...]) -> list[Edge | Pivot] | None:
        """Pivot at ``a`` onto the chord, the straight chord, pivot at ``b``, if clear."""
        chord = math.hypot(b[0] - a[0], b[1] - a[1])
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        for sign in self._signs():
            phi = heading if sign > 0 else heading + math.pi
            a1 = (float(a[0]), float(a[1]), a[2] + math.remainder(phi - a[2], 2 * math.pi))
            b1 = (float(b[0]), float(b[1]), a1[2])
            parts: list[Edge | Pivot] = []
            turns = (pivot(tuple(a), a1), pivot(b1, tuple(b)))  # type: ignore[arg-type]
            straight = edge(a1, b1, sign, self.m)
            if abs(turns[0].turn) > 1e-9:
                parts.append(turns[0])
            parts.append(straight)
            if abs(turns[1].turn) > 1e-9:
                parts.append(turns[1])
            if not self._edge_ok(straight, chord):
                continue
            turned: list[Edge | Pivot] = []
            for part in parts:  # the first that fails ends it
                done = self._turn(part) if isinstance(part, Pivot) else part
                if done is None:
                    break
                turned.append(done)
            else:
                return turned
        return None

    def _edge_ok(self, e: Edge, chord: float) -> bool:
        if self._fails(self.sampled(e, 8, refine=False), chord, coarse=True):
            return False
        n = max(8, math.ceil(e.length() / self.spacing()))
        return not self._fails(self.sampled(e, n), chord)

    def pivoted(self, p: Pivot) -> Poses:
        r"""The straight train along the pivot ``p``, no outline point moving more than
        :math:`\delta` between samples."""
        base = self.straight(p.a)
        reach = base.poses[:, 0, :2] - np.array(p.a[:2])
        far = float((np.hypot(reach[:, 0], reach[:, 1]) + self.radii).max())
        n = max(2, math.ceil(abs(p.turn) * far / self.spacing()))
        P, _, theta, _ = rotated(base.poses[:, 0, :], p.a[:2], np.linspace(0.0, p.turn, n + 1))
        poses = np.concatenate([P, theta[:, :, None]], axis=-1)
        alpha = np.repeat(base.alpha, n + 1, axis=1)
        return Poses(poses, alpha, 0.0)

    def _pivot_ok(self, p: Pivot) -> bool:
        poses = self.pivoted(p)
        if np.abs(poses.alpha).max(initial=0.0) > self.hitch_limit:
            return False
        if (self._field(poses)[1] < self.clearance).any():
            return False
        return self.clear(poses)

    def _turn(self, p: Pivot) -> Pivot | None:
        """The pivot ``p`` if it is clear, else the first clear crab turn
        (:func:`~mecatrail.planning.crab.candidates`), else ``None``."""
        if self._pivot_ok(p):
            return p
        crabs = candidates(p, self.alpha0, self.hitch_limit)
        look, owner = first_look(crabs, self.structure, 4)  # all at once: what surely fails
        failed = np.bincount(owner[self._field(look)[1] < self.clearance], minlength=len(crabs))
        for crab in (c for c, bad in zip(crabs, failed, strict=True) if not bad):
            poses = sampled(crab, self.structure, self.radii, self.spacing())
            if not (self._field(poses)[1] < self.clearance).any() and self.clear(poses):
                return crab
        return None

    def expand(self, vertices: tuple[tuple[float, ...], ...]) -> list[Edge | Pivot]:
        """The motions (curves and pivots) through the search's ``vertices``."""
        out: list[Edge | Pivot] = []
        for a, b in itertools.pairwise(vertices):
            parts = self.route(a, b)
            assert parts is not None  # every edge of a path returned was checked
            out.extend(parts)
        return out


def _same(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    """The same pose to rounding (the heading modulo 2 pi)."""
    close = abs(a[0] - b[0]) < 1e-9 and abs(a[1] - b[1]) < 1e-9
    return close and abs(math.remainder(a[2] - b[2], 2 * math.pi)) < 1e-9
