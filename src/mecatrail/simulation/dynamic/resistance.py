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
  :math:`\rho_i = d R_i` the contact's distance from the roller axis, ``d`` the roller
  depth):

  .. math:: F_{w,i} = -c_{sc} N_i\,\mathrm{sg}(w_i)
            - \Bigl(\frac{c_r}{\rho_i^2}
            + \frac{n_r J_{r,i} |\dot\varphi_i|}{2\pi\rho_i^2}\Bigr) w_i,
            \qquad J_{r,i} = J_r + m_r \rho_i^2 / 2,

  the scrub of two rollers touching at once during the changeover (Coulomb, coefficient
  :math:`c_{sc}`), the roller hinge's viscous damping :math:`c_r`, and the spin energy
  :math:`J_r (w_i/\rho)^2` lost at each of the :math:`n_r |\dot\varphi_i| / 2\pi`
  changeovers per second (each new roller is spun up from rest by friction, and its spin is
  then damped away after it leaves the floor) -- the rollers' spin inertia :math:`J_{r,i}`
  averaged over the changeovers (:math:`J_r` the part every roller has, e.g. a hinge's
  armature, and :math:`m_r \rho_i^2 / 2` a solid roller of mass :math:`m_r` and radius
  :math:`\rho_i`, so each wheel's rollers scale with its own radius);

and, for a conventional wheel of tread width :math:`t R_i` on body :math:`k`, the scrub of
its contact patch when the body yaws at :math:`\Omega_k` (a tread touching at both edges
must slide to turn about the vertical: each edge carries :math:`N_i/2` at :math:`t R_i/2`
from the centre),

.. math:: T_{\Omega,i} = -\mu_t N_i \frac{t R_i}{2}\,
          \bigl(1 + (s_t - 1)\,e^{-|\Omega_k| / \Omega_s}\bigr)\,\mathrm{sg}_\Omega(\Omega_k),

the moment :math:`s_t` times larger at rest than when sliding (a Stribeck curve with
the yaw rate :math:`\Omega_s`; :math:`s_t = 1`, the default, is plain Coulomb),

with :math:`\mathrm{sg}(x) = x / \sqrt{x^2 + \varepsilon^2}` a smooth sign
(:math:`\varepsilon` in m/s, and :math:`\varepsilon_\Omega` in rad/s for the yaw). The speeds are
linear in :math:`\dot q` (each body's twist from its :math:`\dot x, \dot y` and heading rate), so
the generalized force is :math:`Q = \sum_i (\partial s_i/\partial\dot q)^T F_{s,i} +
(\partial w_i/\partial\dot q)^T F_{w,i}`, and the equations of motion become
:math:`M\dot u + h = B\tau + G^T Q`. Its power :math:`Q\cdot\dot q \le 0`.

Loads: per body, the minimum-norm wheel loads that carry its weight :math:`m g` at its
reference point (the ideal model's centre of mass) with no moment; the trailers' weight
rests on their own wheels. Roller terms apply to every wheel with rollers, on any body
:math:`k` (its hub velocity from body :math:`k`'s reference point, in its frame at heading
:math:`\chi_k = \psi + \alpha_1 + \dots + \alpha_k`, yaw rate :math:`\dot\chi_k`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train, WheelKind
from mecatrail.model.inertia import body_names

GRAVITY = 9.81


def _real(value: object) -> bool:
    """A finite real number (not a bool)."""
    return (
        isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    )


def shown(value: object) -> str:
    """``value`` for a message: a number plainly (``0.15``, never ``np.float64(0.15)``)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return repr(float(value)) if isinstance(value, float) else repr(int(value))
    return repr(value)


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
        :math:`J_r`, each roller's spin inertia about its own axis [kg m^2] (every wheel's).
    roller_mass
        :math:`m_r`, each roller's mass [kg]: adds :math:`m_r \\rho_i^2 / 2` to wheel
        :math:`i`'s roller spin inertia, :math:`\\rho_i` = ``roller_radius`` :math:`R_i`
        (default 0).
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
    tread_static
        :math:`s_t`, the tread scrub's moment at rest over its sliding moment (default 1).
    tread_stribeck
        :math:`\\Omega_s`, the yaw rate over which it falls to the sliding one [rad/s]
        (default 0.3).
    """

    rolling: float = 0.0
    scrub: float = 0.0
    roller_damping: float = 0.0
    roller_inertia: float = 0.0
    roller_mass: float = 0.0
    rollers: int = 12
    roller_radius: float = 0.3
    smoothing: float = 0.005
    tread_scrub: float = 0.0
    tread: float = 0.5
    yaw_smoothing: float = 0.05
    tread_static: float = 1.0
    tread_stribeck: float = 0.3

    def __post_init__(self) -> None:
        for name in (
            "rolling", "scrub", "roller_damping", "roller_inertia", "roller_mass", "tread_scrub",
            "tread_static",
        ):  # fmt: skip
            value = getattr(self, name)
            if not (_real(value) and value >= 0):
                raise MecatrailError(
                    f"resistance {name}: {shown(value)} is not a non-negative number",
                    field=name, value=value, allowed="a non-negative number",
                )  # fmt: skip
        for name in ("roller_radius", "smoothing", "tread", "yaw_smoothing", "tread_stribeck"):
            value = getattr(self, name)
            if not (_real(value) and value > 0):
                raise MecatrailError(
                    f"resistance {name}: {shown(value)} is not a positive number",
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
        return any((*terms, self.roller_mass, self.tread_scrub))


#: A wheel with rollers, evaluated (:attr:`ResistanceForce.roller_wheels`).
_RollerWheel = tuple[int, int, float, float, float, float, float, float, int, int, np.ndarray]


@dataclass(frozen=True, eq=False)
class ResistanceForce:
    """The resistance of one train, evaluated numerically: :meth:`force` gives :math:`Q`."""

    resistance: Resistance
    rows_s: np.ndarray  # (k, n): s_i = rows_s[i] . qdot (constant)
    loads: np.ndarray  # (k,)
    # per wheel with rollers: (wheel, its rate's index, x, y, R, b_x, b_y, e . b, the body's
    # x and y indices, the row of its heading chi_k = row . q)
    roller_wheels: list[_RollerWheel]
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
                stribeck = 1.0 + (r.tread_static - 1.0) * math.exp(-abs(omega) / r.tread_stribeck)
                sign = omega / math.sqrt(omega**2 + e_yaw**2)
                Q -= row * (r.tread_scrub * stribeck * moment * sign)
        for i, phi, x, y, radius, bx, by, ex_dot_b, ix, iy, heading in self.roller_wheels:
            # w = b . (v_h - s e): v_h = (v_xi - Omega y, v_eta + Omega x) in the frame of the
            # wheel's body, heading chi = heading . q, yaw rate Omega = heading . qdot
            chi = float(heading @ q)
            c, sn = math.cos(chi), math.sin(chi)
            row = (-bx * y + by * x) * heading
            # v_xi = c xd + s yd, v_eta = -s xd + c yd
            row[ix] += bx * c - by * sn
            row[iy] += bx * sn + by * c
            row[phi] -= radius * ex_dot_b
            w = float(row @ qdot)
            rho = r.roller_radius * radius
            inertia = r.roller_inertia + r.roller_mass * (rho * rho) / 2
            viscous = (
                r.roller_damping + r.rollers * inertia * abs(qdot[phi]) / (2 * math.pi)
            ) / (rho * rho)
            f = -r.scrub * self.loads[i] * w / math.sqrt(w * w + eps * eps) - viscous * w
            Q += row * f
        return Q


def resistance_of(masses: Mapping[str, float]) -> Resistance:
    """The resistance the mass parameters ``c_rr``, ``c_sc``, ``c_r``, ``J_r``, ``c_ts`` give
    (checked masses, :func:`~mecatrail.model.inertia.check_masses`: all present, 0 unless
    given), 12 rollers of depth 0.3."""
    return Resistance(
        rolling=masses["c_rr"], scrub=masses["c_sc"], roller_damping=masses["c_r"],
        roller_inertia=masses["J_r"], tread_scrub=masses["c_ts"],
    )  # fmt: skip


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
        if wheel.kind is not WheelKind.CONVENTIONAL:
            body = train.bodies[body_of[wheel.name]]
            beta = float(sp.sympify(wheel.heading).subs(values))
            delta = float(sp.sympify(wheel.roller_angle).subs(values))
            x = float(sp.sympify(wheel.position[0]).subs(values))
            y = float(sp.sympify(wheel.position[1]).subs(values))
            b = (math.cos(beta + math.pi / 2 + delta), math.sin(beta + math.pi / 2 + delta))
            e_dot_b = math.cos(beta) * b[0] + math.sin(beta) * b[1]
            roller_wheels.append((
                i, index[wheel.name], x, y, radius, b[0], b[1], e_dot_b,
                index[body.position[0]], index[body.position[1]], headings[body_of[wheel.name]],
            ))  # fmt: skip
    return ResistanceForce(resistance, rows, loads, roller_wheels, n, tuple(treads))
