"""Polygon map files: obstacles (and optionally the free region) as polygons, in TOML.

The format::

    format = 1
    [[obstacles]]
    name = "rack A"                     # optional; default "obstacle k"
    polygon = [[0.0, 1.0], [4.0, 1.0], [4.0, 1.5], [0.0, 1.5]]   # world frame, metres
    [walls]                             # optional: the free region's boundary
    polygon = [[-1.0, -1.0], [10.0, -1.0], [10.0, 8.0], [-1.0, 8.0]]

Each polygon lists at least three vertices, the ring closed implicitly from the last to the
first (repeating the first at the end is allowed); it must be simple (no edge crossing
another) and enclose an area.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.core.textfile import read_text
from mecatrail.model.keylines import Path_, key_lines
from mecatrail.world.maps import WorldMap, check_polygon

__all__ = ["read_polygon_file"]

_TOP = ("format", "obstacles", "walls")
_ITEM = ("name", "polygon")


def read_polygon_file(path: str | Path) -> WorldMap:
    """The map of the polygon file at ``path`` (module docstring).

    Raises
    ------
    MecatrailError
        Naming the file, the line, the field and the value: not TOML, a format other than 1,
        an unknown key, a polygon with fewer than three points, a point that is not two
        finite numbers, a self-intersecting polygon or one without area.
    """
    text = read_text(path, "map file")
    source = str(path)
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MecatrailError(f"map {source}: not valid TOML: {exc}", source=source) from None
    lines = key_lines(text)

    def fail(where: Path_, message: str, value: object, allowed: str) -> MecatrailError:
        label = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in where).lstrip(".")
        line = next(
            (lines[where[:k]] for k in range(len(where), 0, -1) if where[:k] in lines), None
        )
        place = f"map {source}" + (f", line {line}" if line else "")
        return MecatrailError(
            f"{place}: {label}: {message}", field=label, value=value, allowed=allowed,
            source=source, line=line,
        )  # fmt: skip

    for key in document:
        if key not in _TOP:
            raise fail((key,), "unknown key", key, ", ".join(_TOP))
    version = document.get("format")
    if isinstance(version, bool) or version != 1:
        raise fail(("format",), f"format {version!r} is not supported", version, "format = 1")

    def polygon(raw: object, where: Path_) -> shapely.Polygon:
        if not isinstance(raw, list):
            raise fail(where, f"expected an array of [x, y] points, got {raw!r}"[:120], raw,
                       "an array of at least 3 [x, y] points")  # fmt: skip
        points = []
        for k, point in enumerate(raw):
            ok = (
                isinstance(point, list)
                and len(point) == 2
                and all(isinstance(c, int | float) and not isinstance(c, bool) for c in point)
            )
            if not ok or not all(math.isfinite(float(c)) for c in point):
                message = f"expected a point [x, y] of two finite numbers, got {point!r}"
                raise fail((*where, k), message, point, "[x, y] in metres")
            points.append((float(point[0]), float(point[1])))
        if len(points) > 1 and points[0] == points[-1]:
            points.pop()
        if len(points) < 3:
            raise fail(where, f"{len(points)} distinct points do not make a closed polygon",
                       points, "at least 3 [x, y] points")  # fmt: skip
        shape = shapely.Polygon(points)
        try:
            return check_polygon(shape, "polygon")
        except MecatrailError as exc:
            raise fail(where, str(exc).removeprefix("polygon: "), exc.value,
                       exc.allowed or "a simple polygon") from None  # fmt: skip

    def item(raw: object, where: Path_) -> dict[str, Any]:
        if not isinstance(raw, dict):
            raise fail(where, f"expected a table with a polygon, got {raw!r}"[:120], raw,
                       "a table { polygon = [[x, y], ...] }")  # fmt: skip
        for key in raw:
            if key not in _ITEM:
                raise fail((*where, key), "unknown key", key, ", ".join(_ITEM))
        if "polygon" not in raw:
            raise fail(where, "missing required key 'polygon'", None, "polygon = [[x, y], ...]")
        return raw

    raw_obstacles = document.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise fail(("obstacles",), "expected [[obstacles]] tables", raw_obstacles,
                   "[[obstacles]] tables with a polygon")  # fmt: skip
    obstacles, names = [], []
    for k, raw in enumerate(raw_obstacles):
        spec = item(raw, ("obstacles", k))
        obstacles.append(polygon(spec["polygon"], ("obstacles", k, "polygon")))
        name = spec.get("name", f"obstacle {k + 1}")
        if not isinstance(name, str) or not name:
            raise fail(("obstacles", k, "name"), f"expected a name, got {name!r}", name,
                       "a non-empty string")  # fmt: skip
        names.append(name)
    walls = None
    if "walls" in document:
        walls = polygon(item(document["walls"], ("walls",))["polygon"], ("walls", "polygon"))
    if not obstacles and walls is None:
        raise fail(("obstacles",), "the map has neither obstacles nor walls", None,
                   "at least one [[obstacles]] table or a [walls] table")  # fmt: skip
    return WorldMap(tuple(obstacles), tuple(names), walls, 0.0, (), source)
