r"""A MuJoCo model (MJCF) generated from a train's geometry: hubs, rollers, hitches, trailers.

Nothing here is written per robot; the loop over bodies, wheels and hitches is the one the
constraints use.

* The lead body has a free joint; its frame is at the reference point C, at the height of
  its wheels' axes. Each trailer is a child of the body in front with a ball joint at the
  hitch joint Q, ``b_front`` behind the front body's reference point; the trailer's axle
  centre S lies ``b_rear`` behind Q (eq. 23). A ball joint leaves the trailer free to yaw
  (the rod angle :math:`\alpha`) and to settle on its two wheels.
* Masses: the options' defaults, or the ideal model's (:mod:`mecatrail.validation.inertial`).
* A wheel is a hub on a hinge about the wheel's axis (body frame :math:`e(\beta + \pi/2)`,
  :math:`\beta` the wheel's heading); positive rotation rolls it forwards. Driven wheels (the
  lead body's) have a velocity actuator, trailer wheels turn freely.
* A Mecanum or omni hub carries ``N`` rollers, each a convex barrel mesh on a passive hinge
  about its own axis. Roller :math:`k` is the bottom roller turned by :math:`2\pi k/N` about
  the hub axis; the bottom roller's axis is
  :math:`\cos\delta\,e(\beta) + \sin\delta\,e(\beta + \pi/2)`, the direction of the
  no-slip law (eq. 9), at :math:`r_0 = (1 - \text{roller\_depth}) R` from the hub axis.
  The barrel is :func:`mecatrail.validation.rollers.profile`; with
  ``roller_shape="ellipsoid"`` each roller is instead a smooth ellipsoid
  (:func:`mecatrail.validation.rollers.ellipsoid_half_length`).
* A conventional wheel is a cylinder. A lead body with fewer than three wheels gets two
  frictionless ball casters (front and back) that carry weight and no horizontal force.
* Only wheels, rollers and casters touch the floor; rollers of one wheel do not touch each
  other.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Body, Train, WheelKind
from mecatrail.validation import rollers as barrel
from mecatrail.validation.inertial import ModelMasses
from mecatrail.validation.options import PhysicsOptions
from mecatrail.validation.specs import WheelSpec, wheel_specs

__all__ = ["ROLLER_HINGE", "TREAD", "WheelSpec", "mjcf", "wheel_specs"]

#: Every roller's hinge: damping [N m s] and armature [kg m^2] (the ideal model's
#: :func:`~mecatrail.validation.dynamics.contact_resistance` takes both from here).
ROLLER_HINGE = (1e-5, 1e-6)
#: A hub's (and a conventional wheel's tread) width as a fraction of its radius.
TREAD = 0.5


def _vec(values: object) -> str:
    return " ".join(f"{float(v):.10g}" for v in values)  # type: ignore[attr-defined]


def _rot_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _mesh_name(spec: WheelSpec) -> str:
    return f"barrel_{spec.name}"


def _barrel(spec: WheelSpec, options: PhysicsOptions) -> np.ndarray:
    r0 = (1.0 - options.roller_depth) * spec.radius
    s_max = barrel.half_span(r0, spec.roller_angle, options.rollers, options.overlap)
    sigma, r = barrel.profile(spec.radius, r0, spec.roller_angle, s_max, options.mesh_stations)
    return barrel.mesh_vertices(sigma, r, options.mesh_around)


def _inertia_box(mass: float, a: float, b: float, c: float) -> str:
    return _vec(
        [mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12]
    )


def _wheel_xml(
    spec: WheelSpec,
    options: PhysicsOptions,
    height: float,
    shift: float,
    indent: str,
    masses: ModelMasses | None,
) -> list[str]:
    """A hub or wheel body at ``spec.position`` (moved by ``shift`` along xi: a trailer's frame
    is at its hitch joint, ``b_rear`` ahead of the axle centre the positions refer to),
    ``height`` above or below its body's frame."""
    x, y = spec.position
    x += shift
    r = spec.radius
    width = TREAD * r
    m = options.mass_wheel
    hub, damping = (m, (m * r * r / 4, m * r * r / 2, m * r * r / 4)), 0.001
    if masses is not None:
        hub = (masses.hubs[spec.name].mass, masses.hubs[spec.name].inertia)
        damping = masses.hub_damping
    lines = [
        f'{indent}<body name="hub_{spec.name}" pos="{_vec([x, y, height])}" '
        f'euler="0 0 {spec.heading:.10g}">',
        f'{indent}  <inertial pos="0 0 0" mass="{hub[0]:.10g}" diaginertia="{_vec(hub[1])}"/>',
        f'{indent}  <joint name="{spec.name}" type="hinge" axis="0 1 0" damping="{damping:.10g}"/>',
    ]
    if spec.kind is WheelKind.CONVENTIONAL:
        lines.append(
            f'{indent}  <geom name="tyre_{spec.name}" class="tyre" type="cylinder" '
            f'size="{r:.10g} {width / 2:.10g}" zaxis="0 1 0"/>'
        )
    else:
        lines.append(
            f'{indent}  <geom class="visual" type="cylinder" '
            f'size="{0.5 * r:.10g} {width / 2:.10g}" zaxis="0 1 0"/>'
        )
        r0 = (1.0 - options.roller_depth) * r
        delta = spec.roller_angle
        axis0 = np.array([math.cos(delta), math.sin(delta), 0.0])
        rr = options.roller_depth * r
        mr = options.mass_roller
        if options.roller_shape == "ellipsoid":
            half = barrel.ellipsoid_half_length(r, r0, delta, options.rollers)
            shape = f'type="ellipsoid" size="{rr:.10g} {rr:.10g} {half:.10g}"'
        else:
            shape = f'type="mesh" mesh="{_mesh_name(spec)}"'
        for k in range(options.rollers):
            turn = _rot_y(2.0 * math.pi * k / options.rollers)
            centre = turn @ np.array([0.0, 0.0, -r0])
            axis = turn @ axis0
            lines += [
                f'{indent}  <body name="roller_{spec.name}_{k}" pos="{_vec(centre)}" '
                f'zaxis="{_vec(axis)}">',
                f'{indent}    <inertial pos="0 0 0" mass="{mr:g}" '
                f'diaginertia="{_vec([mr * rr * rr / 3, mr * rr * rr / 3, mr * rr * rr / 2])}"/>',
                f'{indent}    <joint name="roller_{spec.name}_{k}" type="hinge" axis="0 0 1" '
                f'damping="{ROLLER_HINGE[0]:g}" armature="{ROLLER_HINGE[1]:g}"/>',
                f'{indent}    <geom name="roller_{spec.name}_{k}" class="roller" {shape}/>',
                f"{indent}  </body>",
            ]
    lines.append(f"{indent}</body>")
    return lines


