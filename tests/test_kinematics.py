"""Admissible velocities: A(q) G(q) = 0 at random configurations for every preset."""

import numpy as np
import pytest

from mecatrail.analysis.kinematics import generic_point, solve
from mecatrail.model.presets import PRESETS, preset


@pytest.mark.parametrize("name", list(PRESETS))
def test_pfaffian_annihilates_admissible_velocities(name: str) -> None:
    kin = solve(preset(name).train)
    product = kin.constraints.pfaffian * kin.G
    for seed in (3, 4):
        point = generic_point(kin.constraints, seed)
        value = np.array(product.subs(point).evalf(), dtype=float)
        assert np.abs(value).max() < 1e-12
