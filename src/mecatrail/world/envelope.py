r"""The swept path of a run: the area the train's outlines cover, how far each body strays
from the lead's path, the corridor the run needs, and its clearance on a map.

**Swept area.** Each body's outline is cut into convex pieces (itself if convex, else
Shapely's constrained Delaunay triangles). Between two samples :math:`t_k, t_{k+1}`
(:math:`h = t_{k+1} - t_k`) a piece covers at most the convex hull of its two placed copies
grown by :math:`\delta`: every vertex :math:`w(t)` stays within :math:`\delta` of its chord
:math:`w_k \to w_{k+1}` (at the same fraction of the step), so each intermediate copy, the
hull of its vertices, lies in the grown hull of both copies. For a vertex moving with
constant acceleration the largest distance from the chord is :math:`h^2 |a| / 8 = h
|\dot w_{k+1} - \dot w_k| / 8`; the bound used is twice that, the largest over every vertex
and step,

.. math:: \delta = 2 \max_{k, \text{vertex}} \tfrac{h}{8} |\dot w_{k+1} - \dot w_k|,
   \qquad \dot w = (\dot x, \dot y) + \dot h\, J R(h) (\xi, \eta),

from the table's rates (:func:`~mecatrail.simulation.poses.velocities`); where a step turns
the body by :math:`\Delta h`, a vertex at :math:`r` from the reference point also counts with
the sagitta :math:`r (1 - \cos(\min(|\Delta h|, 2\pi) / 2))` of its arc, so that a turn the
rates alias (a full turn between two samples has equal rates at both) is covered too.
The swept area is
the union of every hull of every body, grown by :math:`\delta` (:attr:`Envelope.bound`).
It is conservative, not tight: where a body turns by :math:`\Delta h` in a step, the hull
of its two copies also covers the wedge between them, a sliver of the order of
:math:`\ell |\Delta h| / 4` deep along an edge of length :math:`\ell` that slides along itself
(the inner side of a turn); finer samples (a smaller ``dt``) shrink it in proportion.

**Off-tracking** of a body: the largest distance of its reference point (``C``, ``S``...)
from the lead point's path :math:`\Gamma` (the polyline through the lead body's reference
point at every sample, extended straight by one train length :math:`L` before its start and
after its end along its first and last directions of travel, so that a trailer behind the
lead at the start, or ahead of it at the end of a reverse run, is measured across the path,
not along it), :math:`\max_k d(P_k, \Gamma)`. The lead body's is 0; on a straight run
every body's is 0. **Overhang**: the same for
every point of the body's outline (boundary points at most :data:`SPACING` apart).

**Corridor**: at each sample where the lead point moves, the swept area's extent along the
normal to the lead's path through the lead point, within one train length :math:`L` of it
(:math:`L` = the sum, over the bodies, of twice the outline's reach from the reference
point, and of every hitch rod): the distance between
the outermost points of the swept area on that normal segment. The corridor is the largest
such width: the narrowest straight corridor, across the direction of travel, the run fits.
Without any moving sample it is the shorter side of the swept area's smallest rotated
rectangle.

**Clearance** (with a map): the smallest :meth:`~mecatrail.world.maps.WorldMap.clearance`
of any hull, less :math:`\delta` (0 when that is negative), with the time of the step, the
body, the obstacle and the obstacle's nearest point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.poses import poses, velocities
from mecatrail.simulation.trajectory import Trajectory
from mecatrail.world.maps import WorldMap
from mecatrail.world.outlines import outlines
from mecatrail.world.place import world_coordinates

__all__ = ["SAFETY", "SPACING", "Envelope", "envelope"]

#: The factor on the constant-acceleration chord deviation in :math:`\delta`.
SAFETY = 2.0

#: The largest spacing of outline boundary points for the overhang [m]: where the distance to
#: the path peaks inside an edge (an edge passing a bend's centre at radius r), the points miss
#: the peak by at most SPACING^2 / (8 r).
SPACING = 0.02

#: At most this many samples for the corridor's normals (evenly picked).
_CORRIDOR_SAMPLES = 1000

#: Normals whose crossings with the swept boundary are solved at once (bounds the memory).
_CHUNK = 64


@dataclass(frozen=True)
class Envelope:
    """The swept path of a run (module docstring).

    Attributes
    ----------
    area
        The area of :attr:`swept` [m^2].
    swept
        The union of every body's outline along the run, conservative between samples.
    off_tracking
        Body name -> largest distance of its reference point from the lead point's path [m].
    overhang
        Body name -> largest distance of any point of its outline from that path [m].
    corridor
        The narrowest corridor width the run needs [m].
    bound
        :math:`\\delta`, the growth that makes the swept area conservative between samples [m].
    clearance
        With a map: the smallest clearance of the swept area [m] (0: a collision); else None.
    where
        With a map: ``(t, (X, Y))``, the time [s] of the step with the smallest clearance and
        the obstacle's point nearest to the train then.
    body
        With a map: the name of the body that comes closest.
    obstacle
        With a map: the name of the obstacle it comes closest to.
    """

    area: float
    swept: shapely.Geometry = field(repr=False)
    off_tracking: dict[str, float]
    overhang: dict[str, float]
    corridor: float
    bound: float
    clearance: float | None = None
    where: tuple[float, tuple[float, float]] | None = None
    body: str | None = None
    obstacle: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The figures as plain JSON data (the swept area as WKT omitted)."""
        result: dict[str, Any] = {
            "area": self.area,
            "corridor": self.corridor,
            "off_tracking": dict(self.off_tracking),
            "overhang": dict(self.overhang),
            "bound": self.bound,
        }
        if self.clearance is not None:
            result |= {
                "clearance": self.clearance,
                "collision": self.clearance == 0.0,
                "t": None if self.where is None else self.where[0],
                "point": None if self.where is None else list(self.where[1]),
                "body": self.body,
                "obstacle": self.obstacle,
            }
        return result


