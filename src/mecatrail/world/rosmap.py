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
:math:`Y = y_0 + u\sin\theta + v\cos\theta`. The cells are merged into polygons, exactly
and in time linear in the boundary: each 4-connected component of blocked cells (SciPy's
``label``) is, if one cell, its box, else the faces that Shapely's ``polygonize`` forms from
its boundary (the cell edges between it and the rest, merged into straight runs, split at
the vertices where two of its cells meet only at a corner) that lie on blocked cells. A map
with more than ``max_runs`` (:data:`MAX_RUNS`) such runs is refused (too fragmented to merge
in reasonable time: a noise pattern, not a floor plan). The image's rectangle is the map's
walls (beyond it nothing is known).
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

__all__ = ["MAX_RUNS", "MODES", "occupancy", "read_ros_map"]

#: The modes of nav2's map files.
MODES = ("trinary", "scale", "raw")

_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
_MAX_CELLS = 64_000_000

#: The most boundary runs (straight runs of cell edges between blocked and free cells) a map
#: may have; more is refused (a 1000 x 1000 image of 50 % noise has 750000, a floor plan far
#: fewer).
MAX_RUNS = 1_000_000


def read_ros_map(path: str | Path, *, max_runs: int = MAX_RUNS) -> WorldMap:
    """The map described by the ROS map YAML file at ``path`` (module docstring).

    Parameters
    ----------
    path
        The map's YAML file.
    max_runs
        The most boundary runs of blocked cells accepted (:data:`MAX_RUNS`).

    Raises
    ------
    MecatrailError
        Naming the file and the key: YAML that does not parse, a missing ``image`` or
        ``resolution``, a resolution that is not positive, an origin that is not three
        finite numbers, thresholds outside [0, 1] or free above occupied, an unknown mode,
        an image that does not exist or cannot be read, a map with more than ``max_runs``
        boundary runs.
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
    count = _count_runs(blocked)
    if count > max_runs:
        raise fail("image", f"{count} boundary runs of blocked cells, more than {max_runs}: too "
                   "fragmented to merge (raise occupied_thresh / free_thresh, clean the image, "
                   "or pass max_runs)", count, f"at most {max_runs} runs")  # fmt: skip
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


def _boundary(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cell edges between ``mask`` (rows, columns) and the rest, and the grid vertices
    where two cells of ``mask`` meet only at a corner: ``(horizontal (rows + 1, columns),
    vertical (rows, columns + 1), corners (rows + 1, columns + 1))``, row 0 on top."""
    p = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2), dtype=bool)
    p[1:-1, 1:-1] = mask
    a, b, c, d = p[:-1, :-1], p[:-1, 1:], p[1:, :-1], p[1:, 1:]
    return p[:-1, 1:-1] != p[1:, 1:-1], p[1:-1, :-1] != p[1:-1, 1:], (a == d) & (b == c) & (a != b)


def _runs(edge: np.ndarray, corner: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The straight runs of ``edge`` (lines, n) along each line, split at ``corner``
    (lines, n + 1): ``(line, first, end)`` with the run covering ``[first, end]``."""
    before = np.zeros_like(edge)
    before[:, 1:] = edge[:, :-1]
    after = np.zeros_like(edge)
    after[:, :-1] = edge[:, 1:]
    line, first = np.nonzero(edge & (~before | corner[:, :-1]))
    _, last = np.nonzero(edge & (~after | corner[:, 1:]))
    return line, first, last + 1


def _count_runs(blocked: np.ndarray) -> int:
    """How many boundary runs the blocked cells have (as :func:`_merge` polygonises them):
    the edges that start a run, counted without listing them."""
    horizontal, vertical, corner = _boundary(blocked)
    total = 0
    for edge, at in ((horizontal, corner), (vertical.T, corner.T)):
        before = np.zeros_like(edge)
        before[:, 1:] = edge[:, :-1]
        total += int(np.count_nonzero(edge & (~before | at[:, :-1])))
    return total


def _faces(mask: np.ndarray) -> np.ndarray:
    """The polygons of the cells ``mask`` (rows, columns), in cell units (y up, row 0 on
    top): the faces ``polygonize`` forms from their boundary runs that lie on ``mask``."""
    rows = mask.shape[0]
    horizontal, vertical, corner = _boundary(mask)
    i, x0, x1 = _runs(horizontal, corner)
    j, r0, r1 = _runs(vertical.T, corner.T)
    ends = np.concatenate([
        np.stack([np.column_stack([x0, rows - i]), np.column_stack([x1, rows - i])], axis=1),
        np.stack([np.column_stack([j, rows - r0]), np.column_stack([j, rows - r1])], axis=1),
    ]).astype(float)  # fmt: skip
    faces = shapely.get_parts(shapely.polygonize(shapely.linestrings(ends)))
    inside = shapely.get_coordinates(shapely.point_on_surface(faces))
    column = np.floor(inside[:, 0]).astype(int)
    row = rows - 1 - np.floor(inside[:, 1]).astype(int)
    return np.asarray(faces[mask[row, column]])


def _merge(blocked: np.ndarray) -> list[shapely.Polygon]:
    """The blocked cells as polygons in cell units (x to the right, y up, row 0 on top):
    a lone cell as its box, every other 4-connected component as its :func:`_faces`."""
    from scipy import ndimage

    rows = blocked.shape[0]
    labels, count = ndimage.label(blocked)
    if count == 0:
        return []
    sizes = np.bincount(labels.ravel())
    r, c = np.nonzero(blocked & (sizes[labels] == 1))
    polygons = list(shapely.box(c, rows - 1 - r, c + 1, rows - r))
    for k, (down, across) in enumerate(ndimage.find_objects(labels), start=1):
        if sizes[k] > 1:
            faces = _faces(labels[down, across] == k)
            shift = np.array([across.start, rows - down.stop], dtype=float)
            polygons += list(shapely.transform(faces, lambda q, shift=shift: q + shift))
    return [p for p in polygons if isinstance(p, shapely.Polygon) and not p.is_empty]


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
