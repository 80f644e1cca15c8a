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
:mod:`mecatrail.simulation.compiled.dop853`::

    prepare(p, u, c)    # c: the per-trajectory constants
    rhs(y, c, out)      # out = f restricted to the active coordinates y
    close(q, p)         # trailer positions in q from the hitch closure (eq. 23)
    anchor(q, p, c)     # the integral constants k_r = r(0) - rho_r(q(0)), into c
    complete(q, q0, p, c, t)  # closed-form poses, then r = rho_r(q) + k_r

Unit-circle lift (``lift=True``, the default): every integrated angle :math:`\theta` whose
sine or cosine appears in the monomials is integrated together with
:math:`c = \cos\theta`, :math:`s = \sin\theta`,

.. math::

    \dot c = -s\,\dot\theta, \qquad \dot s = c\,\dot\theta,

with :math:`\dot\theta = f_\theta(y)` the angle's own component, itself written in the
``c`` and ``s``: the right-hand side is then a polynomial in the state, no stage evaluates
a sine or cosine (about 900 per trajectory of the Figs. 8-10 problem before). ``y`` holds
the active coordinates, then ``(c, s)`` per lifted angle
(:func:`~mecatrail.simulation.compiled.arguments.layout`); the integrator starts them from
the angle, the error norm includes them, and the output angle is still the integrated
:math:`\theta` (continuous, no ``atan2``). The circle :math:`c^2 + s^2 = 1` is not
enforced: it drifts as any integral of the integrator does, at the tolerance's level
(checked in ``tests/test_lift.py``).
Sines of sums were already expanded by the addition theorems, so the full kernel
(``reduce=False``) is lifted the same way.

Step guard: the reduced, lifted kernel asks for none (``step_guard``). The guard of
:mod:`mecatrail.simulation.compiled.dop853` caps the steps once a hitch angle settles; it is
needed where the integrated state holds coordinates that keep turning or travelling
(headings, positions: the full kernel). The reduced kernel integrates only hitch and wheel
angles (the poses are in closed form, the rest recovered) and keeps its accuracy without it
(``tests/test_fast.py``); an explicit ``guard`` still applies.

Only the coordinates :func:`~mecatrail.analysis.reduction.reduce_kinematics` leaves free
are integrated (``y``); a coordinate with a constant rate is *linear*,
``q_i(t) = q_i(0) + c_k t``; a body with a constant twist has its SE(2) pose in closed form
(:mod:`mecatrail.simulation.compiled.twist`); the others are recovered from the integrals. With
``reduce=False`` every coordinate but the constant-rate ones ``G`` does not depend on is
integrated (the full integration, kept to check the reduced one).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.analysis.reduction import Reduction, reduce_kinematics
from mecatrail.numeric.printer import cse_lines, free, unpack
from mecatrail.numeric.render import OPTIONS as _OPTIONS

#: Expanded components may grow by at most this factor in operation count (or 200 ops).
_GROWTH = 8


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
    lifted
        Names of the angles whose cosine and sine are integrated beside them (in ``y``
        after the active coordinates, ``cos, sin`` per angle).
    n_state
        Length of the integrated state ``y`` (active coordinates and lifted pairs).
    step_guard
        Whether the integrator's step guard is due (``False`` for the reduced, lifted
        kernel; see the module docstring).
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
    lifted: tuple[str, ...]
    step_guard: bool
    n_state: int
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


