"""Inverse kinematics of a body (twist <-> wheel rates), from the derived wheel rows.

* the four-wheel 45-degree robot agrees with the textbook Mecanum matrix;
* ``twist(wheel_rates(x)) = x`` to 1e-12 for random twists, layouts and roller angles;
* the twist-rates map agrees with the full ``G(q)`` of the train (a second derivation);
* the over-actuated robot's residual is the fourth wheel's relation;
* a differential drive refuses a sideways twist; a layout of rank < 3 is refused.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from mecatrail.analysis.body import body_map, body_rows, twist, wheel_rates
from mecatrail.analysis.kinematics import solve
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model import parts
from mecatrail.model.geometry import Body, Parameter, Train, mecanum, omni
from mecatrail.model.presets import preset

PROPS = settings(max_examples=25, deadline=None, derandomize=True)


def test_textbook_mecanum_matrix() -> None:
    """(1/R)[1 -1 -(rho+l); 1 1 (rho+l); 1 1 -(rho+l); 1 -1 (rho+l)], wheels FL FR RL RR."""
    train = preset("four-mecanum").train.with_parameters({"rho": 0.21, "l_C": 0.13})
    values = train.parameter_values
    k = values["rho"] + values["l_C"]
    textbook = np.array([[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]]) / values["R_C"]
    derived = np.array([wheel_rates(train, e) for e in np.eye(3)]).T
    np.testing.assert_allclose(derived, textbook, rtol=1e-13, atol=1e-13)
    # the other roller pattern (every roller angle negated) does not give it: the check can
    # tell the patterns apart
    body = train.bodies[0]
    flipped = [dataclasses.replace(w, roller_angle=-w.roller_angle) for w in body.wheels]
    other = dataclasses.replace(train, bodies=(dataclasses.replace(body, wheels=tuple(flipped)),))
    wrong = np.array([wheel_rates(other, e) for e in np.eye(3)]).T
    assert np.abs(wrong - textbook).max() > 1.0


def _layout(angles: list[float], rollers: list[float], radius: float, spin: list[float]) -> Train:
    wheels = tuple(
        mecanum(f"phi{i + 1}", (0.3 * math.cos(a), 0.3 * math.sin(a)), radius, r, s)
        for i, (a, r, s) in enumerate(zip(angles, rollers, spin, strict=True))
    )
    body = Body("C", "psi", wheels)
    return Train((body,), (), (Parameter("unused", 1.0),), name="random")


@PROPS
@given(
    st.lists(st.floats(-3.1, 3.1), min_size=3, max_size=6),
    st.floats(0.02, 0.2),
    st.data(),
)
def test_round_trip_random_layouts(angles: list[float], radius: float, data: st.DataObject) -> None:
    n = len(angles)
    rollers = data.draw(st.lists(st.floats(-1.2, 1.2), min_size=n, max_size=n))
    spin = data.draw(st.lists(st.floats(-3.1, 3.1), min_size=n, max_size=n))
    train = _layout(angles, rollers, radius, spin)
    fit_map = body_map(train)
    cond = np.linalg.cond(fit_map.A)
    nu = np.array(data.draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3)))
    try:
        fit = fit_map.twist(fit_map.wheel_rates(nu))
    except MecatrailError as exc:  # a degenerate draw: the error says why
        assert "rank" in str(exc)
        return
    np.testing.assert_allclose(fit.twist, nu, atol=1e-12 * max(1.0, cond))
    np.testing.assert_allclose(fit.residual, 0, atol=1e-12 * max(1.0, cond))


@pytest.mark.parametrize("name", ["four-mecanum-trailer", "two-mecanum-trailer"])
def test_agrees_with_G(name: str) -> None:
    """The wheel rates of a twist, fed as independent velocities, give that twist back
    through the train's G(q) (V_xi, V_eta from eq. 1 of x_C_dot, y_C_dot)."""
    scenario = preset(name)
    train = scenario.train
    kin = solve(train, scenario.independent)
    rng = np.random.default_rng(3)
    values = {symbol(p.name): p.value for p in train.parameters}
    names = [str(r)[: -len("_dot")] for r in kin.rates]
    for _ in range(3):
        nu = rng.normal(size=3)
        rates = dict(
            zip(
                train.bodies[0].wheels and [w.name for w in train.bodies[0].wheels],
                wheel_rates(train, nu),
                strict=True,
            )
        )
        point = dict(values)
        point.update({symbol(n): float(rng.uniform(-3, 3)) for n in names})
        u = []
        for r in kin.independent:
            base = str(r)[: -len("_dot")]
            u.append(rates[base] if base in rates else nu[2])  # psi_dot is Omega
        qdot = np.array(kin.G.subs(point).evalf(), dtype=float) @ np.array(u)
        psi = point[symbol("psi")]
        xd, yd = qdot[names.index("x_C")], qdot[names.index("y_C")]
        got = [
            xd * math.cos(psi) + yd * math.sin(psi),
            -xd * math.sin(psi) + yd * math.cos(psi),
            qdot[names.index("psi")],
        ]
        np.testing.assert_allclose(got, nu, atol=1e-12)


