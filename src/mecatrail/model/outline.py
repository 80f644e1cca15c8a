"""A body's outline: the closed polygon it covers seen from above, in its own frame.

The outline is data of the model layer (no Shapely here; :mod:`mecatrail.world.outlines`
turns it into geometry). Points are ``(xi, eta)`` in the body frame (xi forward, eta to the
left) [m], measured from the body's reference point (``C`` for the lead body, the axle
centre ``S``, ``S1``, ... for a trailer). A body without an outline gets the *derived* one
(:func:`derived`): the rectangle that holds every wheel's footprint, each wheel a disc of
its radius about its centre, i.e. the wheel centres' bounding box grown by the largest
wheel radius on every side.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from mecatrail.core.errors import MecatrailError
from mecatrail.core.limits import MAX_LENGTH, MIN_SIZE

__all__ = ["Outline", "derived", "polygon", "rectangle"]

Point = tuple[float, float]

#: At most this many vertices in one outline.
MAX_VERTICES = 500


@dataclass(frozen=True)
class Outline:
    """A closed simple polygon in a body's frame.

    Attributes
    ----------
    points
        The vertices ``(xi, eta)`` [m] from the body's reference point, in order, the ring
        closed implicitly (the last vertex joins the first; a repeated first vertex at the
        end is dropped). At least three, no two edges crossing, a positive area.
    derived
        ``True`` when derived from the wheels (:func:`derived`), ``False`` when given.
    """

    points: tuple[Point, ...]
    derived: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", check_points(self.points, "outline.polygon"))

    @property
    def area(self) -> float:
        """The enclosed area [m^2] (shoelace formula, ``|sum x_i y_{i+1} - x_{i+1} y_i| / 2``)."""
        return abs(_signed_area(self.points))

    @property
    def reach(self) -> float:
        """The largest distance of a vertex from the reference point [m]."""
        return max(math.hypot(x, y) for x, y in self.points)


def rectangle(
    length: float, width: float, center: Sequence[float] = (0.0, 0.0), *, field: str = "outline"
) -> Outline:
    """The rectangle ``length`` along xi by ``width`` along eta [m], its centre at
    ``center = (xi, eta)`` from the reference point; corners counter-clockwise from the
    front left."""
    length = _number(length, f"{field}.length")
    width = _number(width, f"{field}.width")
    for name, value in (("length", length), ("width", width)):
        if not MIN_SIZE <= value <= MAX_LENGTH:
            raise MecatrailError(
                f"{field}.{name}: {value:g} m is not a size in [{MIN_SIZE:g}, {MAX_LENGTH:g}] m",
                field=f"{field}.{name}",
                value=value,
                allowed=f"a length in [{MIN_SIZE:g}, {MAX_LENGTH:g}] m",
            )
    centre = tuple(center)
    if len(centre) != 2:
        raise MecatrailError(
            f"{field}.center: expected [xi, eta], got {len(centre)} entries",
            field=f"{field}.center",
            value=list(centre),
            allowed="[xi, eta] in metres",
        )
    cx, cy = (_number(c, f"{field}.center") for c in centre)
    a, b = length / 2, width / 2
    corners = ((cx + a, cy + b), (cx - a, cy + b), (cx - a, cy - b), (cx + a, cy - b))
    return Outline(corners)


def polygon(points: Sequence[Sequence[float]], *, field: str = "outline.polygon") -> Outline:
    """The polygon through ``points = [(xi, eta), ...]`` [m], checked (:func:`check_points`)."""
    return Outline(check_points(points, field))


def derived(wheels: Sequence[tuple[float, float, float]]) -> Outline:
    """The default outline from the wheels ``(xi, eta, radius)`` [m]: the rectangle
    ``[min xi - R, max xi + R] x [min eta - R, max eta + R]`` with ``R`` the largest
    radius, which holds each wheel's disc of radius ``R`` about its centre."""
    if not wheels:
        raise MecatrailError(
            "outline: a body without wheels needs an outline", field="outline",
            allowed="an outline (length and width, or polygon)",
        )  # fmt: skip
    radius = max(r for _, _, r in wheels)
    xs = [x for x, _, _ in wheels]
    ys = [y for _, y, _ in wheels]
    x0, x1 = min(xs) - radius, max(xs) + radius
    y0, y1 = min(ys) - radius, max(ys) + radius
    return Outline(((x1, y1), (x0, y1), (x0, y0), (x1, y0)), derived=True)