def envelope(trajectory: Trajectory, map: WorldMap | None = None) -> Envelope:
    """The swept path of ``trajectory`` (module docstring), with its clearance on ``map``.

    Parameters
    ----------
    trajectory
        A run (``simulate``, ``follow``, a table read back).
    map
        Obstacles (:func:`mecatrail.world.maps.read_map`), or ``None``.

    Returns
    -------
    Envelope
        Area, swept geometry, off-tracking, overhang, corridor, bound; with a map the
        clearance, where, which body and which obstacle.

    Raises
    ------
    MecatrailError
        For a trajectory with a coordinate that is not finite, or a map that is no WorldMap.
    """
    if not isinstance(trajectory, Trajectory):
        raise MecatrailError(
            f"envelope: expected a Trajectory, got {type(trajectory).__name__}",
            field="trajectory", value=type(trajectory).__name__, allowed="a Trajectory",
        )  # fmt: skip
    if map is not None and not isinstance(map, WorldMap):
        raise MecatrailError(
            f"envelope: map is a {type(map).__name__}, not a WorldMap",
            field="map", value=type(map).__name__, allowed="a WorldMap (read_map) or None",
        )  # fmt: skip
    train = trajectory.train
    shapes = outlines(train)
    where_pose, where_rate = poses(trajectory), velocities(trajectory)
    for name, (x, y, h) in where_pose.items():
        if not (np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(h).all()):
            raise MecatrailError(
                f"envelope: the pose of body {name} is not finite at some sample",
                field=name, value="nan", allowed="finite coordinates",
            )  # fmt: skip
    t = np.asarray(trajectory.t, dtype=float)
    hulls: dict[str, np.ndarray] = {}
    delta = 0.0
    for name, shape in shapes.items():
        x, y, h = where_pose[name]
        pieces = _convex_pieces(shape)
        body_hulls = []
        for piece in pieces:
            ring = np.asarray(piece.exterior.coords)[:-1]
            corners = world_coordinates(ring, x, y, h)  # (N, M, 2)
            delta = max(delta, _deviation(ring, t, h, where_rate[name]))
            if t.size == 1:
                body_hulls.append(shapely.polygons(corners))
            else:
                pairs = np.concatenate([corners[:-1], corners[1:]], axis=1)
                body_hulls.append(shapely.convex_hull(shapely.multipoints(pairs)))
        hulls[name] = np.stack(body_hulls, axis=1)  # (steps, pieces)
    bound = SAFETY * delta
    bodies = {name: shapely.union_all(table.ravel()) for name, table in hulls.items()}
    swept = shapely.union_all(list(bodies.values()))
    if bound > 0:
        swept = shapely.buffer(swept, bound, quad_segs=16)
    lead = train.bodies[0].name
    length = _length(train, shapes)
    path = _path(where_pose[lead], length)
    off_tracking, overhang = {}, {}
    for name, shape in shapes.items():
        x, y, h = where_pose[name]
        off_tracking[name] = _farthest(np.column_stack([x, y]), path)
        boundary = np.asarray(shapely.segmentize(shape, SPACING).exterior.coords)[:-1]
        overhang[name] = _farthest(world_coordinates(boundary, x, y, h).reshape(-1, 2), path)
    corridor = _corridor(swept, where_pose[lead], where_rate[lead], length)
    result = Envelope(float(swept.area), swept, off_tracking, overhang, corridor, float(bound))
    if map is None:
        return result
    return _on_map(result, map, hulls, bodies, t, bound)


