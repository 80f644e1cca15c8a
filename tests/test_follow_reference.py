"""A ``follow`` result carries its reference as an attribute (issue 21, item 4): it is the
path evaluated at the samples, and it survives ``to_csv``, ``to_json`` and reading back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.io.readback import read_table
from mecatrail.motion.follow import follow
from mecatrail.simulation.trajectory import Trajectory

PATH = {"x_S": "0.3*t", "y_S": "0.5*sin(0.4*t)"}


@pytest.fixture(scope="module")
def plan() -> Trajectory:
    return follow("four-mecanum-trailer", PATH, t_end=4.0, dt=0.1)


def test_the_reference_is_the_path_at_the_samples(plan: Trajectory) -> None:
    assert plan.reference is not None and plan.reference.shape == (plan.t.size, 2)
    expected = np.column_stack([0.3 * plan.t, 0.5 * np.sin(0.4 * plan.t)])  # the expressions
    np.testing.assert_allclose(plan.reference, expected, atol=1e-12)
    np.testing.assert_array_equal(plan["x_ref"], plan.reference[:, 0])
    assert plan.table_columns[-2:] == ("x_ref", "y_ref") and "reference" not in plan.info


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_the_reference_survives_writing_and_reading_back(
    plan: Trajectory, tmp_path: Path, suffix: str
) -> None:
    path = tmp_path / f"plan{suffix}"
    (plan.to_csv if suffix == ".csv" else plan.to_json)(path)
    back = read_table(path, "four-mecanum-trailer").trajectory
    assert back.reference is not None
    np.testing.assert_array_equal(back.reference, plan.reference)  # bit for bit
    np.testing.assert_array_equal(back.table(), plan.table())
    assert back.table_columns == plan.table_columns


def test_a_trajectory_without_a_path_has_no_reference_columns() -> None:
    from mecatrail.simulation.simulator import simulate

    traj = simulate("four-mecanum-trailer", t_end=0.5, dt=0.25)
    assert traj.reference is None and traj.table_columns == traj.columns
    assert "x_ref" not in traj.to_csv().splitlines()[0]


def test_a_reference_of_the_wrong_shape_is_refused(plan: Trajectory) -> None:
    with pytest.raises(MecatrailError, match="reference") as error:
        Trajectory(plan.train, plan.t, plan.q, plan.qdot, reference=plan.reference[:-1])
    assert error.value.field == "reference"
