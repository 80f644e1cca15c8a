"""Simulation with inputs: the paper's closed form (eqs. 40-42), constraint residuals along
trajectories, reversibility, exports and clean failures."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import sample_times, simulate

# the paper's two-wheel example (Section 4): omega = phi1_dot = 10 rad/s, psi = pi/4
R_C, R_S, l_S, b_S, OMEGA = 0.05, 0.03, 0.10, 0.12, 10.0


@pytest.fixture(scope="module")
def two():  # type: ignore[no-untyped-def]
    return simulate("two-mecanum-trailer", t_end=10.0, dt=0.01)


@pytest.fixture(scope="module")
def four():  # type: ignore[no-untyped-def]
    return simulate("four-mecanum-trailer", t_end=10.0, dt=0.01)


def test_alpha_matches_closed_form_eq41(two) -> None:  # type: ignore[no-untyped-def]
    """alpha(t) = 2 arctan(C exp(-R_C omega t / (b_S sqrt 2))) - pi/4, C = tan(3 pi/8)."""
    c = math.tan(3 * math.pi / 8)
    assert c == pytest.approx(math.sqrt(2) + 1, rel=1e-15)
    alpha = 2 * np.arctan(c * np.exp(-R_C * OMEGA / (b_S * math.sqrt(2)) * two.t)) - math.pi / 4
    assert two.t[0] == 0 and two.t[-1] == 10.0
    assert np.abs(two["alpha"] - alpha).max() < 1e-8


def test_trailer_velocities_match_eq40(two) -> None:  # type: ignore[no-untyped-def]
    a = two["alpha"]
    k = R_C * OMEGA / (2 * math.sqrt(2))
    assert np.abs(two["x_S_dot"] - k * (1 - np.sin(2 * a))).max() < 1e-12
    assert np.abs(two["y_S_dot"] - k * np.cos(2 * a)).max() < 1e-12
    w = R_C * OMEGA / (R_S * math.sqrt(2))
    s, c = np.sin(a + math.pi / 4), np.cos(a + math.pi / 4)
    assert np.abs(two["theta1_dot"] - w * (c + l_S / b_S * s)).max() < 1e-10
    assert np.abs(two["theta2_dot"] - w * (c - l_S / b_S * s)).max() < 1e-10
    # the robot moves along OX at constant speed (eq. 39)
    assert np.abs(two["psi"] - math.pi / 4).max() == 0
    assert np.abs(two["y_C"]).max() < 1e-12


def test_limits_eq42(two) -> None:  # type: ignore[no-untyped-def]
    """After 10 s the exponential of eq. (41) is ~1e-13: every quantity is at its limit."""
    end = {name: two[name][-1] for name in ("alpha", "x_S_dot", "y_S_dot")}
    assert end["alpha"] == pytest.approx(-math.pi / 4, abs=1e-8)
    assert end["x_S_dot"] == pytest.approx(R_C * OMEGA / math.sqrt(2), abs=1e-8)
    assert end["y_S_dot"] == pytest.approx(0.0, abs=1e-8)
    for wheel in ("theta1_dot", "theta2_dot"):
        assert two[wheel][-1] == pytest.approx(R_C * OMEGA / (R_S * math.sqrt(2)), abs=1e-7)


def test_alpha_stays_at_equilibrium_when_c_is_zero() -> None:
    """alpha(0) = -pi/4 gives C = 0 and alpha(t) = -pi/4 for all t (paper, after eq. 41)."""
    traj = simulate("two-mecanum-trailer", initial={"alpha": -math.pi / 4}, t_end=5, dt=0.5)
    assert np.abs(traj["alpha"] + math.pi / 4).max() < 1e-9


def test_paper_example_four_wheels(four) -> None:  # type: ignore[no-untyped-def]
    """Figs. 8-10: wheel rates 5, 10, 15 rad/s, phi4_dot = phi1_dot + phi2_dot - phi3_dot
    (eq. 43), psi_dot = R_C (phi2_dot - phi3_dot) / (2 (rho + l_C)) (eq. 26)."""
    assert four["phi1_dot"] == pytest.approx(5.0)
    assert four["phi3_dot"] == pytest.approx(15.0)
    assert np.abs(four["phi4_dot"] - (5 + 10 - 15)).max() < 1e-12
    psi_dot = R_C * (10 - 15) / (2 * (0.15 + 0.15))
    assert np.abs(four["psi"] - (math.pi / 4 + psi_dot * four.t)).max() < 1e-9
    x_s0 = -0.12 * math.cos(3 * math.pi / 4) - 0.25 * math.cos(math.pi / 4)
    assert four["x_S"][0] == pytest.approx(x_s0, abs=1e-15)


@pytest.mark.parametrize(
    ("name", "kwargs"),
    [
        ("two-mecanum-trailer", {}),
        ("four-mecanum-trailer", {}),
        ("four-mecanum-trailer", {"parameters": {"delta": 0.6, "b_C": 0.3}}),
        (
            "four-mecanum-trailer",
            {"inputs": {"phi1_dot": "5*cos(t)", "phi2_dot": lambda t: 10 - t, "phi3_dot": 3}},
        ),
        ("two-mecanum-trailer", {"inputs": {"psi_dot": "0.5*sin(2*t)", "phi2_dot": -4}}),
        ("differential-trailer", {"inputs": {"phi2_dot": "8 + 4*sin(t)"}}),
    ],
)
def test_constraints_hold_along_trajectories(name: str, kwargs: dict) -> None:  # type: ignore[type-arg]
    traj = simulate(name, t_end=6.0, dt=0.05, **kwargs)
    rates, closures = residuals(traj, preset(name).train)
    assert rates < 1e-8
    assert closures < 1e-8


def test_reversed_inputs_return_to_start() -> None:
    """The kinematics is driftless: u_back(t) = -u(T - t) from q(T) retraces the path.

    Backing up, the trailer's angle is unstable (it jackknifes), so integration errors grow
    like exp(lambda T) on the way back; T and the rates are kept moderate for that reason.
    """
    T = 2.0
    forward = {"phi1_dot": "1.5*cos(t)", "phi2_dot": "3 - 0.3*t", "phi3_dot": "4.5 + sin(3*t)"}
    backward = {
        "phi1_dot": f"-1.5*cos({T} - t)",
        "phi2_dot": f"-(3 - 0.3*({T} - t))",
        "phi3_dot": f"-(4.5 + sin(3*({T} - t)))",
    }
    there = simulate("four-mecanum-trailer", forward, t_end=T, dt=0.1)
    back = simulate("four-mecanum-trailer", backward, initial=there.at(-1), t_end=T, dt=0.1)
    assert np.abs(there.q[-1] - there.q[0]).max() > 1.0  # it went somewhere
    assert np.abs(back.q[-1] - there.q[0]).max() < 1e-8
    assert np.abs(back.q[::-1] - there.q).max() < 1e-8


def _wrapped(angle: np.ndarray, period: float) -> np.ndarray:
    return np.abs((angle + period / 2) % period - period / 2)


def test_trailer_heading_is_the_direction_its_axle_moves(two, four) -> None:  # type: ignore[no-untyped-def]
    """``chi`` (a derived column, eq. 24) checked against the trailer's own motion: the
    axle centre S moves along the trailer's axis (no lateral slip), so on the forward run of
    Figs. 8-10 ``chi = atan2(y_S_dot, x_S_dot)``, and on Figs. 4-7's run, which backs up for
    a while, the same modulo pi."""
    direction = np.arctan2(four["y_S_dot"], four["x_S_dot"])
    assert np.hypot(four["x_S_dot"], four["y_S_dot"]).min() > 0.3  # it moves throughout
    assert _wrapped(four["chi"] - direction, 2 * np.pi).max() < 1e-9
    moving = np.hypot(two["x_S_dot"], two["y_S_dot"]) > 1e-4
    direction = np.arctan2(two["y_S_dot"], two["x_S_dot"])[moving]
    assert _wrapped(two["chi"][moving] - direction, np.pi).max() < 1e-9


def test_trajectory_names_and_exports(two) -> None:  # type: ignore[no-untyped-def]
    train = preset("two-mecanum-trailer").train
    assert two.columns == ("t", *train.coordinates, *train.rates)
    text = two.to_csv()
    header, *rows = text.splitlines()
    assert header.split(",") == list(two.columns)
    table = np.array([[float(v) for v in row.split(",")] for row in rows])
    assert np.array_equal(table, two.table())  # lossless
    data = json.loads(two.to_json())
    assert data["train"] == "two-mecanum-trailer"
    assert data["columns"]["alpha"] == two["alpha"].tolist()
    assert data["independent"] == ["phi1_dot", "phi2_dot", "psi_dot"]
    with pytest.raises(MecatrailError, match="did you mean 'alpha'"):
        two["alpah"]
    with pytest.raises(ValueError):
        two.q[0, 0] = 1.0  # frozen


def test_to_pandas(two) -> None:  # type: ignore[no-untyped-def]
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(MecatrailError, match="needs pandas"):
            two.to_pandas()
    else:
        frame = two.to_pandas()
        assert list(frame.columns) == list(two.columns[1:])
        assert frame.index.name == "t"


def test_sample_times() -> None:
    assert np.allclose(sample_times(1.0, 0.25), [0, 0.25, 0.5, 0.75, 1.0])
    assert np.allclose(sample_times(1.0, 0.3), [0, 0.3, 0.6, 0.9, 1.0])
    assert sample_times(2.0).size == 1001
    with pytest.raises(MecatrailError, match="dt"):
        sample_times(1.0, -0.1)
    assert sample_times(0.0).tolist() == [0.0]  # the initial state alone
    with pytest.raises(MecatrailError, match="t_end"):
        sample_times(-1.0)
    with pytest.raises(MecatrailError, match="t_eval"):
        sample_times(1.0, t_eval=[0.0, 2.0])


def test_integrator_is_an_argument() -> None:
    loose = simulate("two-mecanum-trailer", t_end=2.0, dt=0.5, method="RK45", rtol=1e-4, atol=1e-6)
    tight = simulate("two-mecanum-trailer", t_end=2.0, dt=0.5)
    assert loose.info["method"] == "RK45" and loose.info["nfev"] < tight.info["nfev"]
    assert 0 < np.abs(loose["alpha"] - tight["alpha"]).max() < 1e-2


def test_bad_input_stops_with_time_and_state() -> None:
    def blows_up(t: float) -> float:
        return 10.0 if t < 1.0 else math.inf

    with pytest.raises(MecatrailError, match=r"stopped at t = 1.*alpha="):
        simulate("two-mecanum-trailer", {"phi1_dot": blows_up}, t_end=2.0)


def test_singular_rate_stops_cleanly() -> None:
    def pole(t: float) -> float:
        return 1.0 / (1.0 - t)  # ZeroDivisionError or overflow at t = 1

    with pytest.raises(MecatrailError, match="stopped at t"):
        simulate("two-mecanum-trailer", {"phi1_dot": pole}, t_end=2.0)


def test_refusals() -> None:
    with pytest.raises(MecatrailError, match="no value for"):
        simulate(
            preset("two-mecanum-trailer").train,
            {"phi1_dot": 1.0, "phi2_dot": 0.0},
            independent=["phi1_dot", "phi2_dot", "psi_dot"],
        )
    with pytest.raises(MecatrailError, match="degrees of freedom"):
        simulate("two-mecanum-trailer", {"x_C_dot": 1.0})
    with pytest.raises(MecatrailError, match="did you mean 'delta'"):
        simulate("two-mecanum-trailer", parameters={"dleta": 0.5})
    with pytest.raises(MecatrailError, match="breaks the hitch closure"):
        simulate("two-mecanum-trailer", initial={"x_S": 5.0}, t_end=1.0)
    with pytest.raises(MecatrailError, match=r"not allowed|unknown name"):
        simulate("two-mecanum-trailer", {"phi1_dot": "__import__('os')"}, t_end=1.0)
