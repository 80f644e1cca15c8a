"""Common parts to compose trains from: wheel layouts, trailers, parameter declarations.

These build :class:`~mecatrail.model.geometry.Body` and
:class:`~mecatrail.model.geometry.Hitch` values from parameter *names*; they hold no
equations. The wheel patterns follow the paper (Figs. 1-2): wheel 1 front-left, 2
front-right, 3 rear-left, 4 rear-right at ``(+-rho, +-l_C)``; for two wheels, 1 left and 2
right at ``(0, +-l_C)``. Each body takes an ``outline`` (:func:`rectangle` or
:func:`polygon` of :mod:`mecatrail.model.outline`, in the body frame); without one it is
derived from the wheels.
"""

from __future__ import annotations

from collections.abc import Sequence

from mecatrail.model.geometry import (
    Body,
    ExprLike,
    Hitch,
    Parameter,
    Train,
    conventional,
    mecanum,
)
from mecatrail.model.outline import Outline, polygon, rectangle

__all__ = [
    "DESCRIPTIONS",
    "Outline",
    "axle",
    "four_mecanum",
    "parameters",
    "polygon",
    "rectangle",
    "trailers",
    "train",
    "two_mecanum",
]  # fmt: skip

#: Descriptions of the paper's parameter names (Abbreviations, p. 11).
DESCRIPTIONS: dict[str, tuple[str, str]] = {
    "R_C": ("m", "radius of the robot's wheels"),
    "R_S": ("m", "radius of the trailer's wheels"),
    "rho": ("m", "distance from the robot's centre C to its front and rear axles"),
    "l_C": ("m", "half the robot's track width"),
    "l_S": ("m", "half the trailer's track width"),
    "b_C": ("m", "distance from C back to the hitch joint Q"),
    "b_S": ("m", "distance from the hitch joint Q back to the trailer's axle centre S"),
    "delta": ("rad", "angle between the roller axis and the Mecanum wheel plane"),
    "b_T": ("m", "distance from a trailer's axle centre back to the next hitch joint"),
}


def parameters(values: dict[str, float]) -> tuple[Parameter, ...]:
    """Parameters with the given values, units and descriptions from :data:`DESCRIPTIONS`
    where the name is known (``R_S2`` is described like ``R_S``)."""
    result = []
    for name, value in values.items():
        base = name.rstrip("0123456789")
        unit, description = DESCRIPTIONS.get(name, DESCRIPTIONS.get(base, ("m", "")))
        result.append(Parameter(name, value, unit, description))
    return tuple(result)


def four_mecanum(
    name: str = "C",
    heading: str = "psi",
    *,
    wheels: Sequence[str] = ("phi1", "phi2", "phi3", "phi4"),
    half_base: ExprLike = "rho",
    half_track: ExprLike = "l_C",
    radius: ExprLike = "R_C",
    roller_angle: ExprLike = "delta",
    outline: Outline | None = None,
) -> Body:
    """A body on four Mecanum wheels at ``(+-half_base, +-half_track)``, with ``outline``
    (``None``: derived from the wheels).

    The rollers follow the paper's pattern, fixed by eq. (10): front-left and rear-right
    at ``-roller_angle``, front-right and rear-left at ``+roller_angle``.
    """
    fl, fr, rl, rr = wheels
    return Body(
        name,
        heading,
        (
            mecanum(fl, (half_base, half_track), radius, f"-({roller_angle})"),
            mecanum(fr, (half_base, f"-({half_track})"), radius, roller_angle),
            mecanum(rl, (f"-({half_base})", half_track), radius, roller_angle),
            mecanum(rr, (f"-({half_base})", f"-({half_track})"), radius, f"-({roller_angle})"),
        ),
        outline,
    )


def two_mecanum(
    name: str = "C",
    heading: str = "psi",
    *,
    wheels: Sequence[str] = ("phi1", "phi2"),
    half_track: ExprLike = "l_C",
    radius: ExprLike = "R_C",
    roller_angle: ExprLike = "delta",
    outline: Outline | None = None,
) -> Body:
    """A body on two Mecanum wheels at ``(0, +-half_track)``, rollers as in eq. (19):
    the left wheel at ``-roller_angle``, the right at ``+roller_angle``."""
    left, right = wheels
    return Body(
        name,
        heading,
        (
            mecanum(left, (0, half_track), radius, f"-({roller_angle})"),
            mecanum(right, (0, f"-({half_track})"), radius, roller_angle),
        ),
        outline,
    )


def axle(
    name: str,
    heading: str,
    *,
    wheels: Sequence[str],
    half_track: ExprLike,
    radius: ExprLike,
    outline: Outline | None = None,
) -> Body:
    """A body on two conventional wheels at ``(0, +-half_track)``: left first, then right,
    with ``outline`` (``None``: derived from the wheels)."""
    left, right = wheels
    return Body(
        name,
        heading,
        (
            conventional(left, (0, half_track), radius),
            conventional(right, (0, f"-({half_track})"), radius),
        ),
        outline,
    )


def trailers(count: int, outline: Outline | None = None) -> list[tuple[Hitch, Body]]:
    """``count`` two-wheeled trailers with conventional wheels, each behind the one before,
    each with ``outline`` in its frame (``None``: derived from its wheels).

    One trailer uses the paper's names (``x_S``, ``chi``, ``alpha``, ``theta1``, ``theta2``,
    ``l_S``, ``R_S``, ``b_C``, ``b_S``). With several, trailer ``k`` is named ``S<k>`` with
    heading ``chi<k>``, hitch angle ``alpha<k>``, wheels ``theta<k>_1``, ``theta<k>_2`` and
    parameters ``l_S<k>``, ``R_S<k>``, ``b_S<k>``; the first hitch starts ``b_C`` behind the
    lead body, later ones ``b_T<k>`` behind trailer ``k - 1``'s axle.
    """
    if count == 1:
        return [
            (
                Hitch("b_C", "b_S", "alpha"),
                axle(
                    "S",
                    "chi",
                    wheels=("theta1", "theta2"),
                    half_track="l_S",
                    radius="R_S",
                    outline=outline,
                ),
            )
        ]
    result = []
    for k in range(1, count + 1):
        front = "b_C" if k == 1 else f"b_T{k}"
        result.append(
            (
                Hitch(front, f"b_S{k}", f"alpha{k}"),
                axle(
                    f"S{k}",
                    f"chi{k}",
                    wheels=(f"theta{k}_1", f"theta{k}_2"),
                    half_track=f"l_S{k}",
                    radius=f"R_S{k}",
                    outline=outline,
                ),
            )
        )
    return result


def train(
    lead: Body,
    hitched: Sequence[tuple[Hitch, Body]],
    values: dict[str, float],
    name: str = "",
) -> Train:
    """A train from a lead body, ``(hitch, trailer)`` pairs and parameter values."""
    return Train(
        (lead, *(body for _, body in hitched)),
        tuple(hitch for hitch, _ in hitched),
        parameters(values),
        name,
    )
