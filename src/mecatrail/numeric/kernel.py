r"""Kernel source for the compiled fast path, generated from ``G(q)`` of a train.

With constant inputs ``u`` the kinematics are an autonomous system
:math:`\dot q = f(q) = G(q; p)\,u`. Each component is rewritten as

.. math::

    f_i(q) = \sum_k c_{ik}(p, u)\, m_{ik}(q),

where the ``m_ik`` are products of :math:`\sin q_j`, :math:`\cos q_j` (after expanding the
sines and cosines of sums, e.g. :math:`\sin(\alpha - \delta)`) and of whatever else depends
on ``q``, and the ``c_ik`` hold everything that depends only on parameters and inputs. The
``c_ik`` are computed once per trajectory (``prepare``); each step evaluates only the sines
and cosines of the coordinates ``G`` depends on and the monomials (``rhs``). Both parts have
their common subexpressions eliminated. A component whose expansion would grow too large
keeps the unexpanded entries of ``G`` as its monomials.

The generated functions, all numba ``@njit(cache=True)``, are inserted into a copy of
:mod:`mecatrail.simulation.dop853`::

    prepare(p, u, c)    # c: the per-trajectory constants
    rhs(y, c, out)      # out = f restricted to the active coordinates y
    close(q, p)         # trailer positions in q from the hitch closure (eq. 23)

A coordinate whose rate is a single constant and which ``G`` does not depend on (a wheel
angle at a constant rate) is *linear*, ``q_i(t) = q_i(0) + c_k t``, and is left out of the
integrated state ``y``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.numeric.printer import MATH_NAMES, cse_lines, free, unpack

#: Expanded components may grow by at most this factor in operation count (or 200 ops).
_GROWTH = 8
_OPTIONS = 'cache=True, error_model="numpy"'
_BEGIN = "# >>> kernel"
_END = "# <<< kernel"


@dataclass(frozen=True)
class KernelSource:
    """Generated kernel of one train and choice of independent velocities.

    Attributes
    ----------
    source
        Python source of ``N_CONST``, ``GUARD``, ``prepare``, ``rhs`` and ``close``.
    coordinates, independent, parameters
        Names in the order of the arrays ``q``, ``u`` and ``p``.
    hitched
        Names of the coordinates ``close`` sets (trailer positions).
    guarded
        Names of the coordinates ``f`` depends on.
    n_const
        Number of per-trajectory constants.
    active, linear, linear_const
        Indices in ``q`` of the integrated coordinates and of those advanced exactly
        (constant rate ``c[linear_const]``, not used by ``G``).
    """

    source: str
    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    parameters: tuple[str, ...]
    hitched: tuple[str, ...]
    guarded: tuple[str, ...]
    n_const: int
    active: tuple[int, ...]
    linear: tuple[int, ...]
    linear_const: tuple[int, ...]


def _split(expr: sp.Expr, state: set[sp.Symbol]) -> dict[sp.Expr, sp.Expr]:
    """``expr`` as ``{monomial(q): coefficient(p, u)}``, summing like monomials."""
    groups: dict[sp.Expr, sp.Expr] = {}
    for term in sp.Add.make_args(expr):
        coefficient, monomial = term.as_independent(*state, as_Add=False)
        groups[monomial] = groups.get(monomial, sp.Integer(0)) + coefficient
    return {m: c for m, c in groups.items() if c != 0}


def _component(
    row: Sequence[sp.Expr], u: Sequence[sp.Symbol], state: set[sp.Symbol]
) -> dict[sp.Expr, sp.Expr]:
    """Monomials and coefficients of ``f_i = sum_j G_ij u_j``."""
    plain = sp.Add(*(g * w for g, w in zip(row, u, strict=True)))
    if plain == 0:
        return {}
    expanded = sp.expand(sp.expand_trig(plain))
    if sp.count_ops(expanded) <= max(200, _GROWTH * sp.count_ops(plain)):
        return _split(expanded, state)
    groups: dict[sp.Expr, sp.Expr] = {}
    for g, w in zip(row, u, strict=True):
        for m, c in _split(sp.expand(g), state).items():
            groups[m] = groups.get(m, sp.Integer(0)) + c * w
    return groups


def generate_kernel(kinematics: Kinematics) -> KernelSource:
    """Generate the kernel source of ``kinematics`` (see the module docstring)."""
    q = kinematics.coordinates
    u = kinematics.independent
    p = kinematics.constraints.parameter_symbols
    G = kinematics.G
    state = free(G) & set(q)
    guarded = [s for s in q if s in state]
    atoms: dict[sp.Expr, sp.Symbol] = {}
    for s in guarded:
        atoms[sp.sin(s)] = sp.Symbol(f"_s_{s}")
        atoms[sp.cos(s)] = sp.Symbol(f"_c_{s}")
    monomial_state = state | set(atoms.values())

    constants: list[sp.Expr] = []
    components: list[list[tuple[int, sp.Expr]]] = []
    for i in range(G.rows):
        groups = _component(list(G[i, :]), u, state)
        terms = []
        for m, coefficient in _split(
            sp.Add(*(c * sp.sympify(mo).xreplace(atoms) for mo, c in groups.items())),
            monomial_state,
        ).items():
            terms.append((len(constants), m))
            constants.append(coefficient)
        if not terms:
            terms.append((len(constants), sp.Integer(1)))
            constants.append(sp.Integer(0))
        components.append(terms)
    linear = [
        i
        for i, terms in enumerate(components)
        if q[i] not in state and len(terms) == 1 and terms[0][1] == 1
    ]
    active = [i for i in range(len(q)) if i not in linear]
    n_const = max(len(constants), 1)
    # prepare: constants from parameters and inputs
    c_lines, c_exprs = cse_lines(constants, "_x")
    prepare = ["def prepare(p, u, c):"]
    prepare += unpack(p, "p", free(constants))
    prepare += unpack(u, "u", free(constants))
    prepare += c_lines + [f"    c[{k}] = {e}" for k, e in enumerate(c_exprs)]

    # rhs: sines and cosines, monomials, sums, over the active coordinates
    monomials = sorted(
        {m for i in active for _, m in components[i] if m != 1}, key=lambda m: str(m)
    )
    m_lines, m_exprs = cse_lines(monomials, "_m")
    names = dict(zip(monomials, m_exprs, strict=True))
    rhs = ["def rhs(y, c, out):"]
    rhs += [f"    {q[i]} = y[{a}]" for a, i in enumerate(active) if q[i] in state]
    for s in guarded:
        rhs += [f"    _s_{s} = sin({s})", f"    _c_{s} = cos({s})"]
    rhs += m_lines
    for a, i in enumerate(active):
        parts = [f"c[{k}]" if m == 1 else f"c[{k}]*({names[m]})" for k, m in components[i]]
        rhs.append(f"    out[{a}] = {' + '.join(parts)}")

    # close: trailer positions from the hitch closure
    hitched = kinematics.constraints.hitched_positions
    closure = list(hitched.values())
    h_lines, h_exprs = cse_lines(closure, "_h")
    close = ["def close(q, p):"]
    close += unpack(q, "q", free(closure) & set(q))
    close += unpack(p, "p", free(closure))
    close += h_lines
    close += [f"    q[{q.index(s)}] = {e}" for s, e in zip(hitched, h_exprs, strict=True)]
    if not closure:
        close.append("    return")

    blocks = [f"@njit({_OPTIONS})\n" + "\n".join(lines) for lines in (prepare, rhs, close)]
    return KernelSource(
        source="\n\n\n".join(blocks) + "\n",
        coordinates=tuple(str(s) for s in q),
        independent=tuple(str(s) for s in u),
        parameters=tuple(str(s) for s in p),
        hitched=tuple(str(s) for s in hitched),
        guarded=tuple(str(s) for s in guarded),
        n_const=n_const,
        active=tuple(active),
        linear=tuple(linear),
        linear_const=tuple(components[i][0][0] for i in linear),
    )


def module_source(kernel: KernelSource, template: str, header: str = "") -> str:
    """The module for ``kernel``: ``template`` (the source of an integrator module with a
    block between the kernel markers) with that block replaced by the kernel."""
    start = template.index(_BEGIN)
    stop = template.index(_END) + len(_END)
    imports = "from math import " + ", ".join(MATH_NAMES) + "\n\nAbs = abs\n\n\n"
    return header + template[:start] + imports + kernel.source + template[stop:]
