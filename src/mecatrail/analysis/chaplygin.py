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

The limits are counts of the work done (:data:`MAX_CHOICES` choices, :data:`MAX_WORK`
operations examined, :data:`MAX_OPS` per coefficient), so the same train gets the same
verdict on any machine, however loaded. Only a last-resort wall-clock guard (:data:`GUARD`)
depends on the machine; a verdict it decides says so (:attr:`Verdict.clocked`), uncached.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import Any

import sympy as sp

from mecatrail.analysis.integrals import Integral
from mecatrail.analysis.kinematics import Kinematics
from mecatrail.analysis.rank import depends_on
from mecatrail.core.eliminate import Eliminations, Invalid, Tangled
from mecatrail.core.symbols import symbol
from mecatrail.core.work import GUARD_TEXT, OutOfBudget, Work

MAX_CHOICES = 256
"""How many distinct elimination choices the test checks before it answers "undetermined"
(choices that repeat an earlier set of eliminations, or eliminate one coordinate twice, are
skipped without counting)."""

MAX_OPS = 4000
"""The largest coefficient (in SymPy operations, after the eliminations) the test examines;
a larger one makes that choice undecided, and a negative answer "undetermined"."""

MAX_WORK = 6000
"""The work the search may do before it stops and answers "undetermined" (with the choices
checked so far), in operations examined: each coefficient checked costs its SymPy operation
count (after the eliminations) times one more than the coordinates it is differentiated by;
a coefficient met again with the same eliminations of its own coordinates is not checked
again and costs nothing, and each elimination resolved 10 (an elimination is resolved only
when a checked coefficient contains it). A count, not seconds: the verdict does not depend
on the machine. Two carts behind ``four_mecanum`` need 2821 for their "no" (99 choices);
three carts reach the 256 choices of :data:`MAX_CHOICES` (of their 7680), a choice whose
coordinates its integrals cannot be solved for (a singular cycle) skipped at 10 per coordinate
of the cycle."""

GUARD = 600.0
"""Seconds after which the search stops whatever its count (a last resort against a step that
runs away inside SymPy); the verdict is then undetermined and :attr:`Verdict.clocked`, so it
is not cached."""

CRITERION = (
    "Neimark-Fufaev (paper Sec. 3): after eliminating coordinates by the holonomic integrals, "
    "the coefficients of the dependent velocities contain only independent coordinates"
)
"""The criterion, in words, as the analysis reports it."""

_MAX_LISTED = 1 << 16  # choices listed (most are repeats or clashes, skipped at no cost)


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
    clocked
        True if the wall-clock guard (:data:`GUARD`) stopped the test: the verdict depends on
        the machine's speed and is not to be cached.
    """

    value: bool | None
    reason: str
    criterion: str = CRITERION
    clocked: bool = False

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
    invalid: set[frozenset[sp.Symbol]] = set()  # choices the integrals cannot make
    complete = True
    work = _Work(MAX_WORK, start + GUARD, time.perf_counter)
    for n_listed, choice in enumerate(itertools.product(*options)):
        if n_listed >= _MAX_LISTED:
            complete = False
            break
        if work.clocked():
            return _stopped(len(seen), total, first_reason, GUARD_TEXT, True, len(invalid))
        if work.spent > MAX_WORK:
            return _stopped(len(seen), total, first_reason, work.text(), invalid=len(invalid))
        eliminated = {c: e for c, e in choice if c != 0}
        if len(eliminated) < len([c for c, _ in choice if c != 0]):
            continue  # two integrals eliminating the same coordinate
        if frozenset(eliminated) in seen:
            continue
        if len(seen) >= limit:
            return _stopped(len(seen), total, first_reason, invalid=len(invalid))
        seen.add(frozenset(eliminated))
        try:
            substitution = work.eliminations(eliminated)
            failure = _chaplygin_failure(kin, independent_q, substitution, work)
            if failure is None:  # a "yes" needs every elimination made, not only those checked
                substitution.restricted(set(substitution.names()))
        except OutOfBudget as why:
            clocked = why.args[0] == GUARD_TEXT
            return _stopped(len(seen) - 1, total, first_reason, why.args[0], clocked, len(invalid))
        except _Undecided as why:
            undecided = undecided or str(why)
            continue
        except Invalid:  # the integrals cannot be solved for these coordinates: not a choice
            invalid.add(frozenset(eliminated))  # (it counts as checked: the text says how many)
            continue
        except Tangled as why:
            undecided = undecided or f"eliminations of {why} contain each other non-linearly"
            continue
        if failure is None:
            names = ", ".join(str(c) for c in substitution.names()) or "nothing"
            return Verdict(
                True,
                f"with {names} eliminated by the integrals, the coefficients of the dependent "
                "velocities contain only independent coordinates",
            )
        if not first_reason:
            first_reason = failure
    if not complete:
        return _stopped(len(seen), total, first_reason, invalid=len(invalid))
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


def _stopped(
    checked: int,
    total: int,
    first_reason: str,
    why: str = "",
    clocked: bool = False,
    invalid: int = 0,
) -> Verdict:
    failure = f" (first failure: {first_reason})" if first_reason else ""
    because = f" ({why})" if why else ""
    cannot = f", {invalid} of them ones the integrals cannot make" if invalid else ""
    return Verdict(
        None,
        f"undetermined: the search stopped after {checked} of {total} elimination choices"
        f"{cannot}{because} without finding one that works{failure}",
        clocked=clocked,
    )


class _Undecided(Exception):
    """One elimination choice could not be checked within the bounds (the reason as text)."""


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


class _Work(Work):
    """The work done by one test (:data:`MAX_WORK`), with what the test has done so far: the
    coefficients already checked under the same eliminations of their own coordinates, and
    the resolutions made (shared by the choices)."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.checked: dict[tuple[int, int, frozenset], str | _Undecided | None] = {}
        self.symbols: dict[tuple[int, int], frozenset[sp.Symbol]] = {}
        self.resolved: dict[tuple[sp.Expr, frozenset], sp.Expr] = {}

    def eliminations(self, eliminated: dict[sp.Symbol, sp.Expr]) -> Eliminations:
        """One choice's eliminations, resolved lazily: an elimination only when a checked
        coefficient contains it (most choices fail at their first coefficients)."""
        return Eliminations(eliminated, self, self.resolved)


