"""mecatrail: kinematics of Mecanum, omni and conventional wheeled robots with trailers.

The main jobs, as lowercase verbs::

    import mecatrail as mt
    scenario = mt.preset("four-mecanum-trailer")     # or mt.read("my-robot.toml")
    kin = mt.solve(scenario)                          # q_dot = G(q) u, derived
    result = mt.analyze(scenario)                     # counts, integrals, Chaplygin test
    traj = mt.simulate(scenario)                      # a Trajectory: to_csv(), plot(), ...
    swept = mt.envelope(traj, mt.read_map("hall.yaml"))  # swept path, clearance on a map
    dyn = mt.simulate_dynamics(scenario, {"tau1": 0.05})  # forward dynamics, T and P columns
    torques = mt.inverse_dynamics(scenario, traj)     # the torques a motion takes
    batch = mt.simulate_batch(scenario, 1000, parameters={"b_S": ...})
    table = mt.sweep(scenario, 100_000, {"b_S": (0.1, 0.2)})  # iterate, .to_arrays(), .write()

Trains are composed from :mod:`mecatrail.parts` (:mod:`mecatrail.model.parts`) or from
:mod:`mecatrail.model.geometry` directly. The sub-packages are the layers, each importing only
those below it: ``core`` < ``model`` < ``constraints`` < ``analysis`` < ``numeric`` <
``simulation`` < ``present`` < ``io`` < ``cli`` (see ``docs/design.md``).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import types
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mecatrail.analysis.body import twist, wheel_rates
    from mecatrail.analysis.kinematics import Kinematics, solve
    from mecatrail.analysis.report import Analysis, Integral, analyze
    from mecatrail.constraints.derive import Constraints, derive
    from mecatrail.core.errors import MecatrailError
    from mecatrail.dynamics.equations import Dynamics, derive_dynamics
    from mecatrail.estimation import LogOptions, Odometry, SlipReport, odometry
    from mecatrail.io.readback import read_table
    from mecatrail.io.sweepresult import Sweep, sweep
    from mecatrail.io.trainfile import read, write
    from mecatrail.model import parts
    from mecatrail.model.geometry import (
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
    from mecatrail.model.presets import PRESETS, Scenario, preset
    from mecatrail.motion.follow import follow
    from mecatrail.motion.tracking import Tracker
    from mecatrail.present.viewer import view
    from mecatrail.simulation.compiled.batch import BatchResult, simulate_batch
    from mecatrail.simulation.compiled.paths import Compiled
    from mecatrail.simulation.dynamic.forward import DynamicTrajectory, simulate_dynamics
    from mecatrail.simulation.dynamic.inverse import inverse_dynamics
    from mecatrail.simulation.simulator import simulate
    from mecatrail.simulation.trajectory import Trajectory
    from mecatrail.validation.compare import validate
    from mecatrail.validation.options import PhysicsOptions
    from mecatrail.validation.report import Validation

__all__ = [
    "PRESETS",
    "Analysis",
    "BatchResult",
    "Body",
    "Compiled",
    "Constraints",
    "DynamicTrajectory",
    "Dynamics",
    "Envelope",
    "Hitch",
    "Integral",
    "Kinematics",
    "LogOptions",
    "MecatrailError",
    "Odometry",
    "Parameter",
    "PhysicsOptions",
    "Scenario",
    "SlipReport",
    "Sweep",
    "Tracker",
    "Train",
    "Trajectory",
    "Validation",
    "Wheel",
    "WheelKind",
    "WorldMap",
    "analyze",
    "conventional",
    "derive",
    "derive_dynamics",
    "envelope",
    "follow",
    "inverse_dynamics",
    "mecanum",
    "odometry",
    "omni",
    "parts",
    "plan",
    "preset",
    "read",
    "read_map",
    "read_table",
    "simulate",
    "simulate_batch",
    "simulate_dynamics",
    "solve",
    "sweep",
    "twist",
    "validate",
    "view",
    "wheel_rates",
    "write",
]

#: Where each name lives. Everything is imported on first use, so that importing one
#: submodule (the CLI, the compiled kernels) does not pull in the others.
_LAZY = {
    "Analysis": "mecatrail.analysis.report",
    "Integral": "mecatrail.analysis.report",
    "analyze": "mecatrail.analysis.report",
    "Constraints": "mecatrail.constraints.derive",
    "derive": "mecatrail.constraints.derive",
    "MecatrailError": "mecatrail.core.errors",
    "BatchResult": "mecatrail.simulation.compiled.batch",
    "Compiled": "mecatrail.simulation.compiled.paths",
    "simulate_batch": "mecatrail.simulation.compiled.batch",
    **dict.fromkeys(
        ("Body", "Hitch", "Parameter", "Train", "Wheel", "WheelKind", "conventional",
         "mecanum", "omni"),
        "mecatrail.model.geometry",
    ),
    "twist": "mecatrail.analysis.body",
    "follow": "mecatrail.motion.follow",
    "plan": "mecatrail.planning.plan",
    "Tracker": "mecatrail.motion.tracking",
    "wheel_rates": "mecatrail.analysis.body",
    "Kinematics": "mecatrail.analysis.kinematics",
    "solve": "mecatrail.analysis.kinematics",
    "PRESETS": "mecatrail.model.presets",
    "Scenario": "mecatrail.model.presets",
    "preset": "mecatrail.model.presets",
    "simulate": "mecatrail.simulation.simulator",
    "read": "mecatrail.io.trainfile",
    "write": "mecatrail.io.trainfile",
    "Trajectory": "mecatrail.simulation.trajectory",
    "Dynamics": "mecatrail.dynamics.equations",
    "derive_dynamics": "mecatrail.dynamics.equations",
    "DynamicTrajectory": "mecatrail.simulation.dynamic.forward",
    "simulate_dynamics": "mecatrail.simulation.dynamic.forward",
    "inverse_dynamics": "mecatrail.simulation.dynamic.inverse",
    "PhysicsOptions": "mecatrail.validation.options",
    "validate": "mecatrail.validation.compare",
    "Validation": "mecatrail.validation.report",
    **dict.fromkeys(("LogOptions", "Odometry", "SlipReport", "odometry"), "mecatrail.estimation"),
    "read_table": "mecatrail.io.readback",
    "Sweep": "mecatrail.io.sweepresult",
    "sweep": "mecatrail.io.sweepresult",
    "view": "mecatrail.present.viewer",
    **dict.fromkeys(("Envelope", "envelope"), "mecatrail.world.envelope"),
    **dict.fromkeys(("WorldMap", "read_map"), "mecatrail.world.maps"),
}  # fmt: skip

#: Modules, reachable as attributes of the package (``mecatrail.parts`` is also the module
#: ``src/mecatrail/parts.py``, which hands out the same module object).
_MODULES = {"parts": "mecatrail.model.parts"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _MODULES:
        return importlib.import_module(_MODULES[name])
    raise AttributeError(f"module 'mecatrail' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The public names (``__all__``), not the modules this file imports."""
    return sorted(__all__)


