r"""The Chaplygin test (paper, Sec. 3, after Neimark and Fufaev), with a three-valued verdict.

Independent coordinates are those whose rates are the inputs ``u``. The integrals
(:mod:`.integrals`) may each eliminate one dependent coordinate in which they are linear
with a constant coefficient. The system is a Chaplygin system in the paper's sense if, for
some such choice of eliminations, every remaining dependent velocity

.. math:: \dot q_i = \sum_j G_{ij}(q)\,u_j

has coefficients :math:`G_{ij}` that depend on independent coordinates only.

The verdict is **yes** (a choice that works, named in the reason), **no** (every choice
tried, with all the holonomic integrals at hand, leaves a coefficient that depends on a
dependent coordinate, named in the reason) or **undetermined** (``None``): the search
stopped at its limit before trying every choice, or fewer integrals were found in closed
form than the holonomic count, so a coordinate the test would eliminate is not available.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from mecatrail.analysis.integrals import Integral
from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core.symbols import symbol

MAX_CHOICES = 256
"""How many distinct elimination choices the test checks before it answers "undetermined"
(choices that repeat an earlier set of eliminations, or eliminate one coordinate twice, are
skipped without counting)."""

MAX_OPS = 4000
"""The largest coefficient (in SymPy operations, after the eliminations) the test examines;
a larger one makes that choice undecided, and a negative answer "undetermined"."""

BUDGET = 3.0
"""Seconds the search may take before it stops and answers "undetermined" (with the choices
checked so far); a bound on the work, like :data:`MAX_CHOICES`."""

CRITERION = (
    "Neimark-Fufaev (paper Sec. 3): after eliminating coordinates by the holonomic integrals, "
    "the coefficients of the dependent velocities contain only independent coordinates"
)
"""The criterion, in words, as the analysis reports it."""

_MAX_LISTED = 1 << 16  # choices listed (most are repeats or clashes, skipped at no cost)
_DEPENDENCE_POINTS = 8
_DEPENDENCE_DIGITS = 40
_DEPENDENCE_TOL = 1e-20
#: The relative size of a derivative that double precision reports as a dependence.
_QUICK_TOL = 1e-6


@dataclass(frozen=True)
class Verdict:
    """The outcome of the Chaplygin test.

    Attributes
    ----------
    value
        ``True`` (Chaplygin), ``False`` (not) or ``None`` (undetermined).
    reason
        Why, in words: the eliminations that work, the coefficient that fails, or what
        stopped the test.
    criterion
        The criterion applied (:data:`CRITERION`).
    """

    value: bool | None
    reason: str
    criterion: str = CRITERION

    @property
    def text(self) -> str:
        """``yes``, ``no`` or ``undetermined``."""
        return {True: "yes", False: "no", None: "undetermined"}[self.value]


def chaplygin_test(
    kin: Kinematics,
    integrals: list[Integral],
    holonomic: int | None = None,
    max_choices: int | None = None,
) -> Verdict:
    """Whether the system is a Chaplygin system in the paper's sense, and why.

    Parameters
    ----------
    kin
        The admissible velocities; their independent velocities define the independent
        coordinates.
    integrals
        The holonomic integrals found in closed form.
    holonomic
        The number of holonomic constraints (from the Lie closure); if more than
        ``len(integrals)``, a negative answer is undetermined.
    max_choices
        The most distinct elimination choices checked (default :data:`MAX_CHOICES`); if
        there are more and none works, the answer is undetermined.
    """
    limit = MAX_CHOICES if max_choices is None else max_choices
    start = time.perf_counter()
    q = kin.coordinates
    independent_q = {q[kin.rates.index(u)] for u in kin.independent}
    options: list[list[tuple[sp.Symbol, sp.Expr]]] = []
    parameters = set(kin.constraints.parameter_symbols)
    for integral in integrals:
        choices = []
        for c in _ordered_candidates(kin, integral):
            coefficient = sp.diff(integral.expr, c)
            if c in independent_q or coefficient == 0 or coefficient.free_symbols & set(q):
                continue
            constant = next(iter(integral.solution.free_symbols - set(q) - parameters), 0)
            # the integral is linear in c with a constant coefficient: solve directly
            rest = sp.expand(integral.expr - coefficient * c)
            choices.append((c, sp.expand((constant - rest) / coefficient)))
        options.append(choices or [(sp.Integer(0), sp.Integer(0))])
    total = math.prod(len(o) for o in options)
    first_reason = ""
    undecided = ""
    seen: set[frozenset[sp.Symbol]] = set()
    complete = True
    for n_listed, choice in enumerate(itertools.product(*options)):
        if n_listed >= _MAX_LISTED:
            complete = False
            break
        if time.perf_counter() - start > BUDGET:
            return _stopped(len(seen), total, first_reason, f"the {BUDGET:g} s budget ran out")
        eliminated = {c: e for c, e in choice if c != 0}
        if len(eliminated) < len([c for c, _ in choice if c != 0]):
            continue  # two integrals eliminating the same coordinate
        if frozenset(eliminated) in seen:
            continue
        if len(seen) >= limit:
            return _stopped(len(seen), total, first_reason)
        seen.add(frozenset(eliminated))
        try:
            substitution = _resolve(eliminated, start + BUDGET)
            failure = _chaplygin_failure(kin, independent_q, substitution, start + BUDGET)
        except _OutOfBudget:
            return _stopped(len(seen) - 1, total, first_reason, f"the {BUDGET:g} s budget ran out")
        except _Undecided as why:
            undecided = undecided or str(why)
            continue
        if failure is None:
            names = ", ".join(str(c) for c in substitution) or "nothing"
            return Verdict(
                True,
                f"with {names} eliminated by the integrals, the coefficients of the dependent "
                "velocities contain only independent coordinates",
            )
        if not first_reason:
            first_reason = failure
    if not complete:
        return _stopped(len(seen), total, first_reason)
    if undecided:
        return Verdict(
            None,
            f"undetermined: {undecided}, so a choice that works may have been missed"
            + (f" (first failure: {first_reason})" if first_reason else ""),
        )
    if holonomic is not None and len(integrals) < holonomic:
        return Verdict(
            None,
            f"undetermined: only {len(integrals)} of the {holonomic} holonomic constraints "
            f"were found in closed form, and without the others {first_reason}",
        )
    return Verdict(False, first_reason)


def _stopped(checked: int, total: int, first_reason: str, why: str = "") -> Verdict:
    failure = f" (first failure: {first_reason})" if first_reason else ""
    because = f" ({why})" if why else ""
    return Verdict(
        None,
        f"undetermined: the search stopped after {checked} of {total} elimination choices"
        f"{because} without finding one that works{failure}",
    )


class _Undecided(Exception):
    """One elimination choice could not be checked within the bounds (the reason as text)."""


class _OutOfBudget(Exception):
    """The search's time budget ran out inside the check of one choice."""