def generate_kernel(
    kinematics: Kinematics, *, reduce: bool = True, lift: bool = True
) -> KernelSource:
    """Generate the kernel source of ``kinematics`` (see the module docstring).

    ``reduce``: integrate only what the integrals leave free
    (:func:`~mecatrail.analysis.reduction.reduce_kinematics`); ``False``: every coordinate
    but the constant-rate wheel angles (the full integration, for comparison).
    ``lift``: integrate the cosine and sine of every angle the right-hand side takes them of
    (no sine or cosine per stage); ``False``: evaluate them per stage (for comparison).
    """
    q = kinematics.coordinates
    u = kinematics.independent
    p = kinematics.constraints.parameter_symbols
    G = kinematics.G
    state = free(G) & set(q)
    rows = [list(G[i, :]) for i in range(G.rows)]
    if reduce:
        plan = reduce_kinematics(kinematics)
    else:
        plan = Reduction(
            integrated=tuple(s for s in q if s in state or free(rows[q.index(s)]) & set(q)),
            linear=tuple(s for s in q if s not in state and not free(rows[q.index(s)]) & set(q)),
            poses=(),
            recovered=(),
        )
    active = [q.index(s) for s in plan.integrated]
    linear = [q.index(s) for s in plan.linear]
    guarded = [s for s in plan.integrated if s in state]
    atoms: dict[sp.Expr, sp.Symbol] = {}
    for s in guarded:
        atoms[sp.sin(s)] = sp.Symbol(f"_s_{s}")
        atoms[sp.cos(s)] = sp.Symbol(f"_c_{s}")
    monomial_state = state | set(atoms.values())

    constants: list[sp.Expr] = []
    components: dict[int, list[tuple[int, sp.Expr]]] = {}
    for i in active:
        groups = _component(rows[i], u, state)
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
        components[i] = terms
    linear_const = []
    for i in linear:
        linear_const.append(len(constants))
        constants.append(sp.expand(sp.Add(*(g * w for g, w in zip(rows[i], u, strict=True)))))
    # a parameter (or input) left in a monomial -- a denominator that does not separate --
    # reaches rhs(y, c, out) through a constant slot of its own
    leftover = sorted(
        {v for i in active for _, m in components[i] for v in sp.sympify(m).free_symbols}
        - monomial_state,
        key=str,
    )
    carried = [(v, len(constants) + k) for k, v in enumerate(leftover)]
    constants += leftover
    twist_const = []
    for pose in plan.poses:
        twist_const.append(len(constants))
        constants += [pose.v_xi, pose.v_eta, pose.omega]
    anchor_const = len(constants)
    n_const = max(anchor_const + len(plan.recovered), 1)
    # prepare: constants from parameters and inputs
    c_lines, c_exprs = cse_lines(constants, "_x")
    prepare = ["def prepare(p, u, c):"]
    prepare += unpack(p, "p", free(constants))
    prepare += unpack(u, "u", free(constants))
    prepare += c_lines + [f"    c[{k}] = {e}" for k, e in enumerate(c_exprs)]
    if not constants:
        prepare.append("    c[0] = 0.0")

    # rhs: sines and cosines, monomials, sums, over the active coordinates
    monomials = sorted(
        {m for i in active for _, m in components[i] if m != 1}, key=lambda m: str(m)
    )
    m_lines, m_exprs = cse_lines(monomials, "_m")
    names = dict(zip(monomials, m_exprs, strict=True))
    used = free(monomials)
    lifted = [s for s in guarded if lift and {atoms[sp.sin(s)], atoms[sp.cos(s)]} & used]
    n_a = len(active)
    rhs = ["def rhs(y, c, out):"]
    rhs += [f"    {v} = c[{k}]" for v, k in carried]
    rhs += [f"    {q[i]} = y[{a}]" for a, i in enumerate(active) if q[i] in state]
    for s in guarded:
        if s in lifted:
            m = 2 * lifted.index(s)
            rhs += [f"    _c_{s} = y[{n_a + m}]", f"    _s_{s} = y[{n_a + m + 1}]"]
        else:
            rhs += [f"    _s_{s} = sin({s})", f"    _c_{s} = cos({s})"]
    rhs += m_lines
    for a, i in enumerate(active):
        parts = [f"c[{k}]" if m == 1 else f"c[{k}]*({names[m]})" for k, m in components[i]]
        rhs.append(f"    out[{a}] = {' + '.join(parts)}")
    for m, s in enumerate(lifted):  # (cos s)' = -sin(s) s', (sin s)' = cos(s) s'
        a = plan.integrated.index(s)
        rhs.append(f"    out[{n_a + 2 * m}] = -_s_{s}*out[{a}]")
        rhs.append(f"    out[{n_a + 2 * m + 1}] = _c_{s}*out[{a}]")
    if not active:
        rhs.append("    return")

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

    anchor, complete = _recovery(plan, q, p, twist_const, anchor_const)
    blocks = [
        f"@njit({_OPTIONS})\n" + "\n".join(lines)
        for lines in (prepare, rhs, close, anchor, complete)
    ]
    return KernelSource(
        source="\n\n\n".join(blocks) + "\n",
        coordinates=tuple(str(s) for s in q),
        independent=tuple(str(s) for s in u),
        parameters=tuple(str(s) for s in p),
        hitched=tuple(str(s) for s in hitched),
        guarded=tuple(str(s) for s in guarded),
        lifted=tuple(str(s) for s in lifted),
        step_guard=not (reduce and lift),
        n_state=n_a + 2 * len(lifted),
        n_const=n_const,
        active=tuple(active),
        linear=tuple(linear),
        linear_const=tuple(linear_const),
    )


