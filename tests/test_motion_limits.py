"""Every run ``follow`` simulates is held to its limits (issue 20, items 3, 5, 7, 15): open
loop and closed loop alike keep the hitch limit or are refused with time, value and fitting
advice; in closed loop every lead wheel (the dependent one too) keeps the wheel limit; the
feedback switch is explicit and failed Riccati solves are counted."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import minimize

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.model import parts
from mecatrail.model.geometry import Train
from mecatrail.motion import tracking
from mecatrail.motion.follow import follow
from mecatrail.motion.tracking import Tracker

FOUR = "four-mecanum-trailer"
DIFF = "differential-trailer"
LINE = {"x_S": "0.3*t", "y_S": "0"}


def _two_carts() -> Train:
    """A differential-drive robot with two off-axle trailers."""
    lead = parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
    values = {"R_C": 0.05, "l_C": 0.15, "b_C": 0.1, "l_S1": 0.1, "R_S1": 0.03, "b_S1": 0.3}
    values |= {"b_T2": 0.1, "l_S2": 0.1, "R_S2": 0.03, "b_S2": 0.3}
    return parts.train(lead, parts.trailers(2), values, "two-carts")


def test_an_open_loop_run_is_held_to_the_hitch_limit() -> None:
    train = _two_carts()
    path = {"x_S2": "-0.2*t", "y_S2": "0"}
    with pytest.raises(MecatrailError) as caught:
        follow(train, path, reverse=True, initial={"alpha2": 0.05}, hitch_limit=1.0,
               t_end=12.0, dt=0.05)  # fmt: skip
    message = str(caught.value)
    assert re.search(r"hitch limit: alpha\d = -?1\.\d+ rad at t = [\d.]+ s exceeds 1 rad", message)
    assert "reversing from an offset is unstable" in message and "--feedback" in message
    # the same run with feedback keeps the limit
    run = follow(train, path, reverse=True, initial={"alpha2": 0.05}, hitch_limit=1.0,
                 t_end=12.0, dt=0.05, feedback=True)  # fmt: skip
    assert max(np.abs(run[a]).max() for a in ("alpha1", "alpha2")) <= 1.0


def _lead_rates(run: object) -> np.ndarray:
    return np.column_stack([run[f"phi{i}_dot"] for i in range(1, 5)])  # type: ignore[index]


def test_closed_loop_keeps_the_wheel_limit_on_every_lead_wheel() -> None:
    plan = follow(FOUR, LINE, t_end=20.0, dt=0.05)
    limit = 1.05 * float(np.abs(_lead_rates(plan)).max())  # 6.3 rad/s
    start = {"psi": plan.at(0)["psi"] - 0.8}
    run = follow(FOUR, LINE, t_end=20.0, dt=0.05, initial=start, feedback=True,
                 wheel_limit=limit)  # fmt: skip
    rates = np.abs(_lead_rates(run))
    assert rates.max() <= limit * (1 + 1e-9)  # the landed code let phi4_dot reach 7.635
    assert rates[:, 3].max() >= limit * (1 - 1e-6)  # the dependent wheel is the one at it
    assert max(residuals(run)) <= 1e-8
    # phi4 = phi1 + phi2 - phi3 (paper eq. 10) holds for the saturated rates too
    np.testing.assert_allclose(rates[:, 3], np.abs(run["phi1_dot"] + run["phi2_dot"]
                                                   - run["phi3_dot"]), atol=1e-9)  # fmt: skip


@pytest.mark.slow
def test_with_room_to_spare_the_saturated_tracker_still_converges() -> None:
    plan = follow(FOUR, LINE, t_end=20.0, dt=0.05)
    limit = 1.3 * float(np.abs(_lead_rates(plan)).max())
    start = {"y_C": plan.at(0)["y_C"] + 0.5}
    run = follow(FOUR, LINE, t_end=20.0, dt=0.05, initial=start, feedback=True,
                 wheel_limit=limit)  # fmt: skip
    assert np.abs(_lead_rates(run)).max() <= limit * (1 + 1e-9)
    reference = run.reference
    assert math.hypot(run["x_S"][-1] - reference[-1, 0], run["y_S"][-1] - reference[-1, 1]) < 1e-3


def _nearest(rows: np.ndarray, x: np.ndarray, limit: float) -> object:
    """min |v - x| subject to |rows v| <= limit, by SciPy's SLSQP."""
    return minimize(
        lambda y: 0.5 * float((y - x) @ (y - x)), np.zeros(x.size), jac=lambda y: y - x,
        constraints=[{"type": "ineq", "fun": lambda y: limit - rows @ y},
                     {"type": "ineq", "fun": lambda y: limit + rows @ y}],
        method="SLSQP", options={"ftol": 1e-14, "maxiter": 500},
    )  # fmt: skip


