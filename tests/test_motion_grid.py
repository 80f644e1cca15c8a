"""A plan does not depend on which times were asked for (issue 20, items 1, 4 and 11):
headings and wheel angles at a coarse ``dt`` equal those of a fine one, the wheel angles
equal an independent integral of the wheel rates, and the work is bounded."""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Callable
from functools import lru_cache

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from constraint_check import residuals
from mecatrail.analysis.body import body_map
from mecatrail.core.errors import MecatrailError
from mecatrail.model.source import as_train
from mecatrail.motion.follow import follow

FOUR = "four-mecanum-trailer"
#: A circle of 0.3 m at 0.5 m/s: the trailer turns 1.67 rad in each second.
CIRCLE = {"x_S": "0.3*sin(5/3*t)", "y_S": "0.3*(1 - cos(5/3*t))"}


def _common(coarse: np.ndarray, step: float) -> np.ndarray:
    """Indices of the coarse sample times in a plan sampled every ``step``."""
    return np.round(coarse / step).astype(int)


@pytest.mark.parametrize("source", [FOUR, "differential-trailer"])
def test_a_coarse_plan_equals_the_fine_plan_at_its_times(source: str) -> None:
    fine = follow(source, CIRCLE, t_end=8.0, dt=0.01)
    coarse = follow(source, CIRCLE, t_end=8.0, dt=1.0)
    index = _common(coarse.t, 0.01)
    np.testing.assert_allclose(coarse.t, fine.t[index], atol=1e-12)
    np.testing.assert_allclose(coarse.q, fine.q[index], atol=1e-9)  # wheel angles too
    np.testing.assert_allclose(coarse.qdot, fine.qdot[index], atol=1e-9)
    # every sample moves along its trailer heading, which is the circle's tangent 5/3 t
    for plan in (coarse, fine):
        chi = plan["chi"]
        along = np.cos(chi) * plan["x_S_dot"] + np.sin(chi) * plan["y_S_dot"]
        assert np.all(along > 0.49)  # 0.5 m/s
        np.testing.assert_allclose(np.cos(chi - 5 / 3 * plan.t), 1.0, atol=1e-12)
        assert max(residuals(plan)) <= 1e-8


@lru_cache(maxsize=1)
def _hand() -> tuple[Callable[[float], list[float]], object]:
    """The lead's velocity, heading and turn rate on ``LANE`` in closed form (alpha = 0, so
    psi = chi = atan2(y', x') and the robot's centre C = S + (b_S + b_C) e(chi)), and its
    wheel rows."""
    train = as_train(FOUR)
    values = train.parameter_values
    ts = sp.Symbol("t")
    x, y = 0.3 * ts, 0.5 * sp.sin(0.8 * ts)
    chi = sp.atan2(sp.diff(y, ts), sp.diff(x, ts))
    reach = values["b_S"] + values["b_C"]
    cx, cy = x + reach * sp.cos(chi), y + reach * sp.sin(chi)
    f = sp.lambdify(ts, [sp.diff(cx, ts), sp.diff(cy, ts), chi, sp.diff(chi, ts)], "math")
    return f, body_map(train, 0)


def _wheel_rates_by_hand(t: float) -> np.ndarray:
    """The four Mecanum wheel rates of four-mecanum-trailer on ``LANE`` at time ``t``, from
    the closed form of :func:`_hand`, through the derived wheel rows."""
    f, rows = _hand()
    vx, vy, psi, omega = f(t)
    c, s = math.cos(psi), math.sin(psi)
    twist = [c * vx + s * vy, -s * vx + c * vy, omega]
    return np.asarray(rows.wheel_rates(twist))  # type: ignore[attr-defined]


LANE = {"x_S": "0.3*t", "y_S": "0.5*sin(0.8*t)"}


