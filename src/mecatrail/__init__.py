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

if TYPE_CHECKING:
    from mecatrail.analysis import Analysis, Integral, analyze
    from mecatrail.constraints import Constraints, derive
    from mecatrail.errors import MecatrailError
    from mecatrail.fast import BatchResult, simulate_batch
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
    from mecatrail.simulate import simulate
    from mecatrail.trainfile import read, write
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

#: Where each name lives. Everything is imported on first use, so that importing one
#: submodule (the CLI, the fast path's cached kernels) does not pull in the others.
_LAZY = {
    "Analysis": "mecatrail.analysis",
    "Integral": "mecatrail.analysis",
    "analyze": "mecatrail.analysis",
    "Constraints": "mecatrail.constraints",
    "derive": "mecatrail.constraints",
    "MecatrailError": "mecatrail.errors",
    "BatchResult": "mecatrail.fast",
    "simulate_batch": "mecatrail.fast",
    "Body": "mecatrail.geometry",
    "Hitch": "mecatrail.geometry",
    "Parameter": "mecatrail.geometry",
    "Train": "mecatrail.geometry",
    "Wheel": "mecatrail.geometry",
    "WheelKind": "mecatrail.geometry",
    "conventional": "mecatrail.geometry",
    "mecanum": "mecatrail.geometry",
    "omni": "mecatrail.geometry",
    "Kinematics": "mecatrail.kinematics",
    "solve": "mecatrail.kinematics",
    "PRESETS": "mecatrail.presets",
    "Scenario": "mecatrail.presets",
    "preset": "mecatrail.presets",
    "simulate": "mecatrail.simulate",
    "read": "mecatrail.trainfile",
    "write": "mecatrail.trainfile",
    "Trajectory": "mecatrail.trajectory",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'mecatrail' has no attribute {name!r}")
