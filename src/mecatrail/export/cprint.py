r"""SymPy expressions as C99 statements: SymPy's C printer, common subexpressions shared.

:class:`CPrinter` is :class:`sympy.printing.c.C99CodePrinter` with small powers written as
products (``x*x``, ``1.0/x``, ``sqrt(x)``) and floats printed so that they read back to the
same double; :func:`c_block` eliminates the common subexpressions of a list of expressions
(:func:`sympy.cse`) and prints them as ``const double`` locals. Every symbol is renamed to
the C name the caller gives (``q_psi``, ``p_R_C``), so no name of a train can meet a C
keyword or a ``math.h`` function. Anything the printer cannot write in C99 with ``libm``
(a function C does not have) is refused, not commented out.

The identifier rules of C99 (6.4.2, 7.1.3) are here too: :func:`identifier_problem`.
"""

from __future__ import annotations

import keyword
import re
from collections.abc import Mapping, Sequence

import sympy as sp
from sympy.printing.c import C99CodePrinter

from mecatrail.core.errors import MecatrailError

#: The keywords of C99 and C11, and the few macros of the headers the code includes that
#: would shadow a name (``NAN``, ``INFINITY``...).
C_KEYWORDS = frozenset(
    """auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while _Bool _Complex _Imaginary _Alignas _Alignof
    _Atomic _Generic _Noreturn _Static_assert _Thread_local bool true false NULL NAN INFINITY
    HUGE_VAL errno assert""".split()  # noqa: SIM905
)
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def identifier_problem(name: str) -> str | None:
    """Why ``name`` cannot be the prefix of C names, or ``None`` if it can: it must be a C
    identifier (a letter or ``_``, then letters, digits and ``_``), not a keyword, and not
    reserved to the implementation (``_`` followed by a capital or a second ``_``)."""
    if not _IDENTIFIER.match(name):
        return "is not a C identifier (a letter or _, then letters, digits and _)"
    if name in C_KEYWORDS:
        return "is a C keyword"
    if name.startswith("__") or re.match(r"_[A-Z]", name):
        return "is reserved in C (it starts with __ or _ and a capital)"
    return None


def c_identifier(name: str) -> str:
    """``name`` made a C identifier: every other character ``_``, a leading digit or a
    keyword guarded (``four-mecanum-trailer`` gives ``four_mecanum_trailer``)."""
    text = re.sub(r"[^A-Za-z0-9_]", "_", name).strip("_") or "train"
    if text[0].isdigit():
        text = "train_" + text
    if text in C_KEYWORDS or keyword.iskeyword(text):
        text += "_train"
    return text


class CPrinter(C99CodePrinter):
    """SymPy's C99 printer with ``x*x`` for squares, ``1.0/x`` for reciprocals and floats
    printed to 17 significant digits (they read back to the same double)."""

    def __init__(self) -> None:
        super().__init__({"strict": True})

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exponent = expr.args
        b = self.parenthesize(base, 100)
        if exponent == -1:
            return f"(1.0/{b})"
        if exponent == 2:
            return f"({b}*{b})"
        if exponent == -2:
            return f"(1.0/({b}*{b}))"
        if exponent == 3:
            return f"({b}*{b}*{b})"
        if exponent == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        if exponent == sp.Rational(-1, 2):
            return f"(1.0/sqrt({self._print(base)}))"
        return str(super()._print_Pow(expr))

    def _print_Pi(self, expr: sp.Expr) -> str:  # M_PI is POSIX, not C99
        return repr(float(expr))

    def _print_Exp1(self, expr: sp.Expr) -> str:
        return repr(float(expr))

    def _print_Float(self, expr: sp.Float) -> str:
        return repr(float(expr))

    def _print_Rational(self, expr: sp.Rational) -> str:
        return f"({float(expr.p)!r}/{float(expr.q)!r})"

    def _print_Integer(self, expr: sp.Integer) -> str:
        return repr(float(expr))


def c_number(value: float) -> str:
    """A double as C text that reads back to the same double."""
    text = repr(float(value))
    return text if any(ch in text for ch in ".en") else text + ".0"


def c_block(
    exprs: Sequence[sp.Expr], names: Mapping[sp.Symbol, str], prefix: str, indent: str = "    "
) -> tuple[list[str], list[str]]:
    """The common subexpressions of ``exprs`` as ``const double <prefix>k = ...;`` lines,
    and each expression printed in them, every symbol renamed by ``names``.

    Raises
    ------
    MecatrailError
        If an expression holds a symbol ``names`` does not rename, or something C99 and
        ``libm`` cannot compute.
    """
    renamed = {s: sp.Symbol(n) for s, n in names.items()}
    given = [sp.sympify(e).xreplace(renamed) for e in exprs]
    allowed = set(renamed.values())
    replacements, reduced = sp.cse(
        given, symbols=sp.numbered_symbols(prefix), optimizations="basic"
    )
    allowed |= {s for s, _ in replacements}
    printer = CPrinter()
    lines = []
    for s, e in replacements:
        _check(e, allowed)
        lines.append(f"{indent}const double {s} = {_print(printer, e)};")
    printed = []
    for e in reduced:
        _check(e, allowed)
        printed.append(_print(printer, e))
    return lines, printed


def c_block_split(
    exprs: Sequence[sp.Expr],
    names: Mapping[sp.Symbol, str],
    prefix: str,
    constant: set[sp.Symbol],
) -> tuple[list[tuple[str, str]], list[str], list[str], set[str], set[str]]:
    """:func:`c_block` with the subexpressions that depend only on ``constant`` symbols (the
    parameters) split off, to be computed once rather than at every evaluation.

    Returns ``(constants, lines, printed, needed, names)``: each constant subexpression as
    ``(name, C text)``, the other lines, the printed expressions, the names of the constant
    subexpressions the other lines and the expressions use, and every name they use.
    """
    renamed = {s: sp.Symbol(n) for s, n in names.items()}
    given = [sp.sympify(e).xreplace(renamed) for e in exprs]
    allowed = set(renamed.values())
    fixed = {renamed[s] for s in constant if s in renamed}
    replacements, reduced = sp.cse(
        given, symbols=sp.numbered_symbols(prefix), optimizations="basic"
    )
    allowed |= {s for s, _ in replacements}
    printer = CPrinter()
    constants, lines, used = [], [], set()
    for s, e in replacements:
        _check(e, allowed)
        if e.free_symbols <= fixed:
            fixed.add(s)
            constants.append((str(s), _print(printer, e)))
        else:
            used |= e.free_symbols
            lines.append(f"    const double {s} = {_print(printer, e)};")
    printed = []
    for e in reduced:
        _check(e, allowed)
        used |= e.free_symbols
        printed.append(_print(printer, e))
    needed = {name for name, _ in constants if sp.Symbol(name) in used}
    return constants, lines, printed, needed, {str(x) for x in used}


def _check(expr: sp.Expr, allowed: set[sp.Symbol]) -> None:
    unknown = sp.sympify(expr).free_symbols - allowed
    if unknown:
        raise MecatrailError(
            f"C export: the expression {expr} holds {', '.join(sorted(map(str, unknown)))}, "
            "which is no coordinate, input or parameter",
            field="expression",
            value=str(expr),
        )


def _print(printer: CPrinter, expr: sp.Expr) -> str:
    try:
        text: str = printer.doprint(expr)
    except (ValueError, NotImplementedError) as exc:  # strict: a function C99 lacks
        raise MecatrailError(
            f"C export: {expr} cannot be written in C99 with libm ({exc})",
            field="expression",
            value=str(expr),
        ) from exc
    return text
