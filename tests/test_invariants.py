"""Invariants over 1,000 s runs at the default tolerance (DOP853, rtol 1e-10, atol 1e-12).

The holonomic relations are checked against formulas derived here, in the test, from the
rolling law of each wheel (not read from the code under test):

* hitch closure (eq. 23): ``x_C - b_C cos psi - x_S - b_S cos chi = 0`` and the same in y;
* four Mecanum wheels in the paper's pattern: adding the four rolling rows with signs
  ``+ + - -`` cancels every velocity, so ``phi1 + phi2 - phi3 - phi4`` is constant, and
  with signs ``- + - +`` gives ``psi_dot = R (-phi1' + phi2' - phi3' + phi4') / (4 (l + rho
  tan delta))``;
* two coaxial conventional wheels at ``+-l``: ``heading_dot = R (theta2' - theta1') / (2 l)``;

and the non-holonomic residuals ``A(q) q_dot`` along the path. All within 1e-8.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.kinematics import solve
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

TOL = 1e-8
T_END = 1000.0
pytestmark = pytest.mark.slow


def _run(name: str) -> tuple[Trajectory, dict[str, float]]:
    """The 1,000 s run of preset ``name`` (how long it takes is measured by the benchmarks,
    never here)."""
    scenario = preset(name)
    trajectory = simulate(scenario, t_end=T_END, dt=0.5)
    return trajectory, scenario.train.parameter_values


def _drift(values: np.ndarray) -> float:
    return float(np.max(np.abs(values - values[0])))


def _closure(tr: Trajectory, p: dict[str, float]) -> float:
    chi = tr["psi"] + tr["alpha"]
    ex = tr["x_C"] - p["b_C"] * np.cos(tr["psi"]) - tr["x_S"] - p["b_S"] * np.cos(chi)
    ey = tr["y_C"] - p["b_C"] * np.sin(tr["psi"]) - tr["y_S"] - p["b_S"] * np.sin(chi)
    return float(max(np.max(np.abs(ex)), np.max(np.abs(ey))))


def _axle_heading(
    tr: Trajectory, heading: np.ndarray, wheels: tuple[str, str], r: float, half_track: float
) -> float:
    left, right = (tr[w] for w in wheels)
    return _drift(heading - r * (right - left) / (2 * half_track))


def _nonholonomic(tr: Trajectory, name: str) -> float:
    scenario = preset(name)
    kin = solve(scenario.train, scenario.independent)
    constraints = kin.constraints
    a = sp.lambdify(
        [list(constraints.coordinates), list(constraints.parameter_symbols)],
        constraints.pfaffian,
        modules="numpy",
    )
    p = [q.value for q in scenario.train.parameters]
    names = [str(q) for q in constraints.coordinates]
    worst = 0.0
    for k in range(0, tr.t.size, 10):
        q = [tr[n][k] for n in names]
        qdot = np.array([tr[n + "_dot"][k] for n in names])
        worst = max(worst, float(np.max(np.abs(np.asarray(a(q, p), dtype=float) @ qdot))))
    return worst


def test_four_mecanum_trailer() -> None:
    tr, p = _run("four-mecanum-trailer")
    assert _closure(tr, p) < TOL
    assert _drift(tr["phi1"] + tr["phi2"] - tr["phi3"] - tr["phi4"]) < TOL
    psi_from_wheels = (
        p["R_C"]
        * (-tr["phi1"] + tr["phi2"] - tr["phi3"] + tr["phi4"])
        / (4 * (p["l_C"] + p["rho"] * math.tan(p["delta"])))
    )
    assert _drift(tr["psi"] - psi_from_wheels) < TOL
    chi = tr["psi"] + tr["alpha"]
    assert _axle_heading(tr, chi, ("theta1", "theta2"), p["R_S"], p["l_S"]) < TOL
    assert _nonholonomic(tr, "four-mecanum-trailer") < TOL
    assert abs(tr["phi1"][-1]) > 1000  # the wheels really turned for 1000 s


def test_two_mecanum_trailer() -> None:
    tr, p = _run("two-mecanum-trailer")
    assert _closure(tr, p) < TOL
    chi = tr["psi"] + tr["alpha"]
    assert _axle_heading(tr, chi, ("theta1", "theta2"), p["R_S"], p["l_S"]) < TOL
    assert _nonholonomic(tr, "two-mecanum-trailer") < TOL


def test_differential_trailer() -> None:
    tr, p = _run("differential-trailer")
    assert _closure(tr, p) < TOL
    assert _axle_heading(tr, tr["psi"], ("phi1", "phi2"), p["R_C"], p["l_C"]) < TOL
    chi = tr["psi"] + tr["alpha"]
    assert _axle_heading(tr, chi, ("theta1", "theta2"), p["R_S"], p["l_S"]) < TOL
    assert _nonholonomic(tr, "differential-trailer") < TOL
