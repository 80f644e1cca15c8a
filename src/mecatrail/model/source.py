"""What the verbs accept as their first argument: a preset name, a :class:`Scenario` or a
:class:`Train`, turned into one of them by one function each."""

from __future__ import annotations

from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train
from mecatrail.model.presets import preset
from mecatrail.model.scenario import Scenario

Source = Train | Scenario | str


def as_scenario(source: Source, field: str = "source") -> Scenario:
    """The scenario of a preset name, a scenario (itself) or a train (no example motion).

    Examples
    --------
    >>> as_scenario("four-mecanum").train.name
    'four-mecanum'
    """
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Train):
        return Scenario(source)
    if isinstance(source, str):
        return preset(source)
    raise MecatrailError(
        f"{field}: {source!r} is not a Train, a Scenario or a preset name",
        field=field,
        value=source,
        allowed="a Train, a Scenario or a preset name",
    )


def as_train(source: Source, field: str = "source") -> Train:
    """The train of a preset name, a scenario or a train (itself)."""
    return source if isinstance(source, Train) else as_scenario(source, field).train
