"""A generated kernel function as data: the same arithmetic as a flat list of operations.

The five functions of a train's kernel (``prepare``, ``rhs``, ``close``, ``anchor``,
``complete``; see :mod:`mecatrail.simulation.compiled.pointers`) are straight-line Python that numba
compiles per train, a second or more of a train's first run. :func:`tape` turns the source
of one of them into a :class:`Program`: rows ``(op, dst, a, b)`` over a register file, run
by one interpreter compiled once per installation
(:func:`mecatrail.simulation.compiled.tapevm.run`). Each row is one floating-point operation of the
source, in Python's order of evaluation (left to right, as the tree of the source nests
them), so the interpreter rounds as the compiled function does: ``x*y + z`` is
``t = x*y; t + z``, never a fused multiply-add (numba compiles without ``fastmath``).

Integer constants combine as integers (numba types them ``int64``) and become floats where
they meet a float; ``1/2`` is a true division, as in Python and numba. A construct outside
straight-line arithmetic (a loop, a branch, a power other than those the printer writes
as products) raises :class:`TapeError`; the caller then compiles the function instead.

Registers: ``0 .. len(consts) - 1`` hold the constants (loaded once by the interpreter),
the rest the values of the statements in order (a name assigned again gets a new register).
"""

from __future__ import annotations

import ast
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mecatrail.core.errors import MecatrailError

# operation codes (the interpreter's dispatch order follows their frequency)
MUL, ADD, LOAD, STORE, SUB, DIV, NEG, COPY = 0, 1, 2, 3, 4, 5, 6, 7
CALL1, CALL2, SE2 = 8, 9, 10
#: One-argument functions of ``math`` the printer writes, by their code in ``CALL1`` rows.
FUNCTIONS1 = (
    "cos", "sin", "tan", "sqrt", "exp", "log", "acos", "asin", "atan", "cosh", "sinh", "tanh",
    "abs",
)  # fmt: skip
#: Two-argument functions, by their code in ``CALL2`` rows.
FUNCTIONS2 = ("atan2",)
_ALIASES = {"Abs": "abs"}
_CONSTANTS = {"pi": float(np.pi), "e": float(np.e)}
_BINARY = {ast.Mult: MUL, ast.Add: ADD, ast.Sub: SUB, ast.Div: DIV}
#: Arguments of ``se2_position`` (:mod:`mecatrail.simulation.compiled.twist`).
SE2_ARGS = 7


class TapeError(MecatrailError):
    """The source is not straight-line arithmetic the interpreter runs."""


@dataclass(frozen=True)
class Program:
    """A kernel function as rows ``(op, dst, a, b)`` (``int64``, shape ``(n, 4)``).

    ``LOAD dst, slot, k``: ``r[dst] = arrays[slot][k]``; ``STORE slot, k, src``:
    ``arrays[slot][k] = r[src]``; ``MUL/ADD/SUB/DIV dst, a, b``: ``r[dst] = r[a] op r[b]``;
    ``NEG dst, a``; ``COPY dst, a``; ``CALL1 dst, a, f``: ``r[dst] = FUNCTIONS1[f](r[a])``;
    ``CALL2 dst, a, f``: ``r[dst] = FUNCTIONS2[f](r[a], r[a + 1])``; ``SE2 dst, a``:
    ``r[dst], r[dst + 1] = se2_position(r[a], ..., r[a + 6])``. The arrays are the
    function's array arguments in order (slots 0-3); a scalar argument (``complete``'s
    ``t``) is the register after the constants.
    """

    name: str
    code: np.ndarray
    consts: np.ndarray
    registers: int