def _chaplygin_failure(
    kin: Kinematics,
    independent_q: set[sp.Symbol],
    substitution: Eliminations | dict[sp.Symbol, sp.Expr],
    work: _Work | None = None,
) -> str | None:
    """The first coefficient of a dependent velocity that depends on a dependent coordinate
    after the eliminations (why, in words), ``None`` if there is none."""
    work = _Work() if work is None else work
    if isinstance(substitution, dict):
        substitution = work.eliminations(substitution)
    q = set(kin.coordinates)
    for i, rate in enumerate(kin.rates):
        coordinate = kin.coordinates[i]
        if rate in kin.independent or coordinate in substitution:
            continue
        for j in range(len(kin.independent)):
            own = work.symbols.get((i, j))
            if own is None:
                own = work.symbols[(i, j)] = frozenset(kin.G[i, j].free_symbols & q)
            mine = substitution.restricted(own)
            key = (i, j, frozenset(mine.items()))
            if key not in work.checked:
                work.checked[key] = _coefficient_failure(kin, independent_q, mine, i, j, work)
            found = work.checked[key]
            if isinstance(found, _Undecided):
                raise found
            if found is not None:
                return str(found)
    return None


def _coefficient_failure(
    kin: Kinematics,
    independent_q: set[sp.Symbol],
    substitution: dict[sp.Symbol, sp.Expr],
    i: int,
    j: int,
    work: _Work,
) -> str | _Undecided | None:
    """Why the coefficient of input ``j`` in rate ``i`` fails the criterion after
    ``substitution`` (``None`` if it passes, :class:`_Undecided` if it cannot be checked)."""
    rate, u = kin.rates[i], kin.independent[j]
    coefficient = kin.G[i, j].xreplace(substitution)
    size = int(sp.count_ops(coefficient))
    if size > MAX_OPS:
        return _Undecided(
            f"the coefficient of {u} in {rate} has {size} operations after the "
            f"eliminations, over the limit of {MAX_OPS}"
        )
    suspects = sorted(
        (s for s in coefficient.free_symbols & set(kin.coordinates) if s not in independent_q),
        key=str,
    )
    work.charge(max(size, 1) * (1 + len(suspects)))
    try:
        bad = [str(s) for s in suspects if depends_on(coefficient, s)]
    except (ValueError, OverflowError, MemoryError, RecursionError) as error:
        # an internal limit of SymPy or Python (a number it cannot print or convert)
        return _Undecided(
            f"the coefficient of {u} in {rate} could not be evaluated ({type(error).__name__})"
        )
    if bad:
        return (
            f"{rate}: the coefficient of {u} depends on the dependent coordinate"
            f"{'s' if len(bad) > 1 else ''} {', '.join(bad)}"
        )
    return None
