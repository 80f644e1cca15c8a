"""Trains beyond the paper whose derivation used to swell (issue 14, part 3): their analysis
answers and their ``G`` against independent checks.

* the kiwi Mecanum robot (three wheels 120 degrees apart, ``sqrt(3)`` in the positions,
  roller angle ``delta`` symbolic), a six-wheel Mecanum robot and a three-trailer train,
  from ``examples/``;
* ``G`` against the rolling law written anew in NumPy (each wheel's contact velocity along
  its roller axis equals ``R phi_dot cos(delta)``; an off-axle trailer's axle has no lateral
  velocity), at random configurations and random roller angles;
* ``A G = 0``, the numerical rank of ``A``, the counts from the structure (DOF, integrals);
* a wrong model (a wheel heading off by a little) fails the NumPy check.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.kinematics import solve, solve_uncached
from mecatrail.analysis.liealgebra import RankUncertainWarning
from mecatrail.analysis.rank import evaluate_at, numeric_rank
from mecatrail.analysis.report import analyze
from mecatrail.core.symbols import symbol
from mecatrail.io.trainfile import read
from mecatrail.model.geometry import Body, Train
from mecatrail.model.scenario import Scenario

EXAMPLES = Path(__file__).parent.parent / "examples"
TOL = 1e-10


def _scenario(name: str) -> Scenario:
    return read(EXAMPLES / f"{name}.toml")


def _number(expr: sp.Expr, values: dict[sp.Symbol, float]) -> float:
    return float(sp.sympify(expr).xreplace(values))


def _wheel_rows(body: Body, values: dict[sp.Symbol, float]) -> tuple[np.ndarray, np.ndarray]:
    r"""The rolling law of each wheel of ``body``, in NumPy: the contact point's velocity
    :math:`v + \omega \times p` along the roller axis :math:`e(\beta + \delta)` equals
    :math:`R\dot\varphi\cos\delta`. Returns ``M`` (rows x 3, acting on the body-frame twist)
    and ``c`` (``R cos(delta)`` per wheel)."""
    rows, c = [], []
    for wheel in body.wheels:
        px, py = (_number(e, values) for e in wheel.position)
        axis = _number(wheel.heading, values) + _number(wheel.roller_angle, values)
        g = np.array([np.cos(axis), np.sin(axis)])
        rows.append([g[0], g[1], -py * g[0] + px * g[1]])
        c.append(_number(wheel.radius, values) * np.cos(_number(wheel.roller_angle, values)))
    return np.array(rows), np.array(c)


def _lead_rates(
    train: Train, values: dict[sp.Symbol, float], q: dict[str, float], u: dict[str, float]
) -> tuple[np.ndarray, float, dict[str, float]]:
    """World velocity of the lead body, its yaw rate and all its wheel rates from the first
    three wheel rates ``u`` (the rest follow from the twist)."""
    m, c = _wheel_rows(train.bodies[0], values)
    names = [w.name for w in train.bodies[0].wheels]
    given = [names.index(n.removesuffix("_dot")) for n in u]
    twist = np.linalg.solve(m[given], c[given] * np.array(list(u.values())))
    psi = q[train.bodies[0].heading]
    rotation = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
    wheels = dict(zip(names, m @ twist / c, strict=True))
    return rotation @ twist[:2], float(twist[2]), wheels


def _expected(
    train: Train, values: dict[sp.Symbol, float], q: dict[str, float], u: dict[str, float]
) -> dict[str, float]:
    r"""Every rate of a train of a Mecanum lead body and off-axle trailers, from the laws in
    NumPy: the hitch point :math:`Q = C - b_C e(\theta)` moves with
    :math:`v_Q = v_C - b_C\omega\,n(\theta)`; the trailer's axle :math:`S = Q - b_S e(\chi)`
    has no lateral velocity, so :math:`\dot\chi = v_Q\cdot n(\chi) / b_S`."""
    velocity, omega, wheels = _lead_rates(train, values, q, u)
    rates = {"psi": omega} | wheels
    front = train.bodies[0]
    rates |= dict(zip(front.position, velocity, strict=True))
    heading = q[front.heading]
    for hitch, body in zip(train.hitches, train.bodies[1:], strict=True):
        normal = np.array([-np.sin(heading), np.cos(heading)])
        v_q = velocity - _number(hitch.b_front, values) * omega * normal
        chi = heading + q[hitch.angle]
        n_chi = np.array([-np.sin(chi), np.cos(chi)])
        chi_dot = float(v_q @ n_chi) / _number(hitch.b_rear, values)
        velocity = v_q - _number(hitch.b_rear, values) * chi_dot * n_chi
        rates[hitch.angle] = chi_dot - omega
        rates |= dict(zip(body.position, velocity, strict=True))
        m, c = _wheel_rows(body, values)
        e_chi = np.array([np.cos(chi), np.sin(chi)])
        twist = np.array([velocity @ e_chi, velocity @ n_chi, chi_dot])
        for wheel, row, ci in zip(body.wheels, m, c, strict=True):
            if ci != 0:
                rates[wheel.name] = float(row @ twist) / ci
        heading, omega = chi, chi_dot
    return rates


def _check_g(train: Train, seed: int, roller: float | None = None) -> float:
    """Largest difference between ``G u`` and the NumPy laws at a random configuration."""
    kin = solve(train)
    rng = np.random.default_rng(seed)
    values = {symbol(p.name): p.value for p in train.parameters}
    if roller is not None:
        values[symbol("delta")] = roller
    q = {str(c): float(rng.uniform(-np.pi, np.pi)) for c in kin.coordinates}
    u = {str(v): float(rng.uniform(-3, 3)) for v in kin.independent}
    point = values | {symbol(k): v for k, v in q.items()}
    (g,) = evaluate_at(kin.G.xreplace(values), [point])
    got = dict(zip((str(c) for c in kin.coordinates), g @ np.array(list(u.values())), strict=True))
    want = _expected(train, values, q, u)
    assert set(want) == set(got)
    return max(abs(got[k] - want[k]) / max(1.0, abs(want[k])) for k in want)


@pytest.mark.parametrize(
    "name",
    ["kiwi-mecanum", "six-mecanum", pytest.param("three-trailer", marks=pytest.mark.slow)],
)
def test_g_agrees_with_the_laws_in_numpy(name: str) -> None:
    train = _scenario(name).train
    for seed in range(4):
        assert _check_g(train, seed) < TOL
    if name != "three-trailer":  # delta is symbolic in G: any roller angle
        for seed, roller in enumerate((0.3, 0.6, 1.1)):
            assert _check_g(train, 10 + seed, roller) < TOL


def test_a_wrong_model_fails_the_numpy_check() -> None:
    train = _scenario("kiwi-mecanum").train
    body = train.bodies[0]
    wheel = body.wheels[1]
    wrong = Train(
        (
            Body(
                body.name,
                body.heading,
                (
                    body.wheels[0],
                    type(wheel)(
                        wheel.name,
                        wheel.kind,
                        wheel.position,
                        wheel.radius,
                        wheel.roller_angle,
                        wheel.heading + sp.Rational(1, 50),
                    ),
                    body.wheels[2],
                ),
            ),
        ),
        (),
        train.parameters,
        train.name,
    )
    kin = solve_uncached(wrong)
    values = {symbol(p.name): p.value for p in train.parameters}
    rng = np.random.default_rng(0)
    q = {str(c): float(rng.uniform(-np.pi, np.pi)) for c in kin.coordinates}
    u = {str(v): float(rng.uniform(-3, 3)) for v in kin.independent}
    point = values | {symbol(k): v for k, v in q.items()}
    (g,) = evaluate_at(kin.G.xreplace(values), [point])
    got = g @ np.array(list(u.values()))
    want = _expected(train, values, q, u)  # the true geometry
    assert max(abs(got[i] - want[str(c)]) for i, c in enumerate(kin.coordinates)) > 1e-4


@pytest.mark.parametrize(
    ("name", "counts"),
    [
        # n, equations, dof, holonomic: psi from the three wheel angles
        ("kiwi-mecanum", (6, 3, 3, 1)),
        # three wheel angles follow from the other three, psi from the wheel angles
        ("six-mecanum", (9, 6, 3, 4)),
        # per trailer its position (2) and heading (1); psi and phi4 from the wheels
        pytest.param("three-trailer", (22, 19, 3, 11), marks=pytest.mark.slow),
    ],
)
def test_analysis_counts(name: str, counts: tuple[int, int, int, int]) -> None:
    scenario = _scenario(name)
    three = name == "three-trailer"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = analyze(scenario.train, scenario.drives or None)
    said = [str(w.message) for w in caught if issubclass(w.category, RankUncertainWarning)]
    # three carts: the closure rank composed along the chain, proved an upper bound only
    assert len(said) == three and all("is an upper bound: composed" in m for m in said)
    n, equations, dof, holonomic = counts
    assert (len(result.coordinates), result.equations, result.dof) == (n, equations, dof)
    assert (result.rank_certain, result.rank_bound) == ((False, "upper") if three else (True, ""))
    assert (result.holonomic, result.nonholonomic) == (holonomic, equations - holonomic)
    assert len(result.integrals) == holonomic
    # the numerical rank of A at a random point, from the expanded Pfaffian
    kin = solve(scenario.train, scenario.drives or None)
    rng = np.random.default_rng(3)
    point = {symbol(p.name): p.value for p in scenario.train.parameters} | {
        c: float(rng.uniform(-np.pi, np.pi)) for c in kin.coordinates
    }
    a, g = (
        evaluate_at(kin.constraints.expanded_pfaffian, [point])[0],
        evaluate_at(kin.G, [point])[0],
    )
    assert numeric_rank(a) == equations
    assert np.abs(a @ g).max() < 1e-12 * max(1.0, np.abs(a).max() * np.abs(g).max())
    if name == "three-trailer":  # the search is capped: it must say so, not answer no
        assert result.chaplygin is None and result.chaplygin_reason.startswith("undetermined")
    else:
        assert result.chaplygin is True


def test_kiwi_yaw_integral_is_the_mean_of_the_wheel_angles() -> None:
    r"""For the kiwi robot :math:`\psi = \frac{R_C}{3 r_C}(\varphi_1+\varphi_2+\varphi_3) + c`,
    whatever ``delta``: the yaw rows of the three wheels summed (their roller axes' moment
    arms all equal ``r_C cos(delta)``)."""
    result = analyze(_scenario("kiwi-mecanum").train)
    (integral,) = result.integrals
    r_c, big_r = symbol("r_C"), symbol("R_C")
    phis = [symbol(f"phi{k}") for k in (1, 2, 3)]
    expected = big_r * sum(phis) / (3 * r_c)
    constant = sp.expand(integral.solution - expected)
    assert str(integral.solved_for) == "psi"
    assert not constant.free_symbols & {*phis, r_c, big_r}
