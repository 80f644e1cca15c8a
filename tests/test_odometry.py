"""Odometry from logged wheel angles: checks that can fail.

* round trip: wheel angles sampled from ``simulate`` at 100 Hz replay the simulated poses to
  1e-9 for constant wheel rates (the exponential is exact there), the trailer too with a
  hitch column, and within the integration tolerance without;
* for time-varying rates the error shrinks at second order (``exact``) and first order
  (``euler``) over 50, 100, 200, 400 Hz;
* ``exact`` equals WPILib's scheme (least-squares twist + pose exponential) in a closed-form
  case: 1 m on each wheel with a 90 degree gyro step ends at (2/pi, 2/pi);
* a wheel that slips for 1 s is flagged in that second and nowhere else; a drifting gyro
  and a slipping trailer wheel are flagged;
* a wrong model (a wheel radius 1 % off) fails the round trip.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation import odometry
from mecatrail.estimation.se2 import integrate, relative
from mecatrail.model import parts
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

POSE = ("x_C", "y_C", "psi")
_TWO_TRAILERS = {
    "R_C": 0.05,
    "rho": 0.15,
    "l_C": 0.15,
    "delta": math.pi / 4,
    "b_C": 0.25,
    "b_T2": 0.1,
    **{f"{n}{k}": v for k in (1, 2) for n, v in (("l_S", 0.1), ("R_S", 0.03), ("b_S", 0.12))},
}
TRAILER = ("x_S", "y_S", "alpha")


def _log(traj: Trajectory, *names: str) -> dict[str, np.ndarray]:
    wheels = [w.name for w in traj.train.bodies[0].wheels]
    return {"t": traj.t, **{n: np.array(traj[n]) for n in (*wheels, *names)}}


def _error(a: Trajectory, b: Trajectory, names: tuple[str, ...]) -> float:
    return max(float(np.abs(a[n] - b[n]).max()) for n in names)


@pytest.fixture(scope="module")
def constant() -> Trajectory:
    return simulate("four-mecanum-trailer", t_end=5.0, dt=0.01)


def test_constant_rates_replay_exactly_with_hitch_column(constant: Trajectory) -> None:
    est = odometry("four-mecanum-trailer", _log(constant, "alpha"))
    assert _error(est, constant, POSE) < 1e-9
    assert _error(est, constant, TRAILER) < 1e-9
    assert est.columns == constant.columns
    assert not est.report.flags.any()  # type: ignore[union-attr]


def test_constant_rates_trailer_integrated_without_hitch_column(constant: Trajectory) -> None:
    est = odometry("four-mecanum-trailer", _log(constant))
    assert _error(est, constant, POSE) < 1e-9
    assert _error(est, constant, TRAILER) < 1e-6  # RK4 at the log's interval
    assert _error(est, constant, ("alpha",)) > 1e-12  # integrated, not copied
    # at 10 Hz the RK4 error is well above the simulation's; 4 substeps cut it by ~4**4
    coarse = {k: v[::10] for k, v in _log(constant).items()}
    sparse = Trajectory(constant.train, constant.t[::10], constant.q[::10], constant.qdot[::10])
    one = _error(odometry("four-mecanum-trailer", coarse), sparse, TRAILER)
    four = _error(odometry("four-mecanum-trailer", coarse, substeps=4), sparse, TRAILER)
    assert four < one / 50


def test_a_wrong_model_fails_the_round_trip(constant: Trajectory) -> None:
    wrong = preset("four-mecanum-trailer").train.with_parameters({"R_C": 0.0505})
    est = odometry(wrong, _log(constant, "alpha"), initial={"psi": math.pi / 4})
    assert _error(est, constant, POSE) > 1e-3


def test_euler_is_not_exact_for_constant_rates(constant: Trajectory) -> None:
    est = odometry("four-mecanum-trailer", _log(constant, "alpha"), method="euler")
    assert 1e-4 < _error(est, constant, POSE) < 1e-1


def _orders(method: str) -> tuple[list[float], float]:
    rates = {"phi1_dot": "5 + 4*sin(t)", "phi2_dot": "10*cos(0.7*t)", "phi3_dot": "15 - 3*t"}
    errors = []
    for hz in (50, 100, 200, 400):
        traj = simulate("four-mecanum", rates, t_end=4.0, dt=1.0 / hz)
        est = odometry("four-mecanum", _log(traj), method=method)
        errors.append(_error(est, traj, ("x_C", "y_C")))
    slope = float(np.polyfit(np.log([1 / 50, 1 / 100, 1 / 200, 1 / 400]), np.log(errors), 1)[0])
    return errors, slope


@pytest.mark.slow
def test_exact_is_second_order_for_time_varying_rates() -> None:
    errors, slope = _orders("exact")
    print("exact: errors at 50, 100, 200, 400 Hz:", errors, "slope", slope)
    assert 1.8 < slope < 2.2
    assert errors[1] < 1e-4


@pytest.mark.slow
def test_euler_is_first_order_for_time_varying_rates() -> None:
    errors, slope = _orders("euler")
    print("euler: errors at 50, 100, 200, 400 Hz:", errors, "slope", slope)
    assert 0.9 < slope < 1.1


def _wpilib(wheel_deltas: np.ndarray, gyro: np.ndarray, radius: float, k: float) -> np.ndarray:
    """WPILib's MecanumDriveOdometry, written independently: wheel distances -> chassis
    deltas by the pseudo-inverse of the textbook matrix, the gyro's angle change replacing
    the twist's, then Pose2d.exp."""
    m = np.array([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]])
    x, y, th = 0.0, 0.0, float(gyro[0])
    for d, g0, g1 in zip(wheel_deltas, gyro[:-1], gyro[1:], strict=True):
        dx, dy, _ = np.linalg.pinv(m) @ (radius * d)
        dtheta = g1 - g0
        s = math.sin(dtheta) / dtheta if dtheta else 1.0
        c = (1 - math.cos(dtheta)) / dtheta if dtheta else 0.0
        lx, ly = s * dx - c * dy, c * dx + s * dy
        x += math.cos(th) * lx - math.sin(th) * ly
        y += math.sin(th) * lx + math.cos(th) * ly
        th = g1
    return np.array([x, y, th])


