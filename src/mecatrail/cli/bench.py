"""``mecatrail bench``: the fast path against the usual SymPy + lambdify + solve_ivp workflow.

::

    mecatrail bench [PRESET_OR_FILE] [--quick] [--seed S]

Problem: the source's motion (default ``four-mecanum-trailer``, the Figs. 8-10 problem) at
rtol 1e-10, atol 1e-12. Baseline: the researcher's workflow without mecatrail's fast path:
the SymPy expressions ``G(q) u`` (mecatrail's derived ``G``, parameters and inputs
substituted), ``sympy.lambdify`` and ``scipy.integrate.solve_ivp(method="DOP853")``.
Then mecatrail's compiled path for one trajectory and in batches of 1,000, 10,000 and
100,000 (``--quick``: no 100,000) with every length and input drawn within +-20 % of the
source's and the initial heading and hitch angle varied. Error: ``max_i |q_i - q_ref_i| /
max(1, |q_ref_i|)`` at the end time, against the same batch integrated at rtol 1e-13,
atol 1e-15, guard 0.05, which is itself checked against ``solve_ivp`` at rtol 1e-13 on 20
samples. Prints a table and, last, ``speedup single=<x> batch=<y> worst_error=<e>``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from mecatrail.cli.common import add_source, load_source
from mecatrail.model.presets import Scenario

_TIGHT = {"rtol": 1e-13, "atol": 1e-15, "guard": 0.05}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand."""
    parser = subparsers.add_parser(
        "bench",
        help="time the fast path against SymPy + lambdify + solve_ivp (a benchmark)",
        description=__doc__.split("\n\n")[2].replace("\n", " "),
    )
    add_source(parser)
    parser.set_defaults(source="four-mecanum-trailer")
    for action in parser._actions:
        if action.dest == "source":
            action.nargs = "?"
    parser.add_argument("--quick", action="store_true", help="skip the batch of 100,000")
    parser.add_argument("--seed", type=int, default=1, metavar="S", help="random seed (1)")
    parser.add_argument(
        "--dynamics",
        action="store_true",
        help="bench the forward dynamics instead (see mecatrail.cli.bench_dynamics)",
    )
    parser.set_defaults(handler=handler)


def best(run: Callable[[], object], repeat: int) -> float:
    """The shortest of ``repeat`` timed calls of ``run`` [s]."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def _baseline(scenario: Scenario) -> tuple[Callable[..., object], np.ndarray]:
    """``f(t, q, p, u)`` by lambdify from mecatrail's symbolic ``G``; the initial state."""
    import sympy as sp

    from mecatrail.analysis.kinematics import solve
    from mecatrail.simulation.initial import initial_state

    kin = solve(scenario.train, scenario.independent or None)
    p = kin.constraints.parameter_symbols
    f = sp.lambdify((kin.coordinates, p, kin.independent), list(kin.G * sp.Matrix(kin.independent)))
    q0 = initial_state(kin.constraints, dict(scenario.initial))

    def rhs(t: float, q: np.ndarray, pv: np.ndarray, uv: np.ndarray) -> object:
        return f(q, pv, uv)

    return rhs, q0


