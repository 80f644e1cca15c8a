"""Checked values of the geometry layer: expressions in parameter names, identifiers, and
values within the ranges of :mod:`mecatrail.core.limits`."""

from __future__ import annotations

import math
from typing import TypeAlias

import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import RESERVED, parse_expression
from mecatrail.core.limits import MAX_ANGLE, MAX_LENGTH, MIN_SIZE
from mecatrail.core.symbols import DOT, symbol

ExprLike: TypeAlias = "sp.Expr | float | int | str"

def _g(value: float) -> str:
    return f"{value:g}"


def allowed_range(unit: str, zero: bool | None = None) -> str:
    """The allowed values of a quantity of ``unit`` (``"m"``, ``"rad"``, ``""``), in words
    (``zero``: whether 0 is allowed; default: not for a length)."""
    zero = unit != "m" if zero is None else zero
    top = MAX_ANGLE if unit == "rad" else MAX_LENGTH
    if unit == "m" and not zero:
        return f"a length in [{_g(MIN_SIZE)}, {_g(top)}] m"
    return f"0 or a size in [{_g(MIN_SIZE)}, {_g(top)}]" + (f" {unit}" if unit else "")


def in_range(value: float, unit: str, zero: bool | None = None) -> bool:
    """Whether ``value`` lies in the range of ``unit`` (``zero``: whether 0 is allowed;
    default: not for a length)."""
    if not math.isfinite(value):
        return False
    size = abs(value)
    if size == 0:
        return unit != "m" if zero is None else zero
    if unit == "m" and value < 0:
        return False
    top = MAX_ANGLE if unit == "rad" else MAX_LENGTH
    return MIN_SIZE <= size <= top


def check_range(value: float, unit: str, what: str, field: str | None = None) -> None:
    """Refuse a ``value`` of ``unit`` outside its range, naming ``what`` and the range."""
    if in_range(value, unit):
        return
    shown = f"{value:g}" + (f" {unit}" if unit else "")
    raise MecatrailError(
        f"{what} {shown} is outside the allowed range: {allowed_range(unit)}",
        field=field,
        value=value,
        allowed=allowed_range(unit),
    )


def expr(value: ExprLike, where: str) -> sp.Expr:
    if isinstance(value, sp.Basic):
        if value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
            raise MecatrailError(f"{where}: value {value} is not finite")
        # the same name is the same (real) symbol everywhere, however the caller made it
        renamed = {s: symbol(s.name) for s in value.free_symbols if isinstance(s, sp.Symbol)}
        return sp.sympify(value).xreplace(renamed)
    return parse_expression(value, None, where)


def identifier(name: object, where: str) -> str:
    if not isinstance(name, str) or not name.isidentifier() or name.startswith("_"):
        raise MecatrailError(
            f"{where}: {name!r} is not a valid name (letters, digits and '_', "
            "not starting with a digit or '_')"
        )
    if name.endswith(DOT):
        raise MecatrailError(f"{where}: {name!r} may not end in {DOT!r} (reserved for rates)")
    if name in RESERVED:
        raise MecatrailError(
            f"{where}: {name!r} is a constant or function of the expression language "
            f"({', '.join(sorted(RESERVED))}), so an expression could not name it; choose "
            f"another name, e.g. {name + '_1'!r}",
            value=name,
            allowed="a name other than " + ", ".join(sorted(RESERVED)),
        )
    return name
