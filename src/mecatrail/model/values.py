"""Checked values of the geometry layer: expressions in parameter names, identifiers."""

from __future__ import annotations

from typing import TypeAlias

import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression
from mecatrail.core.symbols import DOT, symbol

ExprLike: TypeAlias = "sp.Expr | float | int | str"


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
    return name