def test_fourth_wheel_residual() -> None:
    """Rates off the relation phi4 = phi1 + phi2 - phi3 (in rates) leave a residual; on it,
    none."""
    m = body_map(preset("four-mecanum").train)
    good = np.array([1.0, 2.0, 3.0, 0.0])
    good[3] = good[0] + good[1] - good[2]
    assert m.twist(good).rms < 1e-14
    bad = good + np.array([0, 0, 0, 0.4])
    fit = m.twist(bad)
    # the residual is the rates' deviation from the relation, in m/s along the rollers,
    # spread equally over the four rows
    r_c, delta = 0.05, math.pi / 4
    expected = 0.4 * r_c * math.cos(delta) / 4
    np.testing.assert_allclose(np.abs(fit.residual), expected, rtol=1e-12)


def test_differential_drive_refuses_sideways() -> None:
    train = preset("differential").train
    m = body_map(train)
    rates = m.wheel_rates([0.2, 0.0, 0.5])
    np.testing.assert_allclose(m.twist(rates).twist, [0.2, 0.0, 0.5], atol=1e-13)
    with pytest.raises(MecatrailError, match="no lateral slip"):
        m.wheel_rates([0.0, 0.1, 0.0])


def test_same_hand_layout_is_refused_with_the_free_motion() -> None:
    wheels = tuple(
        mecanum(f"phi{i + 1}", (x, y), 0.05, 0.7)
        for i, (x, y) in enumerate([(0.2, 0.2), (0.2, -0.2), (-0.2, 0.2), (-0.2, -0.2)])
    )
    train = Train((Body("C", "psi", wheels),), (), (Parameter("R", 1.0),), name="same-hand")
    with pytest.raises(MecatrailError, match="rank 2 < 3") as info:
        body_map(train).twist([1.0, 1.0, 1.0, 1.0])
    assert info.value.field == "bodies[0].wheels"


def test_trailer_body_and_symbolic_rows() -> None:
    """A trailer's axle is a differential drive: its rows give V_eta = 0 and rolling."""
    train = parts.train(
        parts.two_mecanum(),
        parts.trailers(1),
        {
            "R_C": 0.05,
            "l_C": 0.15,
            "delta": 0.7,
            "b_C": 0.2,
            "b_S": 0.3,
            "l_S": 0.12,
            "R_S": 0.04,
        },
    )
    rows = body_rows(train, 1)
    assert rows.wheels == ("theta1", "theta2")
    assert sp.simplify(rows.A[:, 1].T * sp.ones(4, 1))[0] != 0
    m = body_map(train, 1)
    np.testing.assert_allclose(
        m.twist(m.wheel_rates([0.3, 0, 0.1])).twist, [0.3, 0, 0.1], atol=1e-13
    )
    with pytest.raises(MecatrailError, match="body"):
        body_map(train, 2)


def test_two_mecanum_needs_the_heading_rate() -> None:
    m = body_map(preset("two-mecanum").train)
    rates = m.wheel_rates([0.1, -0.2, 0.4])
    with pytest.raises(MecatrailError, match="gyro"):
        m.twist(rates)
    np.testing.assert_allclose(m.twist(rates, omega=0.4).twist, [0.1, -0.2, 0.4], atol=1e-13)


def test_omni_kiwi_is_exact() -> None:
    wheels = tuple(
        omni(f"phi{i + 1}", (0.2 * math.cos(a), 0.2 * math.sin(a)), 0.04, a + math.pi / 2)
        for i, a in enumerate([0, 2 * math.pi / 3, 4 * math.pi / 3])
    )
    train = Train((Body("C", "psi", wheels),), (), (Parameter("R", 1.0),), name="kiwi")
    nu = np.array([[0.1, 0.2, 0.3], [0.0, -0.1, 1.0]])
    fit = twist(train, wheel_rates(train, nu))
    np.testing.assert_allclose(fit.twist, nu, atol=1e-13)
    # the wheel rate of wheel 1 (at angle 0, rolling along +eta) is (V_eta + 0.2 Omega)/R
    np.testing.assert_allclose(wheel_rates(train, [0, 0.2, 0.5])[0], (0.2 + 0.1) / 0.04)
