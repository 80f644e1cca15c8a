"""Every body's outline as a Shapely polygon in the body's frame.

The outline is the body's own (``[bodies.outline]`` of a train file, ``outline=`` of the
parts) or, without one, the one derived from its wheels
(:meth:`~mecatrail.model.geometry.Train.outline`: the wheel centres' bounding box grown by
the largest wheel radius on every side).
"""

from __future__ import annotations

import shapely

from mecatrail.model.geometry import Train
from mecatrail.world.shapelib import require_shapely

__all__ = ["outlines"]


def outlines(train: Train) -> dict[str, shapely.Polygon]:
    """Body name -> its outline, a polygon in the body frame (xi forward, eta left) [m].

    Parameters
    ----------
    train
        The train.

    Returns
    -------
    dict[str, shapely.Polygon]
        One valid polygon per body, in body order, counter-clockwise.
    """
    require_shapely()
    return {
        body.name: shapely.geometry.polygon.orient(shapely.Polygon(outline.points))
        for body, outline in zip(train.bodies, train.outlines, strict=True)
    }
