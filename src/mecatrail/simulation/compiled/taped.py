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
import hashlib
import re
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
    (:func:`mecatrail.simulation.compiled.layout.layout`: ``c`` has ``lay[0]`` entries, ``y`` the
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


def taped_calls(template: str) -> str:
    """The integrator template's text calling a :class:`~mecatrail.simulation.compiled.tapevm.Tape`
    ``kern``: ``kern.rhs(...)`` becomes ``kernel_rhs(kern, ...)`` (and so for the other four
    functions), the interpreter's entry points, and the docstring says so. Nothing else
    changes, so the taped integrator does the linked one's arithmetic
    (:mod:`mecatrail.simulation.compiled.dop853_taped` is this text, checked by a test).

    The header holds a digest of the interpreter's source: numba's cache of the taped
    integrator watches only its own file, so a changed interpreter must change this one
    (the test fails until it is written again, which renews the cache)."""
    calls = _CALL.sub(r"kernel_\1(kern, ", template)
    first = calls.index("\n\n", calls.index('"""')) + 2  # after the docstring's summary
    calls = calls[:first] + _NOTE + calls[first:]
    head = calls.index("\nfrom mecatrail.simulation.compiled.twist import")
    interpreter = hashlib.sha256((Path(__file__).parent / "tapevm.py").read_bytes())
    stamp = f"# made with tapevm.py {interpreter.hexdigest()[:16]}\n"
    return _HEADER + stamp + calls[:head] + _IMPORT + calls[head:]


_CALL = re.compile(r"\bkern\.(prepare|rhs|close|anchor|complete)\(")
_HEADER = (
    "# generated from dop853.py by mecatrail.simulation.compiled.taped.taped_calls; do not edit\n"
    "# (python -m mecatrail.simulation.compiled.taped writes it again)\n"
)
_NOTE = (
    "The *taped* rendering of the template below: ``kern`` is a\n"
    ":class:`~mecatrail.simulation.compiled.tapevm.Tape` and every call of a kernel function\n"
    "goes to the interpreter (``kernel_rhs(kern, ...)``); the rest of the text is the\n"
    "template's.\n\n"
)
_IMPORT = (
    "\nfrom mecatrail.simulation.compiled.tapevm import (\n"
    "    kernel_anchor,\n    kernel_close,\n    kernel_complete,\n    kernel_prepare,\n"
    "    kernel_rhs,\n)"
)


if __name__ == "__main__":  # pragma: no cover - writes the taped integrator from its template
    _here = Path(__file__).parent
    _text = taped_calls((_here / "dop853.py").read_text(encoding="utf-8"))
    (_here / "dop853_taped.py").write_text(_text, encoding="utf-8")
