"""Geometry as data: wheels, bodies, hitches, parameters, trains; parts; presets; scenarios.

Imports only :mod:`mecatrail.core`.
"""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {
        **dict.fromkeys(
            ["Body", "Hitch", "Parameter", "Train", "Wheel", "WheelKind", "conventional",
             "mecanum", "omni"],
            "mecatrail.model.geometry",
        ),
        **dict.fromkeys(["PRESETS", "Scenario", "preset"], "mecatrail.model.presets"),
    },
)  # fmt: skip