def _preference(kin: Kinematics) -> list[sp.Symbol]:
    """Coordinates in the order the Chaplygin test eliminates them: wheels last to first,
    then the heading and hitch angles, then positions; dependent ones before independent."""
    train = kin.train
    independent = {kin.coordinates[kin.rates.index(u)] for u in kin.independent}
    angles = [symbol(train.bodies[0].heading)] + [symbol(h.angle) for h in train.hitches]
    wheels = [symbol(w.name) for w in reversed(train.wheels)]
    others = [c for c in kin.coordinates if c not in angles and c not in wheels]
    ordered = wheels + angles + others
    return [c for c in ordered if c not in independent] + [c for c in ordered if c in independent]


def _ordered_candidates(kin: Kinematics, integral: Integral) -> list[sp.Symbol]:
    preference = _preference(kin)
    present = [c for c in kin.coordinates if integral.expr.has(c)]
    first = [integral.solved_for] if integral.solved_for in present else []
    return first + sorted((c for c in present if c not in first), key=preference.index)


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
        function = sp.lambdify(symbols, (derivative, expr), modules="math")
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


def _resolve(
    eliminated: dict[sp.Symbol, sp.Expr], deadline: float = math.inf
) -> dict[sp.Symbol, sp.Expr]:
    """Substitute eliminated coordinates into each other until none is left on the right
    (raises :class:`_OutOfBudget` past ``deadline``)."""
    result = dict(eliminated)
    for _ in range(len(result) + 1):
        if time.perf_counter() > deadline:
            raise _OutOfBudget
        if not any(e.has(*result) for e in result.values()):
            break
        result = {c: e.xreplace(result) for c, e in result.items()}
    return {c: sp.expand(e) for c, e in result.items()}


def _chaplygin_failure(
    kin: Kinematics,
    independent_q: set[sp.Symbol],
    substitution: dict[sp.Symbol, sp.Expr],
    deadline: float = math.inf,
) -> str | None:
    q = set(kin.coordinates)
    for i, rate in enumerate(kin.rates):
        coordinate = kin.coordinates[i]
        if rate in kin.independent or coordinate in substitution:
            continue
        for j, u in enumerate(kin.independent):
            if time.perf_counter() > deadline:
                raise _OutOfBudget
            coefficient = kin.G[i, j].xreplace(substitution)
            size = sp.count_ops(coefficient)
            if size > MAX_OPS:
                raise _Undecided(
                    f"the coefficient of {u} in {rate} has {size} operations after the "
                    f"eliminations, over the limit of {MAX_OPS}"
                )
            suspects = sorted(
                (s for s in coefficient.free_symbols & q if s not in independent_q), key=str
            )
            try:
                bad = [str(s) for s in suspects if depends_on(coefficient, s)]
            except (ValueError, OverflowError, MemoryError, RecursionError) as error:
                # an internal limit of SymPy or Python (a number it cannot print or convert)
                raise _Undecided(
                    f"the coefficient of {u} in {rate} could not be evaluated "
                    f"({type(error).__name__})"
                ) from None
            if bad:
                return (
                    f"{rate}: the coefficient of {u} depends on the dependent coordinate"
                    f"{'s' if len(bad) > 1 else ''} {', '.join(bad)}"
                )
    return None
