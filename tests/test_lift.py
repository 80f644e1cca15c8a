"""The unit-circle lift of the compiled kernel (issue 14): ``cos`` and ``sin`` of the angles
the right-hand side uses are integrated beside them, so no stage evaluates a sine.

Checks: lifted, unlifted and full (unreduced) integration agree to 1e-9 on every preset, with
30-degree rollers and on a three-trailer train; the lifted right-hand side keeps
``c^2 + s^2 = 1`` and ``c = cos(theta)`` along a long run (a residual check, integrated
independently by SciPy); the lift is general (the angles come from the monomials, not from
a preset); and a wrong initial ``c, s`` breaks the agreement.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from batch_draws import mixed_error, random_draws
from mecatrail.model import parts
from mecatrail.model.presets import PRESETS, Scenario, preset
from mecatrail.simulation.compiled.arguments import outputs, settings
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.loader import FastKernel, load_kernel
from mecatrail.simulation.compiled.paths import Compiled

TOL = 1e-9


def _lifted(kernel: FastKernel) -> int:
    return int(kernel.layout[-1])


def _three_ways(scenario: Scenario, n: int, seed: int, samples: int) -> None:
    draws = random_draws(scenario, n, seed)
    t = np.linspace(0.0, scenario.t_end, samples)
    runs = [
        simulate_batch(scenario, **draws, t_eval=t, **options)  # type: ignore[arg-type]
        for options in ({}, {"options": Compiled(lift=False)}, {"reduce": False})
    ]
    for run in runs:
        assert run.ok.all()
    for other in runs[1:]:
        assert mixed_error(runs[0].q, other.q) <= TOL
        assert mixed_error(runs[0].q_end, other.q_end) <= TOL


@pytest.mark.parametrize("name", list(PRESETS))
def test_lifted_unlifted_and_full_integration_agree(name: str) -> None:
    scenario = preset(name)
    _three_ways(scenario, 30, 7, 11)
    lifted = load_kernel(scenario.train, scenario.drives or None)
    plain = load_kernel(scenario.train, scenario.drives or None, lift=False)
    assert _lifted(plain) == 0
    # no step guard by default for the reduced, lifted kernel only (numeric.kernel says why)
    assert lifted.guard == 0.0 and plain.guard > 0.0
    assert load_kernel(scenario.train, scenario.drives or None, reduce=False).guard > 0.0
    # the reduced kernel lifts exactly the integrated angles whose sine/cosine it takes
    assert _lifted(lifted) <= len(lifted.guarded)
    if "trailer" in name:
        assert _lifted(lifted) >= 1  # the hitch angle


def test_thirty_degree_rollers() -> None:
    four = preset("four-mecanum-trailer")
    rollers = Scenario(
        four.train.with_parameters({"delta": math.pi / 6}), four.independent, four.inputs,
        four.initial, four.t_end, "30-degree rollers",
    )  # fmt: skip
    _three_ways(rollers, 30, 8, 6)


@pytest.mark.slow
def test_three_trailers() -> None:
    values = {"R_C": 0.06, "rho": 0.2, "l_C": 0.18, "delta": math.pi / 6, "b_C": 0.3}
    for k in (1, 2, 3):
        values |= {f"l_S{k}": 0.1 + 0.01 * k, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    values |= {"b_T2": 0.12, "b_T3": 0.1}
    train = parts.train(parts.four_mecanum(), parts.trailers(3), values, "tug-three-carts")
    drives = ("phi1_dot", "phi2_dot", "phi3_dot")
    scenario = Scenario(
        train, drives, (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
        (("alpha1", 0.4), ("alpha2", -0.3), ("alpha3", 0.2)), 10.0, "three trailers",
    )  # fmt: skip
    kernel = load_kernel(train, drives)
    assert _lifted(kernel) == 3  # the three hitch angles, found from the monomials
    _three_ways(scenario, 12, 9, 6)


def _arrays(kernel: FastKernel, scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    p = np.array([scenario.train.parameter_values[n] for n in kernel.parameters])
    u = np.array([dict(scenario.inputs)[n] for n in kernel.independent])
    c = np.empty(int(kernel.layout[0]))
    kernel.module.prepare(p, u, c)
    start = {n: 0.0 for n in kernel.coordinates} | dict(scenario.initial)
    y0 = np.array([start[kernel.coordinates[i]] for i in kernel.layout[4 : 4 + kernel.layout[1]]])
    return c, y0


def test_the_lifted_state_stays_on_the_unit_circle() -> None:
    """SciPy's DOP853 on the generated lifted right-hand side over 200 s (about 60 turns of
    the trailer wheel): ``c^2 + s^2 - 1`` and ``c - cos(alpha)`` stay at the tolerance's
    level; the unlifted kernel's own rhs gives the same ``alpha`` and ``theta1``."""
    scenario = preset("four-mecanum-trailer")
    kernel = load_kernel(scenario.train, scenario.drives)
    plain = load_kernel(scenario.train, scenario.drives, lift=False)
    assert _lifted(kernel) == 1
    c, y0 = _arrays(kernel, scenario)
    n_a = y0.size
    alpha = y0[0]
    out = np.empty(n_a + 2)

    def f(_t: float, y: np.ndarray, rhs: object = kernel.module.rhs, o: np.ndarray = out):
        rhs(y, c, o)  # type: ignore[operator]
        return o.copy()

    t = np.linspace(0.0, 200.0, 401)
    y_start = np.concatenate([y0, [math.cos(alpha), math.sin(alpha)]])
    sol = solve_ivp(f, (0, 200.0), y_start, "DOP853", t_eval=t, rtol=1e-11, atol=1e-13)
    a, cs, sn = sol.y[0], sol.y[n_a], sol.y[n_a + 1]
    assert np.max(np.abs(cs**2 + sn**2 - 1)) <= 1e-8
    assert np.max(np.abs(cs - np.cos(a))) <= 1e-8
    assert np.max(np.abs(sn - np.sin(a))) <= 1e-8
    c_plain, _ = _arrays(plain, scenario)
    out_plain = np.empty(n_a)

    def g(_t: float, y: np.ndarray) -> np.ndarray:
        plain.module.rhs(y, c_plain, out_plain)
        return out_plain.copy()

    ref = solve_ivp(g, (0, 200.0), y0, "DOP853", t_eval=t, rtol=1e-11, atol=1e-13)
    assert mixed_error(sol.y[:n_a].T, ref.y.T) <= TOL


