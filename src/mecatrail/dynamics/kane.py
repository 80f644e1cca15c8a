r"""A second derivation of the equations of motion with :mod:`sympy.physics.mechanics`.

Built from the same geometry, independently of :mod:`mecatrail.dynamics.equations`: each
body is a :class:`~sympy.physics.mechanics.RigidBody` (mass ``m_B`` at its centre of mass,
central yaw inertia :math:`J_B - m_B |d_B|^2`) in a frame turned by its heading; each wheel a
massless rigid body at its centre spinning about its axle (inertia ``J_wB`` about the axle),
in a frame turned by the wheel's heading and then by its angle about the axle. A motor torque
acts on the wheel and its reaction on the body; viscous friction likewise. The velocity
constraints are the derived :attr:`~mecatrail.constraints.derive.Constraints.pfaffian` rows
(an independent subset), given to :class:`~sympy.physics.mechanics.KanesMethod` with the
generalized speeds :math:`u_i = \dot q_i`, split into the independent velocities and the
dependent rest; Kane's method then forms the kinetic energy, partial velocities and
generalized forces itself.

This module is a check (tests, ``mecatrail bench``): it is slow for large trains.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
import sympy.physics.mechanics as me

from mecatrail.analysis.kinematics import generic_point, numeric_rank, solve
from mecatrail.core.symbols import symbol
from mecatrail.dynamics.equations import torque_name, wheel_coordinates
from mecatrail.model import inertia
from mecatrail.model.geometry import Train


@dataclass(frozen=True, eq=False)
class KaneModel:
    """The equations of :class:`~sympy.physics.mechanics.KanesMethod`, lambdified.

    Attributes
    ----------
    coordinates, independent, torques, masses
        Names in the order of the arguments of :meth:`accelerations`.
    method
        The :class:`~sympy.physics.mechanics.KanesMethod` object.
    """

    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    torques: tuple[str, ...]
    masses: tuple[str, ...]
    method: me.KanesMethod
    _function: Callable[..., tuple[np.ndarray, np.ndarray]]
    _independent_index: tuple[int, ...]

    def accelerations(
        self, q: np.ndarray, qdot: np.ndarray, masses: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        r"""The independent accelerations :math:`\dot u` at ``q``, ``qdot`` (admissible)."""
        mass, forcing = self._function(q, qdot, masses, tau)
        all_udot = np.linalg.solve(np.asarray(mass, dtype=float), np.asarray(forcing, float))
        return np.asarray(all_udot, dtype=float).ravel()[list(self._independent_index)]


def kane_model(
    train: Train,
    independent: Sequence[str] | None = None,
    *,
    geometry: Mapping[str, float] | None = None,
    offsets: bool = False,
) -> KaneModel:
    """Kane's equations of ``train``, with the geometry parameters replaced by numbers
    (``geometry``, default the train's values) so that SymPy's elimination stays fast."""
    kin = solve(train, independent)
    con = kin.constraints
    values = {symbol(k): v for k, v in (geometry or train.parameter_values).items()}
    names = [str(q) for q in con.coordinates]
    qf = me.dynamicsymbols(" ".join(f"q_{n}" for n in names))
    uf = me.dynamicsymbols(" ".join(f"u_{n}" for n in names))
    to_q = dict(zip(con.coordinates, qf, strict=True))
    to_u = dict(zip(con.rates, uf, strict=True))
    t = me.dynamicsymbols._t

    N = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(N, 0)
    bodies: list[me.RigidBody] = []
    loads: list[tuple[me.ReferenceFrame, me.Vector]] = []
    driven, _ = wheel_coordinates(train)
    c_w = symbol(inertia.FRICTION)
    mass_names: list[str] = []
    for k, body in enumerate(train.bodies):
        m, J, Jw = (symbol(n) for n in inertia.body_names(train, k))
        mass_names += [str(m), str(J), str(Jw)]
        heading = con.headings[k].xreplace(to_q)
        F = N.orientnew(f"F{k}", "Axis", (heading, N.z))
        x, y = (to_q[symbol(n)] for n in body.position)
        P = origin.locatenew(f"P{k}", x * N.x + y * N.y)
        P.set_vel(N, sp.diff(x, t) * N.x + sp.diff(y, t) * N.y)
        if offsets:
            xi, eta = (symbol(n) for n in inertia.offset_names(train, k))
            d2 = xi**2 + eta**2
        else:
            xi, eta, d2 = sp.Integer(0), sp.Integer(0), sp.Integer(0)
        centre = P.locatenew(f"G{k}", xi * F.x + eta * F.y)
        centre.v2pt_theory(P, N, F)
        bodies.append(
            me.RigidBody(f"B{k}", centre, F, m, (me.inertia(F, 0, 0, J - m * d2), centre))
        )
        for wheel in body.wheels:
            phi = to_q[symbol(wheel.name)]
            W = F.orientnew(f"W_{wheel.name}", "Axis", (wheel.heading.xreplace(values), F.z))
            spin = W.orientnew(f"S_{wheel.name}", "Axis", (phi, W.y))
            xi_w, eta_w = (e.xreplace(values) for e in wheel.position)
            hub = P.locatenew(f"H_{wheel.name}", xi_w * F.x + eta_w * F.y)
            hub.v2pt_theory(P, N, F)
            bodies.append(
                me.RigidBody(f"R_{wheel.name}", hub, spin, 0, (me.inertia(spin, 0, Jw, 0), hub))
            )
            rate = sp.diff(phi, t)
            if wheel.name in driven:
                tau = symbol(torque_name(wheel.name))
                loads += [(spin, tau * W.y), (F, -tau * W.y)]
            loads += [(spin, -c_w * rate * W.y), (F, c_w * rate * W.y)]
    mass_names.append(str(c_w))
    if offsets:
        mass_names[-1:-1] = [
            n for k in range(len(train.bodies)) for n in inertia.offset_names(train, k)
        ]

    # an independent subset of the velocity constraints, chosen at a generic configuration
    pfaffian = con.pfaffian.xreplace(values)
    numeric = np.array(pfaffian.subs(generic_point(con)).evalf(), dtype=float)
    keep: list[int] = []
    for i in range(numeric.shape[0]):
        if numeric_rank(numeric[[*keep, i], :]) == len(keep) + 1:
            keep.append(i)
    rows = pfaffian.extract(keep, list(range(pfaffian.cols)))
    constraints = list((rows.xreplace(to_q) * sp.Matrix(uf)).applyfunc(sp.expand))
    u_ind = [to_u[r] for r in kin.independent]
    u_dep = [u for u in uf if u not in u_ind]
    kd = [sp.diff(q, t) - u for q, u in zip(qf, uf, strict=True)]
    method = me.KanesMethod(
        N, q_ind=qf, u_ind=u_ind, kd_eqs=kd, u_dependent=u_dep, velocity_constraints=constraints
    )
    method.kanes_equations(bodies, loads)
    # mass_matrix and forcing: the dynamic equations and the differentiated constraints,
    # in the time derivatives of all speeds (in the order u_ind, then u_dep)
    mass, forcing = method.mass_matrix, method.forcing
    q_sym = sp.symbols(f"q0:{len(qf)}")
    u_sym = sp.symbols(f"u0:{len(uf)}")
    plain = dict(zip(qf, q_sym, strict=True)) | dict(zip(uf, u_sym, strict=True))
    mass_args = tuple(symbol(n) for n in mass_names)
    torques = tuple(symbol(torque_name(w)) for w in driven)
    mass, forcing = (expr.xreplace(plain) for expr in (mass, forcing))
    function = sp.lambdify(
        (q_sym, u_sym, mass_args, torques), (mass, forcing), modules="numpy", cse=True
    )
    speeds = [*u_ind, *u_dep]
    return KaneModel(
        coordinates=tuple(names),
        independent=tuple(str(r) for r in kin.independent),
        torques=tuple(str(s) for s in torques),
        masses=tuple(mass_names),
        method=method,
        _function=function,
        _independent_index=tuple(speeds.index(u) for u in u_ind),
    )
