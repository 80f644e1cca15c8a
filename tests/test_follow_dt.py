"""What ``follow`` simulates and checks does not depend on ``dt`` (issue 20, item 1, F1/F2).

A simulated run (open loop from an offset, closed loop) takes its reference from the plan's
fine grid, and its integrator steps the same whatever the output samples: at the times two
runs share they agree to far below the integrator's tolerance. The hitch and wheel limits are
checked on the plan's fine grid (and a run's own steps), so a coarse ``dt`` cannot step over
a fold, and the refusal names the same time and value at every ``dt``.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.motion.follow import follow
from mecatrail.motion.summary import summary

FOUR = "four-mecanum-trailer"
DIFF = "differential-trailer"
WAVE = {"x_S": "0.3*t", "y_S": "0.5*sin(0.8*t)"}
CIRCLE = {"x_S": "0.3*cos(0.5/0.3*t)", "y_S": "0.3*sin(0.5/0.3*t)"}
#: Largest difference [m, rad, m/s, rad/s] allowed between the same run sampled at two dt.
#: The run is integrated by DOP853 at rtol 1e-9, atol 1e-11 over values up to about 100
#: (wheel angles in rad): its own error is about 1e-7 absolute, so anything the samples
#: change beyond 1e-6 is the reference depending on dt (it was 0.3 m and 0.77 rad).
SAME = 1e-6


def _shared(coarse: object, fine: object) -> np.ndarray:
    """Indices of ``coarse``'s sample times in ``fine``'s."""
    index = np.searchsorted(fine.t, coarse.t)  # type: ignore[attr-defined]
    np.testing.assert_allclose(fine.t[index], coarse.t, atol=1e-12)  # type: ignore[attr-defined]
    return index


@pytest.mark.parametrize(
    ("source", "path", "t_end", "initial"),
    [(DIFF, WAVE, 10.0, {"y_C": 0.1}), (FOUR, CIRCLE, 8.0, {"y_C": 0.32}),
     (FOUR, WAVE, 6.0, {"y_C": 0.1})],
    ids=["non-flat differential-trailer", "flat four-mecanum-trailer circle",
         "flat four-mecanum-trailer wave"],
)
@pytest.mark.parametrize("feedback", [False, True], ids=["open loop", "closed loop"])
def test_a_simulated_run_is_the_same_at_every_dt(
    source: str, path: dict[str, str], t_end: float, initial: dict[str, float], feedback: bool
) -> None:
    runs = [follow(source, path, t_end=t_end, dt=dt, initial=initial, feedback=feedback)
            for dt in (1.0, 0.05)]  # fmt: skip
    coarse, fine = runs
    assert coarse.info["mode"] == ("closed loop" if feedback else "open loop")
    index = _shared(coarse, fine)
    assert np.abs(coarse.q - fine.q[index]).max() <= SAME
    assert np.abs(coarse.qdot - fine.qdot[index]).max() <= SAME
    assert summary(coarse).split(";")[1:] == summary(fine).split(";")[1:]


@pytest.mark.parametrize("feedback", [False, True], ids=["open loop", "closed loop"])
def test_a_retimed_simulated_run_is_the_same_at_every_dt(feedback: bool) -> None:
    options = {"t_end": 5.0, "wheel_limit": 15.0, "slow_down": True, "initial": {"y_C": 0.1}}
    coarse, fine = (follow(FOUR, WAVE, dt=dt, feedback=feedback, **options)  # type: ignore[arg-type]
                    for dt in (1.0, 0.05))  # fmt: skip
    assert "retimed" in coarse.info
    index = _shared(coarse, fine)
    assert np.abs(coarse.q - fine.q[index]).max() <= SAME
    assert np.abs(coarse.qdot - fine.qdot[index]).max() <= SAME


@pytest.mark.parametrize("feedback", [False, True], ids=["open loop", "closed loop"])
def test_a_run_started_on_the_plan_is_the_plan_at_a_coarse_dt(feedback: bool) -> None:
    # The plan is algebraic (flat) or the hitch ODE integrated on its own grid: a run from
    # its exact start, open loop on its inputs or closed loop, must reproduce it, which it
    # cannot if its inputs are splines through samples 2 s apart.
    plan = follow(DIFF, WAVE, t_end=10.0, dt=2.0)
    start = {"y_C": plan.at(0)["y_C"]}  # the plan's own start value: simulated, no offset
    run = follow(DIFF, WAVE, t_end=10.0, dt=2.0, initial=start, feedback=feedback)
    assert run.info["mode"] == ("closed loop" if feedback else "open loop")
    assert np.abs(run.q - plan.q).max() <= SAME
    assert np.abs(run.qdot - plan.qdot).max() <= SAME


STOP_AND_RETURN = {"x_S": "sin(0.2*t)", "y_S": "0.05*sin(0.4*t)"}


def _refusal(**options: object) -> str:
    with pytest.raises(MecatrailError) as caught:
        follow(**options)  # type: ignore[arg-type]
    return str(caught.value)


def _first_beyond(traj: object, name: str, limit: float) -> tuple[float, float]:
    """Time and value of the first sample of ``name`` beyond ``limit`` (a fine sampling)."""
    values = traj[name]  # type: ignore[index]
    k = int(np.argmax(np.abs(values) > limit))
    return float(traj.t[k]), float(values[k])  # type: ignore[attr-defined]


def test_a_plan_that_folds_between_coarse_samples_is_refused_at_every_dt() -> None:
    # |alpha| peaks at 2.129 rad near t = 7 s; samples 5 s apart see only 1.017 rad
    options = {"source": DIFF, "path": STOP_AND_RETURN, "t_end": 20.0}
    messages = {dt: _refusal(**options, dt=dt) for dt in (0.01, 2.5, 5.0)}
    assert len(set(messages.values())) == 1, messages
    match = re.search(r"alpha = (-?[\d.]+) rad at t = ([\d.]+) s exceeds 1.4 rad", messages[5.0])
    assert match, messages[5.0]
    # against the plan sampled every millisecond without a limit
    free = follow(DIFF, STOP_AND_RETURN, t_end=20.0, dt=0.001, hitch_limit=math.inf)
    t_cross, value = _first_beyond(free, "alpha", 1.4)
    assert abs(float(match.group(2)) - t_cross) <= 0.01  # the grid's spacing is 0.005 s
    assert 1.4 < abs(float(match.group(1))) <= abs(value) + 0.01
    assert abs(float(np.abs(free["alpha"]).max()) - 2.129) < 1e-3
    # and the summary's largest |alpha| is the grid's, not the samples'
    sums = [summary(follow(DIFF, STOP_AND_RETURN, t_end=20.0, dt=dt, hitch_limit=math.inf))
            for dt in (0.01, 5.0)]  # fmt: skip
    found = [re.search(r"largest \|alpha\| ([\d.]+) rad", s) for s in sums]
    assert found[0] and found[1]
    assert found[0].group(1) == found[1].group(1) == "2.129"


def test_a_wheel_rate_beyond_the_limit_between_coarse_samples_is_refused_at_every_dt() -> None:
    # phi1_dot first passes 20.05 rad/s near t = 1.85 s, between samples 2.5 s apart
    options = {"source": FOUR, "path": WAVE, "t_end": 20.0, "wheel_limit": 20.05}
    messages = {dt: _refusal(**options, dt=dt) for dt in (0.01, 2.5, 5.0)}
    assert len(set(messages.values())) == 1, messages
    match = re.search(r"phi1_dot = (-?[\d.]+) rad/s at t = ([\d.]+) s exceeds", messages[2.5])
    assert match, messages[2.5]
    free = follow(FOUR, WAVE, t_end=20.0, dt=0.001)
    t_cross, _ = _first_beyond(free, "phi1_dot", 20.05)
    peak = float(np.abs(free["phi1_dot"]).max())
    assert abs(float(match.group(2)) - t_cross) <= 0.01
    assert 20.05 < abs(float(match.group(1))) <= peak + 1e-3
    assert abs(t_cross - 1.85) < 0.01


def test_a_closed_loop_transient_between_coarse_samples_is_refused_at_every_dt() -> None:
    path = {"x_S": "-0.2*t", "y_S": "0"}
    start = follow(DIFF, path, reverse=True, t_end=1.0).at(0)
    options = {"source": DIFF, "path": path, "reverse": True, "t_end": 10.0, "feedback": True,
               "initial": {"psi": start["psi"] - 0.5}}  # fmt: skip
    free = follow(**options, dt=0.01, hitch_limit=math.inf)  # type: ignore[arg-type]
    peak = float(np.abs(free["alpha"]).max())
    t_peak = float(free.t[int(np.argmax(np.abs(free["alpha"])))])
    assert 0.5 < t_peak < 9.5  # inside, not at a sample 2.5 s apart
    limit = 0.999 * peak
    messages = {dt: _refusal(**options, dt=dt, hitch_limit=limit) for dt in (0.01, 2.5)}
    assert len(set(messages.values())) == 1, messages
    assert "transient" in messages[2.5]