def _body_xml(
    train: Train,
    k: int,
    specs: tuple[WheelSpec, ...],
    options: PhysicsOptions,
    height: float,
    indent: str,
    masses: ModelMasses | None = None,
) -> list[str]:
    """Body ``k`` (frame at ``height`` above the floor) with its wheels and the trailer behind."""
    body: Body = train.bodies[k]
    own = [s for s in specs if s.body == k]
    lead = k == 0
    mass = options.mass_lead if lead else options.mass_trailer
    xs = [s.position[0] for s in own]
    ys = [s.position[1] for s in own]
    if lead:
        centre = (0.0, 0.0)
        half_x = max(max(abs(v) for v in xs), 0.5 * max(abs(v) for v in ys), 0.05)
    else:
        rear = float(train.hitches[k - 1].b_rear.subs(train.parameter_symbols))
        centre = (-rear, 0.0)
        half_x = max(0.5 * rear, 0.05)
    half_y = max(max(abs(v) for v in ys) - 0.3 * max(s.radius for s in own), 0.05)
    plate = 0.02
    mass, yaw = (mass, None) if masses is None else masses.chassis[k]
    box = _inertia_box(mass, 2 * half_x, 2 * half_y, plate)
    if yaw is not None:  # the plate's shape, the ideal model's mass and yaw inertia
        box = _vec([float(v) * yaw / float(box.split()[2]) for v in box.split()])
    lines = [
        f'{indent}<inertial pos="{_vec([*centre, 0])}" mass="{mass:.10g}" diaginertia="{box}"/>',
        f'{indent}<geom name="chassis_{body.name}" class="visual" type="box" '
        f'pos="{_vec([*centre, 0])}" size="{_vec([half_x, half_y, plate / 2])}"/>',
    ]
    for spec in own:
        lines += _wheel_xml(spec, options, spec.radius - height, centre[0], indent, masses)
    if lead and len(own) < 3:
        lead_radius = max(s.radius for s in own)
        ball = 0.5 * lead_radius
        reach = max(max(abs(v) for v in ys), 0.1)
        for sign, label in ((1, "front"), (-1, "back")):
            lines.append(
                f'{indent}<geom name="caster_{label}" class="caster" type="sphere" '
                f'size="{ball:.10g}" pos="{_vec([sign * reach, 0, ball - height])}"/>'
            )
    if k + 1 < len(train.bodies):
        values = train.parameter_symbols
        hitch = train.hitches[k]
        front = float(hitch.b_front.subs(values))
        base = 0.0 if lead else -float(train.hitches[k - 1].b_rear.subs(values))
        trailer = train.bodies[k + 1]
        rear = float(hitch.b_rear.subs(values))
        lines += [
            f'{indent}<geom class="visual" type="capsule" size="0.005" '
            f'fromto="{_vec([base, 0, 0, base - front, 0, 0])}"/>',
            f'{indent}<body name="body_{trailer.name}" pos="{_vec([base - front, 0, 0])}">',
            f'{indent}  <joint name="{hitch.angle}" type="ball" damping="0.0001"/>',
            f'{indent}  <geom class="visual" type="capsule" size="0.005" '
            f'fromto="{_vec([0, 0, 0, -rear, 0, 0])}"/>',
            *_body_xml(train, k + 1, specs, options, height, indent + "  ", masses),
            f"{indent}</body>",
        ]
    return lines


