"""A map drawn in a top view: obstacles as grey areas (their holes open), the walls as a dark
line around the free region; and the swept area of a run. Shapely is imported only when a
map is drawn (the ``[world]`` extra)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import PathPatch
from matplotlib.path import Path

if TYPE_CHECKING:
    from mecatrail.world.maps import WorldMap

__all__ = ["draw_map", "draw_region", "map_rings", "region_path"]

#: Colours: obstacles, their edges, the walls.
OBSTACLE, EDGE, WALL = "0.62", "0.35", "0.15"


def _rings(polygon: Any) -> list[np.ndarray]:
    """The polygon's rings, the exterior counter-clockwise and the holes clockwise (so
    that the non-zero fill rule leaves the holes open)."""
    import shapely

    oriented = shapely.geometry.polygon.orient(polygon, sign=1.0)
    rings = [oriented.exterior, *oriented.interiors]
    return [np.asarray(r.coords, dtype=float)[:, :2] for r in rings]


def map_rings(world: WorldMap) -> tuple[list[list[np.ndarray]], list[np.ndarray] | None]:
    """The obstacles' rings (each ``[exterior, *holes]``, arrays (N, 2) [m], closed) and the
    walls' rings, or ``None`` without walls."""
    obstacles = [_rings(p) for p in world.obstacles]
    return obstacles, None if world.walls is None else _rings(world.walls)


def region_path(geometry: Any) -> Path:
    """One matplotlib path of every polygon of ``geometry`` (holes open)."""
    import shapely

    rings = [r for part in shapely.get_parts(geometry) if not part.is_empty for r in _rings(part)]
    if not rings:
        return Path(np.zeros((1, 2)))
    return Path.make_compound_path(*(Path(r, closed=True) for r in rings))


def draw_map(ax: Axes, world: WorldMap, *, zorder: float = 0.5) -> list[Any]:
    """Draw ``world`` on ``ax`` below the train: the obstacles filled grey, the walls as a
    dark line; returns the artists."""
    obstacles, walls = map_rings(world)
    artists: list[Any] = []
    if obstacles:
        path = Path.make_compound_path(
            *(Path(r, closed=True) for rings in obstacles for r in rings)
        )
        patch = PathPatch(path, facecolor=OBSTACLE, edgecolor=EDGE, lw=0.6, zorder=zorder)
        patch.set_label("obstacles")
        artists.append(ax.add_patch(patch))
    if walls is not None:
        for k, ring in enumerate(walls):
            label = "walls" if k == 0 else None
            artists += ax.plot(*ring.T, color=WALL, lw=1.8, zorder=zorder, label=label)
    return artists


def draw_region(ax: Axes, geometry: Any, color: str, *, alpha: float = 0.18,
                label: str | None = None, zorder: float = 0.8) -> PathPatch:  # fmt: skip
    """Draw a swept area (any polygonal geometry) filled and outlined; returns the patch."""
    patch = PathPatch(
        region_path(geometry), facecolor=color, edgecolor=color, alpha=alpha, lw=0.8,
        zorder=zorder, label=label,
    )  # fmt: skip
    ax.add_patch(patch)
    return patch
