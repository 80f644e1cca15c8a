"""The planner's inputs, checked: poses, direction, clearance, time limit, seed; and the
start and goal held against the map (inside it, every body clear of every obstacle)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.planning.steer import DIRECTIONS

#: The longest search allowed [s].
MAX_TIME = 3600.0


def _plain(value: object) -> str:
    return repr(value.item() if isinstance(value, np.generic) else value)


def pose(value: object, field: str) -> tuple[float, float, float]:
    """A pose ``(x, y, heading)``: three finite numbers [m, m, rad]."""
    allowed = "three finite numbers x, y, heading [m, m, rad]"
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        raise MecatrailError(f"{field}: {_plain(value)} is not a pose x, y, heading",
                             field=field, value=value, allowed=allowed)  # fmt: skip
    items = list(value)
    if len(items) != 3 or any(isinstance(v, bool) or not isinstance(
            v, int | float | np.integer | np.floating) for v in items):  # fmt: skip
        raise MecatrailError(f"{field}: {_plain(items)} is not a pose x, y, heading",
                             field=field, value=items, allowed=allowed)  # fmt: skip
    out = tuple(float(v) for v in items)
    if not all(math.isfinite(v) for v in out):
        raise MecatrailError(f"{field}: {list(out)} is not finite", field=field, value=list(out),
                             allowed=allowed)  # fmt: skip
    return out[0], out[1], out[2]


def direction(value: object) -> str:
    """One of :data:`~mecatrail.planning.steer.DIRECTIONS`."""
    if value not in DIRECTIONS:
        raise MecatrailError(f"direction: {_plain(value)} is not one of {', '.join(DIRECTIONS)}",
                             field="direction", value=value,
                             allowed=", ".join(DIRECTIONS))  # fmt: skip
    return str(value)


def positive(value: object, field: str, *, zero: bool = False, top: float = math.inf) -> float:
    """A finite number > 0 (``>= 0`` with ``zero``), at most ``top``."""
    allowed = f"a number {'>=' if zero else '>'} 0" + (f" and <= {top:g}" if top < math.inf else "")
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise MecatrailError(f"{field}: {_plain(value)} is not a number", field=field,
                             value=value, allowed=allowed)  # fmt: skip
    x = float(value)
    if not math.isfinite(x) or x < 0 or (x == 0 and not zero) or x > top:
        raise MecatrailError(f"{field}: {x:g} must be {allowed}", field=field, value=x,
                             allowed=allowed)  # fmt: skip
    return x


def seed(value: object) -> int:
    """A non-negative integer seed."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or int(value) < 0:
        raise MecatrailError(f"seed: {_plain(value)} is not an integer >= 0", field="seed",
                             value=value, allowed="an integer >= 0")  # fmt: skip
    return int(value)


def distinct(start: tuple[float, float, float], goal: tuple[float, float, float]) -> None:
    """Refuse a goal that is the start (nothing to plan): the same point and heading."""
    turn = abs(math.remainder(goal[2] - start[2], 2 * math.pi))
    if math.hypot(goal[0] - start[0], goal[1] - start[1]) < 1e-9 and turn < 1e-9:
        raise MecatrailError(
            f"goal: ({goal[0]:g}, {goal[1]:g}, {goal[2]:g}) is the start; there is nothing to plan",
            field="goal",
            value=list(goal),
            allowed="a pose other than the start",
        )


def inside(where: str, p: tuple[float, float, float], bounds: tuple[float, ...]) -> None:
    """Refuse a pose outside the map's bounds."""
    x0, y0, x1, y1 = bounds
    if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
        raise MecatrailError(
            f"{where}: ({p[0]:g}, {p[1]:g}) is outside the map, which spans x {x0:g} to "
            f"{x1:g} m, y {y0:g} to {y1:g} m",
            field=where,
            value=[p[0], p[1]],
            allowed=f"x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}]",
        )


def clear(where: str, placed: dict[str, shapely.Polygon], world: object, clearance: float) -> None:
    """Refuse a pose where a body's placed outline comes closer than ``clearance`` to an
    obstacle or the walls, naming the body and the obstacle."""
    for body, polygon in placed.items():
        distance, name, point = world.nearest(polygon)  # type: ignore[attr-defined]
        if distance < clearance:
            what = "collides with" if distance <= 0 else f"is {distance:.3g} m from"
            raise MecatrailError(
                f"{where}: body {body} {what} {name} near ({point[0]:.3g}, {point[1]:.3g}); "
                f"it must keep the clearance {clearance:g} m",
                field=where,
                value=body,
                allowed=f"every body at least {clearance:g} m from every obstacle",
            )
