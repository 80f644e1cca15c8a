"""Singular configurations from the symbolic G; wheel layouts that lose rank everywhere."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecatrail.analysis import singular
from mecatrail.analysis.kinematics import solve
from mecatrail.core.errors import MecatrailError
from mecatrail.model import parts
from mecatrail.model.geometry import Body, mecanum, omni
from mecatrail.model.presets import PRESETS, preset
from mecatrail.simulation.simulator import simulate


def _heading_driven():
    return solve(preset("differential-trailer").train, ["x_C_dot", "psi_dot"])


def test_prescribing_x_is_singular_where_the_robot_faces_sideways() -> None:
    kin = _heading_driven()
    assert singular.singular_factors(kin)[0] == "cos(psi)"
    assert singular.singular_at(kin, {"psi": math.pi / 2}) == ["cos(psi) = 0"]
    assert singular.singular_at(kin, {"psi": 0.3}) == []
    d = singular.distance(kin)
    q = np.zeros(len(kin.coordinates))
    p = np.array([p.value for p in kin.train.parameters])
    assert d(q, p) == pytest.approx(1.0)
    q[2] = math.pi / 2
    assert d(q, p) < 1e-15
    assert singular.closest(kin, {"psi": 1.57}) == ("cos(psi) = 0", pytest.approx(7.96e-4, 1e-2))


def test_trailer_driven_hitch_folds_where_b_C_plus_b_S_cos_alpha_vanishes() -> None:
    kin = solve(preset("differential-trailer").train, ["x_S_dot", "alpha_dot"])
    found = singular.singularities(kin)
    texts = [f.text for f in found.configuration]
    assert "b_C + b_S*cos(alpha)" in texts and "cos(alpha + psi)" in texts
    values = kin.train.parameter_values
    fold = math.acos(-values["b_C"] / values["b_S"])
    assert "b_C + b_S*cos(alpha) = 0" in singular.singular_at(kin, {"alpha": fold})
    assert found.regular
    assert any("singular configurations" in line for line in found.messages())


@pytest.mark.parametrize("name", list(PRESETS))
def test_presets_are_regular_with_their_independent_velocities(name: str) -> None:
    kin = solve(preset(name).train, preset(name).independent)
    found = singular.check(kin)
    assert found.configuration == ()  # paper's choice: G depends on no configuration factor
    assert all(f.value is not None and f.value != 0 for f in found.parameter)


def test_four_mecanum_factors_are_the_roller_terms() -> None:
    kin = solve(preset("four-mecanum").train)
    assert set(singular.singular_factors(kin)) == {"sin(delta)", "l_C*cos(delta) + rho*sin(delta)"}


def test_roller_angle_zero_makes_the_four_wheel_layout_singular() -> None:
    train = preset("four-mecanum").train.with_parameters({"delta": 0.0})
    (issue,) = singular.layout_issues(train)
    assert (issue.body, issue.rank, issue.expected) == ("C", 2, 3)
    with pytest.raises(MecatrailError, match="rank 2"):
        singular.check(solve(train))
    with pytest.raises(MecatrailError, match="do not determine the motion"):
        solve(train, ["phi1_dot", "phi2_dot", "phi3_dot"])


def test_parallel_rollers_and_omni_wheels_facing_one_way_are_flagged() -> None:
    corners = [("rho", "l_C"), ("rho", "-l_C"), ("-rho", "l_C"), ("-rho", "-l_C")]
    values = {"R_C": 0.05, "rho": 0.15, "l_C": 0.15, "delta": 0.6}
    parallel = Body(
        "C", "psi", tuple(mecanum(f"phi{i}", c, "R_C", "delta") for i, c in enumerate(corners, 1))
    )
    issues = singular.layout_issues(parts.train(parallel, [], values))
    assert [i.rank for i in issues] == [2]
    facing = Body("C", "psi", tuple(omni(f"phi{i}", c, "R_C") for i, c in enumerate(corners, 1)))
    values.pop("delta")
    assert [i.rank for i in singular.layout_issues(parts.train(facing, [], values))] == [2]


def test_regular_layouts_are_not_flagged() -> None:
    for name in PRESETS:
        assert singular.layout_issues(preset(name).train) == ()


def test_simulation_through_a_singular_configuration_stops_with_time_and_state() -> None:
    with pytest.raises(MecatrailError) as info:
        simulate(
            preset("differential-trailer"),
            {"x_C_dot": 0.1, "psi_dot": 0.5},
            initial={"psi": 0.0, "alpha": 0.0},
            t_end=5.0,
        )
    message = str(info.value)
    assert "t = 3.14" in message and "psi=1.57" in message
    assert "nan" not in message.lower()


def test_state_of_wrong_size_or_name() -> None:
    kin = _heading_driven()
    with pytest.raises(MecatrailError, match="did you mean 'psi'"):
        singular.singular_at(kin, {"pis": 1.0})
    with pytest.raises(MecatrailError, match="coordinates"):
        singular.singular_at(kin, [0.0, 1.0])
