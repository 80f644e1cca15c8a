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


#: A parameter factor vanishes when ``|f(p)| <= _VANISH_TOL * s(p)`` (as
#: :func:`~mecatrail.analysis.factors.parameter_value`).
_VANISH_TOL = 1e-9


def singular_rows(
    factors: Sequence[tuple[str, str]], names: Sequence[str], values: np.ndarray
) -> np.ndarray:
    r"""Rows of ``values`` (parameters ``names``) where a parameter factor of :math:`G`
    vanishes: :math:`|f(p)| \le 10^{-9}\, s(p)` with :math:`s` the factor's scale
    (:func:`~mecatrail.analysis.singular.factor_scale`), so :math:`G` is undefined for every
    configuration (``l_C cos(delta) + rho sin(delta) = 0``); ``(N,)`` booleans."""
    bad = np.zeros(values.shape[0], dtype=bool)
    columns = {name: values[:, j] for j, name in enumerate(names)}
    for text, scale in factors:
        symbols, value, size = _factor(text, scale, tuple(names))
        args = [columns[str(s)] for s in symbols]
        f = np.broadcast_to(value(*args), bad.shape)
        s = np.broadcast_to(size(*args), bad.shape)
        bad |= ~(np.abs(f) > _VANISH_TOL * np.maximum(s, 1e-300))
    return bad


@lru_cache(maxsize=256)
def _factor(
    text: str, scale: str, names: tuple[str, ...]
) -> tuple[list[sp.Symbol], Callable[..., np.ndarray], Callable[..., np.ndarray]]:
    """A factor and its scale as NumPy functions of their parameters (names read as symbols,
    never as SymPy's functions: ``beta``, ``gamma``)."""
    local = {name: sp.Symbol(name) for name in names}
    expr, size = sp.sympify(text, locals=local), sp.sympify(scale, locals=local)
    symbols = sorted(expr.free_symbols | size.free_symbols, key=str)
    return (
        symbols,
        sp.lambdify(symbols, expr, modules=[np]),
        sp.lambdify(symbols, size, modules=[np]),
    )
