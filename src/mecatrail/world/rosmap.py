r"""ROS ``map_server`` / nav2 occupancy maps: a YAML file and its PGM or PNG image.

The YAML keys (as nav2's ``map_io``): ``image`` (path, relative to the YAML file),
``resolution`` [m per cell], ``origin`` ``[x, y, yaw]`` (the pose of the image's lower-left
corner in the world, yaw [rad]), ``negate`` (0 or 1), ``occupied_thresh``, ``free_thresh``
(in [0, 1]) and ``mode`` (``trinary``, the default, ``scale`` or ``raw``).

Each pixel's shade :math:`s \in [0, 1]` (the mean of its colour channels over their full
scale: 255, or 65535 for a 16-bit image; a 1-bit image's white is 1) gives the occupancy
:math:`p = 1 - s`, or :math:`p = s` with ``negate``. In ``trinary`` mode an image with an
alpha channel averages the alpha in as a fourth channel, :math:`s = (R + G + B + A) / 4`
over 255, as nav2 does (a transparent white pixel is then unknown, not free). Then

* ``trinary``: occupied if :math:`p >` ``occupied_thresh``, free if :math:`p <`
  ``free_thresh``, unknown otherwise;
* ``scale``: as trinary, except that values in between are free (a cost, not unknown) and a
  pixel with alpha below 255 is unknown;
* ``raw``: the pixel value :math:`v` itself is the occupancy in percent (``negate`` is
  ignored, as nav2 does): occupied if :math:`v/100 >` ``occupied_thresh``, unknown if
  :math:`v > 100`, free otherwise.

Occupied and unknown cells are obstacles (nothing is known to be free there). Image row 0 is
the top of the map: the cell in row :math:`r`, column :math:`c` of an image :math:`H` rows high
covers :math:`[c, c+1] \times [H-1-r, H-r]` times the resolution in the map frame, which the
origin puts in the world: :math:`X = x_0 + u\cos\theta - v\sin\theta`,
:math:`Y = y_0 + u\sin\theta + v\cos\theta`. The cells are merged into polygons (each row's
runs of cells as boxes, their union by Shapely); the image's rectangle is the map's walls
(beyond it nothing is known).
"""

from __future__ import annotations

import contextlib
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.core.textfile import read_text
from mecatrail.world.maps import WorldMap
from mecatrail.world.shapelib import require

__all__ = ["MODES", "occupancy", "read_ros_map"]

#: The modes of nav2's map files.
MODES = ("trinary", "scale", "raw")

_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
_MAX_CELLS = 64_000_000


def read_ros_map(path: str | Path) -> WorldMap:
    """The map described by the ROS map YAML file at ``path`` (module docstring).

    Raises
    ------
    MecatrailError
        Naming the file and the key: YAML that does not parse, a missing ``image`` or
        ``resolution``, a resolution that is not positive, an origin that is not three
        finite numbers, thresholds outside [0, 1] or free above occupied, an unknown mode,
        an image that does not exist or cannot be read.
    """
    require("yaml", "a ROS map")
    require("PIL", "a ROS map image")
    import yaml

    source = str(path)
    text = read_text(path, "map file")
    try:
        spec = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        reason = str(exc).replace("\n", " ")
        raise MecatrailError(f"map {source}: not valid YAML: {reason}", source=source) from None

    def fail(key: str, message: str, value: object, allowed: str) -> MecatrailError:
        return MecatrailError(
            f"map {source}: {key}: {message}", field=key, value=value, allowed=allowed,
            source=source,
        )  # fmt: skip

    if not isinstance(spec, dict):
        raise fail("(top)", "expected a mapping of keys", type(spec).__name__, ", ".join(_KEYS))
    for key in ("image", "resolution"):
        if key not in spec:
            raise fail(key, "missing required key", None, f"{key}: ... (nav2 map YAML)")
    image = spec["image"]
    if not isinstance(image, str) or not image:
        raise fail("image", f"expected a file name, got {image!r}", image, "a PGM or PNG file")
    resolution = _number(spec["resolution"], "resolution", fail)
    if resolution <= 0:
        raise fail("resolution", f"{resolution:g} is not positive", resolution, "a cell size > 0 m")
    origin = spec.get("origin", [0.0, 0.0, 0.0])
    if not isinstance(origin, list) or len(origin) != 3:
        raise fail("origin", f"expected [x, y, yaw], got {origin!r}", origin, "[x, y, yaw]")
    x0, y0, yaw = (_number(v, "origin", fail) for v in origin)
    negate = spec.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise fail("negate", f"{negate!r} is not 0 or 1", negate, "0 or 1")
    occupied = _number(spec.get("occupied_thresh", 0.65), "occupied_thresh", fail)
    free = _number(spec.get("free_thresh", 0.25), "free_thresh", fail)
    for key, value in (("occupied_thresh", occupied), ("free_thresh", free)):
        if not 0 <= value <= 1:
            raise fail(key, f"{value:g} is outside [0, 1]", value, "a number in [0, 1]")
    if free > occupied:
        raise fail("free_thresh", f"{free:g} is above occupied_thresh {occupied:g}", free,
                   f"at most occupied_thresh ({occupied:g})")  # fmt: skip
    mode = spec.get("mode", "trinary")
    if mode not in MODES:
        raise fail("mode", f"unknown mode {mode!r}", mode, ", ".join(MODES))
    picture = Path(image) if Path(image).is_absolute() else Path(path).parent / image
    pixels = _pixels(picture, fail)
    blocked = occupancy(pixels, mode=mode, negate=bool(negate), occupied=occupied, free=free)
    rows, cols = blocked.shape
    polygons = _merge(blocked)
    c, s = math.cos(yaw), math.sin(yaw)
    move = [c * resolution, -s * resolution, s * resolution, c * resolution, x0, y0]
    obstacles = [shapely.affinity.affine_transform(p, move) for p in polygons]
    walls = shapely.affinity.affine_transform(shapely.box(0, 0, cols, rows), move)
    names = tuple(f"cells {k + 1}" for k in range(len(obstacles)))
    bounds = tuple(float(b) for b in walls.bounds)
    return WorldMap(tuple(obstacles), names, walls, resolution, bounds, source)


