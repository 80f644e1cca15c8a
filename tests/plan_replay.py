"""Checks of a planned table shared by the planner's tests (test helper): its limits and
goal, and a re-simulation of its wheel rates.

``holds``: constraint residuals <= 1e-8 (``constraint_check``), ``|alpha| <=`` the hitch
limit, every lead wheel rate within the wheel limit, the followed point within 2 cm and
0.02 rad of the goal, and no coordinate jumping between samples.
``resimulated``: the plan's independent rates, smoothed between its stops (quintic splines
through the table's samples, zero at the stops, where the plan rests), driven through
``simulate`` from the plan's first state; it must give back the plan's path.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
from scipy.interpolate import make_interp_spline

from constraint_check import residuals
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory


def holds(planned: Trajectory, goal: tuple[float, float, float], hitch_limit: float = 1.4,
          wheel_limit: float | None = None) -> None:  # fmt: skip
    """Assert the plan's residuals, limits, goal and continuity (module docstring)."""
    rate, closure = residuals(planned)
    assert rate <= 1e-8 and closure <= 1e-8
    assert np.abs(planned["alpha"]).max() <= hitch_limit
    if wheel_limit is not None:
        lead = planned.train.bodies[0].wheels
        wheels = np.column_stack([planned[w.name + "_dot"] for w in lead])
        assert np.abs(wheels).max() <= wheel_limit * (1 + 1e-9)
    chi = planned["psi"][-1] + planned["alpha"][-1]
    assert math.hypot(planned["x_S"][-1] - goal[0], planned["y_S"][-1] - goal[1]) <= 0.02
    assert abs(math.remainder(chi - goal[2], 2 * math.pi)) <= 0.02
    for name in planned.train.coordinates:  # continuous across the joints of the pieces
        assert np.abs(np.diff(planned[name])).max() < 0.5


def resimulated(planned: Trajectory, source: str) -> Trajectory:
    """``source`` driven by the plan's smoothed independent rates (module docstring)."""
    stops, t = planned.info["stops"], planned.t
    values = np.column_stack([planned[n] for n in planned.independent])
    pieces = []
    for a, b in itertools.pairwise(stops):  # smooth between stops, at rest there
        inner = (t > a + 1e-9) & (t < b - 1e-9)
        times = np.concatenate([[a], t[inner], [b]])
        rows = np.vstack([np.zeros(values.shape[1]), values[inner], np.zeros(values.shape[1])])
        pieces.append((a, b, make_interp_spline(times, rows, k=5)))

    def column(j: int) -> Callable[[float], float]:
        def value(time: float) -> float:
            for a, b, spline in pieces:
                if time <= b:
                    return float(spline(min(max(time, a), b))[j])
            return 0.0

        return value

    inputs = {n: column(j) for j, n in enumerate(planned.independent)}
    return simulate(source, inputs, initial=planned.at(0), t_eval=t, t_end=float(t[-1]))
