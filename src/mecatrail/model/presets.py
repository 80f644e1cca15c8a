"""The paper's systems as data: a geometry, the paper's parameter values, inputs, initial state.

Values are from Section 4 of Zeidis et al., *Appl. Sci.* 2023, 13, 7449. The paper gives no
example for the differential-drive train; it gets the two-wheel example's values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model import parts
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
    """

    train: Train
    independent: tuple[str, ...] = ()
    inputs: tuple[tuple[str, float], ...] = ()
    initial: tuple[tuple[str, float], ...] = ()
    t_end: float = 10.0
    description: str = ""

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
