r"""Equations of motion in the independent velocities, by Maggi's method on ``q_dot = G(q) u``.

Lagrange's equations with the multipliers of the velocity constraints :math:`A(q)\dot q = 0`,

.. math::

    M_q(q)\,\ddot q + c(q, \dot q) = Q(q, \dot q, \tau) + A^T(q)\,\lambda, \qquad
    c = \dot M_q \dot q - \frac{\partial T}{\partial q},

projected onto the admissible velocities (:math:`A G = 0`, so :math:`G^T A^T = 0`) with
:math:`\dot q = G u`, :math:`\ddot q = G\dot u + \dot G u`, give the equations of motion in
the independent velocities ``u`` alone (Maggi's equations, the projection Kane's method makes):

.. math::

    M(q)\,\dot u + h(q, u) = B(q)\,\tau, \qquad M = G^T M_q G, \qquad B = G^T S,

    h = G^T\bigl(M_q \dot G u + c(q, G u) + c_w W G u\bigr), \qquad
    \dot G = \sum_k \frac{\partial G}{\partial q_k}\,(G u)_k,

with :math:`S` the columns of the driven wheel angles (``tau1`` drives ``phi1``), :math:`W`
the diagonal selecting every wheel angle (viscous friction ``-c_w phi_dot`` on each wheel).
The wheel torques act between a wheel and its body; the wheel angles are measured relative to
the body, so their virtual work is :math:`\tau_i\,\delta\varphi_i`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.core.limits import MAX_SYMBOLIC_CARTS, check_symbolic_carts
from mecatrail.core.symbols import DOT, symbol
from mecatrail.dynamics.energy import kinetic_energy, mass_symbols
from mecatrail.model import inertia
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_train

DDOT = "_ddot"

#: The longest train whose equations of motion are derived whole, as expressions [carts]
#: (:data:`~mecatrail.core.limits.MAX_SYMBOLIC_CARTS`). The projection above runs on the
#: composed ``G`` of the whole train: :math:`M = G^T M_q G` and the derivatives of ``G`` in
#: :math:`\dot G u` hold every cart's twist expanded into the lead's inputs, and their size
#: (and the time to derive them) grows roughly geometrically with the carts -- 5 carts did
#: not finish in 240 s on 2 cores. Longer trains are simulated from the per-link form
#: (:mod:`mecatrail.dynamics.perlink`), which prints no equations.
MAX_CARTS = MAX_SYMBOLIC_CARTS


def check_length(train: Train, verb: str = "dynamics") -> None:
    """Refuse a train longer than :data:`MAX_CARTS` carts with a :class:`MecatrailError`
    naming its length and the limit (:func:`~mecatrail.core.limits.check_symbolic_carts`)."""
    check_symbolic_carts(len(train.hitches), train.name, verb)


def torque_name(wheel: str) -> str:
    """The torque driving wheel ``wheel``: ``phi1`` -> ``tau1``, another name ``w`` ->
    ``tau_w``."""
    if wheel.startswith("phi") and wheel[3:] and (wheel[3:].isdigit() or wheel[3] == "_"):
        return "tau" + wheel[3:]
    return "tau_" + wheel


def acceleration_name(rate_name: str) -> str:
    """``phi1_dot`` -> ``phi1_ddot``."""
    return rate_name[: -len(DOT)] + DDOT


@dataclass(frozen=True, eq=False)
class Dynamics:
    r"""Equations of motion :math:`M(q)\,\dot u + h(q, u) = B(q)\,\tau` of a train.

    Attributes
    ----------
    kinematics
        :math:`\dot q = G(q) u` they are built on.
    masses
        Mass parameters (:mod:`mecatrail.model.inertia`) as symbols, in their order.
    torques
        The wheel torques ``tau1 ...``, one per wheel of the lead body.
    driven
        The wheel angles the torques drive, in the same order.
    energy
        Kinetic energy :math:`T(q, \dot q)`.
    M_q
        :math:`\partial^2 T / \partial\dot q^2`, ``n x n``.
    M, h, B
        ``m x m``, ``m x 1`` and ``m x k``.
    bias
        :math:`c(q, \dot q) + c_w W \dot q`, ``n x 1``, in ``q`` and ``q_dot``.
    G_dot_u
        :math:`\dot G u`, ``n x 1``, in ``q`` and ``u``.
    S
        The torques' columns, ``n x k``: :math:`Q = S\tau - c_w W \dot q`.
    offsets
        Whether centre-of-mass offsets are symbols (else 0).
    """

    kinematics: Kinematics
    masses: tuple[sp.Symbol, ...]
    torques: tuple[sp.Symbol, ...]
    driven: tuple[str, ...]
    energy: sp.Expr
    M_q: sp.Matrix
    M: sp.Matrix
    h: sp.Matrix
    B: sp.Matrix
    bias: sp.Matrix
    G_dot_u: sp.Matrix
    S: sp.Matrix
    offsets: bool = False

    @property
    def train(self) -> Train:
        """The train."""
        return self.kinematics.train

    @property
    def independent(self) -> tuple[sp.Symbol, ...]:
        """The independent velocities ``u``."""
        return self.kinematics.independent

    @property
    def accelerations(self) -> tuple[sp.Symbol, ...]:
        """Symbols of :math:`\\dot u` (``phi1_ddot`` ...), for printing."""
        return tuple(symbol(acceleration_name(str(u))) for u in self.independent)

    @cached_property
    def energy_u(self) -> sp.Expr:
        r"""Kinetic energy in the independent velocities, :math:`T = \tfrac12 u^T M u`."""
        u = sp.Matrix(self.independent)
        return (u.T * self.M * u)[0] / 2

    @cached_property
    def power(self) -> sp.Expr:
        r"""Power of the torques, :math:`P = \sum_i \tau_i \dot\varphi_i = \tau^T B^T u`."""
        u = sp.Matrix(self.independent)
        return (sp.Matrix(self.torques).T * self.B.T * u)[0]

    def equations(self) -> tuple[sp.Eq, ...]:
        """The equations of motion, one per independent velocity, as ``Eq(lhs, rhs)``."""
        udot = sp.Matrix(self.accelerations)
        lhs = self.M * udot + self.h
        rhs = self.B * sp.Matrix(self.torques)
        return tuple(sp.Eq(lhs[i], rhs[i]) for i in range(lhs.rows))


def wheel_coordinates(train: Train) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(driven, free)`` wheel angles: the lead body's wheels, the trailers' wheels."""
    driven = tuple(w.name for w in train.bodies[0].wheels)
    free = tuple(w.name for b in train.bodies[1:] for w in b.wheels)
    return driven, free


