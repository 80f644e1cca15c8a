"""The kinematic equations as readable text and as LaTeX.

Names follow docs/design.md in text (``alpha_dot = ...``); in LaTeX they become the paper's
symbols: ``phi1_dot`` -> ``\\dot{\\varphi}_{1}``, ``x_S`` -> ``x_{S}``, ``rho`` -> ``\\rho``.

Each coefficient of an independent velocity is simplified for reading (SymPy's
``simplify``), which is where the time goes (seconds per coefficient for a train with two
carts). So the work is bounded, by counts, and its result kept:

* a coefficient of more than :data:`SIMPLIFY_OPS` operations, and every coefficient once
  the coefficients simplified so far hold :data:`SIMPLIFY_WORK` operations in all, is
  printed as derived (the entry of ``G``, exact but longer), and the output says which ones
  (a ``#`` line in text, a ``%`` line in LaTeX). Counts, not seconds: the same train is
  printed the same way on any machine, however loaded;
* a last-resort wall-clock guard (:data:`SIMPLIFY_BUDGET` seconds) stops a simplification
  that runs away inside SymPy; what it decides depends on the machine, so such a result is
  :attr:`Printed.clocked` and never stored;
* the printed forms are stored in the on-disk cache (:mod:`mecatrail.core.cache`), keyed
  by the train's structure, ``G`` itself, the choice of independent velocities, the
  substitutions, the source of the derivation and of this module and the library
  versions, so a second ``mecatrail equations`` of the same train only loads them.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.core import names
from mecatrail.core.cache import DERIVATION, digest_key, load_pickle, store_pickle
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train

__all__ = [
    "SIMPLIFY_BUDGET",
    "SIMPLIFY_OPS",
    "SIMPLIFY_WORK",
    "Printed",
    "equations_latex",
    "equations_text",
    "latex_name",
    "printed",
    "printed_for",
    "printed_text",
    "substituted",
]

SIMPLIFY_OPS = 400
"""Coefficients with more operations than this (``sp.count_ops``) are not simplified."""

SIMPLIFY_WORK = 4000
"""The operations (``sp.count_ops``) of all the coefficients simplified in one set of
equations; the coefficients after it are printed as derived. A count, so the printed form
does not depend on the machine: ``four-mecanum-trailer`` simplifies 1019 operations (8 s on
a loaded 2-core machine), two carts behind ``four_mecanum`` 3619 (37 s), a third cart
reaches the bound."""

SIMPLIFY_BUDGET = 120.0
"""Seconds of simplification per set of equations after which the coefficients left are
printed as derived: a wall-clock guard, the last resort against a simplification that runs
away inside SymPy. A result it decided is :attr:`Printed.clocked` and never cached."""

#: Entries printed as derived are tidied by ``factor_terms`` up to this size, beyond it
#: printed exactly as composed.
_PLAIN_OPS = 20_000

#: The sources the printed forms depend on (with the train's G and the substitutions).
SOURCES = (*DERIVATION, "present/printing.py")

_clock: Callable[[], float] = time.monotonic


def latex_name(name: str) -> str:
    """LaTeX for a mecatrail name, from the name table (:func:`mecatrail.core.names.latex`).

    Examples
    --------
    >>> latex_name("phi1_dot"), latex_name("theta2_1"), latex_name("b_S"), latex_name("psi")
    ('\\\\dot{\\\\varphi}_{1}', '\\\\theta_{2,1}', 'b_{S}', '\\\\psi')
    """
    return names.latex(name)


def _names(expr: sp.Expr) -> dict[sp.Symbol, str]:
    return {s: latex_name(str(s)) for s in expr.free_symbols if isinstance(s, sp.Symbol)}


@dataclass(frozen=True)
class Printed:
    """The equations as printed, as text (what the cache stores: rebuilding SymPy objects
    from a pickle costs more than printing them).

    Attributes
    ----------
    lhs
        The dependent velocities, one per equation (``"alpha_dot"``).
    rhs
        Each right-hand side, ``sum_j c_ij u_j``, as :func:`sympy.srepr` (see
        :attr:`equations`).
    text
        Each equation as text, ``alpha_dot = ...``.
    latex
        Each equation as a LaTeX ``align`` row.
    unsimplified
        The coefficients printed as derived, not simplified, each as
        ``"theta2_1_dot (phi2_dot)"``.
    reason
        Why those were not simplified ("" if all were).
    clocked
        True if the wall-clock guard (:data:`SIMPLIFY_BUDGET`) decided which: the form
        depends on the machine, and is not stored in the cache.
    """

    lhs: tuple[str, ...]
    rhs: tuple[str, ...]
    text: tuple[str, ...]
    latex: tuple[str, ...]
    unsimplified: tuple[str, ...] = ()
    reason: str = ""
    clocked: bool = False

    @property
    def equations(self) -> tuple[sp.Eq, ...]:
        """The equations as SymPy objects."""
        return tuple(
            sp.Eq(symbol(name), sp.sympify(rhs), evaluate=False)
            for name, rhs in zip(self.lhs, self.rhs, strict=True)
        )

    def note(self) -> str:
        """One line saying which coefficients are printed as derived ("" if none)."""
        if not self.unsimplified:
            return ""
        return f"not simplified ({self.reason}): {', '.join(self.unsimplified)}"


class _OutOfTime(BaseException):
    """Raised by the timer inside a simplification that ran past the budget (a
    ``BaseException``, so that no ``except Exception`` in SymPy swallows it)."""


@contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`_OutOfTime` in the block after ``seconds`` (a real-time interval
    timer; only in the main thread on POSIX, elsewhere the block is not interrupted and the
    budget is checked between coefficients only)."""
    usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
    if not usable:
        yield
        return

    def expire(signum: int, frame: object) -> None:
        raise _OutOfTime

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, max(seconds, 1e-3))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextmanager
def _all_digits() -> Iterator[None]:
    """Lift Python's limit on the digits of an integer converted to text
    (``sys.set_int_max_str_digits``) inside the block: an exact coefficient may hold an
    integer of thousands of digits, which SymPy prints through ``str`` (a ``ValueError``
    beyond 4300 digits otherwise)."""
    getter = getattr(sys, "get_int_max_str_digits", None)
    if getter is None:  # pragma: no cover - Python before 3.11 has no limit
        yield
        return
    previous = getter()
    sys.set_int_max_str_digits(0)
    try:
        yield
    finally:
        sys.set_int_max_str_digits(previous)


