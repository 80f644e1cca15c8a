r"""The per-link form of the equations of motion: bounded symbolic work per cart.

The whole-train projection (:mod:`mecatrail.dynamics.equations`) expands every cart's twist
into the lead's inputs. Here nothing is composed symbolically; the same Maggi equations

.. math::

    M = G^T M_q G, \qquad h = G^T\bigl(M_q\,\dot G u + c(q, G u) + c_w W G u\bigr),
    \qquad B = G^T S,

are assembled from three parts of bounded size, and evaluated as numbers per state
(:mod:`mecatrail.numeric.chaindynamics`):

* :math:`G(q)` from the chain's straight-line program
  (:meth:`Chain.program <mecatrail.analysis.chain.Chain.program>`): each assignment
  :math:`s = e_s(a, q; p)` reads the assigned symbols ``a`` of its own and the front body's
  block, the body's own coordinate (the lead's heading, a hitch angle) and ``u``;
* :math:`\dot G u` by forward differentiation of the same program in time at fixed ``u``
  (the product rule along the chain): for every assignment, derived once from its own
  bounded expression,

  .. math:: \dot s = \sum_{a \in e_s} \frac{\partial e_s}{\partial a}\,\dot a
            + \sum_{q_i \in e_s} \frac{\partial e_s}{\partial q_i}\,\dot q_i,

  with :math:`\dot u = 0`; for the twist of cart :math:`k`, :math:`T_k = A_k(\alpha_k)\,
  T_{k-1}`, this is :math:`\dot T_k = A_k'(\alpha_k)\,\dot\alpha_k\,T_{k-1} + A_k\,\dot
  T_{k-1}`, and each rate's :math:`(\dot G u)_i` is the derivative of its expression;
* :math:`M_q` and :math:`c` per body: the kinetic energy of body ``B`` in its own
  coordinates :math:`s_B = (x_B, y_B, \theta_B, \varphi_{B1}, \dots)`
  (:func:`~mecatrail.dynamics.energy.body_energy`, the one implementation of the law) gives
  :math:`M_B = \partial^2 T_B / \partial\dot s_B^2` and :math:`c_B = \dot M_B \dot s_B -
  \partial T_B / \partial s_B`. The own coordinates are linear in ``q`` with constant
  coefficients, :math:`s_B = P_B q` (the heading :math:`\theta_B = \psi + \alpha_1 + \dots
  + \alpha_B`), so :math:`T = \sum_B T_B(P_B q, P_B\dot q)` and Lagrange's equations
  transform as

  .. math:: M_q = \sum_B P_B^T M_B P_B, \qquad c = \sum_B P_B^T c_B(P_B q, P_B \dot q).

Each cart adds one block of the program, its derivative and one body: :math:`O(N)`
symbolic work, and :math:`O(N)` numbers per evaluation before the products with ``G``.
Why the result equals Maggi's projection: ``docs/dynamics.md``; checked against the
whole-train derivation in ``tests/test_chain_dynamics.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from mecatrail.analysis.chain import Chain
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.dynamics.energy import body_energy, mass_symbols
from mecatrail.dynamics.equations import torque_name, wheel_coordinates

#: A straight-line program: blocks of assignments ``(target, expression)``.
Program = list[list[tuple[sp.Symbol, sp.Expr]]]


@dataclass(frozen=True, eq=False)
class BodyPart:
    r"""One body's share of :math:`M_q` and :math:`c`, in its own coordinates.

    Attributes
    ----------
    body
        Index of the body.
    own, own_rates
        Its own coordinates :math:`s_B = (x_B, y_B, \theta_B, \varphi \dots)` and rates, as
        symbols (:math:`\theta_B` is ``_theta_<body>``).
    selection
        :math:`P_B`: row ``a`` holds the coefficients of ``q`` in ``own[a]`` (constants).
    heading
        :math:`\theta_B` in ``q`` (the train's heading of the body).
    M_B, c_B
        :math:`\partial^2 T_B/\partial \dot s_B^2` and :math:`\dot M_B \dot s_B -
        \partial T_B/\partial s_B`, in the own coordinates, rates and mass parameters.
    """

    body: int
    own: tuple[sp.Symbol, ...]
    own_rates: tuple[sp.Symbol, ...]
    selection: tuple[tuple[int, ...], ...]
    heading: sp.Expr
    M_B: sp.Matrix
    c_B: sp.Matrix


@dataclass(frozen=True, eq=False)
class ChainDynamics:
    r"""The per-link parts of :math:`M\dot u + h = B\tau` (see the module docstring).

    Attributes
    ----------
    chain
        The recursive kinematics.
    masses, torques, driven
        As :class:`~mecatrail.dynamics.equations.Dynamics`'s.
    program, rates
        :meth:`Chain.program`'s assignments and rate expressions.
    derivatives
        Per block, each assignment's time derivative ``(_d<target>, expression)`` in the
        assigned symbols, their derivatives ``_d<symbol>`` and the coordinate rates
        ``_r<coordinate>``.
    rate_derivatives
        :math:`(\dot G u)_i`, one expression per rate.
    coordinate_rates
        ``(_r<coordinate>, rate expression)`` for the coordinates the program reads.
    bodies
        One :class:`BodyPart` per body.
    wheels
        Every wheel angle (driven and free): the friction :math:`c_w W \dot q` acts on them.
    """

    chain: Chain
    masses: tuple[sp.Symbol, ...]
    torques: tuple[sp.Symbol, ...]
    driven: tuple[str, ...]
    program: Program
    rates: tuple[sp.Expr, ...]
    derivatives: Program
    rate_derivatives: tuple[sp.Expr, ...]
    coordinate_rates: tuple[tuple[sp.Symbol, sp.Expr], ...]
    bodies: tuple[BodyPart, ...]
    wheels: tuple[str, ...]

    def operations(self) -> list[int]:
        """SymPy operations of each body's parts (its block, derivative and body part): the
        symbolic work per cart, bounded (for the benchmarks)."""
        counts = []
        for block, dblock, part in zip(self.program, self.derivatives, self.bodies, strict=True):
            exprs = [e for _, e in (*block, *dblock)] + list(part.M_B) + list(part.c_B)
            counts.append(sum(sp.count_ops(e) for e in exprs))
        return counts


def _d(s: sp.Symbol) -> sp.Symbol:
    return symbol(f"_d{s}")


def _r(s: sp.Symbol) -> sp.Symbol:
    return symbol(f"_r{s}")


def derive_chain_dynamics(chain: Chain) -> ChainDynamics:
    """The per-link parts of ``chain``'s equations of motion (memoized).

    Raises
    ------
    MecatrailError
        If a body's heading is not linear in the coordinates with constant coefficients (the
        per-link form needs :math:`s_B = P_B q`).
    """
    return _derive(chain)


@lru_cache(maxsize=16)
def _derive(chain: Chain) -> ChainDynamics:
    c = chain.constraints
    train = c.train
    blocks, rates = chain.program()
    coordinates = set(c.coordinates)
    assigned = {t for block in blocks for t, _ in block}
    rate_of = dict(zip(c.coordinates, rates, strict=True))
    read = sorted(
        {s for block in blocks for _, e in block for s in e.free_symbols if s in coordinates}
        | {s for e in rates for s in e.free_symbols if s in coordinates},
        key=c.coordinates.index,
    )

    def derivative(expr: sp.Expr) -> sp.Expr:
        total = sp.Integer(0)
        for s in sorted(expr.free_symbols, key=str):
            if s in assigned:
                total += sp.diff(expr, s) * _d(s)
            elif s in coordinates:
                total += sp.diff(expr, s) * _r(s)
        return total

    derivatives = [[(_d(t), derivative(e)) for t, e in block] for block in blocks]
    rate_derivatives = tuple(derivative(e) for e in rates)
    masses = mass_symbols(train)
    driven, free = wheel_coordinates(train)
    return ChainDynamics(
        chain=chain,
        masses=masses,
        torques=tuple(symbol(torque_name(w)) for w in driven),
        driven=driven,
        program=blocks,
        rates=tuple(rates),
        derivatives=derivatives,
        rate_derivatives=rate_derivatives,
        coordinate_rates=tuple((_r(s), rate_of[s]) for s in read),
        bodies=tuple(_body_part(chain, k) for k in range(len(train.bodies))),
        wheels=(*driven, *free),
    )


def _body_part(chain: Chain, k: int) -> BodyPart:
    """Body ``k``'s mass matrix and bias in its own coordinates (module docstring)."""
    c = chain.constraints
    train = c.train
    body = train.bodies[k]
    theta = symbol(f"_theta_{body.name}")
    own = (
        *(symbol(n) for n in body.position),
        theta,
        *(symbol(w.name) for w in body.wheels),
    )
    own_rates = tuple(symbol(f"{s}_dot") for s in own)
    T = body_energy(train, k, theta, own, own_rates)
    M_B = sp.hessian(T, own_rates)
    s, sdot = sp.Matrix(own), sp.Matrix(own_rates)
    c_B = (M_B * sdot).jacobian(s) * sdot - sp.Matrix([sp.diff(T, x) for x in own])
    heading = c.headings[k]
    slope = sp.Matrix([heading]).jacobian(sp.Matrix(c.coordinates))
    if (
        not all(e.is_Integer for e in slope)
        or sp.expand(heading - (slope * sp.Matrix(c.coordinates))[0]) != 0
    ):
        raise MecatrailError(
            f"dynamics: the heading of body {body.name!r} ({heading}) is not a sum of "
            "coordinates; the per-link equations of motion need it",
            field="train",
            value=str(heading),
            allowed="headings linear in the coordinates",
        )
    rows = []
    for a, x in enumerate(own):
        if a == 2:
            rows.append(tuple(int(e) for e in slope))
        else:
            rows.append(tuple(int(q == x) for q in c.coordinates))
    return BodyPart(
        k, own, own_rates, tuple(rows), heading, M_B.applyfunc(sp.expand), c_B.applyfunc(sp.expand)
    )


__all__ = ["BodyPart", "ChainDynamics", "derive_chain_dynamics"]
