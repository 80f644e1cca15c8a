r"""The search's fast collision test: a distance field of the map and sample points on every
outline.

The map is rasterized once on square cells of side :math:`h`: a cell is occupied when its
centre lies within :math:`h/\sqrt2` of an obstacle (so every cell an obstacle touches) or
outside the walls. :func:`scipy.ndimage.distance_transform_edt` gives each cell centre
:math:`c` the distance :math:`D(c)` to the nearest occupied centre. For a point :math:`p` in
the cell of centre :math:`c_p` and any obstacle point :math:`o` (in a cell of centre
:math:`c_o`, occupied), :math:`|p - o| \ge |c_p - c_o| - |p - c_p| - |o - c_o| \ge D(c_p) -
\sqrt2\,h`: the field is a lower bound on the clearance to within :math:`\sqrt2\,h`.
Each outline is sampled on its boundary at spacing at most :math:`\delta`; a point of the
boundary is within :math:`\delta/2` of a sample, and the edges' samples are dense enough that
no outline point moves more than :math:`\delta` between them. So a pose passes when every
sample has :math:`D - \sqrt2 h - \delta \ge` the clearance: conservative, never optimistic
for outlines whose inside holds no whole obstacle (the realised plan is checked exactly
with Shapely afterwards, which covers that case too).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.ndimage import distance_transform_edt

#: Largest number of cells of the field.
MAX_CELLS = 6_000_000


@dataclass(frozen=True, eq=False)
class Field:
    """Distances ``D`` ``(rows, columns)`` [m] of the cell centres to the nearest occupied
    one, the lower-left corner ``origin`` and the cell side ``h``; ``margin`` is what is
    taken off every lookup (:math:`\\sqrt2 h + \\delta`)."""

    distance: np.ndarray
    origin: tuple[float, float]
    h: float
    margin: float

    def at(self, points: np.ndarray) -> np.ndarray:
        """The clearance bound at ``points`` ``(..., 2)``: :math:`D - margin`, and
        ``-inf`` outside the field."""
        i = np.floor((points[..., 1] - self.origin[1]) / self.h).astype(np.int64)
        j = np.floor((points[..., 0] - self.origin[0]) / self.h).astype(np.int64)
        rows, cols = self.distance.shape
        inside = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
        out = np.full(points.shape[:-1], -np.inf)
        out[inside] = self.distance[i[inside], j[inside]] - self.margin
        return out


def build(
    obstacles: tuple[shapely.Polygon, ...],
    walls: shapely.Polygon | None,
    bounds: tuple[float, ...],
    spacing: float,
    resolution: float = 0.0,
) -> Field:
    """The field of a map over ``bounds`` (``min x, min y, max x, max y``), its cells
    :math:`h = \\max(` ``resolution`` :math:`/2`, 1 cm, what :data:`MAX_CELLS` allows
    :math:`)`; ``spacing`` the outlines' sample spacing :math:`\\delta`."""
    x0, y0, x1, y1 = bounds
    area = max((x1 - x0) * (y1 - y0), 1e-9)
    h = max(0.01, 0.5 * resolution, math.sqrt(area / MAX_CELLS))
    cols, rows = max(1, math.ceil((x1 - x0) / h)), max(1, math.ceil((y1 - y0) / h))
    xs = x0 + h * (np.arange(cols) + 0.5)
    ys = y0 + h * (np.arange(rows) + 0.5)
    gx, gy = np.meshgrid(xs, ys)
    occupied = np.zeros((rows, cols), dtype=bool)
    if obstacles:
        grown = shapely.union_all([shapely.buffer(o, h / math.sqrt(2)) for o in obstacles])
        shapely.prepare(grown)
        occupied |= shapely.contains_xy(grown, gx, gy)
    if walls is not None:
        inner = shapely.buffer(walls, -h / math.sqrt(2))
        shapely.prepare(inner)
        occupied |= ~shapely.contains_xy(inner, gx, gy)
    if occupied.any():
        distance = distance_transform_edt(~occupied) * h
    else:
        distance = np.full((rows, cols), np.inf)
    return Field(np.asarray(distance), (x0, y0), h, math.sqrt(2) * h + spacing)


def samples(polygon: shapely.Polygon, spacing: float) -> np.ndarray:
    """Points ``(n, 2)`` on the boundary of ``polygon`` (body frame), at most ``spacing``
    apart, every vertex among them."""
    ring = np.asarray(polygon.exterior.coords)
    out = []
    for p, q in itertools.pairwise(ring):
        n = max(1, math.ceil(float(np.hypot(*(q - p))) / spacing))
        u = np.arange(n)[:, None] / n
        out.append(p + u * (q - p))
    return np.vstack(out)
