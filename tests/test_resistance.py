"""The optional rolling and roller resistance of the ideal dynamics
(:mod:`mecatrail.simulation.dynamic.resistance`): it dissipates, it is the ideal model when
zero, its loads carry the weight, and bad coefficients are refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.presets import preset
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.model import load_model
from mecatrail.simulation.dynamic.resistance import (
    GRAVITY,
    Resistance,
    resistance_force,
    wheel_loads,
)
from mecatrail.simulation.dynamic.start import split_parameters

_TORQUES = {"tau1": 0.02, "tau2": 0.05, "tau3": 0.08, "tau4": 0.1}


def test_loads_carry_each_bodys_weight() -> None:
    train, masses = split_parameters(preset("four-mecanum-trailer"), None)
    loads = wheel_loads(train, masses)
    lead = [loads[w.name] for w in train.bodies[0].wheels]
    trailer = [loads[w.name] for w in train.bodies[1].wheels]
    assert sum(lead) == pytest.approx(masses["m_C"] * GRAVITY, rel=1e-12)
    assert sum(trailer) == pytest.approx(masses["m_S"] * GRAVITY, rel=1e-12)
    assert np.allclose(lead, lead[0])  # symmetric robot, centre of mass at C


def test_zero_resistance_is_the_ideal_model() -> None:
    plain = simulate_dynamics("four-mecanum", _TORQUES, t_end=0.5, dt=0.1)
    zero = simulate_dynamics("four-mecanum", _TORQUES, t_end=0.5, dt=0.1, resistance=Resistance())
    assert np.array_equal(plain.q, zero.q)


def test_resistance_dissipates_and_closes_the_energy_balance() -> None:
    res = Resistance(rolling=0.01, scrub=0.01, roller_damping=1e-5, roller_inertia=1e-6)
    traj = simulate_dynamics("four-mecanum", _TORQUES, t_end=1.0, dt=0.01, resistance=res)
    plain = simulate_dynamics("four-mecanum", _TORQUES, t_end=1.0, dt=0.01)
    loss = traj["D"]
    assert np.all(loss <= 1e-15) and loss.min() < -1e-3
    # T(t) - T(0) = int (P + D) dt (trapezoid on 0.01 s samples: to 1e-4 of the work)
    work = np.trapezoid(traj["P"] + loss, traj.t)
    assert traj["T"][-1] - traj["T"][0] == pytest.approx(work, rel=1e-4)
    assert traj["T"][-1] < 0.97 * plain["T"][-1]  # and it does slow the robot


@pytest.mark.parametrize(
    "change",
    [
        {"rolling": -0.1}, {"roller_radius": 0.0}, {"rollers": 0}, {"scrub": float("nan")},
        {"tread_static": -1.0}, {"tread_stribeck": 0.0},
    ],
)  # fmt: skip
def test_bad_coefficients_are_refused(change: dict[str, float]) -> None:
    name = next(iter(change))
    with pytest.raises(MecatrailError, match=name):
        Resistance(**change)  # type: ignore[arg-type]


def test_the_compiled_backend_refuses_a_resistance() -> None:
    with pytest.raises(MecatrailError, match="resistance"):
        simulate_dynamics(
            "four-mecanum", {"tau1": 0.1}, t_end=0.1, backend="compiled",
            resistance=Resistance(rolling=0.01),
        )  # fmt: skip


def test_tread_scrub_acts_on_conventional_wheels_only() -> None:
    """The robot's Mecanum wheels have no tread: the scrub leaves it alone; the trailer's
    conventional wheels resist its yaw (it dissipates, and the trailer turns less)."""
    res = Resistance(tread_scrub=1.0)
    plain = simulate_dynamics("four-mecanum", _TORQUES, t_end=0.3, dt=0.1)
    robot = simulate_dynamics("four-mecanum", _TORQUES, t_end=0.3, dt=0.1, resistance=res)
    assert np.array_equal(plain.q, robot.q)
    free = simulate_dynamics("four-mecanum-trailer", _TORQUES, t_end=0.5, dt=0.05)
    held = simulate_dynamics("four-mecanum-trailer", _TORQUES, t_end=0.5, dt=0.05, resistance=res)
    assert np.all(held["D"] <= 1e-15) and held["D"].min() < -1e-4

    def turned(traj: object) -> float:
        chi = traj["psi"] + traj["alpha"]  # type: ignore[index]
        return abs(float(chi[-1] - chi[0]))

    assert turned(held) < 0.9 * turned(free)


def test_the_trailers_tread_scrub_closes_the_energy_balance() -> None:
    """With a hitch the tread scrub acts on the trailer's yaw (heading plus hitch angle):
    ``T(t) - T(0) = int (P + D) dt`` still holds (measured 2e-7 of the work at 5 ms samples),
    and the scrub takes a quarter of the work."""
    res = Resistance(tread_scrub=1.0)
    traj = simulate_dynamics("four-mecanum-trailer", _TORQUES, t_end=1.0, dt=0.005, resistance=res)
    loss = np.trapezoid(traj["D"], traj.t)
    work = np.trapezoid(traj["P"], traj.t)
    assert traj["T"][-1] - traj["T"][0] == pytest.approx(work + loss, rel=1e-5)
    assert loss < -0.15 * work


@pytest.mark.slow
def test_the_roller_terms_act_on_a_trailers_rollers_too(tmp_path: Path) -> None:
    """A cart on two Mecanum wheels behind the robot: with hinge damping alone the resistance's
    power is ``D = -sum_i c_r (w_i / rho_i)^2`` over all six wheels, the roller speeds
    ``w_i`` written here again in the world frame (hub velocity from the body's reference
    point and yaw rate, less the hub's rolling, across the roller axis); the cart's two
    wheels take a good part of it (they were left out before)."""
    text = (Path(__file__).parents[1] / "examples" / "four-mecanum-trailer.toml").read_text()
    for wheel, angle in (("theta1", "pi/4"), ("theta2", "-pi/4")):
        text = text.replace(
            f'name = "{wheel}"\nkind = "conventional"',
            f'name = "{wheel}"\nkind = "mecanum"\nroller_angle = "{angle}"',
        )
    rates = '"phi1_dot", "phi2_dot", "phi3_dot"'
    text = text.replace(f"independent = [{rates}]", f'independent = [{rates}, "alpha_dot"]')
    path = tmp_path / "mecanum-cart.toml"
    path.write_text(text)
    damping, depth = 1e-3, 0.3
    res = Resistance(roller_damping=damping, roller_radius=depth)
    traj = simulate_dynamics(str(path), _TORQUES, t_end=0.5, dt=0.05, resistance=res)
    train = traj.train
    values = {symbol(p.name): p.value for p in train.parameters}

    def number(expr: object) -> float:
        return float(sp.sympify(expr).subs(values))

    expected = np.zeros(len(traj.t))
    cart = np.zeros(len(traj.t))
    for k, body in enumerate(train.bodies):
        chi = traj["psi"] + (traj["alpha"] if k else 0.0)
        chi_dot = traj["psi_dot"] + (traj["alpha_dot"] if k else 0.0)
        xd, yd = traj[f"{body.position[0]}_dot"], traj[f"{body.position[1]}_dot"]
        for wheel in body.wheels:
            x, y = number(wheel.position[0]), number(wheel.position[1])
            radius, beta = number(wheel.radius), number(wheel.heading)
            delta = number(wheel.roller_angle)
            # world offset of the hub, and its velocity v = v_ref + chi_dot x r
            ox, oy = np.cos(chi) * x - np.sin(chi) * y, np.sin(chi) * x + np.cos(chi) * y
            vx, vy = xd - chi_dot * oy, yd + chi_dot * ox
            rate = traj[f"{wheel.name}_dot"]
            ex, ey = np.cos(chi + beta), np.sin(chi + beta)
            across = chi + beta + np.pi / 2 + delta
            slip_x, slip_y = vx - radius * rate * ex, vy - radius * rate * ey
            w = np.cos(across) * slip_x + np.sin(across) * slip_y
            term = -damping * (w / (depth * radius)) ** 2
            expected += term
            if k:
                cart += term
    assert np.allclose(traj["D"], expected, rtol=1e-9, atol=1e-12)
    assert np.trapezoid(cart, traj.t) < 0.1 * np.trapezoid(expected, traj.t)


def test_the_tread_scrub_is_static_at_rest_and_sliding_when_turning() -> None:
    """The tread scrub's Stribeck curve, in closed form: the trailer yawing alone at
    ``Omega`` dissipates ``-c_ts sum_i N_i t R_i / 2 (1 + (s_t - 1) e^(-|Omega| / Omega_s))
    sg(Omega) Omega``, ``s_t`` times the sliding moment near rest and the sliding one when
    turning fast."""
    scenario = preset("four-mecanum-trailer")
    train, masses = split_parameters(scenario, None)
    model = load_model(scenario.train, scenario.independent or None)
    res = Resistance(tread_scrub=0.8, tread_static=1.25, tread_stribeck=0.3, yaw_smoothing=1e-4)
    rf = resistance_force(train, masses, model.coordinates, res)
    loads = wheel_loads(train, masses)
    moment = 0.8 * sum(loads[w.name] * 0.5 * 0.03 / 2 for w in train.bodies[1].wheels)
    q = np.zeros(len(model.coordinates))
    for omega in (0.01, 0.3, 3.0, -0.01, -0.3, -3.0):
        qdot = np.zeros(len(model.coordinates))
        qdot[model.coordinates.index("alpha")] = omega
        stribeck = 1 + 0.25 * np.exp(-abs(omega) / 0.3)
        sign = omega / np.hypot(omega, 1e-4)
        expected = -moment * stribeck * sign * omega
        assert rf.force(q, qdot) @ qdot == pytest.approx(expected, rel=1e-12)
    # at rest no moment and no NaN; continuous through zero (no jump at Omega = 0)
    assert np.array_equal(rf.force(q, np.zeros(len(model.coordinates))), np.zeros(len(q)))
    near = []
    for omega in (-1e-9, 1e-9):
        qdot = np.zeros(len(model.coordinates))
        qdot[model.coordinates.index("alpha")] = omega
        near.append(rf.force(q, qdot))
    # sg(1e-9) = 1e-5 with eps = 1e-4: the moment there is 1e-5 of s_t times the sliding one
    assert np.all(np.isfinite(near)) and np.abs(np.array(near)).max() < 2e-5 * moment
    assert np.array_equal(near[0], -near[1])


def test_the_contact_models_tread_scrub_closes_the_energy_balance() -> None:
    """``contact_resistance`` (the Stribeck tread scrub, ``s_t = 1 / 0.95``, ``Omega_s`` =
    0.3 rad/s, smoothing 0.01 rad/s, and the roller terms) on the trailer's ``equal`` plan:
    ``T(t) - T(0) = int (P + D) dt`` to 7e-9 of the work at 1 ms samples (the trapezoid's
    error: 7e-7 at 5 ms), the tread taking 8 % of the work."""
    from mecatrail.validation.dynamics import DYNAMIC_OPTIONS, contact_resistance

    scenario = preset("four-mecanum-trailer")
    res = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    assert res.tread_static > 1.0 and res.yaw_smoothing == 0.01
    torques = dict.fromkeys(_TORQUES, 0.1)
    traj = simulate_dynamics(scenario, torques, t_end=1.0, dt=0.001, resistance=res)
    loss = np.trapezoid(traj["D"], traj.t)
    work = np.trapezoid(traj["P"], traj.t)
    assert np.all(np.isfinite(traj["D"])) and np.all(traj["D"] <= 1e-15)
    assert traj["T"][-1] - traj["T"][0] == pytest.approx(work + loss, rel=1e-7)
    assert loss < -0.05 * work


def _cart_on_rollers(tmp_path: Path, source: str) -> Path:
    """``source`` (an example) with its cart's two conventional wheels made Mecanum."""
    text = (Path(__file__).parents[1] / "examples" / f"{source}.toml").read_text()
    for wheel, angle in (("theta1", "pi/4"), ("theta2", "-pi/4")):
        assert f'name = "{wheel}"\nkind = "conventional"' in text
        text = text.replace(
            f'name = "{wheel}"\nkind = "conventional"',
            f'name = "{wheel}"\nkind = "mecanum"\nroller_angle = "{angle}"',
        )
    path = tmp_path / f"{source}-rollers.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("source", ["four-mecanum-trailer", "differential-trailer"])
def test_contact_resistance_takes_each_wheels_own_roller_inertia(
    tmp_path: Path, source: str
) -> None:
    """A cart on Mecanum wheels of its own radius (``R_S`` = 0.03 m, the robot's 0.05 m),
    behind a Mecanum robot and behind a differential one: the contact model's rollers are
    ``m_r (d R_i)^2 / 2 + J_arm`` on each wheel (the generator's), so with only wheel ``i``
    turning at ``phi_dot`` the resistance's power is, in closed form,
    ``-(c_r + n_r J_r,i |phi_dot| / 2 pi) (sin(delta) phi_dot / d)^2``. Before, every wheel
    took the lead's first roller wheel's radius, and a lead without rollers none at all."""
    from mecatrail.model.tomlreader import read
    from mecatrail.validation.dynamics import DYNAMIC_OPTIONS as options
    from mecatrail.validation.dynamics import contact_resistance
    from mecatrail.validation.mjcf import ROLLER_HINGE

    scenario = read(_cart_on_rollers(tmp_path, source))
    train, masses = split_parameters(scenario, None)
    res = contact_resistance(train, options)
    # the coordinates the force reads (no need to derive the dynamics for them)
    coordinates = tuple(
        dict.fromkeys([
            *(c for body in train.bodies for c in body.position), train.bodies[0].heading,
            *(h.angle for h in train.hitches), *(w.name for b in train.bodies for w in b.wheels),
        ])
    )  # fmt: skip
    values = {symbol(p.name): p.value for p in train.parameters}
    rf = resistance_force(train, masses, coordinates, res)
    checked = 0
    for body in train.bodies:
        for wheel in body.wheels:
            if wheel.kind.value == "conventional":
                continue
            radius = float(sp.sympify(wheel.radius).subs(values))
            delta = float(sp.sympify(wheel.roller_angle).subs(values))
            spin = options.mass_roller * (options.roller_depth * radius) ** 2 / 2
            inertia = spin + ROLLER_HINGE[1]
            rate = 2.0
            qdot = np.zeros(len(coordinates))
            qdot[coordinates.index(wheel.name)] = rate
            viscous = ROLLER_HINGE[0] + options.rollers * inertia * rate / (2 * np.pi)
            expected = -viscous * (np.sin(delta) * rate / options.roller_depth) ** 2
            q = np.zeros(len(coordinates))
            assert rf.force(q, qdot) @ qdot == pytest.approx(expected, rel=1e-9), wheel.name
            checked += 1
    assert checked == (6 if source == "four-mecanum-trailer" else 2)


@pytest.mark.parametrize(
    "change", [{"tread_static": np.float64(-1.0)}, {"tread_stribeck": np.float64(0.0)}]
)
def test_a_bad_coefficients_message_shows_a_plain_number(change: dict[str, float]) -> None:
    (name, value), = change.items()
    with pytest.raises(MecatrailError, match=name) as info:
        Resistance(**change)  # type: ignore[arg-type]
    assert f"{name}: {float(value)!r} is not" in str(info.value)
    assert "np.float64" not in str(info.value)


@pytest.mark.parametrize("name", ["tread_static", "roller_mass", "tread_stribeck"])
def test_a_bool_is_not_a_coefficient(name: str) -> None:
    with pytest.raises(MecatrailError, match=name):
        Resistance(**{name: True})  # type: ignore[arg-type]