def test_wheel_angles_are_the_integral_of_the_rates_whatever_dt() -> None:
    fine = follow(FOUR, LANE, t_end=20.0, dt=0.001)
    coarse = follow(FOUR, LANE, t_end=20.0, dt=2.5)
    index = _common(coarse.t, 0.001)
    wheels = [w.name for w in coarse.train.wheels]
    assert np.abs(fine["phi1"]).max() > 150  # the wheels turn many times
    for name in wheels:
        np.testing.assert_allclose(coarse[name], fine[name][index], atol=1e-6, rtol=0)
    # the wheel angles against an integral of rates derived by hand (scipy quad)
    for t_end in (7.5, 20.0):
        k = int(np.argmin(np.abs(coarse.t - t_end)))
        for j in range(4):
            exact, _ = quad(lambda t, j=j: _wheel_rates_by_hand(t)[j], 0.0, t_end,
                            limit=400, epsabs=1e-11, epsrel=1e-12)  # fmt: skip
            assert abs(coarse[f"phi{j + 1}"][k] - exact) <= 1e-7
    # and the rates themselves agree with the hand derivation
    for k in (1, 4, 7):
        t = float(coarse.t[k])
        rates = [coarse[f"phi{j + 1}_dot"][k] for j in range(4)]
        np.testing.assert_allclose(rates, _wheel_rates_by_hand(t), atol=1e-9)


def test_a_long_curvy_horizon_is_refused_with_the_reason() -> None:
    with pytest.raises(MecatrailError, match=r"more than 200,000 internal samples over 100000 s"):
        follow("differential-trailer", {"x_S": "0.3*t", "y_S": "0.5*sin(0.4*t)"},
               t_end=1e5, dt=100.0)  # fmt: skip


def test_too_many_samples_are_refused_before_any_work() -> None:
    with pytest.raises(MecatrailError, match=r"dt: 1e-05 s gives 10,000,001 samples.*at most"):
        follow(FOUR, {"x_S": "0.3*t", "y_S": "0"}, t_end=100.0, dt=1e-5)


_LONG = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (3_000_000_000, 3_000_000_000))
import numpy as np
from mecatrail.motion.follow import follow
plan = follow("differential-trailer", {"x_S": "0.3*t", "y_S": "0"}, t_end=1e5, dt=100.0)
print(plan.t.size, float(np.abs(plan["x_S"] - 0.3 * plan.t).max()),
      float(np.abs(plan["x_C"] - 0.3 * plan.t - 0.22).max()))
"""


@pytest.mark.slow
def test_a_long_straight_horizon_works_in_bounded_memory() -> None:
    # 1e5 s in 3 GB of address space (the fixed 0.005 s grid needed 20 million samples)
    done = subprocess.run([sys.executable, "-c", _LONG], capture_output=True, text=True,
                          check=False)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    size, on_path, lead = done.stdout.split()
    assert int(size) == 1001 and float(on_path) <= 1e-9 and float(lead) <= 1e-9  # b_S + b_C


@pytest.mark.parametrize("b_C", [1e-4, 1e-6, 1e-9])
def test_a_hitch_nearly_on_the_axle_finishes_and_keeps_the_constraints(b_C: float) -> None:
    path = {"x_S": "0.3*t", "y_S": "0.5*sin(0.4*t)"}
    plan = follow("differential-trailer", path, t_end=10.0, dt=0.05, parameters={"b_C": b_C})
    assert not plan.info["flatness"].startswith("flat")  # the stiff hitch ODE, integrated
    assert max(residuals(plan)) <= 1e-8
    # b_C -> 0 is the on-axle train (flat: the lead's heading is that of the joint's
    # velocity); the off-axle plan tends to it linearly in b_C, rates included
    on_axle = follow("differential-trailer", path, t_end=10.0, dt=0.05, parameters={"b_C": 1e-13})
    assert on_axle.info["flatness"].startswith("flat")
    assert np.abs(plan["alpha"] - on_axle["alpha"]).max() <= 20 * b_C
    assert np.abs(plan["psi_dot"] - on_axle["psi_dot"]).max() <= 2e-5 + 20 * b_C
    assert np.abs(plan["phi1_dot"] - on_axle["phi1_dot"]).max() <= 1e-4 + 200 * b_C
