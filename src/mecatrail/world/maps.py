r"""A map of the world: obstacles as polygons, an optional free region, and the distance of
a footprint to them.

:class:`WorldMap` holds the obstacles (Shapely polygons, world frame, metres) in an
``STRtree`` and prepared, so that a query costs a tree search and an exact distance to the
few obstacles near it. :func:`read_map` reads one from a ROS occupancy map
(:mod:`mecatrail.world.rosmap`), a polygon file (:mod:`mecatrail.world.polygonfile`) or a
DXF floor plan (:mod:`mecatrail.world.dxfmap`), by the file's suffix.

Clearance of a geometry :math:`G` (a placed outline, a swept area):

.. math:: c(G) = \min\Big(\min_i d(G, O_i),\; d(G, \partial W)\Big),

the smallest Euclidean distance to any obstacle :math:`O_i` and, with walls :math:`W` (the
free region), to their boundary; :math:`c = 0` when :math:`G` touches or overlaps an
obstacle or is not strictly inside :math:`W` (a collision, :meth:`WorldMap.collides`), and
:math:`c = \infty` on a map with neither obstacles nor walls.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.world.shapelib import require_shapely

__all__ = ["WALLS", "WorldMap", "check_polygon", "read_map"]

#: The name :meth:`WorldMap.nearest` gives the walls' boundary.
WALLS = "walls"


@dataclass(frozen=True)
class WorldMap:
    """Obstacles and walls in the world frame (X, Y) [m].

    Attributes
    ----------
    obstacles
        The obstacles, valid polygons (holes allowed).
    names
        One name per obstacle (``"obstacle 3"``, a DXF layer and handle, ``"cells 2"``);
        default ``"obstacle k"`` from 1.
    walls
        The free region, or ``None`` for the unbounded plane: anything not strictly inside
        it collides.
    resolution
        The cell size of a grid map [m]; ``0.0`` for exact polygons.
    bounds
        ``(min X, min Y, max X, max Y)`` [m] of the map: the walls, else the image of a grid
        map, else the obstacles; computed when not given.
    source
        Where the map came from (a file name), for messages.
    """

    obstacles: tuple[shapely.Polygon, ...]
    names: tuple[str, ...] = ()
    walls: shapely.Polygon | None = None
    resolution: float = 0.0
    bounds: tuple[float, ...] = ()
    source: str = "map"
    _tree: shapely.STRtree = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        require_shapely()
        obstacles = tuple(self.obstacles)
        names = tuple(self.names) or tuple(f"obstacle {k + 1}" for k in range(len(obstacles)))
        if len(names) != len(obstacles):
            raise MecatrailError(
                f"{self.source}: {len(names)} names for {len(obstacles)} obstacles",
                field="names", value=len(names), allowed=f"{len(obstacles)} names",
            )  # fmt: skip
        for name, obstacle in zip(names, obstacles, strict=True):
            check_polygon(obstacle, f"{self.source}: {name}")
        if self.walls is not None:
            check_polygon(self.walls, f"{self.source}: {WALLS}")
        resolution = float(self.resolution)
        if not math.isfinite(resolution) or resolution < 0:
            raise MecatrailError(
                f"{self.source}: resolution {resolution:g} is not a cell size >= 0",
                field="resolution", value=resolution, allowed="0 (exact) or a positive size [m]",
            )  # fmt: skip
        bounds = tuple(float(b) for b in self.bounds)
        if not bounds:
            box = self.walls if self.walls is not None else shapely.GeometryCollection(obstacles)
            bounds = tuple(float(b) for b in box.bounds) if not box.is_empty else (0.0,) * 4
        if len(bounds) != 4 or not all(map(math.isfinite, bounds)):
            raise MecatrailError(
                f"{self.source}: bounds {list(bounds)} are not four finite numbers",
                field="bounds", value=list(bounds), allowed="(min X, min Y, max X, max Y)",
            )  # fmt: skip
        for geometry in (*obstacles, self.walls):
            if geometry is not None:
                shapely.prepare(geometry)
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "resolution", resolution)
        object.__setattr__(self, "bounds", bounds)
        object.__setattr__(self, "_tree", shapely.STRtree(obstacles))

    # -- queries -----------------------------------------------------------------------
    def collides(self, geometry: shapely.Geometry) -> bool:
        """Whether ``geometry`` touches or overlaps an obstacle, or is not strictly inside
        the walls."""
        if len(self._tree.query(geometry, predicate="intersects")):
            return True
        return self.walls is not None and not self.walls.contains_properly(geometry)

    def clearance(self, geometry: shapely.Geometry) -> float:
        """The smallest distance [m] of ``geometry`` to any obstacle or to the walls'
        boundary; ``0.0`` on a collision (module docstring)."""
        return float(self.clearances([geometry])[0])

    def clearances(self, geometries: Sequence[shapely.Geometry]) -> np.ndarray:
        """:meth:`clearance` of each of ``geometries``, vectorised (one tree query)."""
        items = np.asarray(list(geometries), dtype=object)
        result = np.full(items.size, math.inf)
        if len(self.obstacles) and items.size:
            index, distance = self._tree.query_nearest(
                items, return_distance=True, all_matches=False
            )
            np.minimum.at(result, index[0], distance)
        if self.walls is not None and items.size:
            inside = shapely.contains_properly(self.walls, items)
            to_wall = shapely.distance(self.walls.boundary, items)
            result = np.where(inside, np.minimum(result, to_wall), 0.0)
        return result

    def nearest(self, geometry: shapely.Geometry) -> tuple[float, str, tuple[float, float]]:
        """``(distance, name, point)``: the clearance of ``geometry`` (as :meth:`clearance`,
        0 on a collision), the obstacle (or :data:`WALLS`) that sets it, and the point of
        that obstacle (or of the walls' boundary) nearest to ``geometry`` [m];
        ``(inf, "", (nan, nan))`` on an empty map."""
        candidates: list[tuple[float, str, tuple[float, float]]] = []
        hits = self._tree.query(geometry, predicate="intersects")
        if len(hits):  # a collision: the first obstacle it touches
            k = int(hits[0])
            x, y = shapely.shortest_line(geometry, self.obstacles[k]).coords[1]
            return 0.0, self.names[k], (x, y)
        if len(self.obstacles):
            k = int(np.atleast_1d(self._tree.query_nearest(geometry, all_matches=False))[0])
            line = shapely.shortest_line(geometry, self.obstacles[k])
            candidates.append((float(line.length), self.names[k], line.coords[1]))
        if self.walls is not None:
            line = shapely.shortest_line(geometry, self.walls.boundary)
            inside = self.walls.contains_properly(geometry)
            candidates.append((float(line.length) if inside else 0.0, WALLS, line.coords[1]))
        if not candidates:
            return math.inf, "", (math.nan, math.nan)
        distance, name, (x, y) = min(candidates, key=lambda c: c[0])
        return distance, name, (float(x), float(y))

    def free(self) -> shapely.Geometry:
        """The free region: the walls (or the bounds' box) minus every obstacle."""
        region = self.walls if self.walls is not None else shapely.box(*self.bounds)
        return shapely.difference(region, shapely.union_all(self.obstacles))


def check_polygon(polygon: object, where: str) -> shapely.Polygon:
    """Refuse anything but a valid, non-empty polygon of finite coordinates with an area,
    saying why (Shapely's validity reason: a self-intersection and where)."""
    if not isinstance(polygon, shapely.Polygon):
        raise MecatrailError(
            f"{where}: {type(polygon).__name__} is not a polygon",
            field=where, value=type(polygon).__name__, allowed="a shapely Polygon",
        )  # fmt: skip
    if polygon.is_empty or not np.isfinite(shapely.get_coordinates(polygon)).all():
        raise MecatrailError(
            f"{where}: the polygon is empty or has coordinates that are not finite",
            field=where, value=polygon.wkt[:80], allowed="finite coordinates [m]",
        )  # fmt: skip
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        raise MecatrailError(
            f"{where}: the polygon is not simple ({reason})",
            field=where, value=reason,
            allowed="a simple closed polygon (no self-intersection)",
        )  # fmt: skip
    if polygon.area <= 0:
        raise MecatrailError(
            f"{where}: the polygon has no area", field=where, value=polygon.wkt[:80],
            allowed="a polygon enclosing a positive area",
        )  # fmt: skip
    return polygon


def read_map(
    path: str | Path, *, layers: Sequence[str] | None = None, units: float | None = None
) -> WorldMap:
    """Read the map at ``path``, by its suffix.

    Parameters
    ----------
    path
        ``.yaml`` / ``.yml``: a ROS ``map_server`` / nav2 occupancy map
        (:func:`mecatrail.world.rosmap.read_ros_map`); ``.toml``: a polygon file
        (:func:`mecatrail.world.polygonfile.read_polygon_file`); ``.dxf``: a floor plan
        (:func:`mecatrail.world.dxfmap.read_dxf`).
    layers
        DXF only: the layers whose closed polylines are obstacles (``None``: every layer).
    units
        DXF only: metres per drawing unit, instead of the file's ``$INSUNITS``.

    Raises
    ------
    MecatrailError
        For a file that does not exist, an unknown suffix, or a malformed map (the message
        names the file, the field, the value and what is allowed).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    kinds = ".yaml, .yml (ROS map), .toml (polygons), .dxf (floor plan)"
    if suffix not in (".yaml", ".yml", ".toml", ".dxf"):
        raise MecatrailError(
            f"map {path}: unknown suffix {suffix or '(none)'!r}", field="map", value=suffix,
            allowed=kinds,
        )  # fmt: skip
    if not path.is_file():
        raise MecatrailError(
            f"map {path}: no such file", field="map", value=str(path),
            allowed="an existing map file",
        )  # fmt: skip
    if layers is not None and suffix != ".dxf":
        raise MecatrailError(
            f"map {path}: layers apply to DXF files only", field="layers", value=list(layers),
            allowed="no layers for a .yaml or .toml map",
        )  # fmt: skip
    if units is not None and suffix != ".dxf":
        raise MecatrailError(
            f"map {path}: units apply to DXF files only", field="units", value=units,
            allowed="no units for a .yaml or .toml map",
        )  # fmt: skip
    if suffix in (".yaml", ".yml"):
        from mecatrail.world.rosmap import read_ros_map

        return read_ros_map(path)
    if suffix == ".toml":
        from mecatrail.world.polygonfile import read_polygon_file

        return read_polygon_file(path)
    from mecatrail.world.dxfmap import read_dxf

    return read_dxf(path, layers=layers, units=units)
