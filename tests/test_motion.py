"""The exact plan: jets against SymPy, flatness of the presets, admissibility, limits, stops,
retiming, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.interpolate import make_interp_spline

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.model import parts
from mecatrail.model.geometry import Hitch, Train
from mecatrail.model.source import as_train
from mecatrail.motion.flatness import structure
from mecatrail.motion.follow import follow
from mecatrail.motion.jet import Jet, atan2, sincos
from mecatrail.motion.path import expression_path
from mecatrail.simulation.simulator import simulate

FOUR = "four-mecanum-trailer"
LANE = {"x_S": "0.3*t", "y_S": "0.5*tanh(t - 5)"}


def test_jets_agree_with_sympy_derivatives() -> None:
    t = sp.Symbol("t")
    x, y = 0.3 * t + sp.sin(t), sp.cos(0.7 * t) + t**2 / 5
    times = np.linspace(0.1, 3.0, 7)
    jx = expression_path({"x": str(x), "y": str(y)}).jets(times, 4)
    s, c = sincos(jx["x"] * jx["y"])
    ratio = jx["x"] / (jx["y"] + 2.0)
    heading = atan2(jx["y"].d(), jx["x"].d())
    exact = {
        "sin": sp.sin(x * y),
        "cos": sp.cos(x * y),
        "ratio": x / (y + 2),
        "heading": sp.atan2(sp.diff(y, t), sp.diff(x, t)),
    }
    for name, jet in (("sin", s), ("cos", c), ("ratio", ratio), ("heading", heading)):
        for k in range(jet.order + 1):
            f = sp.lambdify(t, sp.diff(exact[name], t, k), "numpy")
            np.testing.assert_allclose(jet.derivative(k), f(times), rtol=1e-10, atol=1e-12)


def test_a_wrong_product_rule_fails_the_jet_check() -> None:
    a = Jet.from_derivatives([np.ones(1), np.ones(1), np.zeros(1)])  # 1 + t
    square = (a * a).derivative(2)  # (1 + t)^2 has second derivative 2
    assert square[0] == pytest.approx(2.0)
    wrong = Jet(a.c * a.c)  # coefficient-wise product: not the Cauchy product
    assert wrong.derivative(2)[0] != pytest.approx(2.0)


def test_presets_flatness() -> None:
    assert structure(FOUR).flat and structure(FOUR).omnidirectional
    assert structure("two-mecanum-trailer").flat
    differential = structure("differential-trailer")
    assert not differential.flat and "alpha" in differential.why
    on_axle = structure(as_train("differential-trailer").with_parameters({"b_C": 1e-13}))
    assert on_axle.links[0].kind == "on-axle"


@pytest.mark.parametrize("source", [FOUR, "two-mecanum-trailer", "differential-trailer"])
@pytest.mark.parametrize("reverse", [False, True])
def test_plan_satisfies_every_constraint(source: str, reverse: bool) -> None:
    plan = follow(source, LANE, reverse=reverse, t_end=10.0, dt=0.01)
    rates, closure = residuals(plan)
    assert rates <= 1e-8 and closure <= 1e-8
    # the reference and the followed point against the path's expressions, evaluated here
    reference = plan.reference
    lane = np.column_stack([0.3 * plan.t, 0.5 * np.tanh(plan.t - 5)])
    np.testing.assert_allclose(reference, lane, atol=1e-12)
    np.testing.assert_allclose(np.column_stack([plan["x_S"], plan["y_S"]]), lane, atol=1e-12)
    chi = plan["chi"]
    direction = np.stack([np.cos(chi), np.sin(chi)], axis=-1)
    velocity = np.stack([plan["x_S_dot"], plan["y_S_dot"]], axis=-1)
    along = np.sum(direction * velocity, axis=-1)
    assert np.all(along < 0) if reverse else np.all(along > 0)


def test_a_plan_with_the_wrong_heading_breaks_the_constraints() -> None:
    plan = follow(FOUR, LANE, t_end=5.0, dt=0.05)
    q = plan.q.copy()
    q[:, plan.coordinates.index("alpha")] += 0.01
    broken = type(plan)(plan.train, plan.t, q, plan.qdot)
    assert residuals(broken)[0] > 1e-4


def test_extra_flat_output_psi_and_alpha() -> None:
    psi = follow(FOUR, {**LANE, "psi": "0.2*sin(t)"}, t_end=5.0, dt=0.05)
    np.testing.assert_allclose(psi["psi"], 0.2 * np.sin(psi.t), atol=1e-12)
    alpha = follow(FOUR, {**LANE, "alpha": "0.3"}, t_end=5.0, dt=0.05)
    np.testing.assert_allclose(alpha["alpha"], 0.3, atol=1e-12)
    assert max(residuals(psi)) <= 1e-8 and max(residuals(alpha)) <= 1e-8


def test_a_stop_holds_the_heading_and_nothing_is_nan() -> None:
    # starts at rest, stops at t = pi/2 and comes back: heading held, no division by zero
    plan = follow(FOUR, {"x_S": "sin(t)", "y_S": "0.1*sin(t)**2"}, t_end=3.0, dt=0.01)
    assert np.all(np.isfinite(plan.q)) and np.all(np.isfinite(plan.qdot))
    assert max(residuals(plan)) <= 1e-8
    still = follow(FOUR, {"x_S": "t**3", "y_S": "0"}, t_end=1.0, dt=0.1)
    assert still["chi"][0] == pytest.approx(0.0) and np.all(np.isfinite(still.qdot))


def test_waypoints_follow_a_spline_at_the_speed() -> None:
    s = np.linspace(0, 2 * math.pi, 13)
    points = np.column_stack([2 * s, np.sin(s)])
    plan = follow(FOUR, waypoints=points, speed=0.4, dt=0.01)
    speed = np.hypot(plan["x_S_dot"], plan["y_S_dot"])[5:-5]
    np.testing.assert_allclose(speed, 0.4, rtol=1e-6)  # path.py: "to about 1e-6 relative"
    assert max(residuals(plan)) <= 1e-8
    np.testing.assert_allclose(plan.at(0)["x_S"], 0.0, atol=1e-12)


def test_hitch_limit_is_refused_with_its_time() -> None:
    sharp = {"x_S": "0.3*t", "y_S": "0.3*sin(2*t)"}
    with pytest.raises(MecatrailError, match=r"hitch limit: alpha = .* at t = .* exceeds 0.3"):
        follow("differential-trailer", sharp, t_end=5.0, hitch_limit=0.3)


def test_wheel_limit_is_refused_and_slow_down_keeps_the_path() -> None:
    with pytest.raises(MecatrailError, match=r"wheel limit: phi\d_dot = .* at t = .*--slow-down"):
        follow(FOUR, LANE, t_end=10.0, wheel_limit=5.0)
    plan = follow(FOUR, LANE, t_end=10.0, dt=0.01)
    slow = follow(FOUR, LANE, t_end=10.0, dt=0.01, wheel_limit=5.0, slow_down=True)
    lead = np.column_stack([slow[f"phi{i}_dot"] for i in range(1, 5)])
    assert np.abs(lead).max() <= 5.0 and slow.t[-1] > plan.t[-1]
    # the same path: every retimed point lies on the original curve
    fine = follow(FOUR, LANE, t_end=10.0, dt=0.001)
    x, y = make_interp_spline(fine.t, fine["y_S"], k=5), None
    tau = slow["x_S"] / 0.3
    assert np.abs(slow["y_S"] - x(tau)).max() <= 1e-6 and y is None
    # and the retimed wheel rates drive the train along it
    inputs = _inputs(slow)
    run = simulate(FOUR, inputs, initial=slow.at(0), t_eval=slow.t, t_end=float(slow.t[-1]))
    assert np.hypot(run["x_S"] - slow["x_S"], run["y_S"] - slow["y_S"]).max() <= 1e-6
    assert max(residuals(slow)) <= 1e-8


def _inputs(plan):  # type: ignore[no-untyped-def]
    spline = make_interp_spline(plan.t, np.column_stack([plan[n] for n in plan.independent]), k=5)
    memo: dict[float, np.ndarray] = {}

    def column(j: int):  # type: ignore[no-untyped-def]
        def value(t: float) -> float:
            if t not in memo:
                memo.clear()
                memo[t] = spline(t)
            return float(memo[t][j])

        return value

    return {name: column(j) for j, name in enumerate(plan.independent)}


@pytest.mark.parametrize(
    ("path", "kwargs", "message"),
    [
        ({"x_S": "t"}, {}, r"too few coordinates: y_S missing"),
        ({"x_S": "t", "y_S": "0", "z": "1"}, {}, r"path coordinate.*'z'"),
        ({"x_S": "t", "y_S": "0", "psi": "0", "alpha": "0"}, {}, "not both"),
        ({"x_S": "t", "y_S": "0", "q": "t"}, {}, "'q'"),
        ({"x_S": "t", "y_S": "sqrt(t - 1)"}, {}, r"not finite at t = 0"),
        ({"x_S": "0", "y_S": "0"}, {}, "does not move"),
        ({"x_S": "t", "y_S": "0"}, {"hitch_limit": -1.0}, "hitch_limit: -1.0 must be positive"),
        ({"x_S": "t", "y_S": "0"}, {"slow_down": True}, "needs a wheel limit"),
    ],
)
def test_bad_paths_are_refused(path: dict[str, str], kwargs: dict, message: str) -> None:
    with pytest.raises(MecatrailError, match=message):
        follow(FOUR, path, t_end=2.0, **kwargs)


def test_flat_only_request_on_a_non_flat_train() -> None:
    with pytest.raises(MecatrailError, match="only an omnidirectional lead"):
        follow("differential-trailer", {"x_S": "t", "y_S": "0", "psi": "0"}, t_end=1.0)


def test_a_corner_in_the_waypoints_is_refused_with_where() -> None:
    corner = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]], dtype=float)
    with pytest.raises(MecatrailError, match=r"corner of 90 deg at point 3 \(2, 0\)"):
        follow(FOUR, waypoints=corner, speed=0.3)
    with pytest.raises(MecatrailError, match="trailer"):
        follow("four-mecanum", {"x_S": "t", "y_S": "0"})


def _on_axle_chain(lead: str) -> Train:
    """A lead body and two trailers, the second hitched on the first one's axle."""
    body = (
        parts.four_mecanum()
        if lead == "mecanum"
        else parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
    )
    first, second = parts.trailers(2)
    front = first[0] if lead == "mecanum" else Hitch(0, "b_S1", "alpha1")
    values = {"R_C": 0.05, "rho": 0.15, "l_C": 0.15, "delta": math.pi / 4, "b_C": 0.25}
    values |= {"l_S1": 0.1, "R_S1": 0.03, "b_S1": 0.3, "l_S2": 0.1, "R_S2": 0.03, "b_S2": 0.3}
    if lead != "mecanum":
        values = {k: v for k, v in values.items() if k not in ("rho", "delta", "b_C")}
    hitched = [(front, first[1]), (Hitch(0, "b_S2", "alpha2"), second[1])]
    return parts.train(body, hitched, values, f"{lead}-on-axle-chain")


@pytest.mark.slow
@pytest.mark.parametrize("lead", ["mecanum", "differential"])
def test_on_axle_chains_are_flat_and_planned_exactly(lead: str) -> None:
    train = _on_axle_chain(lead)
    st = structure(train)
    assert st.flat and [k.kind for k in st.links][1] == "on-axle"
    path = {"x_S2": "0.3*t", "y_S2": "0.4*sin(0.3*t)"}
    plan = follow(train, path, t_end=10.0, dt=0.01)
    assert max(residuals(plan)) <= 1e-8
    np.testing.assert_allclose(plan["y_S2"], 0.4 * np.sin(0.3 * plan.t), atol=1e-12)
    run = simulate(train, _inputs(plan), initial=plan.at(0), t_end=10.0, dt=0.01)
    assert np.hypot(run["x_S2"] - plan["x_S2"], run["y_S2"] - plan["y_S2"]).max() <= 1e-6
