"""The wheels of a train with their geometry evaluated at the parameter values."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train, WheelKind


@dataclass(frozen=True)
class WheelSpec:
    """A wheel of the generated model with its numbers.

    Attributes
    ----------
    name
        The wheel's coordinate (``"phi1"``); also the hinge's name in the model.
    body
        Index of its body in the train.
    kind
        Mecanum, omni or conventional.
    position
        ``(xi, eta)`` in the body frame [m].
    radius, roller_angle, heading
        [m], [rad], [rad].
    driven
        Whether a velocity actuator drives it.
    """

    name: str
    body: int
    kind: WheelKind
    position: tuple[float, float]
    radius: float
    roller_angle: float
    heading: float
    driven: bool


def _number(expr: sp.Expr, values: dict[sp.Symbol, float]) -> float:
    return float(expr.subs(values))


def wheel_specs(train: Train) -> tuple[WheelSpec, ...]:
    """The train's wheels with their geometry evaluated at the parameter values."""
    values = {symbol(p.name): p.value for p in train.parameters}
    specs = []
    for k, body in enumerate(train.bodies):
        for wheel in body.wheels:
            specs.append(
                WheelSpec(
                    wheel.name,
                    k,
                    wheel.kind,
                    (_number(wheel.position[0], values), _number(wheel.position[1], values)),
                    _number(wheel.radius, values),
                    _number(wheel.roller_angle, values),
                    _number(wheel.heading, values),
                    k == 0,
                )
            )
    return tuple(specs)
