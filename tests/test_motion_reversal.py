"""Trains that are not flat on paths that stop or reverse (issue 20, item 2): each run of the
path is integrated in its own stable direction, so the train does not fold where the path
turns back; a path that does fold it is refused by the default hitch limit, with the time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.motion.follow import follow
from mecatrail.simulation.trajectory import Trajectory

DIFF = "differential-trailer"
#: A cycloid: at rest at t = 0, a cusp at t = 2 pi where the point turns back.
CYCLOID = {"x_S": "0.2*(t - sin(t))", "y_S": "0.2*(1 - cos(t))"}
#: Out along a parabola, a stop at t = 2.5 pi, and back along the same curve.
BACK = {"x_S": "sin(0.2*t)", "y_S": "0.3*sin(0.2*t)**2"}


def _along(plan: Trajectory) -> np.ndarray:
    """The followed point's velocity along its trailer's heading."""
    chi = plan["chi"]
    return np.cos(chi) * plan["x_S_dot"] + np.sin(chi) * plan["y_S_dot"]


def test_a_cycloid_drives_forwards_then_reverses_without_folding() -> None:
    plan = follow(DIFF, CYCLOID, t_end=10.0, dt=0.01)
    assert np.abs(plan["alpha"]).max() < 1.0  # the landed code folded it to 3.115 rad
    assert max(residuals(plan)) <= 1e-8
    along = _along(plan)
    cusp = 2 * math.pi
    assert np.all(along[(plan.t > 0.05) & (plan.t < cusp - 0.05)] > 0)  # forwards
    assert np.all(along[plan.t > cusp + 0.05] < 0)  # then the trailer leads
    # the cycloid itself, from its expressions: the plan follows it
    np.testing.assert_allclose(plan["y_S"], 0.2 * (1 - np.cos(plan.t)), atol=1e-12)
    # the headings are continuous through the cusp (held there, no jump)
    assert np.abs(np.diff(plan["psi"])).max() < 0.05
    assert plan.info["hitch_ode"] == "forwards 0-6.283 s; reversing 6.283-10 s"


@pytest.mark.parametrize("reverse", [False, True])
def test_a_stop_and_return_keeps_the_hitch_straight_enough(reverse: bool) -> None:
    plan = follow(DIFF, BACK, t_end=15.0, dt=0.05, reverse=reverse)
    assert np.abs(plan["alpha"]).max() < 0.2  # the landed code folded it to 3.13 rad
    assert max(residuals(plan)) <= 1e-8
    along = _along(plan)
    stop = 2.5 * math.pi
    first, second = along[plan.t < stop - 0.1], along[plan.t > stop + 0.1]
    sign = -1 if reverse else 1
    assert np.all(sign * first > 0) and np.all(sign * second < 0)


def test_a_tight_u_turn_is_refused_by_the_default_hitch_limit() -> None:
    # x stops at t = 7.85 s but y does not: a U-turn of 1 cm radius, which folds the train
    path = {"x_S": "sin(0.2*t)", "y_S": "0.05*sin(0.4*t)"}
    with pytest.raises(
        MecatrailError, match=r"alpha = 1\.4\d* rad at t = .* exceeds 1.4 rad"
    ):
        follow(DIFF, path)
    folded = follow(DIFF, path, hitch_limit=math.inf)
    assert np.abs(folded["alpha"]).max() > 2.0 and max(residuals(folded)) <= 1e-8


def test_reversing_then_driving_forwards_is_refused_with_the_reason() -> None:
    with pytest.raises(MecatrailError, match=r"at t = 6\.283 s the path turns from reversing to "
                       r"driving forwards.*not flat cannot follow it exactly"):  # fmt: skip
        follow(DIFF, CYCLOID, t_end=10.0, reverse=True)


def test_a_hitch_limit_above_pi_over_2_is_the_users_choice_and_none_is_inf() -> None:
    plan = follow(DIFF, CYCLOID, t_end=10.0, dt=0.05, reverse=True, hitch_limit=math.inf)
    assert plan.info["hitch_limit"] == math.inf and max(residuals(plan)) <= 1e-8
    with pytest.raises(MecatrailError, match=r"hitch_limit: None is not a number"):
        follow(DIFF, CYCLOID, t_end=1.0, hitch_limit=None)  # type: ignore[arg-type]