def _convex_pieces(shape: shapely.Polygon) -> list[shapely.Polygon]:
    """``shape`` itself if convex, else its constrained Delaunay triangles."""
    if shape.convex_hull.area - shape.area <= 1e-12 * max(shape.area, 1e-30):
        return [shapely.geometry.polygon.orient(shape.convex_hull)]
    return list(shapely.get_parts(shapely.constrained_delaunay_triangles(shape)))


def _deviation(ring: np.ndarray, t: np.ndarray, h: np.ndarray, rate: tuple) -> float:
    """The largest ``h |w_dot(k+1) - w_dot(k)| / 8`` over the ``ring``'s vertices and the
    steps, or the sagitta ``r (1 - cos(dh / 2))`` of the arc a vertex at ``r`` from the
    reference point turns through where that is larger (module docstring)."""
    if t.size < 2:
        return 0.0
    x_dot, y_dot, h_dot = rate
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    xi, eta = ring[:, 0][None, :], ring[:, 1][None, :]
    rx, ry = xi * c - eta * s, xi * s + eta * c  # R(h) p
    vx = x_dot[:, None] - h_dot[:, None] * ry
    vy = y_dot[:, None] + h_dot[:, None] * rx
    change = np.hypot(np.diff(vx, axis=0), np.diff(vy, axis=0))
    steps = np.diff(t)[:, None]
    turn = np.minimum(np.abs(np.diff(h)), 2.0 * math.pi)[:, None]
    arc = np.hypot(xi, eta) * (1.0 - np.cos(turn / 2.0))  # an arc's sagitta: no aliasing
    value = float(np.maximum(steps * change / 8.0, arc).max())
    if not math.isfinite(value):
        raise MecatrailError(
            "envelope: a rate of the table is not finite", field="rates", value="nan",
            allowed="finite rates",
        )  # fmt: skip
    return value


def _path(pose: tuple[np.ndarray, np.ndarray, np.ndarray], length: float) -> shapely.Geometry:
    """The lead point's path: a line through every sample, extended by ``length`` straight
    back from its start and straight on from its end, along its first and last directions
    of travel (a point if it never moves)."""
    xy = np.column_stack(pose[:2])
    keep = np.concatenate([[True], np.any(np.diff(xy, axis=0) != 0, axis=1)])
    xy = xy[keep]
    if len(xy) == 1:
        return shapely.Point(xy[0])
    first, last = xy[1] - xy[0], xy[-1] - xy[-2]
    before = xy[0] - length * first / np.hypot(*first)
    after = xy[-1] + length * last / np.hypot(*last)
    return shapely.LineString(np.vstack([before, xy, after]))


def _farthest(points: np.ndarray, path: shapely.Geometry) -> float:
    r"""The largest distance of ``points`` (N, 2) from ``path``, exact (Shapely's distance
    to the path's segments), computed only for the points that can be the farthest.

    With the path segmentized to segments at most :math:`s` long (:data:`SPACING`), a
    point's distance :math:`d_v` to the nearest vertex (a k-d tree) brackets its distance
    :math:`d` to the path: :math:`\sqrt{d_v^2 - s^2/4} \le d \le d_v` (the nearest point of
    the path is a vertex or the foot of a perpendicular within :math:`s/2` of one). So
    :math:`\max d \ge \max \sqrt{d_v^2 - s^2/4}`, and only the points with :math:`d_v` at
    least that can reach the maximum: their exact distances (nearest segment in an STRtree)
    give it.
    """
    from scipy.spatial import cKDTree

    coords = shapely.get_coordinates(shapely.segmentize(path, SPACING))
    if len(coords) == 1:
        return float(np.hypot(*(points - coords[0]).T).max())
    step = float(np.hypot(*np.diff(coords, axis=0).T).max())
    vertex, _ = cKDTree(coords).query(points)
    low = np.sqrt(np.maximum(vertex * vertex - 0.25 * step * step, 0.0))
    candidates = points[vertex >= low.max()]
    segments = shapely.linestrings(np.stack([coords[:-1], coords[1:]], axis=1))
    _, exact = shapely.STRtree(segments).query_nearest(
        shapely.points(candidates), return_distance=True, all_matches=False
    )
    return float(exact.max())


def _length(train: Any, shapes: dict[str, shapely.Polygon]) -> float:
    """One train length: every outline's diameter and every hitch rod, summed [m]."""
    values = train.parameter_symbols
    rods = sum(float(h.b_front.subs(values)) + float(h.b_rear.subs(values)) for h in train.hitches)
    reach = sum(
        2.0 * float(np.hypot(*np.asarray(s.exterior.coords).T).max()) for s in shapes.values()
    )
    return abs(rods) + reach


