"""The paper's systems as data: a geometry, the paper's parameter values, inputs, initial state.

Values are from Section 4 of Zeidis et al., *Appl. Sci.* 2023, 13, 7449. The paper gives no
example for the differential-drive train; it gets the two-wheel example's values.

The paper gives no masses. The mass parameters (:mod:`mecatrail.model.inertia`) are
estimates for a robot of the paper's size, stated in :data:`MASSES` with how they were
estimated; train files and ``--param`` replace them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping

from mecatrail.core.errors import unknown_name
from mecatrail.model import parts
from mecatrail.model.catalogue import PRESET_NAMES
from mecatrail.model.geometry import Body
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


#: Outlines (body frame, metres; the paper gives none, so these are estimates for its
#: robot): the four-wheel robot a 0.44 m x 0.40 m plate about C, over its wheels (centres at
#: +-0.15 m, radius 0.05 m); the two-wheel robots 0.22 m x 0.38 m about their axle; the
#: trailer a 0.20 m x 0.26 m cart about its axle (wheels at +-0.10 m), short of the hitch
#: joint 0.12 m ahead of it.
OUTLINES = {
    "four": parts.rectangle(0.44, 0.40),
    "two": parts.rectangle(0.22, 0.38),
    "trailer": parts.rectangle(0.20, 0.26),
}


def _lead(kind: str) -> Body:
    if kind == "four":
        return parts.four_mecanum(outline=OUTLINES["four"])
    if kind == "two":
        return parts.two_mecanum(outline=OUTLINES["two"])
    return parts.axle(
        "C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C",
        outline=OUTLINES["two"],
    )  # fmt: skip


_FOUR_INITIAL = (("x_C", 0.0), ("y_C", 0.0), ("psi", math.pi / 4), ("alpha", math.pi / 2))
_TWO_INITIAL = _FOUR_INITIAL


def _scenario(name: str) -> Scenario:
    """Build the preset ``name`` (each on first use: a command needs one, and building all
    six would run the geometry checks of all six)."""
    trailer = parts.trailers(1, OUTLINES["trailer"])
    if name == "four-mecanum-trailer":
        return Scenario(
            parts.train(_lead("four"), trailer, _FOUR_WHEEL | _DELTA, "four-mecanum-trailer"),
            ("phi1_dot", "phi2_dot", "phi3_dot"),
            (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
            _FOUR_INITIAL,
            10.0,
            "four-wheel Mecanum robot and a two-wheel trailer (paper Sec. 3.1, Figs. 8-10)",
            tuple(MASSES.items()),
        )
    if name == "two-mecanum-trailer":
        return Scenario(
            parts.train(_lead("two"), trailer, _TWO_WHEEL | _DELTA, "two-mecanum-trailer"),
            ("phi1_dot", "phi2_dot", "psi_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0), ("psi_dot", 0.0)),
            _TWO_INITIAL,
            10.0,
            "two-wheel Mecanum robot and a two-wheel trailer (paper Sec. 3.2, Figs. 4-7)",
            tuple(MASSES.items()),
        )
    if name == "differential-trailer":
        return Scenario(
            parts.train(_lead("diff"), trailer, _TWO_WHEEL, "differential-trailer"),
            ("phi1_dot", "phi2_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0)),
            _TWO_INITIAL,
            10.0,
            "differential-drive robot and a two-wheel trailer (paper Sec. 3.3)",
            tuple(MASSES.items()),
        )
    if name == "four-mecanum":
        four_values = _only(_FOUR_WHEEL, "R_C", "rho", "l_C") | _DELTA
        return Scenario(
            parts.train(_lead("four"), [], four_values, "four-mecanum"),
            ("phi1_dot", "phi2_dot", "phi3_dot"),
            (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
            _FOUR_INITIAL[:3],
            10.0,
            "four-wheel Mecanum robot (paper Sec. 2.2)",
            tuple(_LEAD_MASSES.items()),
        )
    if name == "two-mecanum":
        return Scenario(
            parts.train(_lead("two"), [], _only(_TWO_WHEEL, "R_C", "l_C") | _DELTA, "two-mecanum"),
            ("phi1_dot", "phi2_dot", "psi_dot"),
            (("phi1_dot", 10.0), ("phi2_dot", 0.0), ("psi_dot", 0.0)),
            _TWO_INITIAL[:3],
            10.0,
            "two-wheel Mecanum robot (paper Sec. 2.4)",
            tuple(_LEAD_MASSES.items()),
        )
    return Scenario(
        parts.train(_lead("diff"), [], _only(_TWO_WHEEL, "R_C", "l_C"), "differential"),
        ("phi1_dot", "phi2_dot"),
        (("phi1_dot", 10.0), ("phi2_dot", 0.0)),
        _TWO_INITIAL[:3],
        10.0,
        "differential-drive robot with conventional wheels (paper Sec. 2.3, eq. 18)",
        tuple(_LEAD_MASSES.items()),
    )


class _Presets(Mapping[str, Scenario]):
    """A read-only mapping name -> :class:`Scenario` that builds each preset on first use."""

    def __init__(self, names: tuple[str, ...], build: Callable[[str], Scenario]) -> None:
        self._names = names
        self._build = build
        self._built: dict[str, Scenario] = {}

    def __getitem__(self, name: str) -> Scenario:
        if name not in self._names:
            raise KeyError(name)
        if name not in self._built:
            self._built[name] = self._build(name)
        return self._built[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def __repr__(self) -> str:
        return f"PRESETS({', '.join(self._names)})"


PRESETS: Mapping[str, Scenario] = _Presets(PRESET_NAMES, _scenario)
"""Every preset by name (each built on first use)."""


def preset(name: str) -> Scenario:
    """The preset called ``name``: a train, its parameter values, example inputs and initial
    state (see :data:`PRESETS`).

    Parameters
    ----------
    name
        A preset's name (``"four-mecanum-trailer"``; every name: ``list(PRESETS)``).

    Returns
    -------
    Scenario
        The preset (the same object on every call).

    Raises
    ------
    MecatrailError
        For a name that is no preset (the message suggests a near one).
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise unknown_name("preset", name, PRESETS) from None