def _draw(scenario: Scenario, n: int, seed: int) -> dict[str, dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    train = scenario.train
    parameters = {
        p.name: p.value * rng.uniform(0.8, 1.2, n) for p in train.parameters if p.unit == "m"
    }
    inputs = {name: value * rng.uniform(0.8, 1.2, n) for name, value in scenario.inputs}
    initial = {name: value + rng.uniform(-0.4, 0.4, n) for name, value in scenario.initial}
    initial = {k: v for k, v in initial.items() if k not in ("x_C", "y_C")}
    return {"parameters": parameters, "inputs": inputs, "initial": initial}


def _error(q: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.asarray(np.max(np.abs(q - ref) / np.maximum(1.0, np.abs(ref)), axis=-1))


def handler(args: argparse.Namespace) -> int:
    """Run the benchmark and print the table."""
    if getattr(args, "dynamics", False):
        from mecatrail.cli.bench_dynamics import run

        return run(args)
    from scipy.integrate import solve_ivp

    from mecatrail.simulation.batch import simulate_batch
    from mecatrail.simulation.kernel import load_kernel

    scenario = load_source(args.source)
    train = scenario.train
    t_end = scenario.t_end
    rhs, q0 = _baseline(scenario)
    kernel = load_kernel(train, scenario.independent or None)
    pv = np.array([train.parameter(name).value for name in kernel.parameters])
    uv = np.array([dict(scenario.inputs)[name] for name in kernel.independent])

    def baseline(rtol: float = 1e-10, atol: float = 1e-12) -> np.ndarray:
        sol = solve_ivp(rhs, (0, t_end), q0, method="DOP853", rtol=rtol, atol=atol, args=(pv, uv))
        return np.asarray(sol.y[:, -1])

    baseline()
    t_base = best(baseline, 5)

    simulate_batch(scenario)  # load and, on a cold cache, compile
    rows = (kernel.layout, q0[None, :].copy(), pv[None, :], uv[None, :], t_end, np.zeros(0))
    q_out = np.empty((1, 0, q0.size))
    q_max = np.empty((1, q0.size))
    info = np.zeros((1, 3), dtype=np.int64)

    def single() -> None:
        state = rows[1].copy()
        kernel.module.simulate_rows(
            rows[0], state, *rows[2:], 1e-10, 1e-12, 2.0, 100_000, q_out, q_max, info, 0, 1
        )

    single()
    t_single = best(single, 200)
    t_api = best(lambda: simulate_batch(scenario), 50)
    single_end = simulate_batch(scenario).q_end[0]
    ref_single = baseline(1e-13, 1e-15)
    table = [
        (
            "baseline (lambdify + solve_ivp DOP853)",
            1,
            t_base,
            float(_error(baseline(), ref_single)),
        ),
        ("mecatrail single, compiled call", 1, t_single, float(_error(single_end, ref_single))),
        ("mecatrail single, simulate_batch(n=1)", 1, t_api, float(_error(single_end, ref_single))),
    ]
    sizes = [1_000, 10_000] + ([] if args.quick else [100_000])
    worst = 0.0
    t_batch = t_single
    for n in sizes:
        draws = _draw(scenario, n, args.seed + n)
        start = time.perf_counter()
        result = simulate_batch(scenario, n, **draws)  # type: ignore[arg-type]
        t_batch = (time.perf_counter() - start) / n
        ref = simulate_batch(scenario, n, **draws, **_TIGHT)  # type: ignore[arg-type]
        err = float(_error(result.q_end, ref.q_end).max())
        worst = max(worst, err)
        table.append((f"mecatrail batch of {n:,}", n, t_batch, err))
        if n == 10_000:
            check = _check_reference(scenario, rhs, draws, ref.q_end, kernel.parameters)
    print(f"{'run':<42} {'N':>8} {'time/traj':>12} {'speedup':>9} {'worst error':>12}")
    for name, n, seconds, err in table:
        print(f"{name:<42} {n:>8,} {seconds * 1e6:>9.1f} us {t_base / seconds:>8.0f}x {err:>12.1e}")
    print(f"reference (rtol 1e-13) vs solve_ivp DOP853 at rtol 1e-13 on 20 samples: {check:.1e}")
    single_x, batch_x = t_base / t_single, t_base / t_batch
    print(f"speedup single={single_x:.0f} batch={batch_x:.0f} worst_error={worst:.1e}")
    return 0


def _check_reference(
    scenario: Scenario,
    rhs: Callable[..., object],
    draws: dict[str, dict[str, np.ndarray]],
    ref: np.ndarray,
    parameter_names: tuple[str, ...],
) -> float:
    """Largest error of the tight compiled reference against ``solve_ivp`` on 20 samples."""
    from scipy.integrate import solve_ivp

    from mecatrail.simulation.batch import simulate_batch
    from mecatrail.simulation.kernel import load_kernel

    kernel = load_kernel(scenario.train, scenario.independent or None)
    values = scenario.train.parameter_values
    worst = 0.0
    for i in range(20):
        p = np.array(
            [draws["parameters"].get(k, np.full(i + 1, values[k]))[i] for k in parameter_names]
        )
        u = np.array([draws["inputs"][k][i] for k in kernel.independent])
        one = simulate_batch(
            scenario,
            parameters={k: v[i] for k, v in draws["parameters"].items()},
            inputs={k: v[i] for k, v in draws["inputs"].items()},
            initial={k: v[i] for k, v in draws["initial"].items()},
            t_end=0.0,
        )
        sol = solve_ivp(
            rhs,
            (0, scenario.t_end),
            one.q_end[0],
            method="DOP853",
            rtol=1e-13,
            atol=1e-15,
            args=(p, u),
        )
        worst = max(worst, float(_error(ref[i], sol.y[:, -1])))
    return worst
