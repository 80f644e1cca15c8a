r"""Voronets' equations, and Chaplygin's for the systems that are Chaplygin systems.

When the independent velocities are generalized velocities :math:`\dot s` (the paper's
choice: wheel rates), the constraints read :math:`\dot r_k = \sum_i a_{ki}(s, r)\,\dot s_i`
for the other coordinates :math:`r`. With :math:`T^*(q, \dot s) = T` at the admissible
velocities, :math:`p_k = \partial T/\partial\dot r_k` there and the derivative along the
constraints :math:`X_i = \partial/\partial s_i + \sum_l a_{li}\,\partial/\partial r_l`,
Voronets' equations are

.. math::

    \frac{d}{dt}\frac{\partial T^*}{\partial\dot s_i} - X_i T^*
    - \sum_k p_k \sum_j \bigl(X_j a_{ki} - X_i a_{kj}\bigr)\,\dot s_j = \tilde Q_i,
    \qquad \tilde Q = G^T Q.

They come from Lagrange's equations by substituting the constraints *before*
differentiating, unlike Maggi's projection (:mod:`mecatrail.dynamics.equations`), which
substitutes after: the two must agree.

**Chaplygin form.** A dependent coordinate whose rate has constant coefficients is a
holonomic integral :math:`r_k = r_k^0 + \sum_i a_{ki}\,s_i` (for a single Mecanum robot its
heading and the fourth wheel angle). Eliminating those (``chaplygin=True``), the single bodies
are Chaplygin systems: neither :math:`T^*` nor the remaining :math:`a_{ki}` depend on the
remaining dependent coordinates (the position, cyclic), :math:`X_i = \partial/\partial s_i`,
and the equations above are Chaplygin's,

.. math::

    \frac{d}{dt}\frac{\partial T^*}{\partial\dot s_i} - \frac{\partial T^*}{\partial s_i}
    - \sum_k p_k \sum_j \Bigl(\frac{\partial a_{ki}}{\partial s_j}
    - \frac{\partial a_{kj}}{\partial s_i}\Bigr)\dot s_j = \tilde Q_i .
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.dynamics.energy import kinetic_energy
from mecatrail.dynamics.equations import wheel_coordinates
from mecatrail.model import inertia


@dataclass(frozen=True, eq=False)
class VoronetsForm:
    r"""Voronets' (or Chaplygin's) equations :math:`M\dot u + h = B\tau`.

    Attributes
    ----------
    M, h, B
        As in :class:`~mecatrail.dynamics.equations.Dynamics`.
    eliminated
        Each eliminated coordinate as :math:`r_k^0 + \sum_i a_{ki} s_i`, the constant
        :math:`r_k^0` a symbol ``<name>_0``.
    chaplygin
        Whether nothing depends on the remaining dependent coordinates (Chaplygin form).
    """

    M: sp.Matrix
    h: sp.Matrix
    B: sp.Matrix
    eliminated: dict[sp.Symbol, sp.Expr]
    chaplygin: bool


def voronets(kin: Kinematics, *, chaplygin: bool = False, offsets: bool = False) -> VoronetsForm:
    """Voronets' equations of ``kin`` (Chaplygin's after eliminating the integrals if
    ``chaplygin``; see the module docstring).

    Raises
    ------
    MecatrailError
        If an independent velocity is not a generalized velocity, or ``chaplygin`` is asked
        of a system that is not a Chaplygin system after the elimination.
    """
    q = list(kin.coordinates)
    rates = list(kin.rates)
    u = list(kin.independent)
    G = kin.G
    s = [q[rates.index(w)] for w in u]
    eliminated: dict[sp.Symbol, sp.Expr] = {}
    if chaplygin:
        for i, c in enumerate(q):
            if c in s:
                continue
            row = G[i, :]
            if any(e != 0 for e in row) and not any(e.has(*q) for e in row):
                eliminated[c] = symbol(f"{c}_0") + sum(
                    (row[j] * s[j] for j in range(len(s))), sp.Integer(0)
                )
    keep = [i for i, c in enumerate(q) if c not in eliminated]
    r = [q[i] for i in keep if q[i] not in s]
    G_red = G.xreplace(eliminated)
    a = {c: [G_red[q.index(c), j] for j in range(len(u))] for c in r}
    on_path = {rates[i]: (G_red[i, :] * sp.Matrix(u))[0] for i in range(len(q))}
    T = kinetic_energy(kin.constraints, offsets=offsets).xreplace(eliminated)
    # T' (s, r, s_dot, r_dot): the eliminated rates replaced by their constraints
    r_rates = [rates[q.index(c)] for c in r]
    T_red = T.xreplace({rates[q.index(c)]: on_path[rates[q.index(c)]] for c in eliminated})
    p = [sp.diff(T_red, w).xreplace(on_path) for w in r_rates]
    L = sp.expand(T_red.xreplace(on_path))
    coords = [q[i] for i in keep]

    def X(j: int, f: sp.Expr) -> sp.Expr:
        return sum((G_red[q.index(c), j] * sp.diff(f, c) for c in coords), sp.Integer(0))

    exprs = [L, *(x for row in a.values() for x in row)]
    depends = [c for c in r if any(e.has(c) for e in exprs)]
    is_chaplygin = not depends
    if chaplygin and not is_chaplygin:
        raise MecatrailError(
            "chaplygin: after eliminating the integrals the kinetic energy or the constraint "
            f"coefficients still depend on {', '.join(map(str, depends))}; not a Chaplygin "
            "system",
            field="chaplygin",
            allowed="a train whose reduced equations are free of the dependent coordinates",
        )
    m = len(u)
    M = sp.Matrix(m, m, lambda i, j: sp.diff(L, u[i], u[j]))
    velocity = {c: on_path[rates[q.index(c)]] for c in coords}
    h = []
    for i in range(m):
        dL = sp.diff(L, u[i])
        term = sum((sp.diff(dL, c) * velocity[c] for c in coords), sp.Integer(0)) - X(i, L)
        for k, c in enumerate(r):
            bracket = sum(((X(j, a[c][i]) - X(i, a[c][j])) * u[j] for j in range(m)), sp.Integer(0))
            term -= p[k] * bracket
        h.append(term)
    # generalized forces: torques on the lead body's wheels, friction on every wheel
    driven, free = wheel_coordinates(kin.train)
    c_w = symbol(inertia.FRICTION)
    names = [str(c) for c in q]
    B = sp.zeros(m, len(driven))
    friction = sp.zeros(m, 1)
    for wheel in (*driven, *free):
        i = names.index(wheel)
        for j in range(m):
            coefficient = G_red[i, j]
            if wheel in driven:
                B[j, driven.index(wheel)] = coefficient
            friction[j] += coefficient * c_w * on_path[rates[i]]
    return VoronetsForm(M, sp.Matrix(h) + friction, B, eliminated, is_chaplygin)
