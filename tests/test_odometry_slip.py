"""The slip report's thresholds: one for the lead body's wheel rows, one for the trailers'
rows, each by default from its sensors' resolution, and a terminal summary that says what it
left out.

* the lead rows' default for encoders of N ticks is the closed form of two ticks per wheel
  through the four-Mecanum fit's residual, ``2 (2 pi / N) / dt * R cos(delta)``;
* an ideal encoder (counts rounded down) never passes it over a long log of varying rates,
  and a wheel slipping by 30 % for 1 s passes it in exactly that second;
* hitch sensors with 0.002 rad of noise at 50 Hz: with ``hitch_resolution`` at three times
  the noise no interval is flagged, and the lead rows keep their own threshold, so a
  slipping lead wheel is still found; an explicit ``trailer_threshold`` serves the trailers'
  rows only;
* the CLI prints ten stretches and ``... and N more stretches``, N from the JSON report.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.estimation import odometry
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

N = 4096
WHEELS = ("phi1", "phi2", "phi3", "phi4")
LEAD = "wheel phi1: rolling along the roller axis"
TRAILER = "wheel theta1: no lateral slip"


def _ticks(traj: Trajectory, slip: tuple[str, float, float, float] | None = None) -> dict:  # type: ignore[type-arg]
    """Wheel angles as an ideal encoder counts them (rounded down), optionally one wheel
    advancing ``factor`` times as far between ``start`` and ``end``."""
    log: dict[str, np.ndarray] = {"t": traj.t}
    for w in WHEELS:
        angle = np.array(traj[w])
        if slip is not None and slip[0] == w:
            _, factor, start, end = slip
            steps = np.diff(angle)
            inside = (traj.t[:-1] >= start - 1e-9) & (traj.t[1:] <= end + 1e-9)
            steps[inside] *= factor
            angle = np.concatenate([[angle[0]], angle[0] + np.cumsum(steps)])
        log[w] = np.floor(angle * N / (2 * math.pi)).astype(np.int64)
    return log


@pytest.fixture(scope="module")
def varying() -> Trajectory:
    rates = {"phi1_dot": "8 + 3*sin(0.7*t)", "phi2_dot": "10*cos(0.3*t)", "phi3_dot": "6 - t"}
    return simulate("four-mecanum", rates, t_end=10.0, dt=0.01)


def test_the_lead_rows_threshold_is_two_ticks_through_the_fit(varying: Trajectory) -> None:
    est = odometry("four-mecanum", _ticks(varying), options=_options())
    assert est.report is not None
    values = varying.train.parameter_values
    closed = 2 * (2 * math.pi / N) / 0.01 * values["R_C"] * math.cos(values["delta"])
    for w in WHEELS:
        residual = est.report[f"wheel {w}: rolling along the roller axis"]
        assert residual.threshold == pytest.approx(closed, rel=1e-9)
    assert not est.report.flags.any(), "an ideal encoder passed the threshold"
    assert est.report.summary()["lead_threshold"].startswith("2 ticks of 4096")


def test_a_slipping_wheel_passes_it_in_that_second(varying: Trajectory) -> None:
    log = _ticks(varying, ("phi1", 0.7, 4.0, 5.0))
    report = odometry("four-mecanum", log, options=_options()).report
    assert report is not None
    assert report.intervals() == [pytest.approx((4.0, 5.0), abs=1e-9)]


def _options():  # type: ignore[no-untyped-def]
    from mecatrail.estimation import LogOptions

    return LogOptions(ticks_per_rev=N)


@pytest.fixture(scope="module")
def towed() -> Trajectory:
    rates = {"phi1_dot": "4 + 2*sin(0.3*t)", "phi2_dot": "6", "phi3_dot": "5 + cos(0.2*t)"}
    return simulate("four-mecanum-trailer", rates, t_end=30.0, dt=0.02)


def _noisy(traj: Trajectory, sigma: float = 0.002) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(7)
    log = {n: np.array(traj[n]) for n in ("t", *WHEELS)}
    log["alpha"] = np.array(traj["alpha"]) + rng.normal(0.0, sigma, traj.t.size)
    return log


def test_hitch_sensor_noise_is_not_slip_with_its_resolution(towed: Trajectory) -> None:
    log = _noisy(towed)
    old = odometry("four-mecanum-trailer", log, slip_threshold=0.005, trailer_threshold=0.005)
    assert old.report is not None and old.report.flags.mean() > 0.5  # one threshold: noise
    est = odometry("four-mecanum-trailer", log, hitch_resolution=0.006)  # 3 sigma
    assert est.report is not None
    assert not est.report.flags.any()
    lead, trailer = est.report[LEAD].threshold, est.report[TRAILER].threshold
    assert lead == 0.005  # radians logged: the lead rows' default, apart from the trailer's
    b_s = towed.train.parameter_values["b_S"]
    assert trailer >= 0.005 + 2 * 0.006 * b_s / 0.02  # the lever of the hitch sensor
    # the lead rows still find a slipping lead wheel among the noisy hitch readings
    steps = np.diff(log["phi2"])
    steps[500:550] *= 0.9  # 10 % for 1 s from t = 10 s
    log["phi2"] = np.concatenate([[log["phi2"][0]], log["phi2"][0] + np.cumsum(steps)])
    slipped = odometry("four-mecanum-trailer", log, hitch_resolution=0.006).report
    assert slipped is not None
    assert slipped.intervals() == [pytest.approx((10.0, 11.0), abs=1e-9)]


def test_the_trailer_threshold_serves_the_trailer_rows_only(towed: Trajectory) -> None:
    est = odometry("four-mecanum-trailer", _noisy(towed), trailer_threshold=0.5)
    assert est.report is not None
    assert est.report[TRAILER].threshold == 0.5
    assert est.report[LEAD].threshold == 0.005
    assert est.report.summary()["trailer_threshold"] == "given"


def test_the_cli_says_how_many_stretches_it_left_out(
    towed: Trajectory, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = _noisy(towed)
    path = tmp_path / "log.csv"
    names = list(log)
    rows = [",".join(repr(float(log[n][k])) for n in names) for k in range(towed.t.size)]
    path.write_text(",".join(names) + "\n" + "\n".join(rows) + "\n")
    report = tmp_path / "report.json"
    argv = ["odometry", "four-mecanum-trailer", "--log", str(path), "-o", str(tmp_path / "o.csv"),
            "--trailer-threshold", "0.005", "--report", str(report)]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    stretches = len(json.loads(report.read_text())["flagged"])
    assert stretches > 10
    assert out.count("  flagged: ") == 10
    assert f"  ... and {stretches - 10} more stretches, all in {report}" in out
    assert main(argv[:-2]) == 0
    assert f"... and {stretches - 10} more stretches, see --report" in capsys.readouterr().out
