"""Fixes of the review of the table reader and the reduced integration.

Each test failed before its fix: a twist test that passed on NaN, runs reported successful
on a singular parameter set, a ``reduce`` flag ignored or misreported, a table reader that
took non-numbers, geometry that disagreed with the table, errors without field/value/allowed
and reader traps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.reduction import reduce_kinematics
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.compiled.batch import SINGULAR_PARAMETERS, simulate_batch, status_message
from mecatrail.simulation.compiled.dop853 import NOT_FINITE
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.sweep import run_chunks

TRAILER_DRIVEN = {"y_S_dot": 0.1, "theta1_dot": 2.0}


def _error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def test_a_trailer_driven_lead_is_not_a_pose() -> None:
    kin = solve(preset("differential-trailer").train, tuple(TRAILER_DRIVEN))
    plan = reduce_kinematics(kin)
    assert not plan.poses  # the lead's twist depends on alpha (it was taken at q = 0: nan, zoo)
    for pose in reduce_kinematics(
        solve(preset("four-mecanum").train, preset("four-mecanum").drives)
    ).poses:
        for e in (pose.v_xi, pose.v_eta, pose.omega):
            assert not e.has(sp.nan, sp.zoo, sp.oo)


def test_trailer_driven_compiled_run_equals_scipy() -> None:
    scenario = preset("differential-trailer")
    a = simulate(scenario, TRAILER_DRIVEN, backend="compiled", t_end=0.3, dt=0.1)
    b = simulate(scenario, TRAILER_DRIVEN, t_end=0.3, dt=0.1, rtol=1e-12, atol=1e-14)
    for name in a.train.coordinates:
        assert _error(a[name], b[name]) <= 1e-8, name
    batch = simulate_batch(
        scenario,
        3,
        inputs=TRAILER_DRIVEN,
        independent=tuple(TRAILER_DRIVEN),
        t_end=0.3,
        t_eval=[0.0, 0.1, 0.3],
    )
    assert batch.ok.all()
    assert _error(batch.q[0, -1], np.array([b[n][-1] for n in a.train.coordinates])) <= 1e-8


def test_a_parameter_in_a_denominator_that_does_not_separate() -> None:
    # the full kernel: rhs(y, c, out) used b_C, which it has no argument for (NameError)
    scenario = preset("differential-trailer")
    a = simulate(scenario, TRAILER_DRIVEN, backend="compiled", t_end=0.3, dt=0.1, reduce=False)
    b = simulate(scenario, TRAILER_DRIVEN, t_end=0.3, dt=0.1, rtol=1e-12, atol=1e-14)
    for name in a.train.coordinates:
        assert _error(a[name], b[name]) <= 1e-8, name


@pytest.mark.parametrize("reduce", [True, False])
def test_a_singular_parameter_row_fails_on_both_paths(reduce: bool) -> None:
    # l_C cos(delta) + rho sin(delta) = 0 (rho = l_C): reduced, this was status 0, psi ~ 6e16
    scenario = preset("four-mecanum")
    values = dict(scenario.train.parameter_values)
    assert values["rho"] == values["l_C"]
    batch = simulate_batch(
        scenario, parameters={"delta": [-math.pi / 4, 0.5]}, t_eval=[0.0, 1.0], reduce=reduce
    )
    assert list(batch.status) == [SINGULAR_PARAMETERS, 0]
    assert list(batch.ok) == [False, True]
    assert "singular parameters" in status_message(SINGULAR_PARAMETERS)
    assert np.isnan(batch.q[0]).all() and np.isfinite(batch.q[1]).all()
    seen: list[int] = []
    alone = simulate_batch(
        scenario, parameters={"delta": [-math.pi / 4]}, reduce=reduce, progress=seen.append
    )
    assert list(alone.status) == [SINGULAR_PARAMETERS] and sum(seen) == 1
    # one trajectory through simulate is refused, naming the factor and the parameters
    with pytest.raises(MecatrailError, match="rho") as info:
        simulate(scenario, parameters={"delta": -math.pi / 4}, backend="compiled")
    assert info.value.field == "parameters" and "delta" in info.value.value  # type: ignore[operator]


def test_closed_form_outputs_that_overflow_are_not_a_success() -> None:
    # nothing to integrate (four-mecanum: every coordinate in closed form); a pose that
    # overflows was reported as success
    batch = simulate_batch(
        "four-mecanum",
        2,
        inputs={"phi1_dot": [1.7e308, 1.0], "phi2_dot": [1.7e308, 1.0]},
        t_eval=[0.0, 1.0],
    )
    assert list(batch.status) == [NOT_FINITE, 0]


@pytest.mark.parametrize("value", ["no", 1, 0.0])
def test_reduce_must_be_a_switch(value: object) -> None:
    for call in (
        lambda: simulate("differential", reduce=value, t_end=0.1),  # type: ignore[arg-type]
        lambda: simulate_batch("differential", reduce=value, t_end=0.1),  # type: ignore[arg-type]
        lambda: run_chunks(
            "differential", 2, {"R_C": (0.1, 0.2)}, reduce=value  # type: ignore[arg-type]
        ),
    ):
        with pytest.raises(MecatrailError) as info:
            list(call() or ())  # type: ignore[call-overload]
        assert info.value.field == "reduce" and info.value.value == value
        assert info.value.allowed


def test_reduce_is_reported_as_run_and_refused_with_prescribed_coordinates() -> None:
    assert simulate("differential", t_end=0.1).info["reduce"] is False
    assert simulate("differential", t_end=0.1, reduce=True).info["reduce"] is True
    prescribed = {"x_C": "0.2*t", "psi": "0.1*t"}
    full = simulate("differential", prescribe=prescribed, t_end=0.1, reduce=False)
    assert full.info["reduce"] is False
    with pytest.raises(MecatrailError, match="prescribed") as info:
        simulate("differential", prescribe=prescribed, t_end=0.1, reduce=True)
    assert info.value.field == "reduce"
