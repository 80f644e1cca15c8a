"""``follow``'s messages give advice a user can follow and print plain numbers (issue 20,
F5, F6): the closed-loop remedies name what the CLI offers (``--initial``, the path) and the
Python tracker weight; NumPy booleans are booleans and no NumPy repr reaches a message; the
horizon's message states the range that is accepted."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.motion import tracking
from mecatrail.motion.follow import follow
from mecatrail.motion.tracking import Tracker
from mecatrail.simulation.simulator import simulate

DIFF = "differential-trailer"
LINE = {"x_S": "0.2*t", "y_S": "0"}
BACK = {"x_S": "-0.2*t", "y_S": "0"}


def _offset() -> dict[str, float]:
    return {"psi": follow(DIFF, BACK, reverse=True, t_end=1.0).at(0)["psi"] - 0.5}


def test_a_closed_loop_transient_names_remedies_the_cli_and_python_offer() -> None:
    options = {"reverse": True, "t_end": 10.0, "dt": 0.5, "initial": _offset()}
    free = follow(DIFF, BACK, **options, feedback=True, hitch_limit=math.inf)  # type: ignore[arg-type]
    limit = 0.9 * float(np.abs(free["alpha"]).max())
    with pytest.raises(MecatrailError) as caught:
        follow(DIFF, BACK, **options, feedback=True, hitch_limit=limit)  # type: ignore[arg-type]
    message = str(caught.value)
    assert "--initial" in message and "more time" in message
    assert "Tracker(effort=10)" in message and "Tracker effort)" not in message
    # and the advice is true: a larger effort weight keeps that limit
    soft = follow(DIFF, BACK, **options, feedback=Tracker(effort=10), hitch_limit=limit)  # type: ignore[arg-type]
    assert float(np.abs(soft["alpha"]).max()) <= limit


def test_a_stiff_closed_loop_names_remedies_the_cli_and_python_offer(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(tracking, "_MAX_CALLS", 50)
    with pytest.raises(MecatrailError) as caught:
        follow(DIFF, LINE, t_end=2.0, dt=0.5, initial={"y_C": 0.1}, feedback=True)
    message = str(caught.value)
    assert "ever smaller steps" in message and "--initial" in message
    assert "Tracker(effort=10)" in message and "raise the tracker's effort weight" not in message


def test_numpy_booleans_switch_the_feedback_like_booleans() -> None:
    on = follow(DIFF, LINE, t_end=2.0, dt=0.5, initial={"y_C": 0.05}, feedback=np.bool_(True))
    ref = follow(DIFF, LINE, t_end=2.0, dt=0.5, initial={"y_C": 0.05}, feedback=True)
    assert on.info["mode"] == "closed loop"
    np.testing.assert_array_equal(on.q, ref.q)
    off = follow(DIFF, LINE, t_end=2.0, dt=0.5, feedback=np.bool_(False))
    assert off.info["mode"] == "plan"


@pytest.mark.parametrize(("feedback", "shown"), [(np.int64(1), "1"), (np.float64(0.5), "0.5")])
def test_a_refused_feedback_is_printed_plainly(feedback: object, shown: str) -> None:
    with pytest.raises(MecatrailError) as caught:
        follow(DIFF, LINE, t_end=2.0, feedback=feedback)  # type: ignore[arg-type]
    assert str(caught.value) == f"feedback: {shown} is not True, False or a Tracker"


@pytest.mark.parametrize(
    ("t_end", "shown"), [(-2.0, "-2"), (0.0, "0"), (0, "0"), (math.inf, "inf"), (math.nan, "nan"),
                         (np.float64(-1.5), "-1.5")],
)  # fmt: skip
def test_a_horizon_outside_the_range_gets_the_range_accepted(t_end: float, shown: str) -> None:
    with pytest.raises(MecatrailError) as caught:
        follow(DIFF, LINE, t_end=t_end)
    assert str(caught.value) == f"t_end: {shown} s must be a time in (0, 1e+06] s"
    # the ends of the range are accepted
    assert follow(DIFF, LINE, t_end=1e-3, dt=1e-3).t[-1] == pytest.approx(1e-3)


def test_a_horizon_beyond_the_longest_run_prints_both_times_alike() -> None:
    with pytest.raises(MecatrailError) as caught:
        follow(DIFF, LINE, t_end=1e7)
    assert str(caught.value).startswith("t_end: 1e+07 s is longer than the longest run, 1e+06 s")
    with pytest.raises(MecatrailError) as caught:
        simulate("four-mecanum", t_end=1e7)
    assert str(caught.value).startswith(
        "t_end: 10000000.0 s is longer than the longest run, 1000000.0 s"
    )


def test_the_cli_refuses_a_zero_horizon_in_one_line_with_the_range(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x.csv")
    args = ["follow", DIFF, "--path", "x_S=0.2*t", "--path", "y_S=0", "--t-end", "0", "-o", out]
    assert main(args) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "mecatrail: error: t_end: 0 s must be a time in (0, 1e+06] s"
    ]
