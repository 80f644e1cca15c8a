"""Numeric code generated once from ``G(q)``: no SymPy past this module.

:func:`generate_source` writes plain Python source through the one printer of
:mod:`mecatrail.numeric.printer` (``math`` functions, scalar statements, common
subexpressions eliminated) for two functions::

    G(q, p, out)        # out[i, j] = G_ij(q; p)
    rhs(q, u, p, out)   # out[i] = sum_j G_ij(q; p) u_j

with ``q`` the coordinates in :attr:`Train.coordinates` order, ``u`` the independent
velocities and ``p`` the parameter values in :attr:`Train.parameters` order. The same source
runs as plain Python (:func:`compile_kinematics`) and compiles under numba.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.numeric.printer import cse_lines, run, unpack


def generate_source(kinematics: Kinematics) -> str:
    """Python source of ``G(q, p, out)`` and ``rhs(q, u, p, out)`` for ``kinematics``."""
    q = kinematics.coordinates
    u = kinematics.independent
    p = kinematics.constraints.parameter_symbols
    n, m = kinematics.G.shape
    entries = [(i, j, kinematics.G[i, j]) for i in range(n) for j in range(m)]
    nonzero = [(i, j, e) for i, j, e in entries if e != 0]
    used = set().union(*(e.free_symbols for _, _, e in nonzero)) if nonzero else set()
    common, reduced = cse_lines([e for _, _, e in nonzero], "_g")

    def header(with_u: bool) -> list[str]:
        lines = unpack(q, "q", used) + unpack(p, "p", used)
        if with_u:
            lines += unpack(u, "u", set(u))
        return lines + common

    g_lines = ["def G(q, p, out):", *header(False)]
    g_lines += [f"    out[{i}, {j}] = 0.0" for i, j, e in entries if e == 0]
    g_lines += [f"    out[{i}, {j}] = {e}" for (i, j, _), e in zip(nonzero, reduced, strict=True)]
    rows: dict[int, list[str]] = {i: [] for i in range(n)}
    for (i, j, _), e in zip(nonzero, reduced, strict=True):
        rows[i].append(f"({e})*{u[j]}")
    r_lines = ["def rhs(q, u, p, out):", *header(True)]
    r_lines += [
        f"    out[{i}] = {' + '.join(terms) if terms else '0.0'}" for i, terms in rows.items()
    ]
    return "\n".join(g_lines) + "\n\n\n" + "\n".join(r_lines) + "\n"


@dataclass(frozen=True, eq=False)
class NumericKinematics:
    """``G(q)`` and ``q_dot = G(q) u`` as plain Python functions of float arrays.

    Attributes
    ----------
    coordinates, independent, parameters
        Names, in the order the arrays use.
    source
        The generated source (see :func:`generate_source`).
    """

    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    parameters: tuple[str, ...]
    source: str
    _namespace: dict[str, Any] = field(repr=False)

    def G(self, q: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The matrix ``G(q)``, shape ``(n, m)``."""
        out = np.empty((len(self.coordinates), len(self.independent)))
        self._namespace["G"](q, p, out)
        return out

    def qdot(self, q: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The generalized velocities ``G(q) u``, shape ``(n,)``."""
        out = np.empty(len(self.coordinates))
        self._namespace["rhs"](q, u, p, out)
        return out


def compile_kinematics(kinematics: Kinematics) -> NumericKinematics:
    """Generate and compile the numeric form of ``kinematics`` once."""
    if kinematics.chain is not None:  # O(N) statements, from the links (numeric/chainsource)
        from mecatrail.numeric.chainsource import generate_chain_source

        source = generate_chain_source(kinematics.chain)
    else:
        source = generate_source(kinematics)
    namespace = run(source, f"G of {kinematics.train.name or 'train'}")
    return NumericKinematics(
        coordinates=tuple(str(s) for s in kinematics.coordinates),
        independent=tuple(str(s) for s in kinematics.independent),
        parameters=tuple(str(s) for s in kinematics.constraints.parameter_symbols),
        source=source,
        _namespace=namespace,
    )


@lru_cache(maxsize=64)
def compiled(kinematics: Kinematics) -> NumericKinematics:
    """:func:`compile_kinematics`, once per process for each ``kinematics``."""
    return compile_kinematics(kinematics)
