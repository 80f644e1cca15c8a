r"""The factors of the denominators of :math:`G`: where the admissible velocities are
undefined.

Each entry of :math:`G` is rational in the coordinates' sines and cosines and in the
parameters; its denominator is factored (tangents written as sines over cosines, multiple
angles expanded) into irreducible factors. A factor in the coordinates vanishes on singular
*configurations*; a factor in the parameters only vanishes for singular *geometries*.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train

_VANISH_TOL = 1e-9

FACTOR_OPS = 3000
"""The largest entry of :math:`G` (in SymPy operations) whose denominator is factored; a
larger one is left unsearched and reported so (see :func:`search`)."""

FACTOR_WORK = 30_000
"""The total size (SymPy operations) of the entries the search factors; the entries left when
it is reached are reported unsearched. A count, not seconds, so the same train gets the same
factors on any machine (the three-cart train's ``G`` has 3871 operations in all)."""

GUARD = 600.0
"""Seconds after which the search stops whatever its count (a last resort against a step that
runs away inside SymPy); the entries left are reported unsearched and the result is
:attr:`Search.clocked`, never cached."""


@dataclass(frozen=True)
class Factor:
    """A factor of a denominator of :math:`G`; :math:`G` is undefined where it is zero.

    Attributes
    ----------
    expr
        The factor, in coordinates and parameters.
    coordinates
        The coordinates it depends on; empty if it depends on parameters only.
    rates
        The generalized velocities whose row of :math:`G` has it in a denominator.
    value
        For a parameter factor, its value at the train's parameter values; else ``None``.
    """

    expr: sp.Expr
    coordinates: tuple[str, ...]
    rates: tuple[str, ...]
    value: float | None

    @property
    def text(self) -> str:
        """The factor as text."""
        return str(self.expr)

    @property
    def vanishes(self) -> bool:
        """True for a parameter factor that is zero at the train's parameter values."""
        return self.value is not None and self.value == 0.0

    def __str__(self) -> str:
        return f"{self.expr} = 0"


def _as_sin_cos(expr: sp.Expr) -> sp.Expr:
    return (
        expr.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
        .replace(sp.cot, lambda a: sp.cos(a) / sp.sin(a))
        .replace(sp.sec, lambda a: 1 / sp.cos(a))
        .replace(sp.csc, lambda a: 1 / sp.sin(a))
    )


def _normalized(factor: sp.Expr) -> sp.Expr:
    return -factor if factor.could_extract_minus_sign() else factor


def denominator_factors(entry: sp.Expr) -> list[sp.Expr]:
    """The irreducible factors of the denominator of one entry of :math:`G` that are not
    numbers, sign-normalized (tangents are written as sines over cosines first)."""
    if entry.is_number:
        return []
    _, denominator = sp.fraction(sp.cancel(sp.together(_as_sin_cos(entry))))
    if denominator.is_number:
        return []
    return list(_denominator_pieces(denominator))


@lru_cache(maxsize=1024)
def _denominator_pieces(denominator: sp.Expr) -> tuple[sp.Expr, ...]:
    """The sign-normalized irreducible factors of a cancelled denominator, in order.

    Memoized: the entries of a row of :math:`G`, and the rows of one trailer, share their
    denominators (the three-trailer train: 51 denominators, 21 distinct), and each of their
    factors (``sin(delta)``, ``b_S1``) recurs, so each is factored and simplified once."""
    result: list[sp.Expr] = []
    for factor in _irreducible(denominator):
        for piece in _factor_pieces(factor):
            if piece not in result:
                result.append(piece)
    return tuple(result)


@lru_cache(maxsize=1024)
def _factor_pieces(factor: sp.Expr) -> tuple[sp.Expr, ...]:
    """One irreducible factor split by :func:`_split_trig`, each part simplified and
    factored again, sign-normalized (memoized, see :func:`_denominator_pieces`)."""
    result: list[sp.Expr] = []
    for part in _split_trig(factor):
        for piece in _irreducible(sp.trigsimp(part)) or [part]:
            if _normalized(piece) not in result:
                result.append(_normalized(piece))
    return tuple(result)


def scale(factor: sp.Expr) -> sp.Expr:
    """A size of ``factor`` to compare its value with: the sum of the absolute values of its
    terms with every sine and cosine replaced by 1."""
    terms = sp.Add.make_args(sp.expand(factor))
    bounded = [
        sp.Abs(t.replace(sp.sin, lambda a: sp.Integer(1)).replace(sp.cos, lambda a: sp.Integer(1)))
        for t in terms
    ]
    return sum(bounded, sp.Integer(0))


def _irreducible(expr: sp.Expr) -> list[sp.Expr]:
    return [f for f, _ in sp.factor_list(expr)[1] if not f.is_number]


def _split_trig(factor: sp.Expr) -> list[sp.Expr]:
    """``factor`` split further where trigonometric identities allow: multiple angles
    expanded and even powers of cosines written in sines, so that ``-l sin(2d) + r cos(2d)
    - r`` gives ``sin(d)`` and ``l cos(d) + r sin(d)``. Unsplit if that gives one factor."""
    if not factor.has(sp.sin, sp.cos):
        return [factor]
    expanded = sp.expand(sp.expand_trig(factor)).replace(
        lambda x: x.is_Pow and isinstance(x.base, sp.cos) and x.exp.is_even and x.exp > 0,
        lambda x: (1 - sp.sin(x.base.args[0]) ** 2) ** (x.exp // 2),
    )
    parts = _irreducible(sp.expand(expanded))
    return parts if len(parts) > 1 else [factor]


def parameter_value(factor: sp.Expr, train: Train) -> float:
    """The factor at the train's parameter values, 0.0 if it vanishes to rounding."""
    values = {symbol(p.name): p.value for p in train.parameters}
    value = float(factor.subs(values))
    size = float(scale(factor).subs(values))
    return 0.0 if abs(value) <= _VANISH_TOL * max(size, 1e-300) else value


def factors(kinematics: Kinematics) -> tuple[Factor, ...]:
    """The factors :func:`search` found."""
    return search(kinematics)[0]


class Search(tuple[tuple[Factor, ...], tuple[str, ...]]):
    """What :func:`search` returns: ``(factors, reasons)``, and whether the wall-clock
    guard stopped it (``clocked``: the result depends on the machine, not to be cached)."""

    clocked: bool = False


def search(kinematics: Kinematics) -> Search:
    """The factors of the denominators of :math:`G`, and the reasons some entries were not
    searched (bounded work: entries over :data:`FACTOR_OPS` operations, or left when
    :data:`FACTOR_WORK` operations are factored; also an entry SymPy cannot factor, such as
    one with a number it cannot print). The skipped entries are named ``rate (input)``.

    Memoized in the process unless the wall-clock guard (:data:`GUARD`) stopped it."""
    if kinematics in _SEARCHED:
        return _SEARCHED[kinematics]
    result = _search(kinematics)
    if not result.clocked:
        if len(_SEARCHED) >= 64:  # as many as the process kept before (an lru_cache of 64)
            _SEARCHED.pop(next(iter(_SEARCHED)))
        _SEARCHED[kinematics] = result
    return result


_SEARCHED: dict[Kinematics, Search] = {}


def _search(kinematics: Kinematics) -> Search:
    coordinates = {str(q) for q in kinematics.coordinates}
    found: dict[sp.Expr, list[str]] = {}
    skipped: dict[str, list[str]] = {}
    deadline = time.perf_counter() + GUARD
    spent = 0
    clocked = False
    for i, rate in enumerate(kinematics.rates):
        for j in range(kinematics.G.shape[1]):
            entry = kinematics.G[i, j]
            name = f"{rate} ({kinematics.independent[j]})"
            if entry.is_number:
                continue
            if clocked or time.perf_counter() > deadline:
                clocked = True
                skipped.setdefault(f"past the {GUARD:g} s wall-clock guard", []).append(name)
                continue
            size = int(sp.count_ops(entry))
            if size > FACTOR_OPS:
                skipped.setdefault(f"over {FACTOR_OPS} operations", []).append(name)
                continue
            if spent + size > FACTOR_WORK:
                skipped.setdefault(f"past {FACTOR_WORK} operations factored", []).append(name)
                continue
            spent += size
            try:
                pieces = denominator_factors(entry)
            except (ValueError, OverflowError, MemoryError, RecursionError, sp.PolynomialError):
                skipped.setdefault("SymPy could not factor them", []).append(name)
                continue
            for factor in pieces:
                rows = found.setdefault(factor, [])
                if str(rate) not in rows:
                    rows.append(str(rate))
    # a length parameter is positive by validation (geometry.Parameter), so it cannot vanish
    positive = {symbol(p.name) for p in kinematics.train.parameters if p.unit == "m"}
    result = []
    for factor, rows in found.items():
        if factor in positive:
            continue
        depends = tuple(str(q) for q in kinematics.coordinates if q in factor.free_symbols)
        unknown = {str(s) for s in factor.free_symbols} - coordinates
        unknown -= {p.name for p in kinematics.train.parameters}
        if unknown:  # pragma: no cover - G holds only coordinates and parameters
            raise MecatrailError(f"singular: factor {factor} has unknown names {unknown}")
        value = None if depends else parameter_value(factor, kinematics.train)
        result.append(Factor(factor, depends, tuple(rows), value))
    ordered = sorted(result, key=lambda f: (len(f.coordinates) == 0, sp.default_sort_key(f.expr)))
    reasons = tuple(f"{', '.join(names)}: {why}" for why, names in skipped.items())
    out = Search((tuple(ordered), reasons))
    out.clocked = clocked
    return out