def check_points(points: object, field: str) -> tuple[Point, ...]:
    """``points`` as a tuple of float pairs, refused unless they make a closed simple
    polygon: at least three distinct vertices, every coordinate a finite number within the
    length limit, a positive area, no two edges meeting except neighbours at their shared
    vertex."""
    if isinstance(points, str | bytes) or not isinstance(points, Sequence):
        raise MecatrailError(
            f"{field}: expected an array of [xi, eta] points, got {points!r}",
            field=field, value=points, allowed="an array of at least 3 [x, y] points",
        )  # fmt: skip
    result: list[Point] = []
    for k, point in enumerate(points):
        where = f"{field}[{k}]"
        if isinstance(point, str | bytes) or not isinstance(point, Sequence) or len(point) != 2:
            raise MecatrailError(
                f"{where}: expected a point [x, y], got {point!r}",
                field=where, value=point, allowed="a point [x, y] of two numbers",
            )  # fmt: skip
        x, y = (_number(c, where) for c in point)
        result.append((x, y))
    if len(result) > 1 and result[0] == result[-1]:
        result.pop()
    if len(result) > MAX_VERTICES:
        raise MecatrailError(
            f"{field}: {len(result)} vertices, more than {MAX_VERTICES}",
            field=field, value=len(result), allowed=f"at most {MAX_VERTICES} vertices",
        )  # fmt: skip
    if len(result) < 3:
        raise MecatrailError(
            f"{field}: {len(result)} distinct points do not make a closed polygon",
            field=field, value=[list(p) for p in result], allowed="at least 3 [x, y] points",
        )  # fmt: skip
    flat = all(_orient(result[0], result[1], p) == 0 for p in result[2:])
    crossing = None if flat else _crossing(result)
    if crossing is not None:
        i, j = crossing
        raise MecatrailError(
            f"{field}: the polygon is self-intersecting (edge {i} from {list(result[i])} "
            f"crosses edge {j} from {list(result[j])})",
            field=field, value=[list(p) for p in result],
            allowed="a simple polygon (no edge crossing another)",
        )  # fmt: skip
    if abs(_signed_area(result)) <= MIN_SIZE**2:
        raise MecatrailError(
            f"{field}: the polygon {[list(p) for p in result][:6]} has no area",
            field=field, value=[list(p) for p in result],
            allowed="a polygon enclosing a positive area",
        )  # fmt: skip
    return tuple(result)


def _number(value: object, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise MecatrailError(
            f"{field}: expected a number, got {value!r}",
            field=field, value=value, allowed="a finite number in metres",
        )  # fmt: skip
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number) or abs(number) > MAX_LENGTH:
        raise MecatrailError(
            f"{field}: {value!r} is not a finite number within {MAX_LENGTH:g} m",
            field=field, value=value,
            allowed=f"a finite number in [-{MAX_LENGTH:g}, {MAX_LENGTH:g}] m",
        )  # fmt: skip
    return number


def _signed_area(points: Sequence[Point]) -> float:
    n = len(points)
    return 0.5 * sum(
        points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1]
        for i in range(n)
    )


def _orient(a: Point, b: Point, c: Point) -> float:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _on_segment(a: Point, b: Point, p: Point) -> bool:
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether the closed segments ``ab`` and ``cd`` share a point (orientation test)."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return (
        (o1 == 0 and _on_segment(a, b, c))
        or (o2 == 0 and _on_segment(a, b, d))
        or (o3 == 0 and _on_segment(c, d, a))
        or (o4 == 0 and _on_segment(c, d, b))
    )


def _crossing(points: Sequence[Point]) -> tuple[int, int] | None:
    """The first pair of edges ``(i, j)`` that meet though they are not neighbours (edge
    ``i`` runs from vertex ``i`` to ``i + 1``), or two neighbours that fold back onto each
    other; ``None`` for a simple polygon. Checks every pair: O(n^2), for outlines of a few
    dozen vertices (maps go through Shapely's validity check)."""
    n = len(points)
    for i in range(n):
        a, b = points[i], points[(i + 1) % n]
        for j in range(i + 1, n):
            c, d = points[j], points[(j + 1) % n]
            if j == i + 1 or (i == 0 and j == n - 1):
                shared, other_i, other_j = (b, a, d) if j == i + 1 else (a, b, c)
                # neighbours share a vertex; they must not overlap along a line
                if _orient(other_i, shared, other_j) == 0 and (
                    (other_i[0] - shared[0]) * (other_j[0] - shared[0])
                    + (other_i[1] - shared[1]) * (other_j[1] - shared[1])
                    > 0
                ):
                    return i, j
                continue
            if _meet(a, b, c, d):
                return i, j
    return None
