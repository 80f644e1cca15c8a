r"""The exact check of a realised motion against the map: every body's outline placed at
every sample (Shapely), and the motion between samples bounded.

At samples :math:`t_i` the clearance :math:`c_i = \min_k c(O_k(t_i))` is Shapely's exact
distance of each placed outline :math:`O_k` to the map (:meth:`WorldMap.clearances`).
Between two samples a point :math:`p` of body :math:`k`'s outline (at most :math:`r_k` from
its reference point) moves at most :math:`d_i = \max_k(|\Delta P_k| + r_k|\Delta\theta_k|)`
(to first order, the samples being dense), so its distance to any obstacle stays above
:math:`\min(c_i, c_{i+1}) - d_i/2`: the bound this check reports.
"""

from __future__ import annotations

import numpy as np

from mecatrail.simulation.poses import poses
from mecatrail.simulation.trajectory import Trajectory
from mecatrail.world.maps import WorldMap
from mecatrail.world.outlines import outlines
from mecatrail.world.place import footprints


def clearance(trajectory: Trajectory, world: WorldMap) -> tuple[float, str, float]:
    """The smallest clearance [m] along ``trajectory`` (bounded between samples), the body
    that sets it and the time [s]."""
    shapes = outlines(trajectory.train)
    where = poses(trajectory)
    placed = footprints(trajectory.train, where)
    worst = np.full(trajectory.t.size, np.inf)
    moved = np.zeros(max(trajectory.t.size - 1, 0))
    owner = np.zeros(trajectory.t.size, dtype=int)
    names = list(shapes)
    for k, name in enumerate(names):
        values = world.clearances(placed[name])
        owner = np.where(values < worst, k, owner)
        worst = np.minimum(worst, values)
        x, y, h = where[name]
        radius = float(np.hypot(*np.asarray(shapes[name].exterior.coords).T).max())
        moved = np.maximum(moved, np.hypot(np.diff(x), np.diff(y)) + radius * np.abs(np.diff(h)))
    between = np.minimum(worst[:-1], worst[1:]) - 0.5 * moved
    bound = np.concatenate([worst, between]) if between.size else worst
    i = int(np.argmin(bound))
    sample = i if i < worst.size else i - worst.size
    return float(bound[i]), names[int(owner[sample])], float(trajectory.t[sample])
