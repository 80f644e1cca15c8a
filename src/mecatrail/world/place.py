r"""Outlines placed in the world: a body's polygon at a pose, every body along a run.

A point :math:`(\xi, \eta)` of a body at pose :math:`(x, y, h)` lies at

.. math:: X = x + \xi \cos h - \eta \sin h, \qquad Y = y + \xi \sin h + \eta \cos h,

the rotation by the heading about the reference point, then the translation to it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train
from mecatrail.simulation.poses import Pose, poses
from mecatrail.world.outlines import outlines

__all__ = ["Pose", "footprints", "placed", "poses", "world_coordinates"]


def placed(polygon: shapely.Polygon, x: float, y: float, heading: float) -> shapely.Polygon:
    """``polygon`` (body frame) at the pose ``(x, y, heading)``: rotated by ``heading``
    about the origin, then moved by ``(x, y)`` (module docstring)."""
    c, s = math.cos(heading), math.sin(heading)
    return shapely.affinity.affine_transform(polygon, [c, -s, s, c, float(x), float(y)])


def world_coordinates(
    points: np.ndarray, x: np.ndarray, y: np.ndarray, h: np.ndarray
) -> np.ndarray:
    """Body-frame ``points`` (M, 2) at N poses: array (N, M, 2) of world coordinates."""
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    xi, eta = points[:, 0][None, :], points[:, 1][None, :]
    return np.stack([x[:, None] + xi * c - eta * s, y[:, None] + xi * s + eta * c], axis=-1)


def footprints(train: Train, poses: Mapping[str, Pose]) -> dict[str, list[shapely.Polygon]]:
    """Body name -> its outline placed at each of its poses (``poses``: body name ->
    ``(x, y, heading)`` arrays, as :func:`mecatrail.simulation.poses.poses` gives)."""
    shapes = outlines(train)
    result: dict[str, list[shapely.Polygon]] = {}
    for name, shape in shapes.items():
        if name not in poses:
            raise MecatrailError(
                f"footprints: no pose of body {name!r}", field="poses", value=sorted(poses),
                allowed=", ".join(shapes),
            )  # fmt: skip
        x, y, h = (np.asarray(a, dtype=float).ravel() for a in poses[name])
        ring = np.asarray(shape.exterior.coords)[:-1]
        corners = world_coordinates(ring, x, y, h)
        result[name] = list(shapely.polygons(corners))
    return result
