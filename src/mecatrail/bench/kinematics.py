r"""The benchmark of ``mecatrail bench`` (kinematics): the fast path against SymPy + ``lambdify`` +
``solve_ivp``, both measured in the same run.

Problem: a scenario's motion (the CLI's default ``four-mecanum-trailer``, the Figs. 8-10
problem) at rtol 1e-10, atol 1e-12. Baseline: :mod:`mecatrail.bench.baseline` and
``scipy.integrate.solve_ivp(method="DOP853")``. Then the compiled, reduced path for one
trajectory and in batches of 1,000, 10,000 and 100,000 (``quick``: no 100,000), every length
and input drawn within +-20 % of the scenario's and the initial values of its coordinates
moved by up to 0.4. Error of a result ``q`` against a reference ``r`` at the end time:

.. math::

    e = \max_i \frac{|q_i - r_i|}{\max(1, |r_i|)},

the reference being the same batch integrated at rtol 1e-13, atol 1e-15, guard 0.05, itself
checked against ``solve_ivp`` at rtol 1e-13 on 20 samples. Speed-ups are baseline time over
time per trajectory. :func:`extra_problems` adds lines beyond the paper's problem
(30-degree rollers, three trailers) with the same definitions on a batch of 1,000.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from mecatrail.bench.baseline import Rhs, lambdified, values
from mecatrail.bench.timing import best, error
from mecatrail.model import parts
from mecatrail.model.presets import Scenario, preset
from mecatrail.simulation.compiled.arguments import outputs, settings
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.loader import FastKernel, load_kernel
from mecatrail.simulation.compiled.paths import Compiled

#: The reference's tolerances and its step guard [rad].
TIGHT = {"rtol": 1e-13, "atol": 1e-15}
TIGHT_GUARD = 0.05
#: The fastest path, whatever the cache holds: the train's inlined module.
INLINED = Compiled(path="inlined")


@dataclass(frozen=True)
class Line:
    """One row of the table: ``n`` trajectories, ``seconds`` per trajectory, ``error``."""

    name: str
    n: int
    seconds: float
    error: float


@dataclass(frozen=True)
class Extra:
    """A problem beyond the paper's: baseline and compiled single run [s], batch of 1,000
    per trajectory [s], worst error of that batch, coordinates integrated / all."""

    name: str
    baseline: float
    single: float
    batch: float
    error: float
    integrated: int
    coordinates: int


@dataclass(frozen=True)
class Report:
    """The benchmark's results (see the module docstring)."""

    baseline: float
    lines: tuple[Line, ...]
    check: float
    single: float
    batch: float
    worst: float
    integrated: int
    coordinates: int
    extras: tuple[Extra, ...] = ()


def draw(scenario: Scenario, n: int, seed: int) -> dict[str, dict[str, np.ndarray]]:
    """Lengths and inputs within +-20 %, initial values moved by up to 0.4 (not x_C, y_C)."""
    rng = np.random.default_rng(seed)
    train = scenario.train
    parameters = {
        p.name: p.value * rng.uniform(0.8, 1.2, n) for p in train.parameters if p.unit == "m"
    }
    inputs = {name: value * rng.uniform(0.8, 1.2, n) for name, value in scenario.inputs}
    initial = {name: value + rng.uniform(-0.4, 0.4, n) for name, value in scenario.initial}
    initial = {k: v for k, v in initial.items() if k not in ("x_C", "y_C")}
    return {"parameters": parameters, "inputs": inputs, "initial": initial}