def derive_dynamics(
    source: Source | Kinematics,
    independent: Sequence[str] | None = None,
    *,
    offsets: bool = False,
) -> Dynamics:
    """Derive :math:`M(q)\\,\\dot u + h(q, u) = B(q)\\,\\tau` (memoized per train and choice).

    Parameters
    ----------
    source
        A train (its kinematics are solved for ``independent``) or solved kinematics.
    independent
        Independent velocities (default: :func:`~mecatrail.analysis.kinematics.solve`'s).
    offsets
        Keep the centre-of-mass offsets ``xi_mB``, ``eta_mB`` as symbols (else they are 0
        and the equations are shorter).

    Raises
    ------
    MecatrailError
        For a train of more than :data:`MAX_CARTS` carts (:func:`check_length`).

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> dyn = derive_dynamics(preset("four-mecanum").train)
    >>> dyn.M.shape, dyn.B.shape, [str(t) for t in dyn.torques]
    ((3, 3), (3, 4), ['tau1', 'tau2', 'tau3', 'tau4'])
    """
    if isinstance(source, Kinematics):
        kin = source
        check_length(kin.train, "derive_dynamics")
    else:
        train = as_train(source, "derive_dynamics")
        check_length(train, "derive_dynamics")
        kin = solve(train, independent)
    return _derive(kin, offsets)


@lru_cache(maxsize=32)
def _derive(kin: Kinematics, offsets: bool) -> Dynamics:
    train = kin.train
    q = sp.Matrix(kin.coordinates)
    qdot = sp.Matrix(kin.rates)
    u = sp.Matrix(kin.independent)
    G = kin.G
    T = kinetic_energy(kin.constraints, offsets=offsets)
    M_q = sp.hessian(T, list(kin.rates))
    momentum = M_q * qdot
    # c = (d/dt M_q) q_dot - dT/dq, in q and q_dot
    c = momentum.jacobian(q) * qdot - sp.Matrix([sp.diff(T, s) for s in kin.coordinates])
    driven, free = wheel_coordinates(train)
    names = [str(s) for s in kin.coordinates]
    S = sp.zeros(len(names), len(driven))
    for j, wheel in enumerate(driven):
        S[names.index(wheel), j] = 1
    c_w = symbol(inertia.FRICTION)
    friction = sp.zeros(len(names), 1)
    for wheel in (*driven, *free):
        i = names.index(wheel)
        friction[i] = c_w * qdot[i]
    on_path = dict(zip(kin.rates, list(G * u), strict=True))
    qdot_u = G * u
    G_dot_u = sp.zeros(G.rows, 1)
    for k, coordinate in enumerate(kin.coordinates):
        if qdot_u[k] != 0 and G.has(coordinate):
            G_dot_u += sp.diff(G, coordinate) * u * qdot_u[k]
    inner = M_q * G_dot_u + (c + friction).xreplace(on_path)
    M = (G.T * M_q * G).applyfunc(_tidy)
    h = (G.T * inner).applyfunc(lambda e: sp.expand(e) if sp.count_ops(e) < 400 else e)
    B = (G.T * S).applyfunc(_tidy)
    return Dynamics(
        kinematics=kin,
        masses=mass_symbols(train, offsets=offsets),
        torques=tuple(symbol(torque_name(w)) for w in driven),
        driven=driven,
        energy=T,
        M_q=M_q,
        M=M,
        h=h,
        B=B,
        bias=c + friction,
        G_dot_u=G_dot_u,
        S=S,
        offsets=offsets,
    )


def _tidy(expr: sp.Expr) -> sp.Expr:
    """Cheap simplification of one entry (trigonometric simplification only when short)."""
    if expr == 0 or expr.is_number:
        return expr
    expanded = sp.expand(expr)
    if sp.count_ops(expanded) > 80:
        return expanded
    return sp.factor_terms(sp.trigsimp(expanded))
