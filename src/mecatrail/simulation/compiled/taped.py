"""A train's kernel as a tape: its five functions read from the generated module as programs
(:mod:`mecatrail.numeric.tape`) for the interpreter of
:mod:`mecatrail.simulation.compiled.tapevm`, which the shared taped integrator
(:mod:`mecatrail.simulation.compiled.shared`) runs.

The programs are made from the generated module's text on disk, the text the compiled
module was imported from: a module is written once per cache key, atomically, and its text
is fixed by the key (the train and every source that produced it), so the two agree. The
module is read from the user's cache directory, so every element a program loads or stores
is checked against its array's length before anything runs (the interpreter, like the
compiled code, does not check).
"""

from __future__ import annotations

import ast
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from mecatrail.numeric.tape import LOAD, STORE, Program, TapeError, tape
from mecatrail.simulation.compiled.tapevm import Tape

if TYPE_CHECKING:
    from mecatrail.simulation.compiled.loader import FastKernel

#: The arguments of each kernel function (array names, scalar names), as generated, in the
#: order of :data:`mecatrail.simulation.compiled.tapevm.NAMES`.
TAPE_ARGUMENTS = {
    "prepare": (("p", "u", "c"), ()),
    "rhs": (("y", "c", "out"), ()),
    "close": (("q", "p"), ()),
    "anchor": (("q", "p", "c"), ()),
    "complete": (("q", "q0", "p", "c"), ("t",)),
}


def kernel_tape(kernel: FastKernel) -> Tape | None:
    """The five kernel functions of ``kernel`` as programs, or ``None`` if the module cannot
    be read, a function is not straight-line arithmetic or an element lies outside its
    array (then the functions are compiled instead). Memoized per module."""
    if kernel.path not in _TAPES:
        try:
            tree = ast.parse(kernel.path.read_text(encoding="utf-8"))
            programs = {
                name: tape(tree, name, arrays, scalars)
                for name, (arrays, scalars) in TAPE_ARGUMENTS.items()
            }
        except (TapeError, SyntaxError, ValueError, OSError):  # ValueError: bad UTF-8, NUL
            _TAPES[kernel.path] = None
        else:
            sizes = _sizes(kernel)
            fits = all(
                _in_bounds(programs[name], arrays, sizes)
                for name, (arrays, _) in TAPE_ARGUMENTS.items()
            )
            _TAPES[kernel.path] = Tape.of(programs) if fits else None
    return _TAPES[kernel.path]


_TAPES: dict[Path, Tape | None] = {}


def _sizes(kernel: FastKernel) -> dict[str, int]:
    """The length of each array a kernel function takes
    (:func:`mecatrail.simulation.compiled.arguments.layout`: ``c`` has ``lay[0]`` entries, ``y`` the
    active coordinates and a cosine and a sine per lifted angle)."""
    lay = kernel.layout
    n_q = len(kernel.coordinates)
    n_y = int(lay[1] + 2 * lay[-1])
    return {"p": len(kernel.parameters), "u": len(kernel.independent), "c": int(lay[0]),
            "y": n_y, "out": n_y, "q": n_q, "q0": n_q}  # fmt: skip


def _in_bounds(program: Program, arrays: Sequence[str], sizes: dict[str, int]) -> bool:
    """Whether every element ``program`` loads or stores lies in its array."""
    code = program.code
    for op, slot, index in ((LOAD, 2, 3), (STORE, 1, 2)):
        rows = code[code[:, 0] == op]
        if rows.size and (rows[:, slot].min() < 0 or rows[:, slot].max() >= len(arrays)):
            return False
        for k, name in enumerate(arrays):
            at = rows[rows[:, slot] == k][:, index]
            if at.size and (at.min() < 0 or at.max() >= sizes[name]):
                return False
    return True
