"""Residuals of a train's original constraints along a simulated trajectory (test helper).

The constraints are evaluated from :mod:`mecatrail.constraints.derive` directly -- the Pfaffian form
``A(q) q_dot = 0`` of every wheel's rolling condition and every hitch's velocity closure, and
the position-level hitch closures (eq. 23) -- not from the ``G(q)`` the simulation used.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from mecatrail.analysis.kinematics import solve
from mecatrail.constraints.derive import Constraints
from mecatrail.model.geometry import Train
from mecatrail.simulation.trajectory import Trajectory


@lru_cache(maxsize=16)
def _functions(constraints: Constraints):  # type: ignore[no-untyped-def]
    q = list(constraints.coordinates)
    p = list(constraints.parameter_symbols)
    pfaffian = sp.lambdify([q, p], constraints.pfaffian, modules="numpy")
    closures = sp.lambdify([q, p], sp.Matrix(constraints.closures), modules="numpy")
    return pfaffian, closures


def residuals(trajectory: Trajectory, base: Train | None = None) -> tuple[float, float]:
    """Largest ``|A(q) q_dot|`` [m/s, rad/s] and largest hitch-closure residual [m] over the
    samples. ``base``: the train whose derivation to use (default the trajectory's)."""
    constraints = solve(base or trajectory.train).constraints
    pfaffian, closures = _functions(constraints)
    values = {p.name: p.value for p in trajectory.train.parameters}
    p = [values[str(s)] for s in constraints.parameter_symbols]
    rate_max = closure_max = 0.0
    for q, qdot in zip(trajectory.q, trajectory.qdot, strict=True):
        a = np.array(pfaffian(list(q), p), dtype=float)
        rate_max = max(rate_max, float(np.abs(a @ qdot).max()))
        if constraints.closures:
            c = np.array(closures(list(q), p), dtype=float)
            closure_max = max(closure_max, float(np.abs(c).max()))
    return rate_max, closure_max
