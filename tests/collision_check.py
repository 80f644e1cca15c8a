"""An independent collision and clearance check for the tests, in plain numpy: no Shapely,
none of ``mecatrail.world``'s code. The maps' and the planner's tests compare the package's
clearance with it.

A polygon is given by its rings (arrays (M, 2) of vertices, not repeated at the end): the
exterior and any holes. Two simple polygons that do not overlap are at the distance of the
nearest vertex of one to an edge of the other, both ways; they overlap when an edge of one
crosses an edge of the other (orientation tests) or a vertex of one lies inside the other
(even-odd ray casting over all its rings, so holes count as outside).

For a run, the clearance between samples is bounded below: every point of a rigid body
moves, over a step, at most as far as the farthest of its outline's vertices (the
displacement ``|dc + (R(dh) - I) R(h) p|`` is convex in ``p``, so it peaks at a vertex), so
a distance that is ``c_k`` and ``c_k+1`` at the ends of a step of path length ``S`` is at
least ``(c_k + c_k+1 - S) / 2`` within it (it changes no faster than the point moves). The
path length is taken as the largest vertex chord ``L`` plus ``L^2`` (a step that turns the
body by well under a radian: the arc exceeds its chord by ``L theta^2 / 24``).
``run_clearance`` returns the smallest of these bounds and the per-sample clearances.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

Rings = Sequence[np.ndarray]


def edges(rings: Rings) -> tuple[np.ndarray, np.ndarray]:
    """Every edge of ``rings`` as start and end points, (E, 2) each."""
    a = np.concatenate([np.asarray(r, dtype=float) for r in rings])
    b = np.concatenate([np.roll(np.asarray(r, dtype=float), -1, axis=0) for r in rings])
    return a, b


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each of ``points`` (N, 2) to each segment ``a[k] b[k]`` (E, 2): (N, E)."""
    ab = b - a
    ap = points[:, None, :] - a[None, :, :]
    s = np.clip((ap * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
    closest = a[None] + s[..., None] * ab[None]
    return np.hypot(*(points[:, None, :] - closest).transpose(2, 0, 1))


def inside(points: np.ndarray, rings: Rings) -> np.ndarray:
    """Even-odd ray casting over every ring: which ``points`` (N, 2) lie inside."""
    a, b = edges(rings)
    x, y = points[:, 0][:, None], points[:, 1][:, None]
    x0, y0, x1, y1 = a[:, 0][None], a[:, 1][None], b[:, 0][None], b[:, 1][None]
    straddle = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return (straddle & (x < at)).sum(axis=1) % 2 == 1


def crossing(first: Rings, second: Rings) -> bool:
    """Whether an edge of ``first`` meets an edge of ``second`` (touching included)."""
    a, b = edges(first)
    c, d = edges(second)

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (
            r[..., 0] - p[..., 0]
        )

    A, B, C, D = a[:, None], b[:, None], c[None], d[None]
    o1, o2, o3, o4 = orient(A, B, C), orient(A, B, D), orient(C, D, A), orient(C, D, B)
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    # collinear pairs: only where the boxes overlap
    boxes = (
        (np.minimum(A[..., 0], B[..., 0]) <= np.maximum(C[..., 0], D[..., 0]))
        & (np.minimum(C[..., 0], D[..., 0]) <= np.maximum(A[..., 0], B[..., 0]))
        & (np.minimum(A[..., 1], B[..., 1]) <= np.maximum(C[..., 1], D[..., 1]))
        & (np.minimum(C[..., 1], D[..., 1]) <= np.maximum(A[..., 1], B[..., 1]))
    )
    return bool((proper & boxes).any())


def clearance(shape: Rings, obstacles: Sequence[Rings], walls: Rings | None = None) -> float:
    """The distance of polygon ``shape`` to the nearest obstacle or to the walls' edges;
    0 on an overlap, a touch, or a vertex outside the walls."""
    mine = np.concatenate([np.asarray(r, dtype=float) for r in shape])
    c, d = edges(shape)
    best = np.inf
    for other in [*obstacles, *([] if walls is None else [walls])]:
        theirs = np.concatenate([np.asarray(r, dtype=float) for r in other])
        a, b = edges(other)
        if crossing(shape, other):
            return 0.0
        if other is not walls and (inside(mine, other).any() or inside(theirs, shape).any()):
            return 0.0
        if other is walls and not inside(mine, walls).all():
            return 0.0
        best = min(best, segment_distance(mine, a, b).min(), segment_distance(theirs, c, d).min())
    return float(best)


def placed(points: np.ndarray, x: float, y: float, heading: float) -> np.ndarray:
    """Body-frame ``points`` (M, 2) at the pose ``(x, y, heading)``."""
    c, s = np.cos(heading), np.sin(heading)
    return np.column_stack([x + c * points[:, 0] - s * points[:, 1],
                            y + s * points[:, 0] + c * points[:, 1]])  # fmt: skip


def run_clearance(
    outlines: dict[str, np.ndarray],
    poses: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
    obstacles: Sequence[Rings],
    walls: Rings | None = None,
) -> tuple[float, float, str]:
    """The smallest clearance of a run: ``(bound, sampled, body)``, the lower bound between
    samples included (module docstring), the smallest clearance at the samples, and the
    body of the bound; ``outlines`` body name -> vertices (M, 2) in its frame, ``poses``
    body name -> ``(x, y, heading)`` arrays."""
    bound, sampled, body = np.inf, np.inf, ""
    for name, points in outlines.items():
        x, y, h = poses[name]
        corners = [placed(points, x[k], y[k], h[k]) for k in range(len(x))]
        values = np.array([clearance([p], obstacles, walls) for p in corners])
        sampled = min(sampled, float(values.min()))
        lower = values
        if len(corners) > 1:
            stack = np.stack(corners)
            chord = np.hypot(*(stack[1:] - stack[:-1]).transpose(2, 0, 1)).max(axis=1)
            step = 0.5 * (values[1:] + values[:-1] - chord - chord**2)
            lower = np.minimum(values, np.r_[step, np.inf])
        if lower.min() < bound:
            bound, body = max(float(lower.min()), 0.0), name
    return bound, sampled, body
