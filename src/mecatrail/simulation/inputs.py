"""Functions of time for simulation: inputs :math:`u_j(t)` and prescribed coordinates
:math:`q_i(t)` with their rates :math:`\\dot q_i(t)`.

A value is a number (constant), an expression in ``t`` (a string such as ``"0.3*sin(t)"``,
parsed safely by :func:`~mecatrail.core.expressions.parse_expression`, or a SymPy expression), or
a Python callable of ``t``. Expressions are differentiated by SymPy once and compiled to plain
``math`` code; nothing symbolic is evaluated while integrating.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeAlias

import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression
from mecatrail.core.symbols import symbol

TimeFunction: TypeAlias = Callable[[float], float]
TimeLike: TypeAlias = (
    "float | int | str | sp.Expr | TimeFunction | tuple[TimeFunction, TimeFunction]"
)
"""What an input or a prescribed coordinate may be: a number, an expression in ``t``, a
callable of ``t``, or (prescribed coordinates only) a pair ``(f, f_dot)`` of callables."""

T = symbol("t")
_FD_STEP = 1e-3


@dataclass(frozen=True)
class Signal:
    """A scalar function of time with its derivative.

    Attributes
    ----------
    value
        :math:`f(t)`.
    rate
        :math:`\\dot f(t)`; exact for expressions and pairs, a five-point central difference
        :math:`(f(t-2h) - 8f(t-h) + 8f(t+h) - f(t+2h)) / 12h`, :math:`h = 10^{-3}` s, for a
        bare callable.
    constant
        The value if it does not depend on time, else ``None``.
    text
        How it was given, for reports.
    """

    value: TimeFunction
    rate: TimeFunction
    constant: float | None
    text: str


def _compiled(expr: sp.Expr) -> TimeFunction:
    function = sp.lambdify(T, expr, modules="math")
    if expr.free_symbols:

        def value(t: float) -> float:
            try:
                return float(function(t))
            except (TypeError, ValueError, ZeroDivisionError, OverflowError) as exc:
                raise MecatrailError(f"{expr} is not defined at t = {t!r} ({exc})") from exc

        return value
    number = float(expr)
    return lambda t: number


def signal(value: TimeLike, field: str) -> Signal:
    """The :class:`Signal` of ``value`` (see :data:`TimeLike`).

    Raises
    ------
    MecatrailError
        If a string is not a safe expression in ``t``, or the value is of another type.
    """
    if isinstance(value, tuple):
        if len(value) != 2 or not all(callable(f) for f in value):
            raise MecatrailError(f"{field}: a pair must be two callables (f, f_dot)")
        f, fdot = value
        return Signal(f, fdot, None, repr(value))
    if callable(value) and not isinstance(value, sp.Basic):
        func = value

        def rate(t: float) -> float:
            h = _FD_STEP
            return (func(t - 2 * h) - 8 * func(t - h) + 8 * func(t + h) - func(t + 2 * h)) / (
                12 * h
            )

        return Signal(func, rate, None, getattr(value, "__name__", repr(value)))
    if isinstance(value, sp.Basic):
        expr = sp.sympify(value)
        unknown = sorted(str(s) for s in expr.free_symbols if s != T)
        if unknown:
            raise MecatrailError(f"{field}: {value} uses {unknown[0]!r}; only t is allowed")
    else:
        expr = parse_expression(value, ["t"], field)
    derivative = sp.diff(expr, T)
    constant = None if expr.free_symbols else float(expr)
    if constant is not None and not math.isfinite(constant):
        raise MecatrailError(f"{field}: value {value!r} is not finite")
    return Signal(_compiled(expr), _compiled(derivative), constant, str(value))
