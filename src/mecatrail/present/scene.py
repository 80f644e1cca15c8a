r"""What the viewer draws, as data: the train's outlines from its geometry, the samples,
the names, units and plot choices, checked.

Each body's outline, wheels and roller stripes come from
:func:`mecatrail.present.topview.shapes` in the body's frame (xi forward, eta left); the
page places them at :math:`(x, y)` turned by the body's heading, a trailer's heading being
:math:`\chi = \psi + \sum_k \alpha_k` (eq. 24). The hitch joint Q lies ``b_front`` behind
the front body's reference point (eq. 23). The samples go into the page as float64, so
nothing is rounded.
"""

from __future__ import annotations

import base64
import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.geometry import WheelKind
from mecatrail.present.plotting import unit
from mecatrail.present.style import COLORS
from mecatrail.present.topview import body_names, shapes
from mecatrail.simulation.trajectory import Trajectory

if TYPE_CHECKING:
    from mecatrail.world.maps import WorldMap

#: Colours of the time plots' curves, in order.
PALETTE = ("#1f4e9c", "#d1495b", "#2a9d8f", "#e9a03b", "#6a4c93", "#3a86ff", "#8d6e63")

#: Units of extra columns other commands write (dynamics: energy, power, torques).
EXTRA_UNITS = {"T": "J", "P": "W"}


def _points(array: np.ndarray) -> list[list[float]]:
    return [[round(float(x), 12), round(float(y), 12)] for x, y in np.asarray(array)]


def _bodies(trajectory: Trajectory) -> tuple[list[dict[str, object]], float]:
    """Each body's outline in its frame, from the geometry; how far any part reaches [m]."""
    train = trajectory.train
    values = {symbol(p.name): p.value for p in train.parameters}
    result: list[dict[str, object]] = []
    reach = 0.0
    for k, (body, shape, label) in enumerate(
        zip(train.bodies, shapes(train), body_names(train), strict=True)
    ):
        stripes = [_points(s) for s in shape.stripes]
        for wheel in body.wheels:  # omni rollers: across the wheel (roller angle 0)
            if wheel.kind is WheelKind.OMNI:
                xi, eta, radius, heading = (
                    float(e.subs(values)) for e in (*wheel.position, wheel.radius, wheel.heading)
                )
                across = heading + math.pi / 2
                centre = np.array([xi, eta])
                d = 0.3 * radius * np.array([math.cos(across), math.sin(across)])
                along = np.array([math.cos(heading), math.sin(heading)])
                stripes += [
                    _points(np.array([centre - d, centre + d]) + f * radius * along)
                    for f in (-0.55, 0.0, 0.55)
                ]
        reach = max(reach, float(np.hypot(*shape.hull.T).max()))
        result.append(
            {
                "name": body.name,
                "label": label,
                "x": body.position[0],
                "y": body.position[1],
                "angle": body.heading if k == 0 else train.hitches[k - 1].angle,
                "heading": body.heading,
                "color": COLORS[k % len(COLORS)],
                "hull": _points(shape.hull),
                "wheels": [_points(w) for w in shape.wheels],
                "stripes": stripes,
            }
        )
    return result, reach


def _finite(name: str, t: np.ndarray, values: np.ndarray) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        raise MecatrailError(
            f"viewer: column {name!r} is {values[k]} at t = {t[k]:g} s (row {k + 1}); "
            "every value must be a finite number",
            field=name,
            value=float(values[k]),
            allowed="finite numbers",
        )


def thin(
    trajectory: Trajectory,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None,
    every: int,
) -> tuple[Trajectory, dict[str, np.ndarray]]:
    """Every ``every``-th sample of ``trajectory`` and of ``extras``, the last one always
    kept (a smaller page for a long run)."""
    n = trajectory.t.size
    rows = np.unique(np.r_[np.arange(0, n, max(int(every), 1)), n - 1]) if n else np.arange(0)
    thinned = dataclasses.replace(
        trajectory, t=trajectory.t[rows], q=trajectory.q[rows], qdot=trajectory.qdot[rows]
    )
    return thinned, {name: np.asarray(v)[rows] for name, v in (extras or {}).items()}


def _default_plots(trajectory: Trajectory) -> list[str]:
    train = trajectory.train
    angles = [h.angle for h in train.hitches] or [train.bodies[0].heading]
    return [*angles, *(w.name + DOT for w in train.bodies[0].wheels)]


