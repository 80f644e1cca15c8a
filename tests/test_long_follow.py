"""``follow`` for long trains (issue 23, item 4): ten carts.

* flat on-axle chains (every cart hitched on the axle of the body in front), behind a
  differential drive and behind the four-Mecanum robot: the exact plan keeps every derived
  constraint (Pfaffian rows and hitch closures, eq. 23) to 1e-8 and puts the last cart's
  axle centre on the path's expressions, evaluated here, to 1e-12;
* a closed-loop off-axle chain (``feedback=True``) behind a differential drive, started off
  the reference: every sample keeps the constraints to 1e-8 and the followed point comes
  back to the path (its error at the end well below its error at the start).

The residuals come from the expanded Pfaffian of the derived constraints
(:attr:`~mecatrail.constraints.derive.Constraints.expanded_pfaffian`), not from the ``G``
the plan used.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from mecatrail.constraints.derive import derived
from mecatrail.model import parts
from mecatrail.model.geometry import Hitch, Train
from mecatrail.motion.follow import follow
from mecatrail.simulation.trajectory import Trajectory

N = 10


def tug(n: int, lead: str, on_axle: bool) -> Train:
    """``n`` carts behind a differential drive or a four-Mecanum robot."""
    if lead == "differential":
        body = parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
        values = {"l_C": 0.15, "R_C": 0.05}
    else:
        body = parts.four_mecanum(roller_angle="delta")
        values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": math.pi / 4}
    hitched = parts.trailers(n)
    for k in range(1, n + 1):
        values |= {f"l_S{k}": 0.1, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
        if not on_axle:
            values[f"b_T{k}" if k > 1 else "b_C"] = 0.12 if k > 1 else 0.3
    if on_axle:
        hitched = [(Hitch(0, h.b_rear, h.angle), b) for h, b in hitched]
    return parts.train(body, hitched, values, f"{lead}-{n}-{'on' if on_axle else 'off'}-axle")


def residuals(run: Trajectory) -> tuple[float, float]:
    """Largest ``|A(q) q_dot|`` and largest hitch-closure residual over the samples."""
    c = derived(run.train)
    args = [*c.coordinates, *c.parameter_symbols]
    p = [run.train.parameter_values[str(s)] for s in c.parameter_symbols]
    pfaffian = sp.lambdify(args, c.expanded_pfaffian, "numpy", cse=True)
    closure = sp.lambdify(args, sp.Matrix(c.closures), "numpy", cse=True)
    names = [str(s) for s in c.coordinates]
    q = np.column_stack([run[n] for n in names])
    qdot = np.column_stack([run[n + "_dot"] for n in names])
    rows = max(
        float(np.abs(np.array(pfaffian(*qi, *p), dtype=float) @ vi).max())
        for qi, vi in zip(q, qdot, strict=True)
    )
    closures = max(float(np.abs(np.array(closure(*qi, *p), dtype=float)).max()) for qi in q)
    return rows, closures


@pytest.mark.slow
@pytest.mark.parametrize("lead", ["differential", "four_mecanum"])
def test_ten_on_axle_carts_are_planned_exactly(lead: str) -> None:
    train = tug(N, lead, on_axle=True)
    plan = follow(train, {f"x_S{N}": "0.3*t", f"y_S{N}": "0.3*sin(0.2*t)"}, t_end=4.0, dt=0.05)
    assert plan.info["mode"] == "plan"
    rows, closures = residuals(plan)
    assert rows <= 1e-8 and closures <= 1e-8
    path = np.column_stack([0.3 * plan.t, 0.3 * np.sin(0.2 * plan.t)])
    followed = np.column_stack([plan[f"x_S{N}"], plan[f"y_S{N}"]])
    np.testing.assert_allclose(followed, path, atol=1e-12)
    assert max(float(np.ptp(plan[f"alpha{k}"])) for k in range(2, N + 1)) > 1e-3  # it bent


@pytest.mark.slow
def test_ten_off_axle_carts_are_pulled_onto_the_path_in_closed_loop() -> None:
    train = tug(N, "differential", on_axle=False)
    path = {f"x_S{N}": "0.3*t", f"y_S{N}": "0.3*sin(0.2*t)"}
    start = follow(train, path, t_end=1.0).at(0)
    run = follow(train, path, t_end=20.0, dt=0.1, initial={"y_C": start["y_C"] + 0.05},
                 feedback=True)  # fmt: skip
    assert run.info["mode"] == "closed loop"
    reference = run.reference
    error = np.hypot(run[f"x_S{N}"] - reference[:, 0], run[f"y_S{N}"] - reference[:, 1])
    assert error[0] > 0.04  # it starts off the path
    assert error[run.t >= 19.0].max() <= 0.02  # and ends on it
    rows, closures = residuals(run)
    assert rows <= 1e-8 and closures <= 1e-8
