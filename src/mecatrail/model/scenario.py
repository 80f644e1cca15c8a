"""A scenario: a train with an example motion (inputs, initial state, duration)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.limits import MAX_T_END
from mecatrail.model import inertia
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

    @property
    def drives(self) -> tuple[str, ...]:
        """The independent velocities the scenario drives: ``independent`` if given, else
        the names of its inputs (as ``--input`` names them on the command line), else
        none (the train's default choice). Every verb uses this one rule."""
        return self.independent or tuple(name for name, _ in self.inputs)

    def __post_init__(self) -> None:
        """Check every name against the train and every value for finiteness."""
        train = self.train
        if not isinstance(train, Train):
            raise MecatrailError(f"scenario: train {train!r} is not a Train")
        rates = train.rates
        independent = tuple(self.independent)
        for name in independent:
            if name not in rates:
                error = unknown_name("independent velocity", str(name), rates)
                error.field = "independent"
                raise error
        if len(set(independent)) != len(independent):
            raise MecatrailError(
                f"independent velocities: {list(independent)} repeat a name",
                field="independent",
                value=list(independent),
            )
        allowed = independent or rates
        inputs = _values("input", "inputs", self.inputs, allowed)
        initial = _values("initial value", "initial", self.initial, train.coordinates, train)
        t_end = self.t_end
        if isinstance(t_end, bool) or not isinstance(t_end, int | float):
            raise MecatrailError(f"t_end: {t_end!r} is not a number", field="t_end", value=t_end)
        if not (math.isfinite(t_end) and 0 < t_end <= MAX_T_END):
            raise MecatrailError(
                f"t_end: {t_end!r} s must be positive and at most {MAX_T_END:g} s",
                field="t_end",
                value=t_end,
                allowed=f"a time in (0, {MAX_T_END:g}] s",
            )
        object.__setattr__(self, "independent", independent)
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "initial", initial)
        object.__setattr__(self, "t_end", float(t_end))
        names = inertia.required(train) + inertia.optional(train)
        masses = _values("mass parameter", "masses", self.masses, names)
        if masses:
            try:
                inertia.check_masses(train, dict(masses))
            except MecatrailError as exc:
                exc.field = f"masses.{exc.field}" if exc.field else "masses"
                raise
        object.__setattr__(self, "masses", masses)


def _values(
    label: str, key: str, pairs: object, allowed: tuple[str, ...], train: Train | None = None
) -> tuple[tuple[str, float], ...]:
    """``(name, value)`` pairs with known names and finite values, as a tuple; errors carry
    the field ``key.name``."""
    items = pairs.items() if isinstance(pairs, dict) else pairs
    result: list[tuple[str, float]] = []
    for name, value in items:  # type: ignore[attr-defined]
        where = f"{key}.{name}"
        if name not in allowed:
            if train is not None and name in train.derived_angles:
                raise MecatrailError(
                    f"{label}: {name!r} is a trailer heading, not a coordinate; give the hitch "
                    f"angle instead ({', '.join(h.angle for h in train.hitches)})",
                    field=where,
                    value=name,
                    allowed=", ".join(h.angle for h in train.hitches),
                )
            error = unknown_name(label, str(name), allowed)
            error.field = where
            raise error
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise MecatrailError(f"{label} {name}: {value!r} is not a number", field=where)
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise MecatrailError(f"{label} {name}: {value!r} is not finite", field=where)
        if any(name == seen for seen, _ in result):
            raise MecatrailError(f"{label} {name}: given twice", field=where)
        result.append((name, number))
    return tuple(result)