def mjcf(
    train: Train,
    options: PhysicsOptions | None = None,
    *,
    yaw_servo: bool = False,
    masses: ModelMasses | None = None,
) -> str:
    """The MJCF text of ``train``'s contact model (see the module docstring).

    Parameters
    ----------
    train
        Any train; its parameter values fix the numbers.
    options
        Rollers, contact and solver settings; default :class:`PhysicsOptions()`.
    yaw_servo
        Add a velocity actuator ``drive_yaw`` on the lead body's yaw, for trains whose ideal
        model takes the heading rate as an input (the two-wheel Mecanum robot, which its two
        wheels alone cannot steer).
    masses
        The ideal model's masses on the bodies (:func:`~.inertial.split_masses`); then the
        driven hubs get torque (``motor``) actuators, ``ctrl`` in N m, not velocity servos.

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> text = mjcf(preset("four-mecanum").train, PhysicsOptions(rollers=8))
    >>> text.count('class="roller" type="mesh"'), text.count("<velocity ")
    (32, 4)
    """
    options = options or PhysicsOptions()
    if not isinstance(train, Train):
        raise MecatrailError(f"mjcf: {train!r} is not a Train", field="train", value=train)
    specs = wheel_specs(train)
    for spec in specs:
        if not spec.radius > 0:
            raise MecatrailError(
                f"wheel {spec.name}: radius {spec.radius:g} m must be positive",
                field=spec.name,
                value=spec.radius,
                allowed="a positive length",
            )
    lead_specs = [s for s in specs if s.body == 0]
    height = max(s.radius for s in lead_specs)
    meshes = [
        f'    <mesh name="{_mesh_name(s)}" vertex="{_vec(_barrel(s, options).ravel())}"/>'
        for s in specs
        if s.kind is not WheelKind.CONVENTIONAL and options.roller_shape == "barrel"
    ]
    mu = options.friction
    lead = train.bodies[0]
    lines = [
        f"<mujoco model={quoteattr(train.name or 'train')}>",
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{options.timestep:g}" integrator="{options.integrator}" '
        f'cone="{options.cone}" impratio="{options.impratio:g}"/>',
        "  <default>",
        '    <geom contype="0" conaffinity="0" density="0"/>',
        '    <default class="visual"><geom rgba="0.6 0.6 0.7 1"/></default>',
        f'    <default class="roller"><geom contype="1" condim="3" friction="{mu:g} 0.005 0.0001" '
        f'solref="{_vec(options.solref)}" solimp="{_vec(options.solimp)}" '
        'rgba="0.9 0.5 0.1 1"/></default>',
        f'    <default class="tyre"><geom contype="1" condim="3" friction="{mu:g} 0.005 0.0001" '
        f'solref="{_vec(options.solref)}" solimp="{_vec(options.solimp)}" '
        'rgba="0.2 0.2 0.2 1"/></default>',
        '    <default class="caster"><geom contype="1" condim="1" priority="1" friction="0 0 0" '
        f'solref="{_vec(options.solref)}" solimp="{_vec(options.solimp)}" '
        'rgba="0.4 0.8 0.4 1"/></default>',
        "  </default>",
        "  <asset>",
        *meshes,
        "  </asset>",
        "  <worldbody>",
        '    <light pos="0 0 3" dir="0 0 -1"/>',
        f'    <geom name="floor" type="plane" size="0 0 0.05" contype="0" conaffinity="1" '
        f'condim="3" friction="{mu:g} 0.005 0.0001" rgba="0.85 0.85 0.8 1"/>',
        f'    <body name="body_{lead.name}" pos="0 0 {height:.10g}">',
        f'      <freejoint name="free_{lead.name}"/>',
        *_body_xml(train, 0, specs, options, height, "      ", masses),
        "    </body>",
        "  </worldbody>",
        "  <actuator>",
        *(
            f'    <velocity name="drive_{s.name}" joint="{s.name}" kv="{options.servo_gain:g}" '
            f'forcerange="{-options.torque_limit:g} {options.torque_limit:g}"/>'
            if masses is None
            else f'    <motor name="drive_{s.name}" joint="{s.name}" '
            f'ctrlrange="{-options.torque_limit:g} {options.torque_limit:g}"/>'
            for s in specs
            if s.driven
        ),
        *(
            [
                f'    <velocity name="drive_yaw" joint="free_{lead.name}" gear="0 0 0 0 0 1" '
                f'kv="{50 * options.servo_gain:g}"/>'
            ]
            if yaw_servo
            else []
        ),
        "  </actuator>",
        "</mujoco>",
    ]
    return "\n".join(lines) + "\n"
