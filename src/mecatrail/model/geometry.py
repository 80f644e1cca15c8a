"""Geometry of a vehicle train, as data: wheels, bodies, hitches, parameters, trains.

Every length and angle is a SymPy expression in the train's parameters (``"rho"``,
``"-delta"``, ``0.15``), so the constraints derived from the geometry stay symbolic and the
same description serves numbers and formulas alike. Conventions (paper, Figs. 1-2): body
frame xi forward, eta to the left; a trailer's reference point is its axle centre; the hitch
joint Q lies ``b_front`` behind the front body's reference point and ``b_rear`` ahead of the
trailer's axle centre (eq. 23). SI units, angles in radians.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import sympy as sp

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.checks import check_train
from mecatrail.model.outline import Outline, derived
from mecatrail.model.values import ExprLike, check_range, expr, identifier
from mecatrail.model.wheel import Wheel, WheelKind, conventional, mecanum, omni

__all__ = [
    "Body", "ExprLike", "Hitch", "Outline", "Parameter", "Train", "Wheel", "WheelKind",
    "conventional", "mecanum", "omni",
]  # fmt: skip


@dataclass(frozen=True)
class Parameter:
    """A named parameter of a train with its value.

    Attributes
    ----------
    name
        Symbol name, e.g. ``"R_C"``.
    value
        Value in SI units (metres for lengths, radians for angles).
    unit
        ``"m"`` for a length (must be positive), ``"rad"`` for an angle, ``""`` otherwise.
    description
        What the parameter is, in words.
    """

    name: str
    value: float
    unit: str = "m"
    description: str = ""

    def __post_init__(self) -> None:
        identifier(self.name, "parameter name")
        value = self.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise MecatrailError(f"parameter {self.name}: value {value!r} is not a number")
        if (isinstance(value, int) and abs(value) > 1e300) or not math.isfinite(value):
            raise MecatrailError(f"parameter {self.name}: value {value!r} is not finite")
        if self.unit not in ("m", "rad", ""):
            raise MecatrailError(
                f"parameter {self.name}: unit {self.unit!r} is not one of 'm', 'rad', ''"
            )
        if self.unit == "m" and value <= 0:
            raise MecatrailError(f"parameter {self.name}: length {value!r} m must be positive")
        kind = {"m": "length", "rad": "angle"}.get(self.unit, "value")
        check_range(
            float(value), self.unit, f"parameter {self.name}: {kind}", f"parameters.{self.name}"
        )
        object.__setattr__(self, "value", float(value))


@dataclass(frozen=True)
class Body:
    """A rigid body with its wheels.

    Attributes
    ----------
    name
        Suffix of the body's position coordinates: ``"C"`` gives ``x_C``, ``y_C``.
    heading
        Name of the body's heading angle from the world X axis (``"psi"``, ``"chi"``).
    wheels
        The body's wheels.
    outline
        What the body covers seen from above, in its frame
        (:class:`~mecatrail.model.outline.Outline`); ``None``: derived from the wheels
        (:meth:`Train.outline`). It takes no part in the kinematics, so it is left out of
        the body's ``repr`` and of the train's cache fingerprint.
    """

    name: str
    heading: str
    wheels: tuple[Wheel, ...]
    outline: Outline | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not (("x_" + self.name).isidentifier()):
            raise MecatrailError(f"body name: {self.name!r} is not a valid name")
        identifier(self.heading, f"body {self.name}: heading")
        wheels = tuple(self.wheels)
        for wheel in wheels:
            if not isinstance(wheel, Wheel):
                raise MecatrailError(f"body {self.name}: wheels: {wheel!r} is not a Wheel")
        object.__setattr__(self, "wheels", wheels)
        if self.outline is not None and not isinstance(self.outline, Outline):
            raise MecatrailError(
                f"body {self.name}: outline: {self.outline!r} is not an Outline",
                field="outline", value=repr(self.outline),
                allowed="an Outline (mecatrail.model.outline.rectangle or polygon) or None",
            )  # fmt: skip

    @property
    def position(self) -> tuple[str, str]:
        """Names of the reference point's world coordinates."""
        return (f"x_{self.name}", f"y_{self.name}")


@dataclass(frozen=True)
class Hitch:
    """Two rods joined by a free joint Q between a front body and the trailer behind it.

    Attributes
    ----------
    b_front
        Distance of Q behind the front body's reference point, on its longitudinal axis [m].
    b_rear
        Distance of Q ahead of the trailer's axle centre, on its longitudinal axis [m].
    angle
        Name of the rod angle, the trailer's heading minus the front body's (eq. 24).
    """

    b_front: sp.Expr
    b_rear: sp.Expr
    angle: str = "alpha"

    def __post_init__(self) -> None:
        identifier(self.angle, "hitch angle")
        object.__setattr__(self, "b_front", expr(self.b_front, f"hitch {self.angle}: b_front"))
        object.__setattr__(self, "b_rear", expr(self.b_rear, f"hitch {self.angle}: b_rear"))


