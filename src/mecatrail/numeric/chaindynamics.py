r"""Numeric equations of motion of a long train from its per-link parts
(:mod:`mecatrail.dynamics.perlink`): :math:`O(N)` generated statements, products per state.

Generated once (plain Python, the printer of :mod:`mecatrail.numeric.printer`, common
subexpressions eliminated within each block):

* ``program(q, u, p, G, qdot, gdu)``: the chain's program once per input (``G``'s columns),
  once with ``u`` (:math:`\dot q = G u`), then its time derivative (:math:`\dot G u`);
* ``bodies(q, qdot, p, Mb, cb)``: each body's :math:`M_B` and :math:`c_B` at its own
  coordinates :math:`s_B = P_B q`;
* ``close(q, p)``: the trailer positions from the hitch closure (eq. 23).

Per state, with NumPy,

.. math::

    M_q = \sum_B P_B^T M_B P_B, \qquad
    \mathit{bias} = \sum_B P_B^T c_B + c_w W \dot q, \qquad
    M = G^T M_q G, \quad h = G^T (M_q \dot G u + \mathit{bias}), \quad B = G^T S,

``S`` selecting the driven wheel angles (so :math:`B = G_{S}^T`, the driven rows of ``G``).
The interface is :class:`~mecatrail.numeric.dynamics.NumericDynamics`'s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import sympy as sp

from mecatrail.dynamics.perlink import ChainDynamics
from mecatrail.model import inertia
from mecatrail.model.geometry import Train
from mecatrail.numeric.dynamics import Solved
from mecatrail.numeric.printer import Printer, cse_lines, free, function_source, run, unpack


def _block_lines(block: list[tuple[sp.Symbol, sp.Expr]], prefix: str) -> list[str]:
    lines, printed = cse_lines([e for _, e in block], prefix)
    return lines + [f"    {w} = {e}" for (w, _), e in zip(block, printed, strict=True)]


def generate_program(dyn: ChainDynamics) -> str:
    """Source of ``program(q, u, p, G, qdot, gdu)`` (module docstring)."""
    c = dyn.chain.constraints
    q, p, u = c.coordinates, c.parameter_symbols, dyn.chain.independent
    printer = Printer()
    body: list[str] = []
    for k, block in enumerate(dyn.program):
        body += _block_lines(block, f"_x{k}_")
    outputs = [printer.doprint(r) for r in dyn.rates]
    used = free([e for block in dyn.program for _, e in block] + list(dyn.rates))
    used |= free([e for block in dyn.derivatives for _, e in block])
    used |= free([e for _, e in dyn.coordinate_rates] + list(dyn.rate_derivatives))
    lines = ["def program(q, u, p, G, qdot, gdu):", *unpack(q, "q", used), *unpack(p, "p", used)]
    for j in range(len(u)):
        lines += [f"    {w} = {float(i == j)!r}" for i, w in enumerate(u)]
        lines += body + [f"    G[{i}, {j}] = {e}" for i, e in enumerate(outputs)]
    lines += unpack(u, "u", set(u)) + body
    lines += [f"    qdot[{i}] = {e}" for i, e in enumerate(outputs)]
    lines += _block_lines(list(dyn.coordinate_rates), "_v")
    for k, block in enumerate(dyn.derivatives):
        lines += _block_lines(block, f"_y{k}_")
    common, printed = cse_lines(list(dyn.rate_derivatives), "_z")
    lines += common + [f"    gdu[{i}] = {e}" for i, e in enumerate(printed)]
    return "\n".join(lines) + "\n"


def generate_bodies(dyn: ChainDynamics) -> str:
    """Source of ``bodies(q, qdot, p, Mb, cb)``: ``Mb[k, a, b]``, ``cb[k, a]`` of each
    body at the state (module docstring)."""
    c = dyn.chain.constraints
    q, qdot = sp.Matrix(c.coordinates), sp.Matrix(c.rates)
    p = (*c.parameter_symbols, *dyn.masses)
    outputs: list[tuple[str, sp.Expr]] = []
    for k, part in enumerate(dyn.bodies):
        slope = sp.Matrix([list(part.selection[2])])
        theta, theta_dot = part.own[2], part.own_rates[2]
        at = {theta: part.heading, theta_dot: (slope * qdot)[0]}
        size = len(part.own)
        outputs += [
            (f"Mb[{k}, {a}, {b}]", part.M_B[a, b].xreplace(at))
            for a in range(size)
            for b in range(size)
            if part.M_B[a, b] != 0
        ]
        outputs += [
            (f"cb[{k}, {a}]", part.c_B[a].xreplace(at)) for a in range(size) if part.c_B[a] != 0
        ]
    exprs = [e for _, e in outputs]
    used = free(exprs)
    lines = ["def bodies(q, qdot, p, Mb, cb):"]
    lines += unpack(list(q), "q", used) + unpack(list(qdot), "qdot", used) + unpack(p, "p", used)
    common, printed = cse_lines(exprs, "_m")
    lines += common + [f"    {t} = {e}" for (t, _), e in zip(outputs, printed, strict=True)]
    if not outputs:
        lines.append("    return")
    return "\n".join(lines) + "\n"


def generate_close(dyn: ChainDynamics) -> str:
    """Source of ``close(q, p)``: the trailer positions from the hitch closure."""
    c = dyn.chain.constraints
    q, p = c.coordinates, c.parameter_symbols
    hitched = c.hitched_positions
    exprs = list(hitched.values())
    used = free(exprs)
    lines = ["def close(q, p):", *unpack(q, "q", used), *unpack(p, "p", used)]
    common, printed = cse_lines(exprs, "_h")
    lines += common + [f"    q[{q.index(s)}] = {e}" for s, e in zip(hitched, printed, strict=True)]
    if not exprs:
        lines.append("    return")
    return "\n".join(lines) + "\n"


def generate_chain_dynamics(dyn: ChainDynamics) -> str:
    """The whole generated source: ``program``, ``bodies`` and ``close``."""
    return "\n\n".join((generate_program(dyn), generate_bodies(dyn), generate_close(dyn)))


@dataclass(frozen=True, eq=False)
class ChainNumericDynamics(Solved):
    """The per-link equations of motion as functions of float arrays, with the interface of
    :class:`~mecatrail.numeric.dynamics.NumericDynamics`.

    Attributes
    ----------
    coordinates, independent, parameters, torques
        Names, in the order the arrays ``q``, ``u``, ``p`` (the train's parameters, then the
        mass parameters) and ``tau`` use.
    source
        The generated source (:func:`generate_chain_dynamics`).
    selection
        :math:`P_B` of every body, stacked and padded with zero rows, ``(K, a, n)``.
    driven, wheels, friction
        Indices of the driven wheel angles and of every wheel angle; index of ``c_w`` in
        ``p``.
    """

    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    parameters: tuple[str, ...]
    torques: tuple[str, ...]
    source: str
    selection: np.ndarray
    driven: tuple[int, ...]
    wheels: tuple[int, ...]
    friction: int
    _namespace: dict[str, Any] = field(repr=False)
    _train: Train = field(repr=False)

    def kinematic_terms(
        self, q: np.ndarray, u: np.ndarray, p: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""``(G(q), G(q) u, G_dot(q, u) u)``."""
        n, m = len(self.coordinates), len(self.independent)
        G, qdot, gdu = np.empty((n, m)), np.empty(n), np.empty(n)
        self._namespace["program"](q, u, p, G, qdot, gdu)
        return G, qdot, gdu

    def G(self, q: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``G(q)``, shape ``(n, m)``."""
        return self.kinematic_terms(q, np.zeros(len(self.independent)), p)[0]

    def _bodies(
        self, q: np.ndarray, qdot: np.ndarray, p: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Every body's ``(M_B, c_B)`` at the state, stacked ``(K, a, a)`` and ``(K, a)``."""
        P = self.selection
        Mb = np.zeros((P.shape[0], P.shape[1], P.shape[1]))
        cb = np.zeros((P.shape[0], P.shape[1]))
        self._namespace["bodies"](q, qdot, p, Mb, cb)
        return Mb, cb

    def _friction(self, qdot: np.ndarray, p: np.ndarray) -> np.ndarray:
        r""":math:`c_w W \dot q`."""
        out = np.zeros(len(self.coordinates))
        wheels = list(self.wheels)
        out[wheels] = p[self.friction] * qdot[wheels]
        return out

    def mass_and_bias(
        self, q: np.ndarray, qdot: np.ndarray, p: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        r"""``(M_q, c(q, q_dot) + c_w W q_dot)`` assembled from the bodies:
        :math:`\sum_B P_B^T M_B P_B` and :math:`\sum_B P_B^T c_B + c_w W \dot q`."""
        P = self.selection
        Mb, cb = self._bodies(q, qdot, p)
        Mq = np.einsum("kai,kaj->ij", P, np.einsum("kab,kbj->kaj", Mb, P))
        return Mq, np.einsum("kai,ka->i", P, cb) + self._friction(qdot, p)

    def terms(
        self, q: np.ndarray, u: np.ndarray, p: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""``(M(q), B(q) tau - h(q, u), G(q) u)``, body by body with :math:`J_B = P_B G`:
        :math:`M = \sum_B J_B^T M_B J_B`, :math:`h = \sum_B J_B^T (M_B P_B \dot G u +
        c_B) + G^T c_w W G u`."""
        G, qdot, gdu = self.kinematic_terms(q, u, p)
        P = self.selection
        Mb, cb = self._bodies(q, qdot, p)
        J = P @ G
        MbJ = Mb @ J
        M = np.einsum("kam,kan->mn", J, MbJ)
        inner = np.einsum("kab,kb->ka", Mb, P @ gdu) + cb
        h = np.einsum("kam,ka->m", J, inner) + G.T @ self._friction(qdot, p)
        return M, G[list(self.driven), :].T @ tau - h, qdot

    def B(self, q: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``B(q) = G^T S``, shape ``(m, k)``."""
        return self.G(q, p)[list(self.driven), :].T.copy()

    def constraint_terms(
        self, q: np.ndarray, qdot: np.ndarray, u: np.ndarray, p: np.ndarray, rows: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(M_q, c + c_w W q_dot, G_dot u, A(q))`` with ``rows`` constraint rows."""
        _, _, gdu = self.kinematic_terms(q, u, p)
        Mq, bias = self.mass_and_bias(q, qdot, p)
        A = self._pfaffian(q, p).reshape(rows, len(self.coordinates))
        return Mq, bias, gdu, A

    @cached_property
    def _pfaffian(self) -> Any:
        """``A(q)`` as a function (generated on first use: only the inverse dynamics'
        constraint forces need it)."""
        from mecatrail.constraints.derive import derived

        c = derived(self._train)
        A = c.expanded_pfaffian
        arrays = {"q": c.coordinates, "p": c.parameter_symbols}
        function = run(function_source("f", arrays, list(A)), "A of a chain")["f"]

        def evaluate(q: np.ndarray, p: np.ndarray) -> np.ndarray:
            out = np.empty(A.rows * A.cols)
            function(q, p, out)
            return out

        return evaluate



def chain_meta(dyn: ChainDynamics) -> dict[str, Any]:
    """What :func:`load_chain_dynamics` needs beside the source (names, :math:`P_B`, the
    indices of the wheels), as JSON-ready values."""
    c = dyn.chain.constraints
    names = [str(s) for s in c.coordinates]
    width = max(len(b.own) for b in dyn.bodies)
    selection = [
        [list(row) for row in part.selection] + [[0] * len(names)] * (width - len(part.own))
        for part in dyn.bodies
    ]
    parameters = [str(s) for s in (*c.parameter_symbols, *dyn.masses)]
    return {
        "coordinates": names,
        "independent": [str(s) for s in dyn.chain.independent],
        "parameters": parameters,
        "torques": [str(s) for s in dyn.torques],
        "selection": selection,
        "driven": [names.index(w) for w in dyn.driven],
        "wheels": [names.index(w) for w in dyn.wheels],
        "friction": parameters.index(inertia.FRICTION),
    }


def load_chain_dynamics(source: str, meta: dict[str, Any], train: Train) -> ChainNumericDynamics:
    """Run ``source`` (:func:`generate_chain_dynamics`) with its ``meta``
    (:func:`chain_meta`) for ``train``."""
    namespace = run(source, f"dynamics of {train.name or 'train'}")
    return ChainNumericDynamics(
        coordinates=tuple(meta["coordinates"]),
        independent=tuple(meta["independent"]),
        parameters=tuple(meta["parameters"]),
        torques=tuple(meta["torques"]),
        source=source,
        selection=np.array(meta["selection"], dtype=float),
        driven=tuple(meta["driven"]),
        wheels=tuple(meta["wheels"]),
        friction=int(meta["friction"]),
        _namespace=namespace,
        _train=train,
    )


def compile_chain_dynamics(dyn: ChainDynamics) -> ChainNumericDynamics:
    """Generate and run the source of ``dyn``."""
    return load_chain_dynamics(generate_chain_dynamics(dyn), chain_meta(dyn), dyn.chain.train)


__all__ = [
    "ChainNumericDynamics",
    "chain_meta",
    "compile_chain_dynamics",
    "generate_chain_dynamics",
    "load_chain_dynamics",
]
