"""Safe parsing of user expressions into SymPy (no ``eval``, no attribute access).

Expressions come from train files and from the CLI's ``--prescribe NAME=EXPR``. They are
parsed with :mod:`ast` and only arithmetic, numbers, known names and a fixed set of
functions are turned into SymPy objects; anything else raises :class:`MecatrailError`.
"""

from __future__ import annotations

import ast
from collections.abc import Callable, Iterable

import sympy as sp

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import symbol

_FUNCTIONS: dict[str, Callable[..., sp.Expr]] = {
    "sin": sp.sin,
    "cos": sp.cos,
    "tan": sp.tan,
    "asin": sp.asin,
    "acos": sp.acos,
    "atan": sp.atan,
    "atan2": sp.atan2,
    "sinh": sp.sinh,
    "cosh": sp.cosh,
    "tanh": sp.tanh,
    "exp": sp.exp,
    "log": sp.log,
    "sqrt": sp.sqrt,
    "abs": sp.Abs,
}
_CONSTANTS: dict[str, sp.Expr] = {"pi": sp.pi, "e": sp.E}

#: Names with a meaning of their own in an expression: its constants and functions. A
#: parameter or coordinate of one of these names would be read as the constant (``e`` as
#: 2.718...) or could not be written at all (``sqrt``), so they are refused as names.
RESERVED = frozenset(_CONSTANTS) | frozenset(_FUNCTIONS)
_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}
_MAX_LENGTH = 2000
_MAX_POWER = 64


def parse_expression(text: object, names: Iterable[str] | None, field: str) -> sp.Expr:
    """Parse ``text`` into a SymPy expression in the symbols ``names``.

    Parameters
    ----------
    text
        A number or a string such as ``"0.2*t"`` or ``"-delta"`` or ``"0.3*sin(t)"``.
    names
        The symbol names allowed in the expression; ``None`` allows any identifier that is
        not a function name (the caller checks the names afterwards).
    field
        What the expression is for, used in error messages.

    Raises
    ------
    MecatrailError
        If ``text`` is not an arithmetic expression in ``names`` and the functions
        ``sin cos tan asin acos atan atan2 sinh cosh tanh exp log sqrt abs`` and ``pi``, ``e``.
    """
    allowed: set[str] | None = None if names is None else set(names)
    if isinstance(text, bool):
        raise MecatrailError(f"{field}: expected a number or an expression, got {text!r}")
    if isinstance(text, int | float):
        if text != text or text in (float("inf"), float("-inf")):
            raise MecatrailError(f"{field}: value {text!r} is not finite")
        return sp.Integer(text) if isinstance(text, int) else sp.Float(text)
    if not isinstance(text, str):
        raise MecatrailError(f"{field}: expected a number or an expression, got {text!r}")
    if len(text) > _MAX_LENGTH:
        raise MecatrailError(f"{field}: expression longer than {_MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError) as exc:
        raise MecatrailError(f"{field}: cannot parse {text!r} as an expression") from exc
    try:
        result = _convert(tree.body, allowed, field, text)
    except RecursionError as exc:
        raise MecatrailError(f"{field}: expression {text!r} is nested too deeply") from exc
    except (TypeError, ZeroDivisionError, OverflowError, ValueError) as exc:
        if isinstance(exc, MecatrailError):
            raise
        raise MecatrailError(f"{field}: cannot evaluate {text!r}: {exc}") from exc
    if result.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        raise MecatrailError(f"{field}: expression {text!r} is not finite")
    if result.has(sp.I) or (result.is_number and result.is_real is False):
        raise MecatrailError(f"{field}: expression {text!r} is not real")
    return result


def _convert(node: ast.AST, allowed: set[str] | None, field: str, text: str) -> sp.Expr:
    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise MecatrailError(f"{field}: {value!r} in {text!r} is not a number")
        return sp.Integer(value) if isinstance(value, int) else sp.Float(value)
    if isinstance(node, ast.Name):
        if node.id in _CONSTANTS:
            return _CONSTANTS[node.id]
        if allowed is None:
            if node.id in _FUNCTIONS or node.id.startswith("_"):
                raise MecatrailError(f"{field}: {node.id!r} in {text!r} is not a valid name")
            return symbol(node.id)
        if node.id in allowed:
            return symbol(node.id)
        raise unknown_name(f"{field} (in {text!r})", node.id, allowed | set(_CONSTANTS))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        operand = _convert(node.operand, allowed, field, text)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left = _convert(node.left, allowed, field, text)
        right = _convert(node.right, allowed, field, text)
        if isinstance(node.op, ast.Pow) and (not right.is_number or abs(float(right)) > _MAX_POWER):
            raise MecatrailError(
                f"{field}: exponent in {text!r} must be a number of size at most {_MAX_POWER}"
            )
        if isinstance(node.op, ast.Div) and right == 0:
            raise MecatrailError(f"{field}: division by zero in {text!r}")
        return _BINARY[type(node.op)](left, right)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        name = node.func.id
        if name not in _FUNCTIONS:
            raise unknown_name(f"{field} (function in {text!r})", name, _FUNCTIONS)
        args = [_convert(arg, allowed, field, text) for arg in node.args]
        expected = 2 if name == "atan2" else 1
        if len(args) != expected:
            raise MecatrailError(f"{field}: {name}() takes {expected} argument(s) in {text!r}")
        return _FUNCTIONS[name](*args)
    raise MecatrailError(
        f"{field}: {text!r} is not allowed; use numbers, names, + - * / **, and functions "
        + " ".join(sorted(_FUNCTIONS))
    )