def test_exact_equals_wpilib_in_a_closed_form_case() -> None:
    train = preset("four-mecanum").train
    r = train.parameter_values["R_C"]
    log = {"t": [0.0, 0.4], "psi": [0.0, math.pi / 2]}
    log |= {f"phi{i}": [0.0, 1.0 / r] for i in range(1, 5)}  # 1 m on each wheel
    est = odometry(train, log)
    end = [float(est[n][-1]) for n in POSE]
    np.testing.assert_allclose(end, [2 / math.pi, 2 / math.pi, math.pi / 2], atol=1e-12)
    k = train.parameter_values["rho"] + train.parameter_values["l_C"]
    np.testing.assert_allclose(
        end, _wpilib(np.full((1, 4), 1 / r), np.array([0, math.pi / 2]), r, k), atol=1e-12
    )
    euler = odometry(train, log, method="euler")  # ros2_controllers: heading first
    np.testing.assert_allclose([float(euler[n][-1]) for n in POSE[:2]], [0.0, 1.0], atol=1e-12)


def test_exact_equals_wpilib_on_random_deltas() -> None:
    train = preset("four-mecanum").train
    values = train.parameter_values
    rng = np.random.default_rng(7)
    deltas = rng.normal(0.0, 0.5, (200, 4))
    gyro = np.concatenate([[0.0], np.cumsum(rng.normal(0.0, 0.05, 200))])
    t = np.arange(201) * 0.01
    log = {"t": t, "psi": gyro}
    log |= {f"phi{i + 1}": np.concatenate([[0.0], np.cumsum(deltas[:, i])]) for i in range(4)}
    est = odometry(train, log, initial={"psi": 0.0})
    ours = np.array([float(est[n][-1]) for n in POSE])
    theirs = _wpilib(deltas, gyro, values["R_C"], values["rho"] + values["l_C"])
    np.testing.assert_allclose(ours, theirs, atol=1e-12)


def test_se2_relative_inverts_integrate() -> None:
    rng = np.random.default_rng(3)
    d = rng.normal(0.0, 0.3, (100, 3))
    d[::7, 2] = 0.0  # straight pieces take the series branch
    poses = integrate((0.3, -0.2, 1.0), d)
    np.testing.assert_allclose(relative(poses), d, atol=1e-12)


def _slip(traj: Trajectory, wheel: str, start: float, end: float) -> dict[str, np.ndarray]:
    log = _log(traj)
    steps = np.diff(log[wheel])
    inside = (traj.t[:-1] >= start - 1e-9) & (traj.t[1:] <= end + 1e-9)
    steps[inside] *= 0.9
    log[wheel] = np.concatenate([[log[wheel][0]], log[wheel][0] + np.cumsum(steps)])
    return log


def test_one_slipping_wheel_is_flagged_in_that_second_only() -> None:
    traj = simulate("four-mecanum", t_end=10.0, dt=0.01)
    clean = odometry("four-mecanum", _log(traj)).report
    assert clean is not None and not clean.flags.any()
    report = odometry("four-mecanum", _slip(traj, "phi3", 4.0, 5.0)).report
    assert report is not None
    (start, end), *rest = report.intervals()
    assert not rest
    assert start == pytest.approx(4.0, abs=1e-9) and end == pytest.approx(5.0, abs=1e-9)
    summary = report.summary()["residuals"]["wheel phi3: rolling along the roller axis"]
    assert 4.0 <= summary["t_max"] < 5.0 and summary["max"] > 0.005


