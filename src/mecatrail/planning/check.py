r"""What the search holds a pose and an edge to: every outline clear of the map by the
clearance (through the conservative field, :mod:`mecatrail.planning.field`), every hitch
within its limit, the followed point moving along the whole edge.

An edge (:mod:`mecatrail.planning.steer`) is sampled in its parameter so densely that no
outline point moves more than the field's sample spacing :math:`\delta` between samples
(:math:`|\Delta P_k| + r_k|\Delta\theta_k| \le \delta`, :math:`r_k` the largest distance of
body :math:`k`'s outline from its reference point), refined until it holds.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import shapely

from mecatrail.motion.flatness import Structure
from mecatrail.planning.field import Field
from mecatrail.planning.poses import Poses, along, order_for
from mecatrail.planning.steer import Edge, edge, sign_of
from mecatrail.world.maps import WorldMap

#: An edge's followed point must keep this fraction of its chord as speed ``|P'|``.
_SLOWEST = 0.2
#: Most samples of one edge: an edge that needs more turns a body on the spot (refused).
MAX_SAMPLES = 4000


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
    radii: np.ndarray = dataclasses.field(init=False)

    def __post_init__(self) -> None:
        self.radii = np.array([float(np.hypot(p[:, 0], p[:, 1]).max()) for p in self.points])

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
        outline point moves more than :math:`\\delta` between samples."""
        order = order_for(self.structure) + 1
        for _ in range(6):
            s = np.linspace(0.0, 1.0, n + 1)
            poses = along(self.structure, e.derivatives(s, order), e.sign, e.a[2], self.alpha0)
            if not refine:
                break
            step = np.hypot(*np.diff(poses.poses[:, :, :2], axis=1).transpose(2, 0, 1))
            turn = np.abs(np.diff(poses.poses[:, :, 2], axis=1))
            moved = float((step + self.radii[:, None] * turn).max(initial=0.0))
            if moved <= self.spacing():
                break
            n = math.ceil(n * moved / self.spacing()) + 1
            if n > MAX_SAMPLES:  # a heading that turns on the spot: refused as a stop
                return dataclasses.replace(poses, slowest=0.0)
        return poses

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
        """The motion from ``a`` to ``b`` along the steering curve is admissible and clear
        (a coarse look first: most edges a search tries fail there)."""
        self.edges += 1
        e = self.curve(a, b)
        if e is None:
            turn = abs((b[2] - a[2] + math.pi) % (2 * math.pi) - math.pi)
            return math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-9 and turn < 1e-9
        chord = math.hypot(b[0] - a[0], b[1] - a[1])
        if self._fails(self.sampled(e, 8, refine=False), chord, coarse=True):
            return False
        n = max(8, math.ceil(e.length() / self.spacing()))
        return not self._fails(self.sampled(e, n), chord)
