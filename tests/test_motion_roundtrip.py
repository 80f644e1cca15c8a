"""Round trip: the wheel rates of an exact plan, fed into ``simulate``, reproduce the plan.

Forwards the trailer is pulled and the check runs forward in time. In reverse it is pushed:
open loop, an error grows like :math:`e^{L/b_S}` over a path of length :math:`L` (shown by
the last test), so no integrator reproduces a 20 s reverse plan forward in time to 1e-6 m.
The same wheel rates are then checked in the stable direction: from the plan's end state,
driven by :math:`-u(T - t)`, the train retraces the plan backwards.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from mecatrail.motion.follow import follow
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

PATHS = {
    "line": {"x_S": "0.3*t", "y_S": "0.1*t"},
    "circle": {"x_S": "1.5*sin(0.2*t)", "y_S": "1.5*(1 - cos(0.2*t))"},
    "lane change": {"x_S": "0.3*t", "y_S": "0.5*tanh(t - 10)"},
    "figure-eight": {"x_S": "2*sin(0.15*t)", "y_S": "sin(0.3*t)"},
}
#: Roller angle per path: the paper's 45 degrees and two others.
DELTA = {"line": math.pi / 4, "circle": 0.6, "lane change": math.pi / 4, "figure-eight": 0.5}
T_END = 20.0


def inputs(plan: Trajectory, backwards: bool = False) -> dict[str, object]:
    """The plan's independent velocities as functions of time (quintic spline); backwards:
    :math:`-u(T - t)`."""
    values = np.column_stack([plan[n] for n in plan.independent])
    spline = make_interp_spline(plan.t, values, k=5)
    end = float(plan.t[-1])
    memo: dict[float, np.ndarray] = {}

    def column(j: int):  # type: ignore[no-untyped-def]
        def value(t: float) -> float:
            if t not in memo:
                memo.clear()
                memo[t] = -spline(end - t) if backwards else spline(t)
            return float(memo[t][j])

        return value

    return {name: column(j) for j, name in enumerate(plan.independent)}


def _error(run: Trajectory, plan: Trajectory, backwards: bool = False) -> float:
    x, y = plan["x_S"], plan["y_S"]
    if backwards:
        x, y = x[::-1], y[::-1]
    return float(np.hypot(run["x_S"] - x, run["y_S"] - y).max())


@pytest.mark.slow
@pytest.mark.parametrize("source", ["four-mecanum-trailer", "two-mecanum-trailer"])
@pytest.mark.parametrize("path", list(PATHS))
@pytest.mark.parametrize("reverse", [False, True])
def test_wheel_rates_reproduce_the_plan(source: str, path: str, reverse: bool) -> None:
    delta = DELTA[path]
    parameters = {"delta": delta}
    plan = follow(source, PATHS[path], reverse=reverse, t_end=T_END, dt=0.01, parameters=parameters)
    if not reverse:
        run = simulate(source, inputs(plan), initial=plan.at(0), t_end=T_END, dt=0.01,
                       parameters=parameters)  # fmt: skip
        assert _error(run, plan) <= 1e-6
    else:
        run = simulate(source, inputs(plan, backwards=True), initial=plan.at(-1), t_end=T_END,
                       dt=0.01, parameters=parameters)  # fmt: skip
        assert _error(run, plan, backwards=True) <= 1e-6


@pytest.mark.slow
def test_reverse_open_loop_forward_in_time_diverges() -> None:
    # the reason for feedback: pushed, the trailer amplifies the tiny integration error
    four, lane = "four-mecanum-trailer", PATHS["lane change"]
    plan = follow(four, lane, reverse=True, t_end=T_END, dt=0.01)
    run = simulate(four, inputs(plan), initial=plan.at(0), t_end=T_END, dt=0.01)
    assert _error(run, plan) > 1e-2
    forwards = follow(four, lane, t_end=T_END, dt=0.01)
    run = simulate(four, inputs(forwards), initial=forwards.at(0), t_end=T_END, dt=0.01)
    assert _error(run, forwards) <= 1e-6
