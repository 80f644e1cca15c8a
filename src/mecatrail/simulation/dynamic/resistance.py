r"""Rolling and roller resistance: an optional generalized force added to the ideal dynamics.

The ideal model's wheels roll without loss on massless rollers. A real (or contact-model)
Mecanum wheel loses energy in four ways (``docs/validation.md`` Part 3 measures each in the
MuJoCo model), modelled here per wheel :math:`i` with its static load :math:`N_i`:

* rolling resistance of the wheel, against the hub's rolling speed
  :math:`s_i = R_i\dot\varphi_i`: :math:`F_{s,i} = -c_{rr} N_i\,\mathrm{sg}(s_i)`;
* for a wheel with rollers, against the roller's rolling speed
  :math:`w_i = \mathbf b_i\cdot(\mathbf v_{h,i} - s_i\mathbf e_i)` (the hub velocity
  :math:`\mathbf v_{h,i}` minus the hub's rolling, across the roller axis, :math:`\mathbf
  b_i = \mathbf e(\beta_i + \pi/2 + \delta_i)`; the roller spins at :math:`w_i/\rho`, with
  :math:`\rho` the contact's distance from the roller axis):

  .. math:: F_{w,i} = -c_{sc} N_i\,\mathrm{sg}(w_i)
            - \Bigl(\frac{c_r}{\rho^2} + \frac{n_r J_r |\dot\varphi_i|}{2\pi\rho^2}\Bigr) w_i,

  the scrub of two rollers touching at once during the changeover (Coulomb, coefficient
  :math:`c_{sc}`), the roller hinge's viscous damping :math:`c_r`, and the spin energy
  :math:`J_r (w_i/\rho)^2` lost at each of the :math:`n_r |\dot\varphi_i| / 2\pi`
  changeovers per second (each new roller is spun up from rest by friction, and its spin is
  then damped away after it leaves the floor) -- the rollers' spin inertia :math:`J_r`
  averaged over the changeovers;

and, for a conventional wheel of tread width :math:`t R_i` on body :math:`k`, the scrub of
its contact patch when the body yaws at :math:`\Omega_k` (a tread touching at both edges
must slide to turn about the vertical: each edge carries :math:`N_i/2` at :math:`t R_i/2`
from the centre),

.. math:: T_{\Omega,i} = -\mu_t N_i \frac{t R_i}{2}\,\mathrm{sg}_\Omega(\Omega_k),

with :math:`\mathrm{sg}(x) = x / \sqrt{x^2 + \varepsilon^2}` a smooth sign
(:math:`\varepsilon` in m/s, and :math:`\varepsilon_\Omega` in rad/s for the yaw). The speeds are
linear in :math:`\dot q` (the lead body's twist from :math:`\dot x, \dot y, \dot\psi`), so
the generalized force is :math:`Q = \sum_i (\partial s_i/\partial\dot q)^T F_{s,i} +
(\partial w_i/\partial\dot q)^T F_{w,i}`, and the equations of motion become
:math:`M\dot u + h = B\tau + G^T Q`. Its power :math:`Q\cdot\dot q \le 0`.

Loads: per body, the minimum-norm wheel loads that carry its weight :math:`m g` at its
reference point (the ideal model's centre of mass) with no moment; the trailers' weight
rests on their own wheels. Roller terms apply to the lead body's wheels with rollers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train, WheelKind
from mecatrail.model.inertia import body_names

GRAVITY = 9.81


@dataclass(frozen=True)
class Resistance:
    """Coefficients of the resistance (module docstring); all default to 0 (none).

    Attributes
    ----------
    rolling
        :math:`c_{rr}`, rolling resistance coefficient of every wheel [-].
    scrub
        :math:`c_{sc}`, Coulomb coefficient against the rollers' rolling [-].
    roller_damping
        :math:`c_r`, viscous damping of each roller's hinge [N m s].
    roller_inertia
        :math:`J_r`, each roller's spin inertia about its own axis [kg m^2].
    rollers
        :math:`n_r`, rollers per wheel (for the changeover rate).
    roller_radius
        :math:`\\rho` as a fraction of the wheel radius (the contact's distance from the
        roller axis, the roller depth; default 0.3).
    smoothing
        :math:`\\varepsilon` of the smooth sign [m/s] (default 0.005).
    tread_scrub
        :math:`\\mu_t`, friction coefficient of a conventional wheel's tread scrub [-].
    tread
        :math:`t`, a conventional wheel's tread width as a fraction of its radius (0.5).
    yaw_smoothing
        :math:`\\varepsilon_\\Omega` of the yaw's smooth sign [rad/s] (default 0.05).
    """

    rolling: float = 0.0
    scrub: float = 0.0
    roller_damping: float = 0.0
    roller_inertia: float = 0.0
    rollers: int = 12
    roller_radius: float = 0.3
    smoothing: float = 0.005
    tread_scrub: float = 0.0
    tread: float = 0.5
    yaw_smoothing: float = 0.05

    def __post_init__(self) -> None:
        for name in ("rolling", "scrub", "roller_damping", "roller_inertia", "tread_scrub"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise MecatrailError(
                    f"resistance {name}: {value!r} is not a non-negative number",
                    field=name, value=value, allowed="a non-negative number",
                )  # fmt: skip
        for name in ("roller_radius", "smoothing", "tread", "yaw_smoothing"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise MecatrailError(
                    f"resistance {name}: {value!r} is not a positive number",
                    field=name, value=value, allowed="a positive number",
                )  # fmt: skip
        if isinstance(self.rollers, bool) or not isinstance(self.rollers, int) or self.rollers < 1:
            raise MecatrailError(
                f"resistance rollers: {self.rollers!r} is not a positive whole number",
                field="rollers", value=self.rollers, allowed="a positive integer",
            )  # fmt: skip

    @property
    def active(self) -> bool:
        """Whether any term is non-zero."""
        terms = (self.rolling, self.scrub, self.roller_damping, self.roller_inertia)
        return any((*terms, self.tread_scrub))


@dataclass(frozen=True, eq=False)
class ResistanceForce:
    """The resistance of one train, evaluated numerically: :meth:`force` gives :math:`Q`."""

    resistance: Resistance
    rows_s: np.ndarray  # (k, n): s_i = rows_s[i] . qdot (constant)
    loads: np.ndarray  # (k,)
    roller_wheels: list[tuple[int, int, float, float, float, float, float, float]]
    psi: int
    xy: tuple[int, int]
    n: int
    treads: tuple[tuple[np.ndarray, float], ...] = ()  # (row of Omega_k, N_i t R_i / 2)

    def force(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """:math:`Q(q, \\dot q)`, length ``n`` (module docstring)."""
        r = self.resistance
        eps = r.smoothing
        Q = np.zeros(self.n)
        s = self.rows_s @ qdot
        Q -= self.rows_s.T @ (r.rolling * self.loads * s / np.sqrt(s * s + eps * eps))
        if r.tread_scrub:
            e_yaw = r.yaw_smoothing
            for row, moment in self.treads:
                omega = float(row @ qdot)
                Q -= row * (r.tread_scrub * moment * omega / math.sqrt(omega**2 + e_yaw**2))
        if not self.roller_wheels:
            return Q
        psi = q[self.psi]
        c, sn = math.cos(psi), math.sin(psi)
        for i, phi, x, y, radius, bx, by, ex_dot_b in self.roller_wheels:
            # w = b . (v_h - s e): v_h = (v_xi - omega y, v_eta + omega x) in the body frame
            row = np.zeros(self.n)
            ix, iy = self.xy
            # v_xi = c xd + s yd, v_eta = -s xd + c yd
            row[ix] = bx * c - by * sn
            row[iy] = bx * sn + by * c
            row[self.psi] = -bx * y + by * x
            row[phi] = -radius * ex_dot_b
            w = float(row @ qdot)
            rho = r.roller_radius * radius
            viscous = (
                r.roller_damping + r.rollers * r.roller_inertia * abs(qdot[phi]) / (2 * math.pi)
            ) / (rho * rho)
            f = -r.scrub * self.loads[i] * w / math.sqrt(w * w + eps * eps) - viscous * w
            Q += row * f
        return Q


def wheel_loads(train: Train, masses: dict[str, float]) -> dict[str, float]:
    """Static load of every wheel [N]: per body the minimum-norm loads with
    :math:`\\sum N_i = m g`, :math:`\\sum N_i (x_i, y_i) = 0` (the reference point as the
    centre of mass)."""
    values = {symbol(p.name): p.value for p in train.parameters}
    loads: dict[str, float] = {}
    for k, body in enumerate(train.bodies):
        mass = float(masses[body_names(train, k)[0]])
        pts = np.array(
            [[1.0, float(sp.sympify(w.position[0]).subs(values)),
              float(sp.sympify(w.position[1]).subs(values))] for w in body.wheels]
        )  # fmt: skip
        weight = np.array([mass * GRAVITY, 0.0, 0.0])
        solution = np.linalg.lstsq(pts.T, weight, rcond=None)[0]
        loads.update({w.name: float(v) for w, v in zip(body.wheels, solution, strict=True)})
    return loads


def resistance_force(
    train: Train,
    masses: dict[str, float],
    coordinates: tuple[str, ...],
    resistance: Resistance,
) -> ResistanceForce:
    """Evaluate the geometry once: the rows of :math:`s_i`, the loads, the roller wheels."""
    values = {symbol(p.name): p.value for p in train.parameters}
    index = {name: j for j, name in enumerate(coordinates)}
    loads_by_name = wheel_loads(train, masses)
    wheels = [w for body in train.bodies for w in body.wheels]
    n = len(coordinates)
    rows = np.zeros((len(wheels), n))
    loads = np.zeros(len(wheels))
    roller_wheels = []
    treads = []
    lead = train.bodies[0]
    headings = [np.zeros(n) for _ in train.bodies]
    headings[0][index[lead.heading]] = 1.0
    for k, hitch in enumerate(train.hitches):  # chi_k = chi_(k-1) + alpha_k
        headings[k + 1] = headings[k].copy()
        headings[k + 1][index[hitch.angle]] += 1.0
    body_of = {w.name: k for k, body in enumerate(train.bodies) for w in body.wheels}
    for i, wheel in enumerate(wheels):
        radius = float(sp.sympify(wheel.radius).subs(values))
        rows[i, index[wheel.name]] = radius
        loads[i] = loads_by_name[wheel.name]
        if wheel.kind is WheelKind.CONVENTIONAL:
            moment = loads[i] * resistance.tread * radius / 2
            treads.append((headings[body_of[wheel.name]], moment))
        if wheel in lead.wheels and wheel.kind is not WheelKind.CONVENTIONAL:
            beta = float(sp.sympify(wheel.heading).subs(values))
            delta = float(sp.sympify(wheel.roller_angle).subs(values))
            x = float(sp.sympify(wheel.position[0]).subs(values))
            y = float(sp.sympify(wheel.position[1]).subs(values))
            b = (math.cos(beta + math.pi / 2 + delta), math.sin(beta + math.pi / 2 + delta))
            e_dot_b = math.cos(beta) * b[0] + math.sin(beta) * b[1]
            roller_wheels.append((i, index[wheel.name], x, y, radius, b[0], b[1], e_dot_b))
    return ResistanceForce(
        resistance, rows, loads, roller_wheels, index[lead.heading],
        (index[lead.position[0]], index[lead.position[1]]), n, tuple(treads),
    )  # fmt: skip
