r"""Kinetic energy of a train from its geometry and mass parameters.

Each body is a rigid body in the plane with mass ``m_B`` and yaw inertia ``J_B`` about its
reference point (position :math:`r_B`, heading :math:`\theta_B`), its centre of mass at the
body-frame offset :math:`d_B = (\xi_{mB}, \eta_{mB})` (0 by default); each wheel spins with
inertia ``J_wB`` about its axle; rollers are massless:

.. math::

    T = \sum_B \Bigl[\tfrac12 m_B\,\bigl|\dot r_B + \dot\theta_B\,R(\theta_B)\,J d_B\bigr|^2
        + \tfrac12 \bigl(J_B - m_B |d_B|^2\bigr)\,\dot\theta_B^2\Bigr]
        + \sum_B \tfrac12 J_{wB} \sum_{i \in B} \dot\varphi_i^2,

with :math:`J = \begin{pmatrix}0&-1\\1&0\end{pmatrix}`; with no offsets this is
:math:`T = \tfrac12 m_C(\dot x_C^2+\dot y_C^2) + \tfrac12 J_C\dot\psi^2 + \tfrac12 m_S(\dot
x_S^2+\dot y_S^2) + \tfrac12 J_S\dot\chi^2 + \tfrac12 J_{wC}\sum\dot\varphi_i^2 + \tfrac12
J_{wS}\sum\dot\theta_j^2`.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from mecatrail.constraints import laws
from mecatrail.constraints.derive import Constraints
from mecatrail.core.symbols import symbol
from mecatrail.model import inertia
from mecatrail.model.geometry import Train


def mass_symbols(train: Train, *, offsets: bool = False) -> tuple[sp.Symbol, ...]:
    """The mass parameters the equations use, as symbols: masses and inertias body by body,
    the offsets if ``offsets``, then ``c_w``."""
    names = list(inertia.required(train))
    if offsets:
        names += [n for k in range(len(train.bodies)) for n in inertia.offset_names(train, k)]
    names.append(inertia.FRICTION)
    return tuple(symbol(n) for n in names)


def body_energy(
    train: Train,
    k: int,
    heading: sp.Expr,
    coordinates: Sequence[sp.Symbol],
    rates: Sequence[sp.Symbol],
    *,
    offsets: bool = False,
) -> sp.Expr:
    r"""The kinetic energy of body ``k`` with its wheels, the summand of the module
    docstring: its heading ``heading`` is an expression in ``coordinates`` (whose rates are
    ``rates``), its position the body's own coordinates, its wheels' rates
    ``<wheel>_dot``. The one implementation of the law: :func:`kinetic_energy` sums it over
    the bodies with the train's headings, the per-link dynamics
    (:mod:`mecatrail.dynamics.perlink`) takes it once per body in the body's own
    coordinates."""
    body = train.bodies[k]
    q = sp.Matrix(list(coordinates))
    qdot = sp.Matrix(list(rates))
    m, j, jw = (symbol(n) for n in inertia.body_names(train, k))
    omega = (sp.Matrix([heading]).jacobian(q) * qdot)[0]
    position = sp.Matrix([symbol(n) for n in body.position])
    if offsets:
        xi, eta = (symbol(n) for n in inertia.offset_names(train, k))
        d = sp.Matrix([xi, eta])
        centre = position + laws.rotation(heading) * d
        d2 = xi**2 + eta**2
    else:
        centre, d2 = position, sp.Integer(0)
    v = centre.jacobian(q) * qdot
    total = m * (v.T * v)[0] / 2 + (j - m * d2) * omega**2 / 2
    for wheel in body.wheels:
        total += jw * symbol(wheel.name + "_dot") ** 2 / 2
    return total


def kinetic_energy(constraints: Constraints, *, offsets: bool = False) -> sp.Expr:
    """The kinetic energy :math:`T(q, \\dot q)` of the module docstring."""
    train = constraints.train
    total = sp.Integer(0)
    for k in range(len(train.bodies)):
        total += body_energy(
            train,
            k,
            constraints.headings[k],
            constraints.coordinates,
            constraints.rates,
            offsets=offsets,
        )
    return sp.expand(total)