def _corridor(swept: shapely.Geometry, pose: tuple, rate: tuple, length: float) -> float:
    """The largest extent of ``swept`` along the lead path's normals (module docstring)."""
    x, y, _ = pose
    vx, vy, _ = rate
    speed = np.hypot(vx, vy)
    moving = np.flatnonzero(speed > 1e-9 * max(float(speed.max()), 1e-300))
    if moving.size == 0:
        box = np.asarray(swept.minimum_rotated_rectangle.exterior.coords)
        sides = np.hypot(*np.diff(box[:3], axis=0).T)
        return float(sides.min())
    if moving.size > _CORRIDOR_SAMPLES:
        moving = moving[np.linspace(0, moving.size - 1, _CORRIDOR_SAMPLES).round().astype(int)]
    nx, ny = -vy[moving] / speed[moving], vx[moving] / speed[moving]
    ends = np.stack(
        [
            np.column_stack([x[moving] - length * nx, y[moving] - length * ny]),
            np.column_stack([x[moving] + length * nx, y[moving] + length * ny]),
        ],
        axis=1,
    )
    return _extent(swept, ends)


def _extent(swept: shapely.Geometry, ends: np.ndarray) -> float:
    r"""The largest extent of ``swept`` along any of the segments ``ends`` (N, 2, 2), each
    through a point of ``swept`` at its middle: where the segment crosses the boundary
    (boundary edges in a tree, candidates by bounding box, the crossings of each pair solved
    in numpy: :math:`p_0 + t d = a + u e` with :math:`t, u \in [0, 1]`), and its ends where
    inside."""
    rings = [
        shapely.get_coordinates(r)
        for part in shapely.get_parts(swept)
        for r in (part.exterior, *part.interiors)
    ]
    a = np.concatenate([r[:-1] for r in rings])
    b = np.concatenate([r[1:] for r in rings])
    tree = shapely.STRtree(shapely.linestrings(np.stack([a, b], axis=1)))
    count = len(ends)
    low, high = np.full(count, 0.5), np.full(count, 0.5)  # the middle is in swept
    for first in range(0, count, _CHUNK):
        part = ends[first : first + _CHUNK]
        line, edge = tree.query(shapely.linestrings(part))  # bounding boxes only
        p0, d = part[line, 0], part[line, 1] - part[line, 0]
        e = b[edge] - a[edge]
        w = a[edge] - p0
        cross = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
        ok = np.abs(cross) > 1e-300  # parallel: no single crossing (t = 1/2, no effect)
        safe = np.where(ok, cross, 1.0)
        t = np.where(ok, (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / safe, 0.5)
        u = np.where(ok, (w[:, 0] * d[:, 1] - w[:, 1] * d[:, 0]) / safe, 0.5)
        hit = (t >= 0.0) & (t <= 1.0) & (u >= 0.0) & (u <= 1.0)  # the segments cross
        np.minimum.at(low, first + line[hit], t[hit])
        np.maximum.at(high, first + line[hit], t[hit])
    for k, end in ((0, 0.0), (1, 1.0)):
        inside = shapely.contains_xy(swept, ends[:, k, 0], ends[:, k, 1])
        low = np.where(inside & (end < low), end, low)
        high = np.where(inside & (end > high), end, high)
    length = np.hypot(*(ends[:, 1] - ends[:, 0]).T)
    return float(((high - low) * length).max())


def _on_map(
    result: Envelope,
    world: WorldMap,
    hulls: dict[str, np.ndarray],
    bodies: dict[str, shapely.Geometry],
    t: np.ndarray,
    bound: float,
) -> Envelope:
    """``result`` with the clearance on ``world`` (module docstring): each body's swept
    union's clearance (the smallest of its hulls'), then the step whose hull is nearest the
    obstacle's nearest point."""
    best: tuple[float, str] = (math.inf, "")
    for name, union in bodies.items():
        value = world.clearance(union)
        if value < best[0] or not best[1]:
            best = (value, name)
    clearance, name = best
    _, obstacle, point = world.nearest(bodies[name])
    if not obstacle:  # an empty map
        return result
    steps = hulls[name]
    tree = shapely.STRtree(steps.ravel())
    k = int(np.atleast_1d(tree.query_nearest(shapely.Point(point), all_matches=False))[0])
    k //= steps.shape[1]
    time = float(t[0]) if t.size < 2 else float(0.5 * (t[k] + t[k + 1]))
    if math.isfinite(clearance):
        clearance = max(clearance - bound, 0.0)
    return Envelope(
        result.area, result.swept, result.off_tracking, result.overhang, result.corridor,
        result.bound, clearance, (time, point), name, obstacle,
    )  # fmt: skip
