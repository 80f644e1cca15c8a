"""The paper's systems as data: a geometry, the paper's parameter values, inputs, initial state.

Values are from Section 4 of Zeidis et al., *Appl. Sci.* 2023, 13, 7449. The paper gives no
example for the differential-drive train; it gets the two-wheel example's values.

The paper gives no masses. The mass parameters (:mod:`mecatrail.model.inertia`) are
estimates for a robot of the paper's size, stated in :data:`MASSES` with how they were
estimated; train files and ``--param`` replace them.
"""

from __future__ import annotations

import math

from mecatrail.core.errors import unknown_name
from mecatrail.model import parts
from mecatrail.model.scenario import Scenario

__all__ = ["MASSES", "PRESETS", "Scenario", "preset"]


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

#: Default mass parameters. The paper gives none; these are estimates for its small robot:
#: the robot (wheel radius 5 cm, wheel base 0.3 m x 0.3 m) as a uniform 0.4 m x 0.4 m plate of
#: 8 kg, J = m (a^2 + b^2) / 12; the trailer as a 0.25 m x 0.25 m plate of 2 kg centred on
#: its axle; each wheel a disc, J_w = m_w R^2 / 2, of 0.3 kg (robot, R = 0.05 m) and 0.05 kg
#: (trailer, R = 0.03 m). Centres of mass at the reference points, no friction.
MASSES: dict[str, float] = {
    "m_C": 8.0,
    "J_C": 8.0 * (0.4**2 + 0.4**2) / 12,
    "J_wC": 0.3 * 0.05**2 / 2,
    "m_S": 2.0,
    "J_S": 2.0 * (0.25**2 + 0.25**2) / 12,
    "J_wS": 0.05 * 0.03**2 / 2,
}
_LEAD_MASSES = {k: MASSES[k] for k in ("m_C", "J_C", "J_wC")}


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
            tuple(MASSES.items()),
        ),
        "two-mecanum-trailer": Scenario(
            parts.train(two, trailer, _TWO_WHEEL | _DELTA, "two-mecanum-trailer"),
            ("phi1_dot", "phi2_dot", "psi_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0), ("psi_dot", 0.0)),
            two_initial,
            10.0,
            "two-wheel Mecanum robot and a two-wheel trailer (paper Sec. 3.2, Figs. 4-7)",
            tuple(MASSES.items()),
        ),
        "differential-trailer": Scenario(
            parts.train(diff, trailer, _TWO_WHEEL, "differential-trailer"),
            ("phi1_dot", "phi2_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0)),
            two_initial,
            10.0,
            "differential-drive robot and a two-wheel trailer (paper Sec. 3.3)",
            tuple(MASSES.items()),
        ),
        "four-mecanum": Scenario(
            parts.train(four, [], _only(_FOUR_WHEEL, "R_C", "rho", "l_C") | _DELTA, "four-mecanum"),
            ("phi1_dot", "phi2_dot", "phi3_dot"),
            (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
            four_initial[:3],
            10.0,
            "four-wheel Mecanum robot (paper Sec. 2.2)",
            tuple(_LEAD_MASSES.items()),
        ),
        "two-mecanum": Scenario(
            parts.train(two, [], _only(_TWO_WHEEL, "R_C", "l_C") | _DELTA, "two-mecanum"),
            ("phi1_dot", "phi2_dot", "psi_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0), ("psi_dot", 0.0)),
            two_initial[:3],
            10.0,
            "two-wheel Mecanum robot (paper Sec. 2.4)",
            tuple(_LEAD_MASSES.items()),
        ),
        "differential": Scenario(
            parts.train(diff, [], _only(_TWO_WHEEL, "R_C", "l_C"), "differential"),
            ("phi1_dot", "phi2_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0)),
            two_initial[:3],
            10.0,
            "differential-drive robot with conventional wheels (paper Sec. 2.3, eq. 18)",
            tuple(_LEAD_MASSES.items()),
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