def tape(
    source: str | ast.Module, name: str, arrays: Sequence[str], scalars: Sequence[str] = ()
) -> Program:
    """The :class:`Program` of function ``name`` in the module source ``source`` (text, or
    parsed once with :func:`ast.parse` for several functions).

    ``arrays``: the names of its array arguments in order (at most four), ``scalars``: of
    its scalar arguments (at most one), as the function declares them.

    Raises
    ------
    TapeError
        If the function is missing, its arguments differ, or it does more than
        straight-line arithmetic on its arguments.
    """
    tree = ast.parse(source) if isinstance(source, str) else source
    found = [node for node in tree.body if isinstance(node, ast.FunctionDef) and node.name == name]
    if len(found) != 1:
        raise TapeError(f"tape: {len(found)} functions named {name!r}", field="name", value=name)
    function = found[0]
    declared = [a.arg for a in function.args.args]
    if declared != [*arrays, *scalars] or len(arrays) > 4 or len(scalars) > 1:
        wanted = ", ".join([*arrays, *scalars])
        raise TapeError(
            f"tape: {name} takes ({', '.join(declared)}), not ({wanted})",
            field=name,
            value=declared,
        )
    return _Builder(name, list(arrays), list(scalars)).build(function.body)


class _Builder:
    """Lowers straight-line statements to rows (see :class:`Program`)."""

    def __init__(self, name: str, arrays: list[str], scalars: list[str]) -> None:
        self.name = name
        self.arrays = {a: k for k, a in enumerate(arrays)}
        self.scalars = scalars
        self.rows: list[tuple[int, int, int, int]] = []
        self.consts: list[float] = []
        self.const_index: dict[bytes, int] = {}
        self.names: dict[str, int] = {}
        self.next = 0  # registers of values, numbered from 0; shifted past the constants last

    def fail(self, node: ast.AST, why: str) -> TapeError:
        return TapeError(
            f"tape: {self.name}: {why}: {ast.unparse(node)!r}", field=self.name, value=why
        )

    def build(self, body: list[ast.stmt]) -> Program:
        for scalar in self.scalars:
            self.names[scalar] = self.value()
        for statement in body:
            self.statement(statement)
        shift = len(self.consts)
        code = np.array(
            [self.shifted(row, shift) for row in self.rows] or np.zeros((0, 4)), dtype=np.int64
        ).reshape(-1, 4)
        consts = np.array(self.consts, dtype=np.float64)
        return Program(self.name, code, consts, shift + self.next)

    @staticmethod
    def shifted(row: tuple[int, int, int, int], shift: int) -> tuple[int, int, int, int]:
        """Value registers placed after the constants (encoded negative until then)."""

        def at(r: int) -> int:
            return -r - 1 if r < 0 else r + shift

        op, dst, a, b = row
        if op == LOAD:
            return op, at(dst), a, b
        if op == STORE:
            return op, dst, a, at(b)
        if op in (CALL1, CALL2):
            return op, at(dst), at(a), b
        if op in (NEG, COPY, SE2):
            return op, at(dst), at(a), b
        return op, at(dst), at(a), at(b)

    def value(self) -> int:
        self.next += 1
        return self.next - 1

    def const(self, number: float) -> int:
        """The (negative, until shifted) register of a float constant."""
        key = np.float64(number).tobytes()
        if key not in self.const_index:
            self.const_index[key] = len(self.consts)
            self.consts.append(float(number))
        return -self.const_index[key] - 1

    def statement(self, node: ast.stmt) -> None:
        if isinstance(node, ast.Return) and node.value is None:
            return
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            return  # a docstring
        if not isinstance(node, ast.Assign) or len(node.targets) != 1:
            raise self.fail(node, "not a single assignment")
        target = node.targets[0]
        if isinstance(target, ast.Tuple):
            self.pair(target, node.value)
            return
        register = self.float_register(self.expr(node.value), node.value)
        self.assign(target, register)

    def assign(self, target: ast.expr, register: int) -> None:
        if isinstance(target, ast.Name):
            if target.id in self.arrays or target.id in self.scalars:
                raise self.fail(target, "an argument assigned")
            self.names[target.id] = register
            return
        slot, index = self.element(target)
        self.rows.append((STORE, slot, index, register))

    def pair(self, target: ast.Tuple, value: ast.expr) -> None:
        if not (
            len(target.elts) == 2
            and isinstance(value, ast.Call)
            and isinstance(value.func, ast.Name)
            and value.func.id == "se2_position"
            and len(value.args) == SE2_ARGS
            and not value.keywords
        ):
            raise self.fail(value, "a tuple assignment other than se2_position")
        args = [self.float_register(self.expr(a), a) for a in value.args]
        base = self.next
        for register in args:  # the arguments in consecutive registers
            self.rows.append((COPY, self.value(), register, 0))
        out = self.value()
        self.value()
        self.rows.append((SE2, out, base, 0))
        self.assign(target.elts[0], out)
        self.assign(target.elts[1], out + 1)

    def element(self, node: ast.expr) -> tuple[int, int]:
        """``(slot, index)`` of ``array[k]`` with a literal ``k >= 0``."""
        if (
            isinstance(node, ast.Subscript)
            and isinstance(node.value, ast.Name)
            and node.value.id in self.arrays
            and isinstance(node.slice, ast.Constant)
            and type(node.slice.value) is int
            and node.slice.value >= 0
        ):
            return self.arrays[node.value.id], node.slice.value
        raise self.fail(node, "not an element of an argument array")

    def float_register(self, value: _Reg | int | float, node: ast.expr) -> int:
        """A register for ``value``: a register as it is, an integer or float constant as a
        float constant (numba converts the ``int64`` where it meets a float)."""
        if isinstance(value, _Reg):
            return value.r
        return self.const(float(value))

    def expr(self, node: ast.expr) -> _Reg | int | float:
        """The value of ``node``: a register, or a Python number (integers folded)."""
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            number: int | float = node.value  # type: ignore[assignment]
            return number
        if isinstance(node, ast.Name):
            if node.id in self.names:
                return _Reg(self.names[node.id])
            if node.id in _CONSTANTS:
                return _CONSTANTS[node.id]
            raise self.fail(node, "an unknown name")
        if isinstance(node, ast.Subscript):
            slot, index = self.element(node)
            dst = self.value()
            self.rows.append((LOAD, dst, slot, index))
            return _Reg(dst)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            operand = self.expr(node.operand)
            if not isinstance(operand, _Reg):
                return -operand
            dst = self.value()
            self.rows.append((NEG, dst, operand.r, 0))
            return _Reg(dst)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = self.expr(node.left), self.expr(node.right)
            op = _BINARY[type(node.op)]
            if type(left) is int and type(right) is int:
                return _fold(op, left, right, node, self)
            if not isinstance(left, _Reg) and not isinstance(right, _Reg):
                return _fold_float(op, float(left), float(right), node, self)
            dst = self.value()
            self.rows.append(
                (op, dst, self.float_register(left, node), self.float_register(right, node))
            )
            return _Reg(dst)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            fname = _ALIASES.get(node.func.id, node.func.id)
            args = [self.float_register(self.expr(a), a) for a in node.args]
            if fname in FUNCTIONS1 and len(args) == 1:
                dst = self.value()
                self.rows.append((CALL1, dst, args[0], FUNCTIONS1.index(fname)))
                return _Reg(dst)
            if fname in FUNCTIONS2 and len(args) == 2:
                base = self.next
                for register in args:
                    self.rows.append((COPY, self.value(), register, 0))
                dst = self.value()
                self.rows.append((CALL2, dst, base, FUNCTIONS2.index(fname)))
                return _Reg(dst)
        raise self.fail(node, "not straight-line arithmetic")


@dataclass(frozen=True)
class _Reg:
    """A value held in a register (as opposed to a Python number)."""

    r: int


def _fold(op: int, left: int, right: int, node: ast.expr, builder: _Builder) -> int | float:
    """Integer arithmetic as numba does it on ``int64`` (``/`` a true division)."""
    if op == DIV:
        if right == 0:
            raise builder.fail(node, "a division by the integer zero")
        return float(left) / float(right)
    result = left * right if op == MUL else left + right if op == ADD else left - right
    if abs(result) >= 2**53:  # numba's int64 converts exactly only below 2**53
        raise builder.fail(node, "an integer beyond float precision")
    return result


def _fold_float(op: int, left: float, right: float, node: ast.expr, builder: _Builder) -> float:
    """Float arithmetic on literals, as the compiled code does it (IEEE double)."""
    if op == DIV:
        if right == 0.0:
            raise builder.fail(node, "a division of literals by zero")
        return left / right
    return left * right if op == MUL else left + right if op == ADD else left - right
