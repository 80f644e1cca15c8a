"""The issue's long train, shared by the long-train tests: ``n`` carts behind a four-Mecanum
robot with the README's parameter names (b_T<k> = 0.12, l_S<k> = 0.1, R_S<k> = 0.04,
b_S<k> = 0.25)."""

from __future__ import annotations

import math

from mecatrail.model import parts
from mecatrail.model.geometry import Train


def tug(n: int) -> Train:
    """``n`` carts behind a four-Mecanum robot, the issue's parameter values."""
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": math.pi / 4, "b_C": 0.3}
    for k in range(1, n + 1):
        s = "" if n == 1 else str(k)
        values |= {f"l_S{s}": 0.1, f"R_S{s}": 0.04, f"b_S{s}": 0.25}
        if k > 1:
            values[f"b_T{k}"] = 0.12
    return parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(n), values)