@dataclass(frozen=True)
class Train:
    """A lead body followed by zero or more trailers, each hitched to the body in front.

    Attributes
    ----------
    bodies
        The lead body first, then the trailers in order.
    hitches
        ``hitches[k]`` joins ``bodies[k]`` (front) and ``bodies[k + 1]`` (rear).
    parameters
        Every parameter the geometry uses, with its value.
    name
        A label for reports.
    """

    bodies: tuple[Body, ...]
    hitches: tuple[Hitch, ...] = ()
    parameters: tuple[Parameter, ...] = ()
    name: str = ""
    _index: dict[str, Parameter] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        bodies = tuple(self.bodies)
        hitches = tuple(self.hitches)
        parameters = tuple(self.parameters)
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "hitches", hitches)
        object.__setattr__(self, "parameters", parameters)
        if not bodies:
            raise MecatrailError(
                "train: bodies is empty; a train needs at least a lead body",
                field="bodies",
                allowed="at least one body",
            )
        if len(hitches) != len(bodies) - 1:
            raise MecatrailError(
                f"train: {len(bodies)} bodies need {len(bodies) - 1} hitches, got {len(hitches)}",
                field="hitches",
                value=len(hitches),
                allowed=str(len(bodies) - 1),
            )
        index: dict[str, Parameter] = {}
        for parameter in parameters:
            if parameter.name in index:
                raise MecatrailError(
                    f"train: parameter {parameter.name!r} is given twice",
                    field=f"parameters.{parameter.name}",
                    value=parameter.name,
                )
            index[parameter.name] = parameter
        object.__setattr__(self, "_index", index)
        check_train(self)

    # -- names -------------------------------------------------------------------------
    @property
    def coordinates(self) -> tuple[str, ...]:
        """Generalized coordinates, in order: for the lead body ``x, y, heading``, its wheel
        angles; for each trailer ``x, y``, the hitch angle, its wheel angles."""
        names: list[str] = []
        for k, body in enumerate(self.bodies):
            names += body.position
            names.append(self.own_angle(k))
            names += [wheel.name for wheel in body.wheels]
        return tuple(names)

    @property
    def rates(self) -> tuple[str, ...]:
        """Names of the generalized velocities: each coordinate with the suffix ``_dot``."""
        return tuple(name + DOT for name in self.coordinates)

    @property
    def derived_angles(self) -> dict[str, str]:
        """Trailer headings, which are not coordinates: name -> body name."""
        return {body.heading: body.name for body in self.bodies[1:]}

    @property
    def parameter_values(self) -> dict[str, float]:
        """Parameter values by name."""
        return {p.name: p.value for p in self.parameters}

    @property
    def parameter_symbols(self) -> dict[sp.Symbol, float]:
        """Parameter values by symbol, for substitution into expressions."""
        return {symbol(p.name): p.value for p in self.parameters}

    def fingerprint(self, independent: Sequence[str] | None = None) -> dict[str, object]:
        """Everything a derived artefact of the train can depend on, as plain data for a
        cache key: the structure, the parameters with their values, and a choice of
        independent velocities."""
        return {
            "bodies": repr(self.bodies),
            "hitches": repr(self.hitches),
            "parameters": [(p.name, p.unit, p.value) for p in self.parameters],
            "independent": None if independent is None else list(independent),
        }

    def own_angle(self, k: int) -> str:
        """The coordinate that is body ``k``'s own angle: the lead body's heading, else the
        hitch angle in front of it (eq. 24: the body's heading is the sum of the lead
        heading and the hitch angles up to its own)."""
        return self.bodies[0].heading if k == 0 else self.hitches[k - 1].angle

    def owner(self, name: str) -> int:
        """Index of the body a coordinate or rate belongs to (a hitch angle: the trailer
        behind it; a trailer heading: that trailer; ``t`` and unknown names: 0)."""
        base = name[: -len(DOT)] if name.endswith(DOT) else name
        for k, body in enumerate(self.bodies):
            if base in (*body.position, body.heading, self.own_angle(k)) or base in (
                w.name for w in body.wheels
            ):
                return k
        return 0

    def parameter(self, name: str) -> Parameter:
        """The parameter called ``name``."""
        try:
            return self._index[name]
        except KeyError:
            raise unknown_name("parameter", name, self._index) from None

    def with_parameters(self, values: Mapping[str, float]) -> Train:
        """A copy of the train with some parameter values replaced."""
        for name in values:
            self.parameter(name)
        parameters = tuple(
            Parameter(p.name, values.get(p.name, p.value), p.unit, p.description)
            for p in self.parameters
        )
        return Train(self.bodies, self.hitches, parameters, self.name)

    def outline(self, k: int) -> Outline:
        """Body ``k``'s outline: its own, else the one derived from its wheels at the
        parameter values (:func:`~mecatrail.model.outline.derived`: the wheel centres'
        bounding box grown by the largest wheel radius)."""
        body = self.bodies[k]
        if body.outline is not None:
            return body.outline
        values = self.parameter_symbols
        return derived(
            [
                (
                    float(w.position[0].subs(values)),
                    float(w.position[1].subs(values)),
                    float(w.radius.subs(values)),
                )
                for w in body.wheels
            ]
        )

    @property
    def outlines(self) -> tuple[Outline, ...]:
        """Every body's outline (:meth:`outline`), in body order."""
        return tuple(self.outline(k) for k in range(len(self.bodies)))

    @property
    def wheels(self) -> tuple[Wheel, ...]:
        """All wheels of all bodies, in coordinate order."""
        return tuple(wheel for body in self.bodies for wheel in body.wheels)
