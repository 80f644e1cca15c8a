"""The train as data: one interpreter, shared by every train, runs a train's kernel.

:class:`Tape` holds a train's five kernel functions as programs (:mod:`mecatrail.numeric.tape`,
made from the generated source), and :func:`run` executes a program row by row, one
floating-point operation per row in the source's order, so a taped run gives the compiled
run's numbers bit for bit (tested on every preset). The taped integrator
(:mod:`mecatrail.simulation.compiled.shared`) is the integrator template with its calls
``kern.rhs(...)`` written ``kernel_rhs(kern, ...)``, the entry points here: its types do not
depend on the train, so numba compiles it once and every train runs on it.

These functions are compiled into the taped integrator and cached with it in the user
cache (whose key covers this file), not on their own, so nothing is written beside the
package's source. A taped step costs more than a compiled one (each row is a dispatch), so
a train's runs take the tape only until it is worth compiling its functions
(:mod:`mecatrail.simulation.compiled.paths`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from mecatrail.numeric.tape import Program
from mecatrail.simulation.compiled.twist import se2_position

# The operation codes of mecatrail.numeric.tape, written out here: numba freezes globals
# into the machine code and the taped integrator's key covers this file, so a code changed
# there alone must not leave a stale interpreter (a test checks that the two agree).
MUL, ADD, LOAD, STORE, SUB, DIV, NEG, COPY, CALL1, CALL2, SE2 = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10
#: ``FUNCTIONS1`` and ``FUNCTIONS2`` of mecatrail.numeric.tape, in their order (as above).
FUNCTIONS1 = (
    "cos", "sin", "tan", "sqrt", "exp", "log", "acos", "asin", "atan", "cosh", "sinh", "tanh",
    "abs",
)  # fmt: skip
FUNCTIONS2 = ("atan2",)


class Tape(NamedTuple):
    """A train's five kernel functions as programs (:class:`~mecatrail.numeric.tape.Program`),
    packed: the rows of all five in ``code``, their constants in ``consts``, and per function
    ``spans[k] = (first row, end row, first constant, end constant)`` in the order of
    :data:`NAMES`; with the register file they share (one per thread: a run gives each
    chunk its own, :meth:`for_thread`) and an empty array for unused slots. Few arrays,
    because the integrator passes the tape to every function it calls."""

    code: np.ndarray
    consts: np.ndarray
    spans: np.ndarray
    registers: np.ndarray
    empty: np.ndarray

    @classmethod
    def of(cls, programs: dict[str, Program]) -> Tape:
        """The tape of the programs named as in :data:`NAMES`."""
        size = max(p.registers for p in programs.values()) + 1  # + the scalar slot
        spans = np.zeros((len(NAMES), 4), dtype=np.int64)
        rows, consts = 0, 0
        for k, name in enumerate(NAMES):
            program = programs[name]
            spans[k] = rows, rows + len(program.code), consts, consts + len(program.consts)
            rows, consts = int(spans[k, 1]), int(spans[k, 3])
        code = np.concatenate([programs[n].code.reshape(-1, 4) for n in NAMES]).astype(np.int64)
        values = np.concatenate([programs[n].consts for n in NAMES]).astype(np.float64)
        return cls(np.ascontiguousarray(code), values, spans, np.zeros(size), np.zeros(0))

    def for_thread(self) -> Tape:
        """The same programs with a register file of their own."""
        return self._replace(registers=np.zeros_like(self.registers))


#: The kernel functions, in the order of :attr:`Tape.spans`.
NAMES = ("prepare", "rhs", "close", "anchor", "complete")


@njit(error_model="numpy")
def run(
    code: np.ndarray,
    consts: np.ndarray,
    span: np.ndarray,
    r: np.ndarray,
    a0: np.ndarray,
    a1: np.ndarray,
    a2: np.ndarray,
    a3: np.ndarray,
    t: float,
) -> None:
    """Execute the program of a packed tape (``code``, ``consts``; see :class:`Tape`) whose
    rows and constants ``span`` bounds (a row of :attr:`Tape.spans`; rows as in
    :class:`~mecatrail.numeric.tape.Program`) on the registers ``r``, with the argument
    arrays ``a0``-``a3`` and the scalar ``t``. (The span is an array, not the program's
    number, so that numba compiles one ``run`` for all five callers, not one per literal.)"""
    first, end, c_first, c_end = span[0], span[1], span[2], span[3]
    for i in range(c_first, c_end):
        r[i - c_first] = consts[i]
    r[c_end - c_first] = t
    for i in range(first, end):
        op = code[i, 0]
        d = code[i, 1]
        a = code[i, 2]
        b = code[i, 3]
        if op == MUL:
            r[d] = r[a] * r[b]
        elif op == ADD:
            r[d] = r[a] + r[b]
        elif op == LOAD:
            if a == 0:
                r[d] = a0[b]
            elif a == 1:
                r[d] = a1[b]
            elif a == 2:
                r[d] = a2[b]
            else:
                r[d] = a3[b]
        elif op == STORE:
            if d == 0:
                a0[a] = r[b]
            elif d == 1:
                a1[a] = r[b]
            elif d == 2:
                a2[a] = r[b]
            else:
                a3[a] = r[b]
        elif op == SUB:
            r[d] = r[a] - r[b]
        elif op == DIV:
            r[d] = r[a] / r[b]
        elif op == NEG:
            r[d] = -r[a]
        elif op == COPY:
            r[d] = r[a]
        elif op == CALL1:
            r[d] = _call1(b, r[a])
        elif op == CALL2:
            r[d] = _call2(b, r[a], r[a + 1])
        elif op == SE2:
            x, y = se2_position(r[a], r[a + 1], r[a + 2], r[a + 3], r[a + 4], r[a + 5], r[a + 6])
            r[d] = x
            r[d + 1] = y


@njit(error_model="numpy", inline="always")
def _call1(f: int, x: float) -> float:
    """``FUNCTIONS1[f](x)`` (:mod:`mecatrail.numeric.tape`)."""
    if f == 0:
        return math.cos(x)
    if f == 1:
        return math.sin(x)
    if f == 2:
        return math.tan(x)
    if f == 3:
        return math.sqrt(x)
    if f == 4:
        return math.exp(x)
    if f == 5:
        return math.log(x)
    if f == 6:
        return math.acos(x)
    if f == 7:
        return math.asin(x)
    if f == 8:
        return math.atan(x)
    if f == 9:
        return math.cosh(x)
    if f == 10:
        return math.sinh(x)
    if f == 11:
        return math.tanh(x)
    return abs(x)


@njit(error_model="numpy", inline="always")
def _call2(f: int, x: float, y: float) -> float:
    """``FUNCTIONS2[f](x, y)``."""
    if f == 0:
        return math.atan2(x, y)
    return math.nan  # no other code is made (mecatrail.numeric.tape)


@njit(error_model="numpy")
def kernel_prepare(kern: Tape, p: np.ndarray, u: np.ndarray, c: np.ndarray) -> None:
    """``prepare(p, u, c)`` of the taped kernel ``kern``."""
    run(kern.code, kern.consts, kern.spans[0], kern.registers, p, u, c, kern.empty, 0.0)


@njit(error_model="numpy")
def kernel_rhs(kern: Tape, y: np.ndarray, c: np.ndarray, out: np.ndarray) -> None:
    """``rhs(y, c, out)`` of the taped kernel ``kern``."""
    run(kern.code, kern.consts, kern.spans[1], kern.registers, y, c, out, kern.empty, 0.0)


@njit(error_model="numpy")
def kernel_close(kern: Tape, q: np.ndarray, p: np.ndarray) -> None:
    """``close(q, p)`` of the taped kernel ``kern``."""
    run(kern.code, kern.consts, kern.spans[2], kern.registers, q, p, kern.empty, kern.empty, 0.0)


@njit(error_model="numpy")
def kernel_anchor(kern: Tape, q: np.ndarray, p: np.ndarray, c: np.ndarray) -> None:
    """``anchor(q, p, c)`` of the taped kernel ``kern``."""
    run(kern.code, kern.consts, kern.spans[3], kern.registers, q, p, c, kern.empty, 0.0)


@njit(error_model="numpy")
def kernel_complete(
    kern: Tape, q: np.ndarray, q0: np.ndarray, p: np.ndarray, c: np.ndarray, t: float
) -> None:
    """``complete(q, q0, p, c, t)`` of the taped kernel ``kern``."""
    run(kern.code, kern.consts, kern.spans[4], kern.registers, q, q0, p, c, t)