def test_a_wrong_initial_cosine_and_sine_break_the_agreement() -> None:
    """The kernel's own integrator with ``c, s`` started from the wrong angle (the trailer
    wheel's instead of the hitch angle's): far off the unlifted run; right: within 1e-9."""
    scenario = preset("four-mecanum-trailer")
    kernel = load_kernel(scenario.train, scenario.drives)
    plain = simulate_batch(scenario, options=Compiled(lift=False))
    p = np.array([scenario.train.parameter_values[n] for n in kernel.parameters])
    u = np.array([dict(scenario.inputs)[n] for n in kernel.independent])
    start = {n: 0.0 for n in kernel.coordinates} | dict(scenario.initial)
    errors = []
    for angle in (0, 1):  # index in y of the angle c, s start from: alpha (right), theta1
        lay = kernel.layout.copy()
        lay[-2] = angle
        q = np.array([start[n] for n in kernel.coordinates])
        c = np.empty(int(lay[0]))
        kernel.module.prepare(p, u, c)
        kernel.module.close(q, p)
        kernel.module.anchor(q, p, c)
        out, q_max = np.empty((0, q.size)), np.empty(q.size)
        status, _, _ = kernel.module.integrate(
            lay, q, p, c, np.zeros(0), settings(scenario.t_end, 1e-10, 1e-12, 2.0, 100_000),
            out, q_max,
        )  # fmt: skip
        assert status == 0
        errors.append(mixed_error(q, plain.q_end[0]))
    assert errors[0] <= TOL
    assert errors[1] > 1e-3


@pytest.mark.slow
def test_unrolled_stages_equal_the_loops_bit_for_bit(tmp_path: Path) -> None:
    """The generated module with the stages and the step's end unrolled and the same module
    with the template's loops (``tableau=None``) give identical results, step for step."""
    from mecatrail.analysis.kinematics import solve
    from mecatrail.numeric.kernel import generate_kernel
    from mecatrail.numeric.render import module_source
    from mecatrail.simulation.compiled import dop853

    scenario = preset("four-mecanum-trailer")
    kernel = load_kernel(scenario.train, scenario.drives)
    source = generate_kernel(solve(scenario.train, scenario.drives))
    template = Path(dop853.__file__).read_text(encoding="utf-8")
    path = tmp_path / "mecatrail_kernel_loops.py"
    path.write_text(module_source(source, template).replace("cache=True", "cache=False"))
    spec = importlib.util.spec_from_file_location("mecatrail_kernel_loops", path)
    assert spec is not None and spec.loader is not None
    loops = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loops)
    assert "def stages(" in kernel.path.read_text() and "step*(" in kernel.path.read_text()
    draws = random_draws(scenario, 5, 12)
    batch = simulate_batch(scenario, **draws, t_end=0.0)  # type: ignore[arg-type]
    p = np.array([[scenario.train.parameter_values[n]] * 5 for n in kernel.parameters]).T.copy()
    for j, name in enumerate(kernel.parameters):
        if name in draws["parameters"]:
            p[:, j] = draws["parameters"][name]
    u = np.column_stack([draws["inputs"][n] for n in kernel.independent])
    ends = []
    for module in (kernel.module, loops):
        q = batch.q_end.copy()
        out = outputs(5, 0, q.shape[1])
        unguarded = settings(scenario.t_end, 1e-10, 1e-12, 0.0, 100_000)
        module.simulate_rows(kernel.layout, q, p, u, np.zeros(0), unguarded, out, 0, 5)
        info = out[2]
        assert (info[:, 0] == 0).all()
        ends.append((q, info.copy()))
    np.testing.assert_array_equal(ends[0][0], ends[1][0])
    np.testing.assert_array_equal(ends[0][1], ends[1][1])