def _readable(coefficient: sp.Expr) -> sp.Expr:
    """One coefficient simplified for reading (the slow step)."""
    return sp.factor_terms(sp.simplify(coefficient))


def _substitution(values: Mapping[str, sp.Expr] | None) -> dict[sp.Symbol, sp.Expr]:
    return {sp.Symbol(k, real=True): v for k, v in (values or {}).items()}


def _key(
    train: Train, independent: Sequence[str] | None, values: Mapping[str, sp.Expr] | None
) -> str:
    """The printed forms are a function of G, which is one of the train (structure and
    values), the choice and the derivation's source: the key of the kinematics' own cache
    (:func:`mecatrail.analysis.kinematics.solve`), with the substitutions and this module."""
    content = train.fingerprint(None if independent is None else list(independent)) | {
        "subs": {k: sp.srepr(v) for k, v in sorted((values or {}).items())},
        "limits": [SIMPLIFY_OPS, SIMPLIFY_WORK],
    }
    return digest_key(content, SOURCES, "equations")


def _cached(key: str, make: Callable[[], Printed]) -> Printed:
    stored = load_pickle("equations", key)
    if isinstance(stored, Printed):
        return stored
    result = make()
    if not result.clocked:  # what the clock decided depends on the machine: not kept
        store_pickle("equations", key, result)
    return result


def printed(kin: Kinematics, values: Mapping[str, sp.Expr] | None = None) -> Printed:
    """The equations with some parameters replaced (``{"delta": pi/4}``), each coefficient
    of an independent velocity simplified for reading within the bounds of the module
    docstring; loaded from the on-disk cache when it holds them."""
    independent = [str(u) for u in kin.independent]
    return _cached(_key(kin.train, independent, values), lambda: _printed(kin, values))


def printed_for(
    train: Train, independent: Sequence[str] | None, values: Mapping[str, sp.Expr] | None = None
) -> Printed:
    """:func:`printed` of ``solve(train, independent)``, the solve skipped when the cache
    holds the printed forms (what ``mecatrail equations`` calls)."""
    return _cached(
        _key(train, independent, values), lambda: _printed(solve(train, independent), values)
    )


