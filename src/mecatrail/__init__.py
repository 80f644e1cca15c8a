"""mecatrail: kinematics of Mecanum, omni and conventional wheeled robots with trailers.

The main jobs, as lowercase verbs::

    import mecatrail as mt
    scenario = mt.preset("four-mecanum-trailer")     # or mt.read("my-robot.toml")
    kin = mt.solve(scenario.train)                    # q_dot = G(q) u, derived
    result = mt.analyze(scenario.train)               # counts, integrals, Chaplygin test
    traj = mt.simulate(scenario)                      # a Trajectory: to_csv(), plot(), ...
    batch = mt.simulate_batch(scenario, 1000, parameters={"b_S": ...})

Trains are composed from :mod:`mecatrail.parts` (or :mod:`mecatrail.geometry` directly).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from mecatrail.analysis import Analysis, Integral, analyze
from mecatrail.constraints import Constraints, derive
from mecatrail.errors import MecatrailError
from mecatrail.geometry import (
    Body,
    Hitch,
    Parameter,
    Train,
    Wheel,
    WheelKind,
    conventional,
    mecanum,
    omni,
)
from mecatrail.kinematics import Kinematics, solve
from mecatrail.presets import PRESETS, Scenario, preset
from mecatrail.trainfile import read, write

if TYPE_CHECKING:
    from mecatrail.fast import BatchResult, simulate_batch
    from mecatrail.simulate import simulate
    from mecatrail.trajectory import Trajectory

__all__ = [
    "PRESETS",
    "Analysis",
    "BatchResult",
    "Body",
    "Constraints",
    "Hitch",
    "Integral",
    "Kinematics",
    "MecatrailError",
    "Parameter",
    "Scenario",
    "Train",
    "Trajectory",
    "Wheel",
    "WheelKind",
    "analyze",
    "conventional",
    "derive",
    "mecanum",
    "omni",
    "preset",
    "read",
    "simulate",
    "simulate_batch",
    "solve",
    "write",
]

_LAZY = {
    # imported on first use: SciPy's integrators and numba are heavier than the rest
    "simulate": ("mecatrail.simulate", "simulate"),
    "Trajectory": ("mecatrail.trajectory", "Trajectory"),
    "simulate_batch": ("mecatrail.fast", "simulate_batch"),
    "BatchResult": ("mecatrail.fast", "BatchResult"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        module, attribute = _LAZY[name]
        return getattr(importlib.import_module(module), attribute)
    raise AttributeError(f"module 'mecatrail' has no attribute {name!r}")
