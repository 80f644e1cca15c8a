"""Checks of a whole train: names used once, every geometric quantity a real number of the
right sign, every body with wheels. Each error carries the field it is about as a path
(``bodies[1].wheels[0].radius``, ``hitches[0].b_rear``, ``parameters.R_C``), which train files
turn into a line number."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.limits import MAX_ANGLE, MAX_LENGTH
from mecatrail.model.values import allowed_range, in_range

if TYPE_CHECKING:
    import sympy as sp

    from mecatrail.model.geometry import Train

#: Wheel quantities by label, with the key of the field they come from.
_WHEEL_KEYS = {
    "position xi": "position",
    "position eta": "position",
    "radius": "radius",
    "roller_angle": "roller_angle",
    "heading": "heading",
}


def _names(train: Train) -> Iterator[tuple[str, str]]:
    """Every name a train defines, with the field that defines it."""
    for k, body in enumerate(train.bodies):
        yield f"x_{body.name}", f"bodies[{k}].name"
        yield f"y_{body.name}", f"bodies[{k}].name"
        if k == 0:
            yield body.heading, f"bodies[{k}].heading"
        else:
            yield train.hitches[k - 1].angle, f"hitches[{k - 1}].angle"
        for j, wheel in enumerate(body.wheels):
            yield wheel.name, f"bodies[{k}].wheels[{j}].name"
    for k, body in enumerate(train.bodies[1:], 1):
        yield body.heading, f"bodies[{k}].heading"


def _quantities(train: Train) -> Iterator[tuple[str, str, sp.Expr, str]]:
    """``(label, field, expression, kind)`` of every geometric quantity."""
    for k, body in enumerate(train.bodies):
        for j, wheel in enumerate(body.wheels):
            for label, expr in wheel.expressions().items():
                kind = {"radius": "length", "roller_angle": "roller"}.get(label, "any")
                where = f"body {body.name}: wheel {wheel.name}: {label}"
                yield where, f"bodies[{k}].wheels[{j}].{_WHEEL_KEYS[label]}", expr, kind
    for k, hitch in enumerate(train.hitches):
        yield f"hitch {hitch.angle}: b_front", f"hitches[{k}].b_front", hitch.b_front, "nonnegative"
        yield f"hitch {hitch.angle}: b_rear", f"hitches[{k}].b_rear", hitch.b_rear, "length"


def check_train(train: Train) -> None:
    """Refuse a train whose names clash or whose geometry is not a real one.

    Raises
    ------
    MecatrailError
        With ``field`` the path of the offending field.
    """
    index = {p.name for p in train.parameters}
    seen: set[str] = set()
    for name, where in _names(train):
        if name in seen:
            raise MecatrailError(
                f"train: the name {name!r} is used twice", field=where, value=name,
                allowed="names used once",
            )  # fmt: skip
        if name in index:
            raise MecatrailError(
                f"train: {name!r} is both a coordinate and a parameter", field=where, value=name
            )
        seen.add(name)
    values = train.parameter_symbols
    for label, where, expr, kind in _quantities(train):
        _check_quantity(label, where, expr, kind, values, index)
    for k, body in enumerate(train.bodies):
        if not body.wheels:
            raise MecatrailError(
                f"body {body.name}: wheels is empty; a body needs wheels",
                field=f"bodies[{k}].wheels",
                allowed="at least one wheel",
            )


def _check_quantity(
    label: str,
    where: str,
    expr: sp.Expr,
    kind: str,
    values: dict[sp.Symbol, float],
    index: set[str],
) -> None:
    unknown = sorted(str(s) for s in expr.free_symbols if s not in values)
    if unknown:
        error = unknown_name(f"{label} ({expr})", unknown[0], index)
        error.field = where
        raise error
    try:
        number = float(expr.subs(values))
    except (TypeError, OverflowError):
        raise MecatrailError(f"{label}: {expr} is not a real number", field=where) from None
    problem = None
    unit = "rad" if kind == "roller" or label.endswith("heading") else "m"
    if not math.isfinite(number):
        problem, allowed = f"{expr} = {number} is not finite", "a finite number"
    elif kind == "length" and number <= 0:
        problem, allowed = f"{expr} = {number:g} m must be positive", "a positive length"
    elif kind == "nonnegative" and number < 0:
        problem, allowed = f"{expr} = {number:g} m must not be negative", "a length >= 0"
    elif kind == "roller" and not abs(number) < math.pi / 2:
        problem = (
            f"{expr} = {number:g} rad ({math.degrees(number):g} deg) must lie in the open "
            "interval (-90 deg, 90 deg)"
        )
        allowed = "(-90 deg, 90 deg)"
    elif kind == "length" and not in_range(number, unit):
        allowed = allowed_range(unit)
        problem = f"{expr} = {number:g} {unit} is outside the allowed range: {allowed}"
    elif abs(number) > (MAX_ANGLE if unit == "rad" else MAX_LENGTH):
        # a position, offset, heading or roller angle: any sign, 0 or tiny (the same as 0
        # to the derivation), but not beyond the largest size
        allowed = f"a size of at most {MAX_ANGLE if unit == 'rad' else MAX_LENGTH:g} {unit}"
        problem = f"{expr} = {number:g} {unit} is outside the allowed range: {allowed}"
    if problem is not None:
        raise MecatrailError(f"{label}: {problem}", field=where, value=number, allowed=allowed)
