r"""Masses and inertias of the contact model from the ideal model's mass parameters.

The ideal model (``docs/dynamics.md``) lumps each body with its wheels: ``m_B`` and the yaw
inertia ``J_B`` about the reference point include the wheels, each wheel spins with
``J_wB`` about its axle, rollers are massless. The contact model has separate bodies for the
chassis, each hub and each roller, so the parameters are split such that the lumped sums
are the same:

* each wheel assembly (hub and its rollers) weighs :math:`m_w = 2 J_w / R^2`, a uniform disc
  (how :data:`~mecatrail.model.presets.MASSES` estimates ``J_w``); its ``N`` rollers of
  ``options.mass_roller`` each are part of it, the hub carries the rest;
* the rollers' inertia tensor about the hub centre (hub frame, :math:`y` the axle) is

  .. math:: I_R = \sum_k \bigl[I_t (1 - a_k a_k^T) + I_a a_k a_k^T
            + m_r (|c_k|^2 \mathbb 1 - c_k c_k^T)\bigr],

  :math:`c_k, a_k` the roller's centre and axis, :math:`I_t = m_r r^2/3`,
  :math:`I_a = m_r r^2/2` (the generator's roller inertia), so the hub spins with
  :math:`J_w - (I_R)_{yy}` and the assembly with :math:`J_w` as if the rollers were locked;
* the chassis weighs :math:`m_B - \sum m_w` and turns about the reference point with

  .. math:: J_B - \sum_w \bigl[(I_w)_{zz} + m_w (\xi_w^2 + \eta_w^2)\bigr],

  :math:`(I_w)_{zz}` the assembly's yaw inertia about its centre; its roll and pitch inertias
  are the generator's plate values scaled by the same factor as its yaw inertia.

What the ideal model leaves out is then only the rollers' own spin (each turns freely about
its axis with :math:`I_a`) and the changeover from roller to roller; ``docs/validation.md``
measures its effect by changing ``mass_roller``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.model import inertia
from mecatrail.model.geometry import Train, WheelKind
from mecatrail.validation.options import PhysicsOptions
from mecatrail.validation.specs import WheelSpec, wheel_specs


@dataclass(frozen=True)
class Inertial:
    """Mass [kg] and principal inertias ``(ixx, iyy, izz)`` [kg m^2] of one model body, in its
    frame (a hub's: :math:`y` the axle; the chassis': :math:`z` vertical)."""

    mass: float
    inertia: tuple[float, float, float]


@dataclass(frozen=True)
class ModelMasses:
    """The split of the ideal model's masses onto the contact model's bodies.

    Attributes
    ----------
    chassis
        Per body index: ``(mass [kg], yaw inertia about the reference point [kg m^2])`` of
        the chassis without its wheels.
    hubs
        Per wheel name: the hub without its rollers.
    roller
        Mass of each roller [kg] (``options.mass_roller``).
    hub_damping
        Viscous friction of every hub's hinge [N m s] (``c_w``).
    """

    chassis: tuple[tuple[float, float], ...]
    hubs: dict[str, Inertial]
    roller: float
    hub_damping: float


def roller_tensor(spec: WheelSpec, options: PhysicsOptions) -> tuple[float, np.ndarray]:
    """Total mass and inertia tensor :math:`I_R` (module docstring) of one wheel's rollers
    about the hub centre, in the hub frame; ``(0, 0)`` for a conventional wheel."""
    if spec.kind is WheelKind.CONVENTIONAL:
        return 0.0, np.zeros((3, 3))
    mr = options.mass_roller
    r0 = (1.0 - options.roller_depth) * spec.radius
    rr = options.roller_depth * spec.radius
    it, ia = mr * rr * rr / 3, mr * rr * rr / 2
    axis0 = np.array([math.cos(spec.roller_angle), math.sin(spec.roller_angle), 0.0])
    total = np.zeros((3, 3))
    for k in range(options.rollers):
        g = 2.0 * math.pi * k / options.rollers
        c, s = math.cos(g), math.sin(g)
        turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        centre = turn @ np.array([0.0, 0.0, -r0])
        a = turn @ axis0
        aa = np.outer(a, a)
        total += it * (np.eye(3) - aa) + ia * aa
        total += mr * (float(centre @ centre) * np.eye(3) - np.outer(centre, centre))
    return options.rollers * mr, total


def _refuse(name: str, value: float, text: str) -> MecatrailError:
    return MecatrailError(
        f"{name}: {value:g} {text}", field=name, value=value, allowed="a larger value"
    )


def split_masses(train: Train, masses: Mapping[str, float], options: PhysicsOptions) -> ModelMasses:
    """Split ``masses`` (checked by :func:`mecatrail.model.inertia.check_masses`) onto the
    contact model's bodies (module docstring)."""
    values = inertia.check_masses(train, masses)
    for k in range(len(train.bodies)):
        for name in inertia.offset_names(train, k):
            if values.get(name, 0.0) != 0.0:
                raise MecatrailError(
                    f"{name}: the contact model puts each centre of mass at its reference "
                    "point; offsets are not supported",
                    field=name,
                    value=values[name],
                    allowed="0",
                )
    specs = wheel_specs(train)
    hubs: dict[str, Inertial] = {}
    chassis: list[tuple[float, float]] = []
    for k in range(len(train.bodies)):
        m_name, j_name, jw_name = inertia.body_names(train, k)
        mass, yaw = values[m_name], values[j_name]
        jw = values[jw_name]
        for spec in (s for s in specs if s.body == k):
            m_wheel = 2.0 * jw / spec.radius**2
            m_rollers, tensor = roller_tensor(spec, options)
            m_hub = m_wheel - m_rollers
            j_hub = jw - float(tensor[1, 1])
            if m_hub <= 0 or j_hub <= 0:
                raise _refuse(
                    jw_name, jw, f"kg m^2 is too small for {options.rollers} rollers of "
                    f"{options.mass_roller:g} kg; lower mass_roller",
                )  # fmt: skip
            side = max(m_hub * spec.radius**2 / 4, j_hub / 2)
            hubs[spec.name] = Inertial(m_hub, (side, j_hub, side))
            x, y = spec.position
            mass -= m_wheel
            yaw -= side + float(tensor[2, 2]) + m_wheel * (x * x + y * y)
        if mass <= 0:
            raise _refuse(m_name, values[m_name], "kg does not exceed the wheels' masses")
        if yaw <= 0:
            raise _refuse(j_name, values[j_name], "kg m^2 does not exceed the wheels' share")
        chassis.append((mass, yaw))
    return ModelMasses(tuple(chassis), hubs, options.mass_roller, values.get(inertia.FRICTION, 0.0))
