"""The paper's systems as data: a geometry, the paper's parameter values, inputs, initial state.

Values are from Section 4 of Zeidis et al., *Appl. Sci.* 2023, 13, 7449. The paper gives no
example for the differential-drive train; it gets the two-wheel example's values.

The paper gives no masses. The mass parameters (:mod:`mecatrail.model.inertia`) are
estimates for a robot of the paper's size, stated in :data:`MASSES` with how they were
estimated; train files and ``--param`` replace them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model import inertia, parts
from mecatrail.model.geometry import Train


@dataclass(frozen=True)
class Scenario:
    """A train with an example motion: what a preset or a train file holds.

    Attributes
    ----------
    train
        The geometry and parameter values.
    independent
        Names of the independent velocities (``"phi1_dot"``, ...); empty for the default.
    inputs
        Constant values of the independent velocities [rad/s or m/s], by name.
    initial
        Initial values of coordinates [m, rad], by name; others follow from the hitch
        (trailer positions) or start at 0 (wheel angles).
    t_end
        Duration of the example [s].
    description
        One line on what it is.
    masses
        Mass parameters (:mod:`mecatrail.model.inertia`) by name [kg, kg m^2, m, N m s];
        empty when the scenario has none (the dynamics then need them given).
    """

    train: Train
    independent: tuple[str, ...] = ()
    inputs: tuple[tuple[str, float], ...] = ()
    initial: tuple[tuple[str, float], ...] = ()
    t_end: float = 10.0
    description: str = ""
    masses: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        """Check every name against the train and every value for finiteness."""
        train = self.train
        if not isinstance(train, Train):
            raise MecatrailError(f"scenario: train {train!r} is not a Train")
        rates = train.rates
        independent = tuple(self.independent)
        for name in independent:
            if name not in rates:
                raise unknown_name("independent velocity", str(name), rates)
        if len(set(independent)) != len(independent):
            raise MecatrailError(f"independent velocities: {list(independent)} repeat a name")
        allowed = independent or rates
        inputs = _values("input", self.inputs, allowed)
        initial = _values("initial value", self.initial, train.coordinates, train)
        t_end = self.t_end
        if isinstance(t_end, bool) or not isinstance(t_end, int | float):
            raise MecatrailError(f"t_end: {t_end!r} is not a number")
        if not (math.isfinite(t_end) and t_end > 0):
            raise MecatrailError(f"t_end: {t_end!r} s must be positive and finite")
        object.__setattr__(self, "independent", independent)
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "initial", initial)
        object.__setattr__(self, "t_end", float(t_end))
        masses = _values(
            "mass parameter", self.masses, inertia.required(train) + inertia.optional(train)
        )
        if masses:
            inertia.check_masses(train, dict(masses))
        object.__setattr__(self, "masses", masses)


def _values(
    field: str, pairs: object, allowed: tuple[str, ...], train: Train | None = None
) -> tuple[tuple[str, float], ...]:
    """``(name, value)`` pairs with known names and finite values, as a tuple."""
    items = pairs.items() if isinstance(pairs, dict) else pairs
    result: list[tuple[str, float]] = []
    for name, value in items:  # type: ignore[attr-defined]
        if name not in allowed:
            if train is not None and name in train.derived_angles:
                raise MecatrailError(
                    f"{field}: {name!r} is a trailer heading, not a coordinate; give the hitch "
                    f"angle instead ({', '.join(h.angle for h in train.hitches)})"
                )
            raise unknown_name(field, str(name), allowed)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise MecatrailError(f"{field} {name}: {value!r} is not a number")
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise MecatrailError(f"{field} {name}: {value!r} is not finite")
        if any(name == seen for seen, _ in result):
            raise MecatrailError(f"{field} {name}: given twice")
        result.append((name, number))
    return tuple(result)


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
