r"""The generated kernel inserted into the integrator template: the template's kernel block
replaced by a train's functions, and the Runge-Kutta stages unrolled for its state size.

The template (:mod:`mecatrail.simulation.compiled.dop853`) holds a block between the markers
``# >>> kernel`` and ``# <<< kernel`` with stand-in kernel functions; as it is (the linked
rendering) it takes the kernel functions as its first argument ``kern`` (``kern.rhs(...)``),
which :func:`inline_calls` turns into direct calls of module globals (numba inlines them):
the inlined rendering, a train's own module. The unrolled stages and step end
(:func:`stages_source`, :func:`finish_source`) do the loops' operations in the loops' order,
so every rendering gives the same numbers bit for bit.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from mecatrail.numeric.printer import MATH_NAMES

if TYPE_CHECKING:
    from mecatrail.numeric.kernel import KernelSource

#: numba's options of every generated function.
OPTIONS = 'cache=True, error_model="numpy"'
_BEGIN = "# >>> kernel"
#: Kernel functions a block may leave out (no recovered coordinates, no closed-form pose).
_STUBS = {"anchor": "def anchor(q, p, c):\n", "complete": "def complete(q, q0, p, c, t):\n"}
_END = "# <<< kernel"


def module_source(
    kernel: KernelSource,
    template: str,
    header: str = "",
    tableau: Tableau | None = None,
) -> str:
    """The module for ``kernel``: ``template`` (the source of an integrator module with a
    block between the kernel markers) with that block replaced by the kernel, and with
    ``tableau`` the stages and the end of a step unrolled (:func:`stages_source`,
    :func:`finish_source`).
    """
    block = kernel.source
    if tableau is not None:
        block += "\n\n" + stages_source(kernel.n_state, tableau.a)
        block += "\n\n" + finish_source(kernel.n_state, tableau)
    return insert_block(block, template, header)


@dataclass(frozen=True)
class Tableau:
    """The coefficients of an embedded Runge-Kutta pair: the matrix ``a``, the weights ``b``
    of the solution and those of the error estimates ``e5``, ``e3`` (length ``S + 1``: the
    last for ``f(y_new)``)."""

    a: Sequence[Sequence[float]]
    b: Sequence[float]
    e5: Sequence[float]
    e3: Sequence[float]


def _sum(weights: Sequence[float], i: int) -> str:
    terms = [f"{float(w)!r}*k[{j}, {i}]" for j, w in enumerate(weights) if w != 0.0]
    return " + ".join(terms) or "0.0"


def finish_source(n: int, tableau: Tableau) -> str:
    r"""Source of ``finish(y, step, k, c, y_new, f, e5, e3)``, the end of a step:

    .. math::

        y_{new} = y + h \sum_j b_j k_j, \qquad k_{S+1} = f(y_{new}), \qquad
        e_5 = \sum_j e_{5,j} k_j, \qquad e_3 = \sum_j e_{3,j} k_j,

    unrolled as :func:`stages_source` (bit for bit the loops' result).
    """
    s = len(tableau.b)
    lines = [f"@njit({OPTIONS})", "def finish(y, step, k, c, y_new, f, e5, e3):"]
    lines += [f"    y_new[{i}] = y[{i}] + step*({_sum(tableau.b, i)})" for i in range(n)]
    lines.append("    rhs(y_new, c, f)")
    lines += [f"    k[{s}, {i}] = f[{i}]" for i in range(n)]
    lines += [f"    e5[{i}] = {_sum(tableau.e5, i)}" for i in range(n)]
    lines += [f"    e3[{i}] = {_sum(tableau.e3, i)}" for i in range(n)]
    return "\n".join(lines) + "\n"


def stages_source(n: int, a: Sequence[Sequence[float]]) -> str:
    r"""Source of ``stages(y, step, k, c, stage, f)`` for a state of ``n`` components:

    .. math::

        k_s = f\Bigl(y + h \sum_{j<s,\ a_{sj} \ne 0} a_{sj}\, k_j\Bigr), \qquad
        s = 2, \dots, S,

    written out with the coefficients as literals and the zeros left out. Same operations
    in the same order as the loops (bit for bit the same result, adding a zero term is exact)
    but no loop counters, no reads of ``a`` and short chains the processor overlaps.
    """
    lines = [f"@njit({OPTIONS})", "def stages(y, step, k, c, stage, f):"]
    for s in range(1, len(a)):
        for i in range(n):
            lines.append(f"    stage[{i}] = y[{i}] + step*({_sum(a[s][:s], i)})")
        lines.append("    rhs(stage, c, f)")
        lines += [f"    k[{s}, {i}] = f[{i}]" for i in range(n)]
    return "\n".join(lines) + "\n"


def insert_block(block: str, template: str, header: str = "") -> str:
    """``template`` with the block between the kernel markers replaced by ``block`` (the
    source of ``prepare``, ``rhs`` and ``close``), after the imports the block may use."""
    start = template.index(_BEGIN)
    stop = template.index(_END) + len(_END)
    for name, stub in _STUBS.items():  # a kernel that recovers nothing may leave them out
        if f"def {name}(" not in block:
            block += f"\n\n@njit({OPTIONS})\n{stub}    return\n"
    for name in ("stages", "finish"):  # the template's loops, called directly
        if f"def {name}(" not in block:
            block += "\n\n" + inline_calls(_block_function(template, name))
    imports = "from math import " + ", ".join(MATH_NAMES) + "\n\nAbs = abs\n\n\n"
    return header + inline_calls(template[:start]) + imports + block + inline_calls(template[stop:])


def _block_function(template: str, name: str) -> str:
    """The source of function ``name`` in the template's kernel block, decorator included."""
    block = template[template.index(_BEGIN) : template.index(_END)]
    start = block.rindex("@njit", 0, block.index(f"def {name}("))
    stop = block.find("\n\n\n", start)
    return block[start : stop if stop >= 0 else len(block)].rstrip() + "\n"


def inline_calls(template: str) -> str:
    """The integrator text with its kernel functions called directly, as module globals.

    The template as it is (the linked rendering) takes the kernel functions as its first
    argument ``kern`` and calls ``kern.rhs(...)``; dropping ``kern, `` and ``kern.`` leaves
    ``rhs(...)``, a global numba inlines. Nothing else changes, so both renderings do the
    same arithmetic.
    """
    return _KERN_CALL.sub("", _KERN_ARG.sub("", template))


_KERN_ARG = re.compile(r"\bkern,\s*")
_KERN_CALL = re.compile(r"\bkern\.")
