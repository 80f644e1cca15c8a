"""Checks of a batch's parameter rows: what :class:`~mecatrail.model.geometry.Train` checks
of one set of values, for every row at once."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import lru_cache

import numpy as np
import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train


def check_rows(train: Train, names: Sequence[str], values: np.ndarray) -> None:
    """Every row's lengths positive and roller angles in (-90 deg, 90 deg), as
    :class:`~mecatrail.geometry.Train` checks one set of values."""
    for j, name in enumerate(names):
        if train.parameter(name).unit == "m" and not (values[:, j] > 0).all():
            i = int(np.argmin(values[:, j] > 0))
            raise MecatrailError(
                f"parameter {name}: length {values[i, j]!r} m (row {i}) must be positive"
            )
    columns = {name: values[:, j] for j, name in enumerate(names)}
    for wheel in train.wheels:
        if wheel.roller_angle.is_number:
            continue
        symbols, angle = _angle(wheel.roller_angle)
        row_values = np.broadcast_to(angle(*(columns[str(s)] for s in symbols)), (values.shape[0],))
        bad = ~(np.abs(row_values) < np.pi / 2)
        if bad.any():
            i = int(np.argmax(bad))
            raise MecatrailError(
                f"wheel {wheel.name}: roller_angle {wheel.roller_angle} = {row_values[i]:g} rad "
                f"(row {i}) must lie in the open interval (-90 deg, 90 deg)"
            )


@lru_cache(maxsize=256)
def _angle(expr: sp.Expr) -> tuple[list[sp.Symbol], Callable[..., np.ndarray]]:
    """The symbols of a roller angle and the angle as a NumPy function of them (memoized:
    ``lambdify`` costs about a millisecond, more than a small batch). ``modules=[np]`` takes
    NumPy's namespace as it is; SymPy's ``"numpy"`` imports all of it, ``numpy.f2py``
    included, 0.1 s at a sweep's first chunk (issue 14)."""
    symbols = sorted(expr.free_symbols, key=str)
    return symbols, sp.lambdify(symbols, expr, modules=[np])
