"""The compiled fast path: against solve_ivp, the closed form of eq. (41), itself, a reference."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mecatrail.analysis.kinematics import solve
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.numeric.evaluate import compile_kinematics
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.loader import load_kernel
from mecatrail.simulation.compiled.paths import Compiled
from mecatrail.simulation.initial import initial_state

FOUR = preset("four-mecanum-trailer")
TWO = preset("two-mecanum-trailer")


def _mixed_error(q: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(q - ref) / np.maximum(1.0, np.abs(ref))))


def _solve_ivp(scenario, p, u, q0, t_eval, rtol=1e-12, atol=1e-14):  # type: ignore[no-untyped-def]
    numeric = compile_kinematics(solve(scenario.train, scenario.independent))
    sol = solve_ivp(
        lambda t, q: numeric.qdot(q, u, p),
        (0, scenario.t_end),
        q0,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
    )
    return sol.y.T


def test_kernel_rhs_equals_plain_python_codegen() -> None:
    """The hoisted, expanded kernel gives the same q_dot as numeric.compile_kinematics."""
    kernel = load_kernel(FOUR.train, FOUR.independent)
    numeric = compile_kinematics(solve(FOUR.train, FOUR.independent))
    rng = np.random.default_rng(0)
    p = np.array([FOUR.train.parameter(n).value for n in kernel.parameters])
    n_const = int(kernel.layout[0])
    active = kernel.layout[4 : 4 + kernel.layout[1]]
    lifted = kernel.layout[len(kernel.layout) - 1 - kernel.layout[-1] : -1]  # y indices
    for _ in range(20):
        q = rng.uniform(-3, 3, len(kernel.coordinates))
        u = rng.uniform(-20, 20, len(kernel.independent))
        c = np.empty(n_const)
        kernel.module.prepare(p, u, c)
        angles = q[active][lifted]  # y: the active coordinates, then cos, sin per lifted angle
        y = np.concatenate([q[active], np.column_stack([np.cos(angles), np.sin(angles)]).ravel()])
        out = np.empty(y.size)
        kernel.module.rhs(y, c, out)
        expected = numeric.qdot(q, u, p)[active]
        rate = expected[lifted]
        lift = np.column_stack([-np.sin(angles) * rate, np.cos(angles) * rate]).ravel()
        np.testing.assert_allclose(out, np.concatenate([expected, lift]), rtol=1e-12, atol=1e-12)


def test_fast_path_matches_solve_ivp_on_figs_8_to_10() -> None:
    t = np.linspace(0, FOUR.t_end, 21)
    result = simulate_batch(FOUR, t_eval=t)
    assert result.ok.all()
    kin = solve(FOUR.train, FOUR.independent)
    q0 = initial_state(kin.constraints, dict(FOUR.initial))
    p = np.array([FOUR.train.parameter(str(s)).value for s in kin.constraints.parameter_symbols])
    u = np.array([dict(FOUR.inputs)[str(s)] for s in kin.independent])
    expected = _solve_ivp(FOUR, p, u, q0, t)
    np.testing.assert_allclose(result.q[0, 0], q0, atol=1e-15)
    assert _mixed_error(result.q[0], expected) < 1e-8
    np.testing.assert_allclose(result.q_end[0], expected[-1], rtol=1e-8, atol=1e-8)


def test_closed_form_eq_41_two_mecanum_trailer() -> None:
    """alpha(t) = 2 atan(C exp(-R_C w t / (b_S sqrt 2))) - pi/4, C = tan(3 pi / 8)."""
    t = np.linspace(0, TWO.t_end, 41)
    result = simulate_batch(TWO, t_eval=t)
    values = TWO.train.parameter_values
    w = dict(TWO.inputs)["phi1_dot"]
    assert w == 10 and dict(TWO.inputs)["phi2_dot"] == 0 and dict(TWO.inputs)["psi_dot"] == 0
    closed = (
        2
        * np.arctan(
            math.tan(3 * math.pi / 8)
            * np.exp(-values["R_C"] * w * t / (values["b_S"] * math.sqrt(2)))
        )
        - math.pi / 4
    )
    assert np.abs(result["alpha"][0] - closed).max() < 1e-9
    np.testing.assert_allclose(result["psi"][0], math.pi / 4, atol=1e-14)


def _draws(n: int, seed: int) -> dict[str, dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    values = FOUR.train.parameter_values
    lengths = ("R_C", "R_S", "rho", "l_C", "l_S", "b_C", "b_S")
    return {
        "parameters": {k: values[k] * rng.uniform(0.7, 1.3, n) for k in lengths},
        "inputs": {k: rng.uniform(-20, 20, n) for k in FOUR.independent},
        "initial": {"psi": rng.uniform(-math.pi, math.pi, n), "alpha": rng.uniform(-2.5, 2.5, n)},
    }


def test_batch_equals_single_runs_and_thread_count_does_not_matter() -> None:
    draws = _draws(64, 1)
    two = simulate_batch(FOUR, **draws, options=Compiled(threads=2))  # type: ignore[arg-type]
    one = simulate_batch(FOUR, **draws, options=Compiled(threads=1))  # type: ignore[arg-type]
    np.testing.assert_array_equal(two.q_end, one.q_end)
    for i in (0, 17, 63):
        single = simulate_batch(
            FOUR,
            parameters={k: v[i] for k, v in draws["parameters"].items()},
            inputs={k: v[i] for k, v in draws["inputs"].items()},
            initial={k: v[i] for k, v in draws["initial"].items()},
        )
        np.testing.assert_array_equal(single.q_end[0], two.q_end[i])
        np.testing.assert_array_equal(single.steps[0], two.steps[i])


def test_random_batch_accuracy_against_tight_reference() -> None:
    """Worst mixed error (abs below 1, rel above) over a random batch at rtol 1e-10 < 1e-9."""
    draws = _draws(400, 2)
    result = simulate_batch(FOUR, **draws)  # type: ignore[arg-type]
    tight = Compiled(guard=0.05)
    ref = simulate_batch(FOUR, **draws, rtol=1e-13, atol=1e-15, options=tight)  # type: ignore[arg-type]
    assert result.ok.all() and ref.ok.all()
    errors = np.max(np.abs(result.q_end - ref.q_end) / np.maximum(1, np.abs(ref.q_end)), axis=1)
    assert errors.max() < 1e-9
    # the reference itself, against solve_ivp on the plain-Python codegen
    kernel = load_kernel(FOUR.train, FOUR.independent)
    for i in (0, 1):
        start = simulate_batch(
            FOUR,
            parameters={k: v[i] for k, v in draws["parameters"].items()},
            inputs={k: v[i] for k, v in draws["inputs"].items()},
            initial={k: v[i] for k, v in draws["initial"].items()},
            t_end=0.0,
        ).q_end[0]
        p = np.array(
            [
                draws["parameters"].get(k, [FOUR.train.parameter(k).value] * 400)[i]
                for k in kernel.parameters
            ]
        )
        u = np.array([draws["inputs"][k][i] for k in kernel.independent])
        expected = _solve_ivp(FOUR, p, u, start, None, rtol=1e-13, atol=1e-15)[-1]
        assert _mixed_error(ref.q_end[i], expected) < 1e-10


def test_guard_is_needed_once_the_hitch_settles() -> None:
    """Without the guard the embedded estimate under-reads the error after settling (in the
    full integration: the reduced one leaves the coordinates that suffered, the lead's pose,
    to the closed form, see tests/test_reduce.py)."""
    draws = _draws(400, 2)
    tight = {"rtol": 1e-13, "atol": 1e-15, "options": Compiled(guard=0.05)}
    ref = simulate_batch(FOUR, **draws, **tight, reduce=False)  # type: ignore[arg-type]
    unguarded = Compiled(guard=0.0)
    loose = simulate_batch(FOUR, **draws, options=unguarded, reduce=False)  # type: ignore[arg-type]
    guarded = simulate_batch(FOUR, **draws, reduce=False)  # type: ignore[arg-type]

    def worst(r):  # type: ignore[no-untyped-def]
        return np.max(np.abs(r.q_end - ref.q_end) / np.maximum(1, np.abs(ref.q_end)))

    assert worst(guarded) < worst(loose)


def test_bad_input_raises_mecatrail_error() -> None:
    with pytest.raises(MecatrailError, match="did you mean"):
        simulate_batch(FOUR, parameters={"b_Q": 0.1})
    with pytest.raises(MecatrailError, match="hitch closure"):
        simulate_batch(FOUR, initial={"x_S": 0.0})
    with pytest.raises(MecatrailError, match="equal lengths"):
        simulate_batch(FOUR, parameters={"b_S": [0.1, 0.2]}, inputs={"phi1_dot": [1, 2, 3]})
    with pytest.raises(MecatrailError, match="positive"):
        simulate_batch(FOUR, parameters={"b_S": [0.1, -0.2]})
    with pytest.raises(MecatrailError, match="not finite"):
        simulate_batch(FOUR, inputs={"phi1_dot": math.nan})


def test_second_process_loads_from_the_disk_cache() -> None:
    kernel = load_kernel(FOUR.train, FOUR.independent)
    expected = simulate_batch(FOUR).q_end[0]
    code = (
        "import sys, time; from mecatrail.model.presets import preset; "
        "from mecatrail.simulation.compiled.batch import simulate_batch; "
        "from mecatrail.simulation.compiled.loader import load_kernel; "
        "s = preset('four-mecanum-trailer'); k = load_kernel(s.train, s.independent); "
        "print(k.origin); print(repr(simulate_batch(s).q_end[0].tolist())); "
        "print('sympy.solvers.solveset' in sys.modules "
        "and 'mecatrail.analysis.kinematics' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=dict(os.environ),
    ).stdout.split("\n")
    assert out[0] == "cache"
    np.testing.assert_array_equal(np.array(eval(out[1])), expected)
    assert out[2] == "False"  # no derivation in the second process
    assert kernel.path.is_file()
