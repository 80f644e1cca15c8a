"""Closed loop: from a lateral and heading offset, the tracker pulls a reversing trailer onto
its path; without feedback the same run diverges. Every sample keeps every constraint."""

from __future__ import annotations

import math

import numpy as np
import pytest

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.model import parts
from mecatrail.model.geometry import Train
from mecatrail.motion.follow import follow
from mecatrail.motion.tracking import Tracker
from mecatrail.simulation.trajectory import Trajectory


def two_trailers() -> Train:
    """A differential-drive robot with two off-axle trailers."""
    lead = parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
    values = {"R_C": 0.05, "l_C": 0.15, "b_C": 0.1, "l_S1": 0.1, "R_S1": 0.03, "b_S1": 0.3}
    values |= {"b_T2": 0.1, "l_S2": 0.1, "R_S2": 0.03, "b_S2": 0.3}
    return parts.train(lead, parts.trailers(2), values, "differential-two-trailers")


CASES = [
    ("differential-trailer", {"x_S": "-0.2*t", "y_S": "0.3*sin(0.05*t)"}, ("x_S", "y_S")),
    (two_trailers(), {"x_S2": "-0.2*t", "y_S2": "0.3*sin(0.05*t)"}, ("x_S2", "y_S2")),
]
T_END = 60.0  # 12 m of reversing at 0.2 m/s


def _errors(run: Trajectory, followed: tuple[str, str]) -> tuple[np.ndarray, np.ndarray]:
    reference = run.reference
    error = np.hypot(run[followed[0]] - reference[:, 0], run[followed[1]] - reference[:, 1])
    travel = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(reference, axis=0).T))])
    return error, travel


@pytest.mark.slow
@pytest.mark.parametrize(("source", "path", "followed"), CASES, ids=["one", "two"])
def test_tracker_pulls_a_reversing_trailer_onto_its_path(
    source: str | Train, path: dict[str, str], followed: tuple[str, str]
) -> None:
    start = follow(source, path, reverse=True, t_end=1.0).at(0)
    offset = {"y_C": start["y_C"] + 0.2, "psi": start["psi"] - 0.2}
    run = follow(source, path, reverse=True, t_end=T_END, dt=0.05, initial=offset, feedback=True)
    error, travel = _errors(run, followed)
    assert error[0] > 0.1  # it starts off the path
    assert error[travel >= 10.0].max() <= 0.01
    rates, closure = residuals(run)
    assert rates <= 1e-8 and closure <= 1e-8
    # without feedback the same reversing run diverges: the trailer jackknifes, which the
    # default hitch limit refuses, naming the time and the remedy
    with pytest.raises(MecatrailError, match=r"hitch limit: alpha\d? = .* at t = .*--feedback"):
        follow(source, path, reverse=True, t_end=T_END, dt=0.05, initial=offset)
    open_loop = follow(source, path, reverse=True, t_end=T_END, dt=0.05, initial=offset,
                       hitch_limit=math.inf)  # fmt: skip
    error, travel = _errors(open_loop, followed)
    assert error[travel >= 10.0].max() > 0.5
    assert max(residuals(open_loop)) <= 1e-8


@pytest.mark.slow
def test_forwards_and_omnidirectional_tracking() -> None:
    path = {"x_S": "0.3*t", "y_S": "0.5*tanh(0.5*(t - 10))"}
    for reverse in (False, True):
        start = follow("four-mecanum-trailer", path, reverse=reverse, t_end=1.0).at(0)
        offset = {"y_C": start["y_C"] + 0.2, "psi": start["psi"] + 0.2}
        run = follow("four-mecanum-trailer", path, reverse=reverse, t_end=20.0, dt=0.05,
                     initial=offset, feedback=True)  # fmt: skip
        error, travel = _errors(run, ("x_S", "y_S"))
        assert error[travel >= 3.0].max() <= 0.01
        assert max(residuals(run)) <= 1e-8


def test_tracker_weights_must_be_positive() -> None:
    with pytest.raises(MecatrailError, match="tracker effort: 0 must be a positive number"):
        Tracker(effort=0)


def test_on_the_reference_the_tracker_changes_nothing() -> None:
    path = {"x_S": "-0.2*t", "y_S": "0.2*sin(0.1*t)"}
    plan = follow("differential-trailer", path, reverse=True, t_end=10.0, dt=0.05)
    run = follow("differential-trailer", path, reverse=True, t_end=10.0, dt=0.05, feedback=True)
    assert np.abs(run.q[:, :3] - plan.q[:, :3]).max() <= 1e-6
