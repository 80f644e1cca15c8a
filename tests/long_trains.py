"""The issue's long train, shared by the long-train tests: ``n`` carts behind a four-Mecanum
robot with the README's parameter names (b_T<k> = 0.12, l_S<k> = 0.1, R_S<k> = 0.04,
b_S<k> = 0.25)."""

from __future__ import annotations

import math

from mecatrail.model import parts
from mecatrail.model.geometry import Hitch, Train


def tug(n: int) -> Train:
    """``n`` carts behind a four-Mecanum robot, the issue's parameter values."""
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": math.pi / 4, "b_C": 0.3}
    for k in range(1, n + 1):
        s = "" if n == 1 else str(k)
        values |= {f"l_S{s}": 0.1, f"R_S{s}": 0.04, f"b_S{s}": 0.25}
        if k > 1:
            values[f"b_T{k}"] = 0.12
    return parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(n), values)


def varied(n: int, lead: str = "four", on_axle: bool = False, name: str = "varied") -> Train:
    """``n`` carts behind a four-Mecanum robot (``"four"``), a two-Mecanum robot (``"two"``)
    or a differential drive (any other ``lead``), each cart's ``b_S`` a little longer than
    the one in front (``0.25 + 0.01 k``), every joint off the axle of the body in front or,
    ``on_axle``, on it (``b_front = 0``)."""
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "b_C": 0.2}
    if lead == "four":
        values["delta"] = 0.6
        body = parts.four_mecanum(roller_angle="delta")
    elif lead == "two":
        del values["rho"]
        values["delta"] = 0.6
        body = parts.two_mecanum(roller_angle="delta")
    else:
        del values["rho"]
        body = parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
    for k in range(1, n + 1):
        tail = "" if n == 1 else str(k)
        values |= {f"l_S{tail}": 0.1, f"R_S{tail}": 0.04, f"b_S{tail}": 0.25 + 0.01 * k}
        if k > 1:
            values[f"b_T{k}"] = 0.12
    hitched = parts.trailers(n)
    if on_axle:  # every joint on the axle of the body in front (b_front = 0)
        hitched = [(Hitch(0, h.b_rear, h.angle), b) for h, b in hitched]
        values = {k: v for k, v in values.items() if not k.startswith(("b_C", "b_T"))}
    return parts.train(body, hitched, values, name)