# --- import paths of mecatrail 0.1 ------------------------------------------------------------

#: The release that removes the 0.1 module paths (named in their deprecation warning).
_REMOVED_IN = "0.3"

#: Modules of the flat 0.1 layout and where they live now. ``None``: the name is a verb of the
#: package now (``mecatrail.simulate`` is the function), so the old module path cannot be kept.
#: (``mecatrail.parts`` is no old path: it is the short name of ``mecatrail.model.parts``.)
_MOVED: dict[str, str | None] = {
    "errors": "mecatrail.core.errors",
    "symbols": "mecatrail.core.symbols",
    "expressions": "mecatrail.core.expressions",
    "geometry": "mecatrail.model.geometry",
    "presets": "mecatrail.model.presets",
    "laws": "mecatrail.constraints.laws",
    "kinematics": "mecatrail.analysis.kinematics",
    "jets": "mecatrail.analysis.jets",
    "liealgebra": "mecatrail.analysis.liealgebra",
    "singular": "mecatrail.analysis.singular",
    "fast": "mecatrail.simulation",
    "inputs": "mecatrail.simulation.inputs",
    "state": "mecatrail.simulation.initial",
    "trajectory": "mecatrail.simulation.trajectory",
    "printing": "mecatrail.present.printing",
    "plotting": "mecatrail.present.plotting",
    "animation": "mecatrail.present.animation",
    "figures": "mecatrail.present.figures",
    "trainfile": "mecatrail.io.trainfile",
    "simulate": None,
}


class _OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the 0.1 module paths: a thin alias of the new module, with a deprecation
    warning naming the new path and the release that removes the old one
    (:data:`_REMOVED_IN`), or an error naming the new path where the name is a verb now."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: types.ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        head, _, tail = fullname.partition(".")
        if head != "mecatrail" or tail not in _MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        new = _MOVED[spec.name.partition(".")[2]]
        if new is None:
            raise ModuleNotFoundError(
                f"{spec.name} is the function mecatrail.simulate now; import it as "
                "'from mecatrail import simulate' (module: mecatrail.simulation.simulator)",
                name=spec.name,
            )
        warnings.warn(
            f"{spec.name} moved to {new}; the old path will be removed in mecatrail "
            f"{_REMOVED_IN}",
            DeprecationWarning,
            stacklevel=2,
        )
        target = importlib.import_module(new)
        alias = types.ModuleType(spec.name, f"Moved to :mod:`{new}`.")
        alias.__dict__["__getattr__"] = lambda name: getattr(target, name)
        return alias

    def exec_module(self, module: types.ModuleType) -> None:
        return None


import sys as _sys  # noqa: E402

if not any(isinstance(f, _OldPaths) for f in _sys.meta_path):
    _sys.meta_path.append(_OldPaths())
