"""A ``follow`` plan in reverse, in the contact model: open loop the reversing trailer leaves
the ideal motion; with the tracker closed around the contact model's pose it stays on it.
And the smooth (ellipsoid) rollers keep the rolling radius within 0.5 %."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.times import sample_times
from mecatrail.validation.compare import compare
from mecatrail.validation.engine import compile_model
from mecatrail.validation.following import along, elapsed
from mecatrail.validation.inspect import check_wheels
from mecatrail.validation.motions import RAMP, plan, wheel_speed
from mecatrail.validation.options import PhysicsOptions
from mecatrail.validation.rollers import ellipsoid_half_length, ellipsoid_support


def test_the_retimed_plan_starts_from_rest_and_is_the_plan() -> None:
    """The ideal motion of ``reverse-follow``: at rest at t = 0, the lead's wheel centres at
    0.2 m/s after the ramp, rates the time derivative of the coordinates (it is a motion,
    not a table), and after the ramp exactly the follow plan delayed by T/2."""
    chosen = plan(preset("four-mecanum-trailer"), "reverse-follow")
    assert chosen.reference is not None and not chosen.feedback
    times = sample_times(chosen.t_end, 0.01)
    ideal = along(chosen.reference, times)
    assert np.abs(ideal.qdot[0]).max() == 0.0
    speed = wheel_speed(ideal)
    assert speed.max() == pytest.approx(0.2, rel=0.02)
    derivative = np.gradient(ideal.q, ideal.t, axis=0)
    inner = slice(5, -5)
    np.testing.assert_allclose(derivative[inner], ideal.qdot[inner], atol=2e-3 * 0.2 / 0.05)
    k = int(np.searchsorted(times, 10.0))
    ref = chosen.reference
    j = int(np.argmin(np.abs(ref.t - (times[k] - RAMP / 2))))
    assert float(elapsed(times[k])) == pytest.approx(float(ref.t[j]), abs=1e-9)
    np.testing.assert_allclose(ideal.q[k], ref.q[j], atol=1e-8)
    # the trailer is pushed: S moves against the trailer's heading
    chi = ideal.headings["chi"][k]
    v = np.array([ideal["x_S_dot"][k], ideal["y_S_dot"][k]])
    assert float(v @ [math.cos(chi), math.sin(chi)]) < -0.9 * np.linalg.norm(v)


def test_follow_motions_need_a_trailer_and_a_known_shape() -> None:
    with pytest.raises(MecatrailError, match="no trailer"):
        plan(preset("four-mecanum"), "reverse-follow")
    with pytest.raises(MecatrailError, match="roller_shape"):
        PhysicsOptions(roller_shape="cube")


@pytest.mark.slow
def test_reversing_open_loop_leaves_and_the_tracker_holds_the_trailer() -> None:
    """7 s (1 m of the trailer's path) of ``reverse-follow`` and ``reverse-track`` at 8
    rollers; docs/validation.md has the whole path (open loop alpha 3.1 rad off, folded;
    closed loop 0.017 rad). Open loop the hitch angle's error grows like e^(s/b_S) from the
    start: measured 0.048 rad at 7 s, growing e-fold every 0.9 s; closed loop it stays at
    0.0068 rad, S 0.8 % (the start-up offset). Tolerances: closed loop alpha 0.02 rad (three
    times the measured value, the full path's 0.017 rad), S 2 % of the distance; open loop
    alpha more than four times the closed loop's and growing at least threefold from 5 s to
    7 s (e^(2 v / b_S) is 13; measured 8.1)."""
    scenario = preset("four-mecanum-trailer")
    options = PhysicsOptions(rollers=8)
    open_loop = compare(scenario, "reverse-follow", options, t_end=7.0)
    closed = compare(scenario, "reverse-track", options, t_end=7.0)
    err = open_loop.errors["alpha"]
    growth = err[-1] / err[int(np.searchsorted(open_loop.contact.t, 5.0))]
    print(open_loop.table(), closed.table(), f"growth 5 s -> 7 s: {growth:.2f}", sep="\n")
    assert closed.deviation("alpha").max < 0.02
    assert closed.deviation("S").percent < 2.0  # type: ignore[operator]
    assert open_loop.deviation("alpha").final > 4 * closed.deviation("alpha").final
    assert growth > 3.0


@pytest.mark.parametrize("rollers", [6, 12])
def test_ellipsoid_rollers_roll_on_the_wheel_radius(rollers: int) -> None:
    """Measured from the compiled ellipsoids (their exact support functions): the ripple is
    0.32 % at 6 rollers, 0.023 % at 12; roller angles as the train's."""
    train = preset("four-mecanum").train
    pm = compile_model(train, PhysicsOptions(rollers=rollers, roller_shape="ellipsoid"))
    for check in check_wheels(pm):
        assert check.rolling.size == 720
        assert check.ripple < 0.005
        assert check.roller_angles.size == rollers
        np.testing.assert_allclose(np.abs(check.roller_angles), math.pi / 4, atol=1e-9)


def test_the_ellipsoid_fit_matters() -> None:
    """The osculating ellipsoid (the barrel's curvature at the roller's centre, not the
    minimax fit) fails the 0.5 % measurement at 6 rollers (1.6 %); the fit passes it."""
    radius, r0, delta, n = 0.05, 0.035, math.pi / 4, 6
    b = radius - r0
    theta = np.linspace(0.0, 2 * math.pi, 1440, endpoint=False)
    directions = np.stack([np.sin(theta), np.zeros_like(theta), -np.cos(theta)], axis=1)

    def ripple(a: float) -> float:
        rolling = np.max(
            [
                ellipsoid_support(
                    directions,
                    np.array([-r0 * math.sin(t), 0.0, -r0 * math.cos(t)]),
                    np.array(
                        [
                            math.cos(delta) * math.cos(t),
                            math.sin(delta),
                            -math.cos(delta) * math.sin(t),
                        ]
                    ),
                    b,
                    a,
                )
                for t in 2 * math.pi * np.arange(n) / n
            ],
            axis=0,
        )
        return float(np.max(np.abs(rolling - radius)) / radius)

    fitted = ellipsoid_half_length(radius, r0, delta, n)
    osculating = 0.0357  # sqrt(rho b) for this barrel, rho its meridian radius of curvature
    assert ripple(fitted) < 0.005
    assert ripple(osculating) > 0.01


def test_the_cli_offers_every_motion() -> None:
    from mecatrail.cli.validate import _MOTIONS
    from mecatrail.validation.motions import MOTIONS

    assert _MOTIONS == MOTIONS


def test_a_follow_plan_gives_its_rates_as_functions() -> None:
    chosen = plan(preset("four-mecanum-trailer"), "follow", t_end=3.0)
    functions = chosen.functions()
    ideal = along(chosen.reference, sample_times(chosen.t_end, 0.01))
    assert set(functions) == set(ideal.independent)
    for name, f in functions.items():
        assert f(0.0) == 0.0
        assert f(2.0) == pytest.approx(float(ideal[name][200]), abs=1e-12)
