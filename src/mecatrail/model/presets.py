"""The paper's systems as data: a geometry, the paper's parameter values, inputs, initial state.

Values are from Section 4 of Zeidis et al., *Appl. Sci.* 2023, 13, 7449. The paper gives no
example for the differential-drive train; it gets the two-wheel example's values.
"""

from __future__ import annotations

import math

from mecatrail.core.errors import unknown_name
from mecatrail.model import parts
from mecatrail.model.scenario import Scenario

__all__ = ["PRESETS", "Scenario", "preset"]


_TWO_WHEEL = {"R_C": 0.05, "R_S": 0.03, "l_C": 0.15, "l_S": 0.10, "b_C": 0.10, "b_S": 0.12}
_FOUR_WHEEL = {
    "R_C": 0.05,
    "R_S": 0.03,
    "rho": 0.15,
    "l_C": 0.15,
    "l_S": 0.10,
    "b_C": 0.25,
    "b_S": 0.12,
}
_DELTA = {"delta": math.pi / 4}


def _only(values: dict[str, float], *names: str) -> dict[str, float]:
    return {name: values[name] for name in names}


def _build() -> dict[str, Scenario]:
    four = parts.four_mecanum()
    two = parts.two_mecanum()
    diff = parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
    trailer = parts.trailers(1)
    four_initial = (("x_C", 0.0), ("y_C", 0.0), ("psi", math.pi / 4), ("alpha", math.pi / 2))
    two_initial = four_initial
    return {
        "four-mecanum-trailer": Scenario(
            parts.train(four, trailer, _FOUR_WHEEL | _DELTA, "four-mecanum-trailer"),
            ("phi1_dot", "phi2_dot", "phi3_dot"),
            (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
            four_initial,
            10.0,
            "four-wheel Mecanum robot and a two-wheel trailer (paper Sec. 3.1, Figs. 8-10)",
        ),
        "two-mecanum-trailer": Scenario(
            parts.train(two, trailer, _TWO_WHEEL | _DELTA, "two-mecanum-trailer"),
            ("phi1_dot", "phi2_dot", "psi_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0), ("psi_dot", 0.0)),
            two_initial,
            10.0,
            "two-wheel Mecanum robot and a two-wheel trailer (paper Sec. 3.2, Figs. 4-7)",
        ),
        "differential-trailer": Scenario(
            parts.train(diff, trailer, _TWO_WHEEL, "differential-trailer"),
            ("phi1_dot", "phi2_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0)),
            two_initial,
            10.0,
            "differential-drive robot and a two-wheel trailer (paper Sec. 3.3)",
        ),
        "four-mecanum": Scenario(
            parts.train(four, [], _only(_FOUR_WHEEL, "R_C", "rho", "l_C") | _DELTA, "four-mecanum"),
            ("phi1_dot", "phi2_dot", "phi3_dot"),
            (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
            four_initial[:3],
            10.0,
            "four-wheel Mecanum robot (paper Sec. 2.2)",
        ),
        "two-mecanum": Scenario(
            parts.train(two, [], _only(_TWO_WHEEL, "R_C", "l_C") | _DELTA, "two-mecanum"),
            ("phi1_dot", "phi2_dot", "psi_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0), ("psi_dot", 0.0)),
            two_initial[:3],
            10.0,
            "two-wheel Mecanum robot (paper Sec. 2.4)",
        ),
        "differential": Scenario(
            parts.train(diff, [], _only(_TWO_WHEEL, "R_C", "l_C"), "differential"),
            ("phi1_dot", "phi2_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0)),
            two_initial[:3],
            10.0,
            "differential-drive robot with conventional wheels (paper Sec. 2.3, eq. 18)",
        ),
    }


PRESETS: dict[str, Scenario] = _build()
"""Every preset by name."""


def preset(name: str) -> Scenario:
    """The preset called ``name`` (see :data:`PRESETS`)."""
    try:
        return PRESETS[name]
    except KeyError:
        raise unknown_name("preset", name, PRESETS) from None
