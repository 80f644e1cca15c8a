r"""Generic rank of a matrix of functions of the coordinates: the one rank helper.

Every count in the analysis is the *generic* rank of a matrix :math:`M(q)` whose entries are
analytic in the coordinates (the constraint system, the Pfaffian :math:`A(q)`, a wheel
layout, the vectors of a Lie-bracket closure). The rank is lower only on a set of measure
zero, so it is taken as the largest numeric rank over several random configurations:

.. math:: \operatorname{rank} M = \max_{k} \operatorname{rank}_\epsilon
    \bigl(M(q_k)\,D_k\bigr),

where :math:`D_k` scales each nonzero column of :math:`M(q_k)` to unit length (so metres
and radians, or a wheel angle and a position, weigh alike) and
:math:`\operatorname{rank}_\epsilon` counts the singular values above
:math:`\epsilon = 10^{-9}` of the largest. One point that happens to lie on the
lower-rank set cannot lower the answer; it could only be raised by rounding, which the
relative threshold guards against.

:func:`depends_on` asks the same kind of generic question of one expression: whether it
changes with a variable (symbolically first, then at random points; the Chaplygin test's
question, :mod:`mecatrail.analysis.chaplygin`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from mecatrail.core.symbols import symbol

if TYPE_CHECKING:
    from mecatrail.constraints.derive import Constraints

RANK_TOL = 1e-9
"""Singular values below this fraction of the largest count as zero."""

SEEDS = (1, 2, 3)
"""The seeds of the random configurations every generic rank is taken at."""


def generic_point(constraints: Constraints, seed: int | None = 1) -> dict[sp.Symbol, float]:
    """A generic configuration: random coordinates in (-pi, pi), the train's parameter
    values. ``seed=None`` draws a fresh point (a different one on every call)."""
    rng = np.random.default_rng(seed)
    point: dict[sp.Symbol, float] = {
        q: float(rng.uniform(-np.pi, np.pi)) for q in constraints.coordinates
    }
    point.update({symbol(p.name): p.value for p in constraints.train.parameters})
    return point


def generic_points(
    constraints: Constraints, seeds: Sequence[int] = SEEDS
) -> list[dict[sp.Symbol, float]]:
    """The configurations of :data:`SEEDS` (or ``seeds``), see :func:`generic_point`."""
    return [generic_point(constraints, seed) for seed in seeds]


def numeric_rank(matrix: np.ndarray) -> int:
    """Rank of one float matrix, columns scaled to unit length, singular values below
    :data:`RANK_TOL` of the largest counted as zero."""
    matrix = np.asarray(matrix, dtype=float)
    if matrix.size == 0:
        return 0
    if not np.all(np.isfinite(matrix)):
        from mecatrail.core.errors import MecatrailError

        raise MecatrailError("rank: the matrix has a non-finite entry at this configuration")
    norms = np.linalg.norm(matrix, axis=0)
    scaled = matrix / np.where(norms > 0, norms, 1.0)
    singular = np.linalg.svd(scaled, compute_uv=False)
    if singular[0] == 0:
        return 0
    return int(np.sum(singular > RANK_TOL * singular[0]))


def max_rank(
    samples: Sequence[np.ndarray],
    rows: Sequence[int] | None = None,
    columns: Sequence[int] | None = None,
) -> int:
    """The largest :func:`numeric_rank` of the samples (one matrix per configuration),
    optionally of the given rows and columns only."""
    best = 0
    for sample in samples:
        part = sample if rows is None else sample[list(rows), :]
        part = part if columns is None else part[:, list(columns)]
        best = max(best, numeric_rank(part))
    return best


def evaluate_at(matrix: sp.Matrix, points: Sequence[Mapping[sp.Symbol, float]]) -> list[np.ndarray]:
    """``matrix`` as floats at each point (symbols not in a point must not occur)."""
    if matrix.rows == 0 or matrix.cols == 0:
        return [np.zeros((matrix.rows, matrix.cols)) for _ in points]
    symbols = sorted(matrix.free_symbols, key=str)
    function = sp.lambdify(symbols, matrix, modules="numpy", docstring_limit=0)
    result = []
    for point in points:
        values = [float(point[s]) for s in symbols]
        result.append(np.array(function(*values), dtype=float).reshape(matrix.shape))
    return result


def generic_rank(matrix: sp.Matrix, points: Sequence[Mapping[sp.Symbol, float]]) -> int:
    """The generic rank of a symbolic ``matrix``: :func:`max_rank` over ``points``."""
    return max_rank(evaluate_at(matrix, points))


_DEPENDENCE_POINTS = 8
_DEPENDENCE_DIGITS = 40
_DEPENDENCE_TOL = 1e-20
#: The relative size of a derivative that double precision reports as a dependence.
_QUICK_TOL = 1e-6


@lru_cache(maxsize=4096)
def depends_on(expr: sp.Expr, variable: sp.Symbol) -> bool:
    r"""Whether ``expr`` changes with ``variable``.

    Decided in two steps. Symbolically: if ``variable`` is not among the free symbols of
    ``expr``, or :math:`\partial expr / \partial variable` is identically zero as SymPy
    writes it, the answer is no. Otherwise numerically, at 8 random points (every symbol
    uniform in (0.2, 1.3)) with 40-digit arithmetic: the answer is yes if the derivative
    exceeds :math:`10^{-20}` of ``max(1, |expr|)`` at any of them. An analytic derivative
    that is not identically zero vanishes only on a set of measure zero, so a false
    "independent" needs all 8 independent random points to land on it (probability zero),
    and terms that cancel leave residues near :math:`10^{-38}`, far below the threshold,
    so a false "depends" is implausible too.
    """
    if variable not in expr.free_symbols:
        return False
    derivative = sp.diff(expr, variable)
    if derivative == 0:
        return False
    rng = np.random.default_rng(7)
    symbols = sorted(expr.free_symbols | derivative.free_symbols, key=str)
    if _clearly_depends(expr, derivative, symbols):
        return True
    for _ in range(_DEPENDENCE_POINTS):
        point = {s: sp.Float(rng.uniform(0.2, 1.3), _DEPENDENCE_DIGITS) for s in symbols}
        # compared as multiprecision numbers: a coefficient beyond double range (an integer
        # of thousands of digits) would overflow to inf as a complex and compare false
        slope = sp.Abs(derivative.evalf(_DEPENDENCE_DIGITS, subs=point)).evalf(_DEPENDENCE_DIGITS)
        size = sp.Abs(expr.evalf(_DEPENDENCE_DIGITS, subs=point)).evalf(_DEPENDENCE_DIGITS)
        if not (isinstance(slope, sp.Float) and isinstance(size, sp.Float)):
            continue  # not a finite number here (a singular point): the other points decide
        if slope > _DEPENDENCE_TOL * max(sp.Float(1), size):
            return True
    return False


def _clearly_depends(expr: sp.Expr, derivative: sp.Expr, symbols: list[sp.Symbol]) -> bool:
    """A first look in double precision at the points of :func:`depends_on`: true if the
    derivative exceeds :data:`_QUICK_TOL` of ``max(1, |expr|)`` at one of them (a residue of
    terms that cancel stays near 1e-16 there, ten orders below); false when undecided (then
    the 40-digit test decides). Saves the slow multiprecision evaluation where the
    dependence is plain, as it is for most coefficients."""
    try:
        # no docstring: printing the expression into it costs as much as the function
        function = sp.lambdify(symbols, (derivative, expr), modules="math", docstring_limit=0)
    except (SyntaxError, TypeError, NameError, ValueError):
        # lambdify's own limits: an integer of more digits than Python prints
        # (sys.get_int_max_str_digits) raises ValueError; the 40-digit test decides then
        return False
    rng = np.random.default_rng(7)
    for _ in range(_DEPENDENCE_POINTS):
        point = [float(v) for v in rng.uniform(0.2, 1.3, len(symbols))]
        try:
            slope, size = (abs(complex(v)) for v in function(*point))
        except (ArithmeticError, ValueError, TypeError):
            return False
        if math.isfinite(slope) and math.isfinite(size) and slope > _QUICK_TOL * max(1.0, size):
            return True
    return False
