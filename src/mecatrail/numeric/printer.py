"""The one code printer of mecatrail: SymPy expressions to flat Python statements.

Every numeric consumer -- the plain-Python kinematics (:mod:`.evaluate`), the compiled kernels
(:mod:`.kernel`), the singular-factor events and whatever else needs numbers from a formula
-- prints through :class:`Printer` and the helpers here, so the same expression gives the
same code everywhere. The source uses bare ``math`` names (``sin``, ``cos``, ``sqrt``,
``pi``), runs in :data:`NAMESPACE` as plain Python and compiles under numba unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from mecatrail.core.mathnames import MATH_NAMES

#: The namespace generated source runs in as plain Python.
NAMESPACE: dict[str, Any] = {name: getattr(math, name) for name in MATH_NAMES} | {
    "Abs": abs,
    "abs": abs,
    "E": math.e,
}


class Printer(PythonCodePrinter):
    """Prints ``math.sin`` as ``sin``, constants as floats, small powers as products."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": False})

    def _print_known_func(self, expr: sp.Expr) -> str:
        name = self.known_functions[expr.__class__.__name__]
        return "{}({})".format(name.split(".")[-1], ", ".join(map(self._print, expr.args)))

    def _print_known_const(self, expr: sp.Expr) -> str:
        return repr(float(expr))

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, exponent = expr.args
        if exponent == -1:
            return f"(1.0/{self.parenthesize(base, 100)})"
        if exponent == 2:
            b = self.parenthesize(base, 100)
            return f"({b}*{b})"
        if exponent == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        return str(super()._print_Pow(expr, rational=rational))


def free(exprs: Iterable[sp.Expr]) -> set[sp.Symbol]:
    """The symbols ``exprs`` depend on."""
    return set().union(*(sp.sympify(e).free_symbols for e in exprs))


def unpack(names: Iterable[sp.Symbol], array: str, used: set[sp.Symbol]) -> list[str]:
    """``    name = array[k]`` for each of ``names`` in ``used``."""
    return [f"    {s} = {array}[{k}]" for k, s in enumerate(names) if s in used]


def cse_lines(exprs: Sequence[sp.Expr], prefix: str) -> tuple[list[str], list[str]]:
    """Common subexpressions of ``exprs`` as statements ``    _x0 = ...``, and each
    expression printed in terms of them."""
    printer = Printer()
    replacements, reduced = sp.cse(
        list(exprs), symbols=sp.numbered_symbols(prefix), optimizations="basic"
    )
    lines = [f"    {name} = {printer.doprint(e)}" for name, e in replacements]
    return lines, [printer.doprint(e) for e in reduced]


def function_source(
    name: str, arrays: Mapping[str, Sequence[sp.Symbol]], exprs: Sequence[sp.Expr]
) -> str:
    """Source of ``def name(<arrays>, out)`` setting ``out[k] = exprs[k]``.

    ``arrays`` maps each argument's name to the symbols it holds, in order
    (``{"q": coordinates, "p": parameters}``).
    """
    used = free(exprs)
    lines = [f"def {name}({', '.join(arrays)}, out):"]
    for array, symbols in arrays.items():
        lines += unpack(symbols, array, used)
    body, printed = cse_lines(exprs, "_x")
    lines += body + [f"    out[{k}] = {e}" for k, e in enumerate(printed)]
    if not exprs:
        lines.append("    return")
    return "\n".join(lines) + "\n"


def run(source: str, label: str) -> dict[str, Any]:
    """Execute generated ``source`` in a fresh copy of :data:`NAMESPACE`; its namespace."""
    namespace = dict(NAMESPACE)
    exec(compile(source, f"<mecatrail {label}>", "exec"), namespace)
    return namespace


def compile_expressions(
    exprs: Sequence[sp.Expr], arrays: Mapping[str, Sequence[sp.Symbol]], label: str
) -> Callable[..., np.ndarray]:
    """``f(*arrays) -> values of exprs`` as plain Python (see :func:`function_source`).

    Examples
    --------
    >>> x, a = sp.symbols("x a")
    >>> f = compile_expressions([sp.cos(x) * a, x**2], {"q": [x], "p": [a]}, "demo")
    >>> f([0.0], [2.0]).tolist()
    [2.0, 0.0]
    """
    function = run(function_source("f", arrays, exprs), label)["f"]
    size = len(exprs)

    def evaluate(*values: Sequence[float]) -> np.ndarray:
        out = np.empty(size)
        function(*values, out)
        return out

    return evaluate