def _printed(kin: Kinematics, values: Mapping[str, sp.Expr] | None) -> Printed:
    substitution = _substitution(values)
    rates = list(kin.rates)
    start = _clock()
    spent = 0  # operations of the coefficients simplified so far (SIMPLIFY_WORK)
    clocked = False
    skipped: list[str] = []
    reasons: set[str] = set()
    guard = f"past the {SIMPLIFY_BUDGET:g} s wall-clock guard"
    lhs, rhs_forms, text, latex = [], [], [], []
    for row, lhs_rate in enumerate(rates):
        if lhs_rate in kin.independent:
            continue
        terms = []
        for j, u in enumerate(kin.independent):
            # the entry of G as derived; expanded (the printed form of a short entry) only
            # when short: a long train's entries are products along the chain, whose
            # expansion is the unbounded step
            entry = kin.G[row, j].subs(substitution)
            coefficient = entry if sp.count_ops(entry) > SIMPLIFY_OPS else sp.expand(entry)
            ops = sp.count_ops(coefficient)
            simple = None
            if coefficient == 0 or coefficient.is_number:
                simple = coefficient
            elif ops > SIMPLIFY_OPS:
                reasons.add(f"over {SIMPLIFY_OPS} operations")
            elif spent + ops > SIMPLIFY_WORK:
                reasons.add(f"past the work bound of {SIMPLIFY_WORK} operations")
            elif clocked or (left := SIMPLIFY_BUDGET - (_clock() - start)) <= 0:
                clocked = True
                reasons.add(guard)
            else:
                spent += ops
                try:
                    with _time_limit(left), _all_digits():
                        simple = _readable(coefficient)
                except _OutOfTime:
                    clocked = True
                    reasons.add(guard)
                except (ValueError, OverflowError, RecursionError, MemoryError):
                    # a limit inside SymPy (e.g. a number Python would not convert): the
                    # entry is printed as derived
                    reasons.add("SymPy could not simplify it")
            if simple is None:
                skipped.append(f"{lhs_rate} ({u})")
                # the entry of G as derived (cancelled, exact), with the substitution
                simple = entry if sp.count_ops(entry) > _PLAIN_OPS else sp.factor_terms(entry)
            terms.append(simple * u)
        total = sum(terms, sp.Integer(0))
        lhs.append(str(lhs_rate))
        symbols = _names(lhs_rate) | _names(total)
        with _all_digits():  # an integer of more digits than Python prints by default
            rhs_forms.append(sp.srepr(total))
            text.append(f"{lhs_rate} = {sp.sstr(total)}")
            latex.append(
                f"  {latex_name(str(lhs_rate))} &= {sp.latex(total, symbol_names=symbols)}"
            )
    return Printed(
        tuple(lhs), tuple(rhs_forms), tuple(text), tuple(latex), tuple(skipped),
        "; ".join(sorted(reasons)), clocked,
    )  # fmt: skip


def substituted(kin: Kinematics, values: Mapping[str, sp.Expr] | None) -> list[sp.Eq]:
    """The equations of :func:`printed`."""
    return list(printed(kin, values).equations)


def _text(result: Printed) -> str:
    lines = list(result.text)
    if result.note():
        lines.append(f"# {result.note()}")
    return "\n".join(lines)


def _latex(result: Printed) -> str:
    text = "\\begin{align}\n" + " \\\\\n".join(result.latex) + "\n\\end{align}"
    return text + (f"\n% {result.note()}" if result.note() else "")


def equations_text(kin: Kinematics, values: Mapping[str, sp.Expr] | None = None) -> str:
    """One line per dependent velocity: ``alpha_dot = ...``; then a ``#`` line naming the
    coefficients printed as derived, if any."""
    return _text(printed(kin, values))


def equations_latex(kin: Kinematics, values: Mapping[str, sp.Expr] | None = None) -> str:
    """A LaTeX ``align`` environment with one row per dependent velocity; then a ``%`` line
    naming the coefficients printed as derived, if any."""
    return _latex(printed(kin, values))


def printed_text(result: Printed, latex: bool = False) -> str:
    """``result`` as :func:`equations_text` or :func:`equations_latex` print it."""
    return _latex(result) if latex else _text(result)