def spec(
    trajectory: Trajectory,
    *,
    columns: Sequence[str] | None = None,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None = None,
    reference: tuple[Sequence[float], Sequence[float]] | None = None,
    hitch_limit: float | None = None,
    title: str | None = None,
    map: WorldMap | None = None,
) -> dict[str, object]:
    """The data the page reads (see :func:`render`), as a JSON-ready dictionary; a ``map``
    as its obstacles' rings and the walls' (:func:`mecatrail.present.mapview.map_rings`)."""
    t = trajectory.t
    if t.size == 0:
        raise MecatrailError("viewer: the trajectory has no samples", field="t", value=0)
    extras = dict(extras or {})
    table = [t, *trajectory.q.T, *trajectory.qdot.T]
    names = list(trajectory.columns)
    for name, values in extras.items():
        if name in names:
            raise MecatrailError(
                f"viewer: extra column {name!r} is already a column of the train", field=name
            )
        array = np.asarray(values, dtype=float)
        if array.shape != t.shape:
            raise MecatrailError(
                f"viewer: extra column {name!r} has {array.size} values for {t.size} samples",
                field=name,
                value=array.size,
                allowed=f"{t.size} values",
            )
        names.append(name)
        table.append(array)
    for name, values in zip(names, table, strict=True):
        _finite(name, t, values)
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise MecatrailError(
            f"viewer: times must increase; t = {t[k]:g} s at row {k + 1} follows {t[k - 1]:g} s",
            field="t",
            value=float(t[k]),
            allowed="strictly increasing times",
        )
    plots = list(_default_plots(trajectory) if columns is None else columns)
    for name in plots:
        if name not in names[1:]:
            raise unknown_name("--columns", name, names[1:])
    if hitch_limit is not None and not (math.isfinite(hitch_limit) and hitch_limit > 0):
        raise MecatrailError(
            f"viewer: hitch limit {hitch_limit!r} rad must be a positive number",
            field="hitch_limit",
            value=hitch_limit,
            allowed="a positive angle [rad]",
        )
    ref = None
    if reference is not None:
        rx, ry = (np.asarray(a, dtype=float) for a in reference)
        if rx.shape != ry.shape or rx.ndim != 1 or rx.size < 2:
            raise MecatrailError(
                f"viewer: reference path needs x and y of equal length >= 2 "
                f"(got {rx.size} and {ry.size})",
                field="reference",
            )
        _finite("reference x", np.arange(rx.size, dtype=float), rx)
        _finite("reference y", np.arange(ry.size, dtype=float), ry)
        ref = {"x": rx.tolist(), "y": ry.tolist()}
    bodies, reach = _bodies(trajectory)
    train = trajectory.train
    units = {n: unit(trajectory, n) for n in (*trajectory.coordinates, *trajectory.rates)}
    units |= {b["heading"]: "rad" for b in bodies[1:]}  # type: ignore[misc]
    units |= {n: EXTRA_UNITS.get(n, "N m" if n.startswith("tau") else "") for n in extras}
    data = np.ascontiguousarray(np.vstack(table), dtype="<f8")
    numbers = {symbol(p.name): p.value for p in train.parameters}
    return {
        "title": title or train.name or "train",
        "samples": int(t.size),
        "columns": names,
        "coordinates": list(trajectory.coordinates),
        "rates": list(trajectory.rates),
        "extras": list(extras),
        "units": units,
        "plots": plots,
        "data": base64.b64encode(data.tobytes()).decode("ascii"),
        "bodies": bodies,
        "reach": reach,
        "hitches": [
            {
                "angle": h.angle,
                "b_front": float(h.b_front.subs(numbers)),
                "b_rear": float(h.b_rear.subs(numbers)),
            }
            for h in train.hitches
        ],
        "hitchAngles": [h.angle for h in train.hitches],
        "hitchLimit": hitch_limit,
        "reference": ref,
        "palette": list(PALETTE),
        "map": None if map is None else _map(map),
    }


def _map(world: WorldMap) -> dict[str, object]:
    """The map's rings as lists of points [m]: ``obstacles`` (each ``[exterior, *holes]``)
    and ``walls`` (or ``None``)."""
    from mecatrail.present.mapview import map_rings

    obstacles, walls = map_rings(world)
    return {
        "obstacles": [[_points(r) for r in rings] for rings in obstacles],
        "walls": None if walls is None else [_points(r) for r in walls],
    }
