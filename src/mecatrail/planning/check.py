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

from mecatrail.motion.flatness import Structure
from mecatrail.planning.field import Field
from mecatrail.planning.poses import Poses, along, order_for
from mecatrail.planning.steer import Edge, edge, sign_of

#: An edge's followed point must keep this fraction of its chord as speed ``|P'|``.
_SLOWEST = 0.2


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
    edges: int = 0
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
        """The field's clearance bound of every body at every sample ``(N,)``: the smallest
        over the bodies."""
        worst = np.full(poses.poses.shape[1], np.inf)
        for k, pts in enumerate(self.points):
            x, y, th = poses.poses[k, :, 0:1], poses.poses[k, :, 1:2], poses.poses[k, :, 2:3]
            c, s = np.cos(th), np.sin(th)
            world = np.stack([x + c * pts[:, 0] - s * pts[:, 1],
                              y + s * pts[:, 0] + c * pts[:, 1]], axis=-1)  # fmt: skip
            worst = np.minimum(worst, self.field.at(world).min(axis=1))
        return worst

    def pose_ok(self, pose: tuple[float, float, float]) -> bool:
        """The straight train at ``pose`` is clear."""
        self.poses += 1
        return bool(self.margin(self.straight(pose))[0] >= self.clearance)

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
        return poses

    def _fails(self, poses: Poses, chord: float) -> bool:
        return bool(
            poses.slowest < _SLOWEST * chord
            or np.abs(poses.alpha).max(initial=0.0) > self.hitch_limit
            or self.margin(poses).min() < self.clearance
        )

    def edge_ok(self, a: tuple[float, ...], b: tuple[float, ...]) -> bool:
        """The motion from ``a`` to ``b`` along the steering curve is admissible and clear
        (a coarse look first: most edges a search tries fail there)."""
        self.edges += 1
        e = self.curve(a, b)
        if e is None:
            turn = abs((b[2] - a[2] + math.pi) % (2 * math.pi) - math.pi)
            return math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-9 and turn < 1e-9
        chord = math.hypot(b[0] - a[0], b[1] - a[1])
        if self._fails(self.sampled(e, 8, refine=False), chord):
            return False
        n = max(8, math.ceil(e.length() / self.spacing()))
        return not self._fails(self.sampled(e, n), chord)