def occupancy(
    pixels: np.ndarray, *, mode: str, negate: bool, occupied: float, free: float
) -> np.ndarray:
    """Which cells are obstacles (occupied or unknown), from the image's ``pixels``
    (rows, columns[, channels], 0-255), by the rules of the module docstring."""
    data = np.asarray(pixels, dtype=float)
    alpha = np.full(data.shape[:2], 255.0)
    has_alpha = data.ndim == 3 and data.shape[2] in (2, 4)
    if data.ndim == 3:
        if has_alpha:
            alpha = data[..., -1]
            data = data[..., :-1]
        value = data.mean(axis=2)
    else:
        value = data
    if mode == "trinary" and has_alpha:  # nav2: R, G, B and alpha averaged
        value = (3.0 * value + alpha) / 4.0
    if mode == "raw":
        return (value / 100.0 > occupied) | (value > 100)
    shade = value / 255.0
    p = shade if negate else 1.0 - shade
    is_occupied = p > occupied
    if mode == "trinary":
        return is_occupied | ~(p < free)
    return is_occupied | (alpha < 255)


def _pixels(picture: Path, fail: Any) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    if not picture.is_file():
        raise fail("image", f"{str(picture)!r} does not exist", str(picture),
                   "an existing PGM or PNG file (relative to the YAML file)")  # fmt: skip
    too_large = f"at most {_MAX_CELLS} pixels"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(picture) as opened:
                img: Image.Image = opened
                if img.width * img.height > _MAX_CELLS:
                    raise fail("image", f"{img.width} x {img.height} pixels is too large",
                               [img.width, img.height], too_large)  # fmt: skip
                data = _channels(img)
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise fail("image", f"{str(picture)!r} is too large ({exc})", str(picture),
                   too_large) from None  # fmt: skip
    except (UnidentifiedImageError, OSError) as exc:
        raise fail("image", f"cannot read {str(picture)!r}: {exc}", str(picture),
                   "a PGM or PNG image") from None  # fmt: skip
    if data.ndim not in (2, 3) or data.size == 0:
        raise fail("image", f"{str(picture)!r} has no pixels", str(picture), "a non-empty image")
    return data


def _channels(img: Any) -> np.ndarray:
    """The pixels of the PIL image ``img`` on the 0-255 scale: a 1-bit image as 0 and 255, a
    16-bit one (Pillow's ``I`` modes, 0-65535) scaled by 255 / 65535, a palette expanded
    (with an alpha channel only where the palette has a transparent entry)."""
    mode = img.mode
    if mode == "1":
        img = img.convert("L")
    elif mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
    elif mode == "PA":
        img = img.convert("RGBA")
    elif mode.startswith("I"):
        return np.asarray(img, dtype=float) * (255.0 / 65535.0)
    elif mode == "F":
        img = img.convert("L")
    return np.asarray(img)


def _merge(blocked: np.ndarray) -> list[shapely.Polygon]:
    """The blocked cells as polygons in cell units (x to the right, y up, row 0 on top):
    every row's runs of blocked cells as boxes, their union."""
    rows = blocked.shape[0]
    boxes = []
    padded = np.zeros((rows, blocked.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = blocked
    change = np.diff(padded, axis=1)
    for r in range(rows):
        starts = np.flatnonzero(change[r] == 1)
        ends = np.flatnonzero(change[r] == -1)
        top = rows - r
        boxes += [shapely.box(a, top - 1, b, top) for a, b in zip(starts, ends, strict=True)]
    if not boxes:
        return []
    merged = shapely.union_all(boxes, grid_size=1.0)  # exact: the corners are whole cells
    merged = shapely.simplify(merged, 0.0)  # drop the collinear vertices of the cell edges
    parts = list(shapely.get_parts(merged))
    return [p for p in parts if isinstance(p, shapely.Polygon) and not p.is_empty]


def _number(value: object, key: str, fail: Any) -> float:
    if isinstance(value, str):  # YAML 1.1 reads 5e-2 (no dot) as text; ROS reads a number
        with contextlib.suppress(ValueError):
            value = float(value.strip())
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise fail(key, f"expected a number, got {value!r}", value, "a finite number")
    number = float(value)
    if not math.isfinite(number):
        raise fail(key, f"{value!r} is not finite", value, "a finite number")
    return number
