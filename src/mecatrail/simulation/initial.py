"""Initial states: a pose and hitch angles given, trailer positions from the hitches."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import sympy as sp

from mecatrail.constraints.derive import Constraints
from mecatrail.core.errors import MecatrailError, unknown_name

_HOLONOMIC_TOL = 1e-9


def initial_state(constraints: Constraints, values: Mapping[str, float]) -> np.ndarray:
    """The full coordinate vector from the values given.

    Coordinates not given start at 0, except trailer positions, which follow from the hitch
    closure (eq. 23). A trailer position that is given must agree with the closure to 1e-9 m.

    Raises
    ------
    MecatrailError
        For an unknown name, a value that is not finite, or a trailer position that breaks
        the hitch closure.
    """
    names = [str(q) for q in constraints.coordinates]
    for name, value in values.items():
        if name not in names:
            if name in constraints.train.derived_angles:
                angles = ", ".join(h.angle for h in constraints.train.hitches)
                raise MecatrailError(
                    f"initial value: {name!r} is a trailer heading, not a coordinate; give "
                    f"the hitch angle instead ({angles})"
                )
            raise unknown_name("initial value", name, names)
        if not math.isfinite(float(value)):
            raise MecatrailError(f"initial value {name}: {value!r} is not finite")
    point: dict[sp.Symbol, sp.Expr] = {
        s: sp.Float(v) for s, v in constraints.train.parameter_symbols.items()
    }
    hitched = constraints.hitched_positions
    for q in constraints.coordinates:
        if q not in hitched:
            point[q] = sp.Float(float(values.get(str(q), 0.0)))
    for q, expr in hitched.items():
        # one simultaneous replacement by numbers (xreplace), not subs: subs tries each of
        # the train's symbols in turn and took seconds for ten carts
        closed = float(expr.xreplace(point).evalf())
        if str(q) in values and abs(float(values[str(q)]) - closed) > _HOLONOMIC_TOL:
            raise MecatrailError(
                f"initial value {q}: {values[str(q)]!r} breaks the hitch closure (eq. 23), "
                f"which gives {q} = {closed!r}; leave it out or give that value"
            )
        point[q] = sp.Float(closed)
    return np.array([point[q] for q in constraints.coordinates], dtype=float)