def test_a_drifting_gyro_is_flagged() -> None:
    traj = simulate("four-mecanum", t_end=4.0, dt=0.01)
    log = _log(traj, "psi")
    assert not odometry("four-mecanum", log).report.flags.any()  # type: ignore[union-attr]
    log["psi"] = log["psi"] + 0.1 * np.clip(traj.t - 2.0, 0.0, None)  # drifts 0.1 rad/s
    report = odometry("four-mecanum", log).report
    assert report is not None
    assert report.intervals()[0][0] == pytest.approx(2.0, abs=0.011)
    assert report["gyro psi_dot"].summary(report.t)["max"] == pytest.approx(0.1, rel=1e-6)


def test_a_slipping_trailer_wheel_is_flagged(constant: Trajectory) -> None:
    log = _log(constant, "alpha", "theta1", "theta2")
    clean = odometry("four-mecanum-trailer", log).report
    assert clean is not None and not clean.flags.any()
    names = {r.name for r in clean.residuals}
    assert "wheel theta1: no lateral slip" in names and "wheel theta2: rolling" in names
    log = _slip(constant, "phi1", 9.0, 9.0) | {"alpha": log["alpha"], "theta1": log["theta1"]}
    steps = np.diff(log["theta1"])
    steps[200:300] *= 0.8
    log["theta1"] = np.concatenate([[log["theta1"][0]], log["theta1"][0] + np.cumsum(steps)])
    report = odometry("four-mecanum-trailer", log).report
    assert report is not None
    assert report.intervals() == [pytest.approx((2.0, 3.0), abs=1e-9)]


def test_a_hitch_angle_that_breaks_the_no_lateral_slip_is_flagged(constant: Trajectory) -> None:
    log = _log(constant, "alpha")
    log["alpha"] = log["alpha"] + 0.05 * np.sin(2 * np.pi * constant.t)  # a wobbling sensor
    report = odometry("four-mecanum-trailer", log).report
    assert report is not None and report.flags.any()
    assert report["wheel theta1: no lateral slip"].summary(report.t)["max"] > 0.005


def test_two_trailers_from_their_hitch_columns() -> None:
    """N trailers come from the same loop: poses of both from alpha1, alpha2 by eq. 23."""
    train = parts.train(parts.four_mecanum(), parts.trailers(2), _TWO_TRAILERS)
    t = np.arange(101) * 0.01
    log = {"t": t, "alpha1": 0.3 + 0.2 * t, "alpha2": -0.1 * t}
    log |= {f"phi{i}": 10.0 * t for i in range(1, 5)}
    est = odometry(train, log, initial={"psi": 0.0})
    v = _TWO_TRAILERS
    chi1 = est["psi"] + est["alpha1"]
    chi2 = chi1 + est["alpha2"]
    qx = est["x_C"] - v["b_C"] * np.cos(est["psi"]) - v["b_S1"] * np.cos(chi1)
    np.testing.assert_allclose(est["x_S1"], qx, atol=1e-12)
    qx2 = est["x_S1"] - v["b_T2"] * np.cos(chi1) - v["b_S2"] * np.cos(chi2)
    np.testing.assert_allclose(est["x_S2"], qx2, atol=1e-12)
    assert est.report is not None
    assert {"wheel theta1_1: no lateral slip", "wheel theta2_2: no lateral slip"} <= {
        r.name for r in est.report.residuals
    }


def test_two_mecanum_needs_the_gyro() -> None:
    traj = simulate("two-mecanum", t_end=1.0, dt=0.01)
    with pytest.raises(MecatrailError, match="give the heading rate"):
        odometry("two-mecanum", _log(traj))
    est = odometry("two-mecanum", _log(traj, "psi"))
    assert _error(est, traj, POSE) < 1e-9


def test_initial_pose_and_logged_values_must_agree(constant: Trajectory) -> None:
    log = _log(constant, "alpha")
    with pytest.raises(MecatrailError, match="disagrees with the log"):
        odometry("four-mecanum-trailer", log, initial={"alpha": 0.3})
    two = parts.train(parts.four_mecanum(), parts.trailers(2), _TWO_TRAILERS)
    with pytest.raises(MecatrailError, match="every hitch angle or none"):
        odometry(two, {**log, "alpha1": log["alpha"]}, initial={"psi": 0.0})
    with pytest.raises(MecatrailError, match="method"):
        odometry("four-mecanum-trailer", log, method="rk4")
    moved = odometry("four-mecanum-trailer", log, initial={"x_C": 1.0, "y_C": 2.0})
    assert _error(moved, constant, ("psi", "alpha")) < 1e-9
    assert float(moved["x_C"][-1] - constant["x_C"][-1]) == pytest.approx(1.0, abs=1e-9)
