"""Mass parameters of a train, as data: names, units, what they mean, and their checks.

Each body ``B`` (``C`` for the lead body, ``S`` or ``S<k>`` for trailers) has

* ``m_B`` [kg], its mass, wheels included;
* ``J_B`` [kg m^2], its yaw inertia about its reference point (wheels included);
* ``J_wB`` [kg m^2], the spin inertia of each of its wheels about the axle;
* optionally ``xi_mB``, ``eta_mB`` [m], the offset of its centre of mass from the reference
  point in the body frame (default 0: the reference point is the centre of mass);

and ``c_w`` [N m s] is the viscous friction of every wheel (torque ``-c_w phi_dot``, default
0). Rollers are massless. The names follow the body names, so ``N`` trailers get theirs
from the same loop as one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model.geometry import Train

#: Viscous wheel friction coefficient.
FRICTION = "c_w"
#: The optional resistance of the wheels and rollers (default 0, none;
#: :mod:`mecatrail.simulation.dynamic.resistance`): rolling resistance coefficient, roller
#: scrub coefficient, roller hinge damping [N m s], roller spin inertia [kg m^2] and the
#: tread scrub coefficient of conventional wheels.
RESISTANCE = {
    "c_rr": ("", "rolling resistance coefficient of every wheel"),
    "c_sc": ("", "Coulomb resistance coefficient against the rollers' rolling"),
    "c_r": ("N m s", "viscous damping of each roller's hinge"),
    "J_r": ("kg m^2", "spin inertia of each roller about its own axis"),
    "c_ts": ("", "friction coefficient of a conventional wheel's tread scrub"),
}


def body_names(train: Train, body: int) -> tuple[str, str, str]:
    """Names ``(m_B, J_B, J_wB)`` of body number ``body`` of ``train``."""
    name = train.bodies[body].name
    return f"m_{name}", f"J_{name}", f"J_w{name}"


def offset_names(train: Train, body: int) -> tuple[str, str]:
    """Names ``(xi_mB, eta_mB)`` of the centre-of-mass offset of body number ``body``."""
    name = train.bodies[body].name
    return f"xi_m{name}", f"eta_m{name}"


def required(train: Train) -> tuple[str, ...]:
    """The mass parameters every train needs, body by body, front to back."""
    return tuple(n for k in range(len(train.bodies)) for n in body_names(train, k))


def optional(train: Train) -> tuple[str, ...]:
    """The mass parameters a train may have (offsets, friction, then the resistance;
    default 0)."""
    offsets = (n for k in range(len(train.bodies)) for n in offset_names(train, k))
    return (*offsets, FRICTION, *RESISTANCE)


def describe(name: str) -> tuple[str, str]:
    """``(unit, description)`` of a mass parameter name."""
    if name in RESISTANCE:
        return RESISTANCE[name]
    for prefix, unit, text in (
        ("m_", "kg", "mass of body {}, wheels included"),
        ("J_w", "kg m^2", "spin inertia of each wheel of body {} about its axle"),
        ("J_", "kg m^2", "yaw inertia of body {} about its reference point"),
        ("xi_m", "m", "centre-of-mass offset of body {} along its xi axis"),
        ("eta_m", "m", "centre-of-mass offset of body {} along its eta axis"),
    ):
        if name.startswith(prefix):
            return unit, text.format(name[len(prefix) :])
    if name == FRICTION:
        return "N m s", "viscous friction of every wheel (torque -c_w phi_dot)"
    return "", ""


def check_masses(train: Train, values: Mapping[str, float]) -> dict[str, float]:
    """The mass parameters of ``train`` from ``values``, checked; offsets and friction
    default to 0.

    Raises
    ------
    MecatrailError
        For an unknown name, a missing mass or inertia, a value that is not a finite number,
        a mass or inertia that is not positive, a negative friction, or a yaw inertia about
        the reference point smaller than ``m d^2`` (``d`` the centre-of-mass offset), which
        would make the inertia about the centre of mass negative.
    """
    need = required(train)
    allowed = (*need, *optional(train))
    result: dict[str, float] = dict.fromkeys(optional(train), 0.0)
    for name, value in values.items():
        if name not in allowed:
            raise unknown_name("mass parameter", str(name), allowed)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise MecatrailError(
                f"mass parameter {name}: {value!r} is not a number",
                field=name,
                value=value,
                allowed="a finite number",
            )
        number = float(value)
        if not math.isfinite(number):
            raise MecatrailError(
                f"mass parameter {name}: {value!r} is not finite",
                field=name,
                value=value,
                allowed="a finite number",
            )
        result[name] = number
    for name in need:
        if name not in result:
            raise MecatrailError(
                f"mass parameter {name}: missing; the dynamics need {', '.join(need)} "
                "(give them with --param NAME=VALUE or in the train file's [masses] table)",
                field=name,
                allowed="a positive number",
            )
        if not result[name] > 0:
            unit, text = describe(name)
            raise MecatrailError(
                f"mass parameter {name}: {result[name]!r} {unit} must be positive ({text})",
                field=name,
                value=result[name],
                allowed="a positive number",
            )
    for name in (FRICTION, *RESISTANCE):
        if result[name] < 0:
            unit = describe(name)[0]
            raise MecatrailError(
                f"mass parameter {name}: {result[name]!r}{' ' + unit if unit else ''} "
                "must not be negative",
                field=name,
                value=result[name],
                allowed="a number >= 0",
            )
    for k in range(len(train.bodies)):
        m, j, _ = body_names(train, k)
        xi, eta = offset_names(train, k)
        d2 = result[xi] ** 2 + result[eta] ** 2
        if result[j] <= result[m] * d2:
            raise MecatrailError(
                f"mass parameter {j}: {result[j]!r} kg m^2 about the reference point must "
                f"exceed {m} * ({xi}^2 + {eta}^2) = {result[m] * d2:g} kg m^2 (the inertia "
                "about the centre of mass must be positive)",
                field=j,
                value=result[j],
                allowed=f"a number > {result[m] * d2:g}",
            )
    return result
