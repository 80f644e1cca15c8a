"""The optional rolling and roller resistance of the ideal dynamics
(:mod:`mecatrail.simulation.dynamic.resistance`): it dissipates, it is the ideal model when
zero, its loads carry the weight, and bad coefficients are refused."""

from __future__ import annotations

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.resistance import GRAVITY, Resistance, wheel_loads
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
    "change", [{"rolling": -0.1}, {"roller_radius": 0.0}, {"rollers": 0}, {"scrub": float("nan")}]
)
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