def _recovery(
    plan: Reduction,
    q: Sequence[sp.Symbol],
    p: Sequence[sp.Symbol],
    twist_const: Sequence[int],
    anchor_const: int,
) -> tuple[list[str], list[str]]:
    """Source of ``anchor(q, p, c)`` (the integral constants from the initial state) and of
    ``complete(q, q0, p, c, t)`` (closed-form poses, then the recovered coordinates)."""
    used_p = free([r.expr for r in plan.recovered] + [pose.heading for pose in plan.poses])
    anchor = ["def anchor(q, p, c):", *unpack(p, "p", used_p)]
    complete = ["def complete(q, q0, p, c, t):", *unpack(p, "p", used_p)]
    for k, pose in zip(twist_const, plan.poses, strict=True):
        h_lines, (h_expr,) = cse_lines([pose.heading], f"_p{k}_")
        ix, iy = q.index(pose.x), q.index(pose.y)
        complete += [
            f"    {s} = q0[{q.index(s)}]" for s in sorted(free([pose.heading]) & set(q), key=str)
        ]
        complete += h_lines
        complete.append(
            f"    q[{ix}], q[{iy}] = se2_position(q0[{ix}], q0[{iy}], {h_expr}, "
            f"c[{k}], c[{k + 1}], c[{k + 2}], t)"
        )
    for n, rec in enumerate(plan.recovered):
        lines, (expr,) = cse_lines([rec.expr], f"_r{n}_")
        reads = [f"    {s} = q[{q.index(s)}]" for s in sorted(free([rec.expr]) & set(q), key=str)]
        i = q.index(rec.coordinate)
        anchor += reads + lines + [f"    c[{anchor_const + n}] = q[{i}] - ({expr})"]
        complete += reads + lines + [f"    q[{i}] = {expr} + c[{anchor_const + n}]"]
    for lines in (anchor, complete):
        lines.append("    return")
    return anchor, complete


def checks_source(
    parameters: Sequence[sp.Symbol], factors: Sequence[sp.Expr], angles: Sequence[sp.Expr]
) -> str:
    """Source of ``def checks(_P)``, the per-row values a batch checks its parameter rows
    with, as NumPy arrays over the rows of ``_P`` (``(N, len(parameters))``, column ``k``
    parameter ``k``): the ``factors`` (the parameter factors of :math:`G`'s denominators and
    their scales), then the roller ``angles`` that depend on parameters, in order.

    Plain Python in the bare ``math`` names of the printer, meant to run with NumPy's
    functions under those names (:func:`mecatrail.simulation.compiled.rows.compile_checks`), so a
    batch checks its rows without SymPy. An expression free of parameters gives a number.
    """
    exprs = [*factors, *angles]
    lines = ["def checks(_P):"]  # no parameter name starts with "_"
    lines += [f"    {s} = _P[:, {k}]" for k, s in enumerate(parameters) if s in free(exprs)]
    body, printed = cse_lines(exprs, "_x")
    lines += [*body, f"    return [{', '.join(printed)}]"]
    return "\n".join(lines) + "\n"
