"""The reduced integration (issue 14, part 1): integrate what the integrals leave free.

Checks: the split of the coordinates (general, from the integrals); the reduced kernel against
the full integration on every preset (batch, single compiled run, sweep), with 30-degree
rollers and on a three-trailer train; the SE(2) exponential near omega = 0 against its
quadrature; the recoveries along a trajectory with inputs that vary in time; and that a
wrong integral constant breaks the agreement.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from batch_draws import mixed_error, random_draws
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.reduction import reduce_kinematics
from mecatrail.model import parts
from mecatrail.model.presets import PRESETS, Scenario, preset
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.loader import load_kernel
from mecatrail.simulation.compiled.twist import se2_position
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.sweep import run_chunks

TOL = 1e-9


def test_figs_8_to_10_leave_the_hitch_angle_and_one_trailer_wheel() -> None:
    kin = solve(preset("four-mecanum-trailer").train, ("phi1_dot", "phi2_dot", "phi3_dot"))
    plan = reduce_kinematics(kin)
    assert [str(s) for s in plan.integrated] == ["alpha", "theta1"]
    assert [str(s) for s in plan.linear] == ["phi1", "phi2", "phi3"]
    assert [(str(p.x), str(p.y)) for p in plan.poses] == [("x_C", "y_C")]
    assert {str(r.coordinate) for r in plan.recovered} == {"psi", "phi4", "x_S", "y_S", "theta2"}
    # inputs that vary in time: no closed form, the integrals still recover five coordinates
    varying = reduce_kinematics(kin, constant_inputs=False)
    assert not varying.linear and not varying.poses
    assert len(varying.recovered) == 5 and len(varying.integrated) == 7


@pytest.mark.parametrize("name", list(PRESETS))
def test_reduced_batch_equals_the_full_integration(name: str) -> None:
    scenario = preset(name)
    draws = random_draws(scenario, 40, 3)
    t = np.linspace(0.0, scenario.t_end, 11)
    reduced = simulate_batch(scenario, **draws, t_eval=t)  # type: ignore[arg-type]
    full = simulate_batch(scenario, **draws, t_eval=t, reduce=False)  # type: ignore[arg-type]
    assert reduced.ok.all() and full.ok.all()
    assert mixed_error(reduced.q, full.q) <= TOL
    assert mixed_error(reduced.q_end, full.q_end) <= TOL
    # fewer coordinates integrated, never more
    small = load_kernel(scenario.train, scenario.drives or None)
    big = load_kernel(scenario.train, scenario.drives or None, reduce=False)
    assert small.layout[1] < big.layout[1]


def test_thirty_degree_rollers_and_the_compiled_single_run() -> None:
    scenario = preset("four-mecanum-trailer")
    delta = {"delta": math.pi / 6}
    a = simulate(scenario, backend="compiled", parameters=delta, dt=0.5)
    b = simulate(scenario, backend="compiled", parameters=delta, dt=0.5, reduce=False)
    c = simulate(scenario, parameters=delta, dt=0.5, rtol=1e-12, atol=1e-14)
    for name in a.train.coordinates:
        assert mixed_error(a[name], b[name]) <= TOL, name
        assert mixed_error(a[name], c[name]) <= TOL, name


def test_reduced_sweep_equals_the_full_one() -> None:
    ranges = {"b_S": (0.08, 0.16), "phi1_dot": (2.0, 8.0), "alpha": (1.0, 2.0)}
    chunks = [
        list(run_chunks("four-mecanum-trailer", 60, ranges, seed=5, reduce=r))
        for r in (True, False)
    ]
    for one, other in zip(*chunks, strict=True):
        for name, column in one.columns.items():
            assert mixed_error(column, other.columns[name]) <= TOL, name


def three_trailer_scenario() -> Scenario:
    """Three trailers behind a four-wheel robot with 30-degree rollers (as in test_analysis)."""
    values = {"R_C": 0.06, "rho": 0.2, "l_C": 0.18, "delta": math.pi / 6, "b_C": 0.3}
    for k in (1, 2, 3):
        values |= {f"l_S{k}": 0.1 + 0.01 * k, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    values |= {"b_T2": 0.12, "b_T3": 0.1}
    train = parts.train(parts.four_mecanum(), parts.trailers(3), values, "tug-three-carts")
    drives = ("phi1_dot", "phi2_dot", "phi3_dot")
    inputs = (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0))
    initial = (("alpha1", 0.4), ("alpha2", -0.3), ("alpha3", 0.2))
    return Scenario(train, drives, inputs, initial, 10.0, "three trailers, 30-degree rollers")


@pytest.mark.slow
def test_three_trailers() -> None:
    scenario = three_trailer_scenario()
    kin = solve(scenario.train, scenario.drives)
    plan = reduce_kinematics(kin)
    # each trailer keeps its hitch angle and one wheel angle
    assert sorted(map(str, plan.integrated)) == sorted(
        [f"alpha{k}" for k in (1, 2, 3)] + [f"theta{k}_1" for k in (1, 2, 3)]
    )
    draws = random_draws(scenario, 20, 4)
    t = np.linspace(0.0, scenario.t_end, 6)
    reduced = simulate_batch(scenario, **draws, t_eval=t)  # type: ignore[arg-type]
    full = simulate_batch(scenario, **draws, t_eval=t, reduce=False)  # type: ignore[arg-type]
    assert reduced.ok.all() and full.ok.all()
    assert mixed_error(reduced.q, full.q) <= TOL


@pytest.mark.parametrize("omega", [0.0, 1e-14, 1e-9, 1e-3, 0.0999, 0.1001, 0.7, -3.0])
def test_se2_exponential_against_quadrature(omega: float) -> None:
    """x(t) = x0 + int_0^t R(h0 + omega s) V ds, on both sides of the series switch."""
    x0, y0, h0, v_xi, v_eta, t = 0.3, -0.2, 0.9, 1.7, -0.6, 1.0
    x, y = se2_position(x0, y0, h0, v_xi, v_eta, omega, t)

    def vx(s: float) -> float:
        h = h0 + omega * s
        return math.cos(h) * v_xi - math.sin(h) * v_eta

    def vy(s: float) -> float:
        h = h0 + omega * s
        return math.sin(h) * v_xi + math.cos(h) * v_eta

    assert abs(x - x0 - quad(vx, 0, t, epsabs=1e-15)[0]) < 1e-14
    assert abs(y - y0 - quad(vy, 0, t, epsabs=1e-15)[0]) < 1e-14
    assert math.isfinite(x) and math.isfinite(y)


def test_recoveries_hold_with_inputs_that_vary_in_time() -> None:
    """Along a full SciPy integration with u(t), every recovered coordinate equals its
    recovery plus the constant from t = 0; a perturbed recovery fails the same check."""
    scenario = preset("four-mecanum-trailer")
    kin = solve(scenario.train, scenario.independent)
    plan = reduce_kinematics(kin, constant_inputs=False)
    inputs = {"phi1_dot": "5 + 3*sin(2*t)", "phi2_dot": "10*cos(t)", "phi3_dot": "15 - t"}
    traj = simulate(scenario, inputs, dt=0.05, rtol=1e-12, atol=1e-14)
    values = dict(scenario.train.parameter_values)
    q = {str(s): traj[str(s)] for s in kin.coordinates}
    for rec in plan.recovered:
        expr = rec.expr.subs({sp.Symbol(k, real=True): v for k, v in values.items()})
        expr = expr.subs({s: v for s in expr.free_symbols if (v := values.get(str(s)))})
        symbols = sorted(expr.free_symbols, key=str)
        f = sp.lambdify(symbols, expr, "numpy")
        rho = np.asarray(f(*(q[str(s)] for s in symbols))) * np.ones_like(traj.t)
        residual = q[str(rec.coordinate)] - rho - (q[str(rec.coordinate)][0] - rho[0])
        assert np.max(np.abs(residual)) < TOL, rec.coordinate
        if rec.coordinate == symbols[0] or not symbols:  # pragma: no cover - never here
            continue
        wrong = rho * (1 + 1e-6) + 1e-6 * q[str(symbols[0])]
        bad = q[str(rec.coordinate)] - wrong - (q[str(rec.coordinate)][0] - wrong[0])
        assert np.max(np.abs(bad)) > 100 * TOL, rec.coordinate


def test_a_wrong_integral_constant_breaks_the_agreement() -> None:
    """Run the kernel's own steps with one integral constant off by 1e-4: the recovered
    coordinate is off by as much, far beyond the tolerance the tests above hold."""
    scenario = preset("four-mecanum-trailer")
    kernel = load_kernel(scenario.train, scenario.independent)
    full = simulate_batch(scenario, reduce=False)
    m = kernel.module
    p = np.array([scenario.train.parameter_values[n] for n in kernel.parameters])
    u = np.array([dict(scenario.inputs)[n] for n in kernel.independent])
    start = {n: 0.0 for n in kernel.coordinates} | dict(scenario.initial)
    q0 = np.array([start[n] for n in kernel.coordinates])
    n_const = int(kernel.layout[0])
    errors = []
    for offset in (0.0, 1e-4):
        q, c = q0.copy(), np.empty(n_const)
        m.prepare(p, u, c)
        m.close(q, p)
        m.anchor(q, p, c)
        c[n_const - 1] += offset  # the constant of the last recovered coordinate
        out, q_max = np.empty((0, q.size)), np.empty(q.size)
        status, _, _ = m.integrate(
            kernel.layout, q, p, c, scenario.t_end, np.zeros(0), 1e-10, 1e-12, 2.0,
            100_000, out, q_max,
        )  # fmt: skip
        assert status == 0
        errors.append(mixed_error(q, full.q_end[0]))
    assert errors[0] <= TOL
    assert errors[1] > 100 * TOL


@pytest.mark.parametrize("name", ["four-mecanum-trailer", "two-mecanum-trailer", "differential"])
def test_reduced_scipy_integration_with_inputs_that_vary_in_time(name: str) -> None:
    """backend scipy, u(t): the integrals still recover what they fix; same trajectory."""
    scenario = preset(name)
    inputs = {k: f"{v} + 3*sin(2*t) - 0.5*t" for k, v in scenario.inputs}
    options = {"dt": 0.1, "rtol": 1e-12, "atol": 1e-14}
    reduced = simulate(scenario, inputs, reduce=True, **options)  # type: ignore[arg-type]
    full = simulate(scenario, inputs, reduce=False, **options)  # type: ignore[arg-type]
    assert reduced.info["integrated"] < len(reduced.train.coordinates)
    for coordinate in reduced.train.coordinates:
        assert mixed_error(reduced[coordinate], full[coordinate]) <= TOL, coordinate


def test_the_kernel_key_covers_the_reduction_sources() -> None:
    """A change to the reduction, its generator, the SE(2) exponential or the template
    gives a new kernel key (the key hashes these files), and reduce=False has its own."""
    from mecatrail.core.cache import source_files
    from mecatrail.simulation.compiled import loader as kernel_module

    names = {p.as_posix().split("mecatrail/")[-1] for p in source_files(kernel_module._SOURCES)}
    for module in (
        "analysis/reduction.py", "analysis/integrals.py", "numeric/kernel.py",
        "simulation/compiled/twist.py", "simulation/compiled/dop853.py",
    ):  # fmt: skip
        assert module in names, module
    train = preset("four-mecanum-trailer").train
    assert kernel_module.train_key(train, None) != kernel_module.train_key(train, None, False)
