"""Wheels: Mecanum (rollers at a signed angle), omni (rollers in the wheel plane) and
conventional, each fixed to a body at a position and heading in the body frame.

Signs (paper, Figs. 1-2): the body frame has xi forward and eta to the left; a wheel's
heading is the angle of its plane from xi; a positive wheel rate rolls the wheel forward
along its plane (for heading 0, towards +xi); the roller angle ``delta`` is measured from
the wheel plane to the roller axis, counter-clockwise seen from above.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import sympy as sp

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model.values import ExprLike, expr, identifier

_ZERO = sp.Integer(0)


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


class WheelKind(StrEnum):
    """How a wheel touches the ground."""

    MECANUM = "mecanum"
    """Rollers at a signed angle to the wheel plane; rolls without slip along the roller axis."""
    OMNI = "omni"
    """Rollers at angle 0 (axis in the wheel plane): free sideways, rolls along its plane."""
    CONVENTIONAL = "conventional"
    """A fixed wheel: rolls without slip and does not slip sideways."""


@dataclass(frozen=True)
class Wheel:
    """A wheel fixed to a body.

    Attributes
    ----------
    name
        Name of the wheel's rotation angle, a generalized coordinate (``"phi1"``).
    kind
        Mecanum, omni or conventional.
    position
        ``(xi, eta)`` of the wheel centre in the body frame [m].
    radius
        Wheel radius [m].
    roller_angle
        Signed angle ``delta`` between the roller axis and the wheel plane [rad], in
        (-pi/2, pi/2). Mecanum wheels only; 0 for omni and conventional wheels.
    heading
        Angle of the wheel plane from the body's xi axis [rad]; 0 for a wheel rolling
        forward.
    """

    name: str
    kind: WheelKind
    position: tuple[sp.Expr, sp.Expr]
    radius: sp.Expr
    roller_angle: sp.Expr = _ZERO
    heading: sp.Expr = _ZERO

    def __post_init__(self) -> None:
        identifier(self.name, "wheel name")
        where = f"wheel {self.name}"
        try:
            kind = WheelKind(self.kind)
        except ValueError:
            raise unknown_name(
                f"{where}: kind", str(self.kind), [k.value for k in WheelKind]
            ) from None
        position = tuple(self.position)
        if len(position) != 2:
            raise MecatrailError(f"{where}: position {self.position!r} must be (xi, eta)")
        roller = expr(self.roller_angle, f"{where}: roller_angle")
        if kind is not WheelKind.MECANUM and not roller.is_zero:
            raise MecatrailError(
                f"{where}: roller_angle {roller} is only allowed for a mecanum wheel "
                f"({_article(kind.value)} {kind.value} wheel has roller angle 0)"
            )
        object.__setattr__(self, "kind", kind)
        object.__setattr__(
            self,
            "position",
            (
                expr(position[0], f"{where}: position xi"),
                expr(position[1], f"{where}: position eta"),
            ),
        )
        object.__setattr__(self, "radius", expr(self.radius, f"{where}: radius"))
        object.__setattr__(self, "roller_angle", roller)
        object.__setattr__(self, "heading", expr(self.heading, f"{where}: heading"))

    def expressions(self) -> dict[str, sp.Expr]:
        """The wheel's geometric quantities by field name."""
        return {
            "position xi": self.position[0],
            "position eta": self.position[1],
            "radius": self.radius,
            "roller_angle": self.roller_angle,
            "heading": self.heading,
        }


def mecanum(
    name: str,
    position: tuple[ExprLike, ExprLike],
    radius: ExprLike,
    roller_angle: ExprLike,
    heading: ExprLike = 0,
) -> Wheel:
    """A Mecanum wheel: rollers at the signed angle ``roller_angle`` to the wheel plane; it
    rolls without slip along the roller axis (eq. 9).

    Parameters
    ----------
    name
        Name of the wheel's rotation angle, a generalized coordinate (``"phi1"``).
    position
        ``(xi, eta)`` of the wheel centre in the body frame [m]: numbers, parameter names
        (``"rho"``) or expressions of them (``"-l_C"``).
    radius
        Wheel radius [m] (a number, a parameter name or an expression).
    roller_angle
        Signed angle ``delta`` from the wheel plane to the roller axis [rad],
        counter-clockwise seen from above, in (-pi/2, pi/2) (a number, a parameter name
        such as ``"delta"`` or an expression, ``"-delta"``).
    heading
        Angle of the wheel plane from the body's xi axis [rad]; 0 for a wheel rolling
        forward.

    Returns
    -------
    Wheel
        The wheel, checked (:class:`Wheel`).
    """
    return Wheel(name, WheelKind.MECANUM, position, radius, roller_angle, heading)


def omni(
    name: str, position: tuple[ExprLike, ExprLike], radius: ExprLike, heading: ExprLike = 0
) -> Wheel:
    """An omni wheel: rollers with their axes in the wheel plane (roller angle 0), free
    sideways, rolling along its plane (eq. 9 with ``delta = 0``).

    Parameters
    ----------
    name
        Name of the wheel's rotation angle, a generalized coordinate (``"phi1"``).
    position
        ``(xi, eta)`` of the wheel centre in the body frame [m]: numbers, parameter names
        (``"rho"``) or expressions of them (``"-l_C"``).
    radius
        Wheel radius [m] (a number, a parameter name or an expression).
    heading
        Angle of the wheel plane from the body's xi axis [rad]; 0 for a wheel rolling
        forward.

    Returns
    -------
    Wheel
        The wheel, checked (:class:`Wheel`).
    """
    return Wheel(name, WheelKind.OMNI, position, radius, 0, heading)


def conventional(
    name: str, position: tuple[ExprLike, ExprLike], radius: ExprLike, heading: ExprLike = 0
) -> Wheel:
    """A conventional fixed wheel: it rolls without slip and does not slip sideways
    (eq. 15).

    Parameters
    ----------
    name
        Name of the wheel's rotation angle, a generalized coordinate (``"phi1"``).
    position
        ``(xi, eta)`` of the wheel centre in the body frame [m]: numbers, parameter names
        (``"rho"``) or expressions of them (``"-l_C"``).
    radius
        Wheel radius [m] (a number, a parameter name or an expression).
    heading
        Angle of the wheel plane from the body's xi axis [rad]; 0 for a wheel rolling
        forward.

    Returns
    -------
    Wheel
        The wheel, checked (:class:`Wheel`).
    """
    return Wheel(name, WheelKind.CONVENTIONAL, position, radius, 0, heading)
