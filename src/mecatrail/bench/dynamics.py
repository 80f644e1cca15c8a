"""The benchmark of ``mecatrail bench --dynamics``: forward dynamics, compiled, against the
usual workflow, both measured in the same run.

Problem: one second of the forward dynamics of the source (default
``four-mecanum-trailer``) from its pose, the wheel rates of its example as initial
velocities, constant torques ``tau1..`` = 0.05, 0.02, -0.03, 0.01, ... N m, at rtol 1e-10,
atol 1e-12. Baseline: ``sympy.physics.mechanics.KanesMethod`` built from the same geometry
(:mod:`mecatrail.dynamics.kane`), its mass matrix and forcing and mecatrail's symbolic
``G(q)`` by ``sympy.lambdify``, integrated by ``scipy.integrate.solve_ivp(method="DOP853")``.
mecatrail: the compiled kernel (one call) and ``simulate_dynamics(..., backend="compiled")``.
Error: ``max_i |y_i - y_ref_i| / max(1, |y_ref_i|)`` at 1 s against mecatrail's SciPy path
at rtol 1e-13, atol 1e-15.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from mecatrail.bench.timing import best
from mecatrail.model.presets import Scenario
from mecatrail.simulation.compiled.arguments import outputs, settings


@dataclass(frozen=True)
class DynamicsReport:
    """Times [s] and errors of the dynamics benchmark (see the module docstring)."""

    train: str
    setup: float
    lines: tuple[tuple[str, float, float], ...]

    @property
    def baseline(self) -> float:
        """The baseline's time [s]."""
        return self.lines[0][1]


def run_dynamics(scenario: Scenario) -> DynamicsReport:
    """Time the baseline and the compiled forward dynamics on ``scenario``."""
    import sympy as sp
    from scipy.integrate import solve_ivp

    from mecatrail.analysis.kinematics import solve
    from mecatrail.dynamics.kane import kane_model
    from mecatrail.simulation.dynamic.forward import simulate_dynamics
    from mecatrail.simulation.dynamic.model import load_model

    train = scenario.train
    model = load_model(train, scenario.independent or None)
    masses = dict(scenario.masses)
    p = model.parameter_vector(train, masses)
    tau = np.array([0.05, 0.02, -0.03, 0.01, 0.0, 0.0][: len(model.torques)])
    torques = dict(zip(model.torques, tau.tolist(), strict=True))
    initial = dict(scenario.inputs)
    t_end = 1.0

    start = time.perf_counter()
    kane = kane_model(train, scenario.independent or None)
    kin = solve(train, scenario.independent or None)
    values = {sp.Symbol(k, real=True): v for k, v in train.parameter_values.items()}
    g = sp.lambdify([list(kin.coordinates)], kin.G.xreplace(values), modules="numpy", cse=True)
    t_setup = time.perf_counter() - start
    mv = np.array([(masses | {"c_w": 0.0}).get(k, 0.0) for k in kane.masses])
    n = len(model.coordinates)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        q, u = y[:n], y[n:]
        qdot = np.asarray(g(q), dtype=float) @ u
        return np.concatenate([qdot, kane.accelerations(q, qdot, mv, tau)])

    reference = simulate_dynamics(
        scenario, torques, initial=initial, t_end=t_end, t_eval=[0.0, t_end], rtol=1e-13,
        atol=1e-15,
    )  # fmt: skip
    y0 = np.concatenate([reference.q[0], [initial.get(u, 0.0) for u in model.independent]])
    y_ref = np.concatenate([reference.q[-1], [reference[u][-1] for u in model.independent]])

    def baseline() -> np.ndarray:
        sol = solve_ivp(rhs, (0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-12)
        return np.asarray(sol.y[:, -1])

    def error(y: np.ndarray) -> float:
        return float(np.max(np.abs(y - y_ref) / np.maximum(1.0, np.abs(y_ref))))

    err_base = error(baseline())
    t_base = best(baseline, 3)
    kernel = model.kernel()  # generated and compiled on a cold cache
    times = np.array([0.0, t_end])
    out = outputs(1, 2, y0.size)
    options = settings(t_end, 1e-10, 1e-12, 2.0, 10_000_000)

    def compiled() -> np.ndarray:
        state = y0[None, :].copy()
        kernel.module.simulate_rows(
            kernel.layout, state, p[None, :], tau[None, :], times, options, out, 0, 1
        )
        return out[0][0, -1].copy()

    err_fast = error(compiled())
    t_fast = best(compiled, 200)

    def api() -> object:
        return simulate_dynamics(
            scenario,
            torques,
            initial=initial,
            t_end=t_end,
            t_eval=[0.0, t_end],
            backend="compiled",
        )

    api()
    t_api = best(api, 20)
    lines = (
        ("baseline (KanesMethod + lambdify + solve_ivp)", t_base, err_base),
        ("mecatrail compiled kernel, one call", t_fast, err_fast),
        ('mecatrail simulate_dynamics(backend="compiled")', t_api, err_fast),
    )
    return DynamicsReport(train.name, t_setup, lines)