def test_the_saturation_is_the_nearest_admissible_input() -> None:
    """Against SciPy's SLSQP on random rows: min |v - x| subject to |rows v| <= L."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        rows = rng.normal(size=(4, 3))
        u, du = rng.normal(size=3), 3 * rng.normal(size=3)
        limit = 1.0 + abs(float(rng.normal()))
        v = tracking._saturate(rows, u, du, limit)
        reference = _nearest(rows, u + du, limit)
        assert np.abs(rows @ v).max() <= limit * (1 + 1e-12)
        np.testing.assert_allclose(v, reference.x, atol=1e-6)  # type: ignore[attr-defined]


@pytest.mark.parametrize("feedback", [None, 0, 1, "yes", 0.5])
def test_only_true_false_or_a_tracker_switch_the_feedback(feedback: object) -> None:
    with pytest.raises(MecatrailError, match=r"feedback: .* is not True, False or a Tracker"):
        follow(DIFF, {"x_S": "0.2*t", "y_S": "0"}, t_end=2.0, dt=0.1, feedback=feedback)  # type: ignore[arg-type]


def test_failed_riccati_solves_are_counted_where_the_reference_starts_at_rest() -> None:
    path = {"x_S": "0.1*t**2", "y_S": "0"}  # at rest at t = 0: (A, B) not stabilizable there
    run = follow(DIFF, path, t_end=5.0, dt=0.05, initial={"y_C": 0.1}, feedback=True)
    assert run.info["mode"] == "closed loop" and run.info["feedback"] == "LQR"
    assert 1 <= run.info["riccati_failures"] < run.info["riccati_solves"]
    reference = run.reference
    assert math.hypot(run["x_S"][-1] - reference[-1, 0], run["y_S"][-1] - reference[-1, 1]) < 0.01


def test_a_schedule_without_any_gain_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(*args: object) -> None:
        raise np.linalg.LinAlgError("no stabilizing solution")

    monkeypatch.setattr(scipy.linalg, "solve_continuous_are", fail)
    with pytest.raises(MecatrailError, match=r"no stabilizing gain anywhere along the reference"):
        follow(DIFF, {"x_S": "0.2*t", "y_S": "0"}, t_end=2.0, dt=0.1, initial={"y_C": 0.1},
               feedback=Tracker())  # fmt: skip


def _numbers(message: str) -> tuple[float, float]:
    match = re.search(r"= (-?[\d.e+-]+) rad at t = .* exceeds ([\d.e+-]+) rad", message)
    assert match, message
    return float(match.group(1)), float(match.group(2))


def test_a_closed_loop_transient_names_value_and_limit_apart_and_its_own_remedy() -> None:
    path = {"x_S": "-0.2*t", "y_S": "0"}
    start = follow(DIFF, path, reverse=True, t_end=1.0).at(0)
    offset = {"psi": start["psi"] - 0.5}
    free = follow(DIFF, path, reverse=True, t_end=10.0, dt=0.05, initial=offset, feedback=True,
                  hitch_limit=math.inf)  # fmt: skip
    peak = float(np.abs(free["alpha"]).max())
    limit = peak * (1 - 1e-7)  # only the peak sample is beyond it
    with pytest.raises(MecatrailError) as caught:
        follow(DIFF, path, reverse=True, t_end=10.0, dt=0.05, initial=offset, feedback=True,
               hitch_limit=limit)  # fmt: skip
    message = str(caught.value)
    value, bound = _numbers(message)
    assert abs(value) > bound  # printed with enough digits to tell them apart
    assert "transient" in message and "wider path" not in message
    # a plan beyond the limit gets the plan's remedy
    with pytest.raises(MecatrailError, match=r"the reference folds the train; choose a wider"):
        follow(DIFF, {"x_S": "0.3*t", "y_S": "0.3*sin(2*t)"}, t_end=5.0, hitch_limit=0.3)