class _Problem:
    """A scenario ready to time: the baseline's right-hand side and the compiled kernel."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        train = scenario.train
        self.rhs: Rhs
        self.rhs, names, p_names, u_names = lambdified(train, scenario.drives or None)
        self.names = (names, p_names, u_names)
        self.kernel: FastKernel = load_kernel(train, scenario.drives or None)
        start = simulate_batch(scenario, t_end=0.0, options=INLINED)  # compiles the module
        q0 = dict(zip(start.coordinates, start.q_end[0], strict=True))
        self.q0 = values(names, q0)
        self.p = values(p_names, train.parameter_values)
        self.u = values(u_names, dict(scenario.inputs))
        self.kp = values(self.kernel.parameters, train.parameter_values)
        self.ku = values(self.kernel.independent, dict(scenario.inputs))
        self.kq0 = values(self.kernel.coordinates, q0)
        self.order = [names.index(n) for n in self.kernel.coordinates]
        self.settings = settings(scenario.t_end, 1e-10, 1e-12, self.kernel.guard, 100_000)

    def baseline(self, rtol: float = 1e-10, atol: float = 1e-12) -> np.ndarray:
        sol = solve_ivp(
            self.rhs, (0, self.scenario.t_end), self.q0, method="DOP853", rtol=rtol,
            atol=atol, args=(self.p, self.u),
        )  # fmt: skip
        return np.asarray(sol.y[:, -1])[self.order]

    def single(self) -> np.ndarray:
        """One trajectory through the compiled entry point, no Python around it."""
        n = self.kq0.size
        state = self.kq0[None, :].copy()
        self.kernel.module.simulate_rows(
            self.kernel.layout, state, self.kp[None, :], self.ku[None, :], np.zeros(0),
            self.settings, outputs(1, 0, n), 0, 1,
        )  # fmt: skip
        return state[0]

    def integrated(self) -> int:
        return int(self.kernel.layout[1])


def _batch(
    problem: _Problem, n: int, seed: int
) -> tuple[float, float, np.ndarray, dict[str, dict[str, np.ndarray]]]:
    draws = draw(problem.scenario, n, seed)
    start = time.perf_counter()
    result = simulate_batch(problem.scenario, n, options=INLINED, **draws)  # type: ignore[arg-type]
    seconds = (time.perf_counter() - start) / n
    tight = Compiled(path="inlined", guard=TIGHT_GUARD)
    ref = simulate_batch(problem.scenario, n, options=tight, **draws, **TIGHT)  # type: ignore[arg-type]
    return seconds, float(error(result.q_end, ref.q_end).max()), ref.q_end, draws


def run_bench(
    scenario: Scenario, *, quick: bool = False, seed: int = 1, extras: bool = True
) -> Report:
    """Time the baseline and the fast path on ``scenario`` (see the module docstring)."""
    problem = _Problem(scenario)
    problem.baseline()
    t_base = best(problem.baseline, 5)
    problem.single()
    t_single = best(problem.single, 200)
    t_api = best(lambda: simulate_batch(scenario, options=INLINED), 50)
    single_end = simulate_batch(scenario, options=INLINED).q_end[0]
    ref_single = problem.baseline(1e-13, 1e-15)
    e_single = float(error(single_end, ref_single))
    lines = [
        Line("baseline (lambdify + solve_ivp DOP853)", 1, t_base,
             float(error(problem.baseline(), ref_single))),
        Line("mecatrail single, compiled call", 1, t_single, e_single),
        Line("mecatrail single, simulate_batch(n=1)", 1, t_api, e_single),
    ]  # fmt: skip
    worst, t_batch, check = 0.0, t_single, math.nan
    for n in [1_000, 10_000] + ([] if quick else [100_000]):
        t_batch, err, ref, draws = _batch(problem, n, seed + n)
        worst = max(worst, err)
        lines.append(Line(f"mecatrail batch of {n:,}", n, t_batch, err))
        if n == 10_000:
            check = _check_reference(problem, draws, ref)
    more = tuple(_extra(name, s, seed) for name, s in extra_problems()) if extras else ()
    return Report(
        t_base, tuple(lines), check, t_base / t_single, t_base / t_batch, worst,
        problem.integrated(), len(problem.kernel.coordinates), more,
    )  # fmt: skip


def _extra(name: str, scenario: Scenario, seed: int) -> Extra:
    problem = _Problem(scenario)
    problem.baseline()
    t_base = best(problem.baseline, 3)
    problem.single()
    t_single = best(problem.single, 50)
    t_batch, err, _, _ = _batch(problem, 1_000, seed)
    n = len(problem.kernel.coordinates)
    return Extra(name, t_base, t_single, t_batch, err, problem.integrated(), n)


def _check_reference(
    problem: _Problem, draws: dict[str, dict[str, np.ndarray]], ref: np.ndarray
) -> float:
    """Largest error of the tight compiled reference against ``solve_ivp`` on 20 samples."""
    scenario = problem.scenario
    worst = 0.0
    for i in range(20):
        one = simulate_batch(
            scenario,
            parameters={k: v[i] for k, v in draws["parameters"].items()},
            inputs={k: v[i] for k, v in draws["inputs"].items()},
            initial={k: v[i] for k, v in draws["initial"].items()},
            t_end=0.0,
        )
        q0 = dict(zip(one.coordinates, one.q_end[0], strict=True))
        p = scenario.train.parameter_values | {k: v[i] for k, v in draws["parameters"].items()}
        u = dict(scenario.inputs) | {k: v[i] for k, v in draws["inputs"].items()}
        names, p_names, u_names = problem.names
        sol = solve_ivp(
            problem.rhs, (0, scenario.t_end), values(names, q0), method="DOP853", rtol=1e-13,
            atol=1e-15, args=(values(p_names, p), values(u_names, u)),
        )  # fmt: skip
        worst = max(worst, float(error(ref[i], np.asarray(sol.y[:, -1])[problem.order])))
    return worst


def three_trailers() -> Scenario:
    """A four-wheel Mecanum robot with 30-degree rollers towing three trailers (22
    coordinates), composed from parts as any user train."""
    v = {"R_C": 0.05, "rho": 0.2, "l_C": 0.15, "delta": math.pi / 6, "b_C": 0.3}
    for k in (1, 2, 3):
        v |= {f"l_S{k}": 0.1 + 0.01 * k, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    v |= {"b_T2": 0.12, "b_T3": 0.1}
    train = parts.train(parts.four_mecanum(), parts.trailers(3), v, "tug-three-carts")
    return Scenario(
        train, ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 5.0), ("phi2_dot", 10.0), ("phi3_dot", 15.0)),
        (("alpha1", 0.4), ("alpha2", -0.3), ("alpha3", 0.2)), 10.0,
        "three trailers behind a four-wheel Mecanum robot, 30-degree rollers",
    )  # fmt: skip


def extra_problems() -> list[tuple[str, Scenario]]:
    """The lines beyond the paper's problem: its train with 30-degree rollers, and a
    three-trailer train."""
    four = preset("four-mecanum-trailer")
    rollers = Scenario(
        four.train.with_parameters({"delta": math.pi / 6}), four.independent, four.inputs,
        four.initial, four.t_end, "Figs. 8-10 with 30-degree rollers",
    )  # fmt: skip
    return [("Figs. 8-10, 30-degree rollers", rollers), ("three trailers", three_trailers())]
