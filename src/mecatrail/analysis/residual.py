r"""The check that a solved :math:`G` satisfies the constraints: :math:`A(q)\,G(q) = 0`.

Each entry of :math:`A G` is compared with the size of its terms, the scale of its
rounding error in floats:

.. math:: \max_{ij} \frac{\bigl|\sum_k A_{ik}(q) G_{kj}(q)\bigr|}
    {\sum_k \|A_{ik}\|(q)\,\|G_{kj}\|(q)} \le 10^{-9},

where :math:`\|f\|` is the size of an entry's own terms (:func:`value_and_size`):
:math:`\|a \sin\delta - a\cos\delta\| = |a \sin\delta| + |a\cos\delta|`. With the plain
:math:`|A_{ik}|` instead, an entry that cancels to rounding noise at the train's values
(:math:`a(\sin\delta - \cos\delta)` at ``delta = pi/4`` in floats, 1e-17) made noise
relative to noise, and a right :math:`G` was refused.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy as sp

from mecatrail.analysis.rank import generic_point
from mecatrail.core.errors import MecatrailError

if TYPE_CHECKING:
    from mecatrail.analysis.kinematics import Kinematics

__all__ = ["CHECK_TOL", "check_solution", "relative_residual", "value_and_size"]

CHECK_TOL = 1e-9
"""The largest relative residual of :math:`A G` accepted."""

_FUNCTIONS: dict[Any, Any] = {
    sp.sin: math.sin, sp.cos: math.cos, sp.tan: math.tan, sp.exp: math.exp,
    sp.log: math.log, sp.asin: math.asin, sp.acos: math.acos, sp.atan: math.atan,
    sp.sinh: math.sinh, sp.cosh: math.cosh, sp.tanh: math.tanh, sp.Abs: abs,
    sp.atan2: math.atan2,
}  # fmt: skip


def check_solution(kinematics: Kinematics, seed: int | None = None) -> None:
    r"""Check that the admissible velocities satisfy every constraint, at a fresh point.

    The test of the module docstring at a random configuration ``q`` (a new one on every
    call unless ``seed`` is given), with :math:`A` the Pfaffian matrix of the constraints;
    entries whose terms are all zero are zero. The parameters take the train's values; where
    :math:`G` is undefined for those (a vanishing parameter factor, see
    :mod:`mecatrail.analysis.singular`), nearby random values instead.

    Raises
    ------
    MecatrailError
        If the residual is larger, or ``A G`` is not finite there.
    """
    constraints = kinematics.constraints
    rng = np.random.default_rng(seed)
    point = generic_point(constraints, int(rng.integers(2**32)))
    worst = relative_residual(constraints.expanded_pfaffian, kinematics.G, point)
    if not np.isfinite(worst):
        # G undefined at the train's parameter values (a vanishing parameter factor, which
        # mecatrail.analysis.singular reports): the identity holds for all values, so check
        # it at nearby random ones instead
        for s in constraints.parameter_symbols:
            point[s] = point[s] * float(rng.uniform(0.8, 1.2)) + float(rng.uniform(0.05, 0.2))
        worst = relative_residual(constraints.expanded_pfaffian, kinematics.G, point)
    if not worst <= CHECK_TOL:
        at = ", ".join(f"{q}={point[q]:.17g}" for q in constraints.coordinates)
        raise MecatrailError(
            f"kinematics: the solved G violates the constraints: A G has relative size "
            f"{worst:.3g} (allowed 1e-9) at {at}",
            field="G",
            value=worst,
            allowed="A(q) G(q) = 0 to 1e-9 relative",
        )


def relative_residual(a: sp.Matrix, g: sp.Matrix, point: dict[sp.Symbol, float]) -> float:
    """The largest entry of ``|A G|`` relative to the size of its terms (``inf`` if not
    finite)."""
    memo: dict[sp.Basic, tuple[float, float]] = {}
    a_value, a_size, g_value, g_size = (
        np.zeros(a.shape), np.zeros(a.shape), np.zeros(g.shape), np.zeros(g.shape)
    )  # fmt: skip
    for matrix, value, size in ((a, a_value, a_size), (g, g_value, g_size)):
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                value[i, j], size[i, j] = value_and_size(matrix[i, j], point, memo)
    with np.errstate(all="ignore"):
        product, size = np.abs(a_value @ g_value), a_size @ g_size
    if not (np.all(np.isfinite(product)) and np.all(np.isfinite(size))):
        return float("inf")
    relative = np.divide(product, size, out=np.zeros_like(product), where=size > 0)
    return float(relative.max(initial=0.0))


def value_and_size(
    expr: sp.Basic,
    point: dict[sp.Symbol, float],
    memo: dict[sp.Basic, tuple[float, float]] | None = None,
) -> tuple[float, float]:
    r"""An expression's value at ``point`` and the size of its terms there, in floats.

    .. math:: \|f_1 + f_2\| = \|f_1\| + \|f_2\|, \quad \|f_1 f_2\| = \|f_1\|\,\|f_2\|,
        \quad \|f^n\| = \|f\|^n \ (n > 0), \quad \|f\| = |f| \text{ else}

    (a function application, a reciprocal, a symbol or a number is its absolute value):
    an upper bound on the value's size and the scale of its rounding error. NaN where the
    value is undefined (a division by zero, a logarithm of a negative number)."""
    memo = {} if memo is None else memo
    found = memo.get(expr)
    if found is not None:
        return found
    try:
        result = _evaluate(expr, point, memo)
    except (ZeroDivisionError, ValueError, OverflowError, TypeError):
        result = (math.nan, math.nan)
    memo[expr] = result
    return result


def _evaluate(
    expr: sp.Basic, point: dict[sp.Symbol, float], memo: dict[sp.Basic, tuple[float, float]]
) -> tuple[float, float]:
    """One step of :func:`value_and_size`."""
    if isinstance(expr, sp.Symbol):
        value = float(point[expr])
        return value, abs(value)
    if expr.is_number and not expr.free_symbols and not isinstance(expr, sp.Add | sp.Mul):
        value = float(expr)
        return value, abs(value)
    parts = [value_and_size(arg, point, memo) for arg in expr.args]
    if isinstance(expr, sp.Add):
        return math.fsum(v for v, _ in parts), math.fsum(s for _, s in parts)
    if isinstance(expr, sp.Mul):
        return math.prod(v for v, _ in parts), math.prod(s for _, s in parts)
    if isinstance(expr, sp.Pow):
        (base, base_size), (exponent, _) = parts
        value = base**exponent
        if isinstance(value, complex):
            return math.nan, math.nan
        if expr.exp.is_Integer and expr.exp > 0:
            return value, base_size**exponent
        return value, abs(value)
    function = _FUNCTIONS.get(expr.func)
    if function is None:
        head: Any = expr.func
        value = float(head(*(sp.Float(v) for v, _ in parts)))
    else:
        value = float(function(*(v for v, _ in parts)))
    return value, abs(value)
