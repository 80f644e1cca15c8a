"""The composed counts against the whole-train computation at four carts (review of issue
23): tests/test_analysis_chain.py compares them for N <= 3 only and checks N = 4..8 against
the pattern, which the composition produces by construction (one memoized increment per
hitch kind). Off-axle hitches, where the whole-train closure is cheap at N = 4 (about 5 s
behind a differential drive, 19 s behind four Mecanum wheels; on-axle ones take 250-300 s)."""

from __future__ import annotations

import pytest

from mecatrail.analysis.chain import counts as chain
from mecatrail.analysis.kinematics import solve
from test_analysis_chain import CAP, _counts, _train


@pytest.mark.slow
@pytest.mark.parametrize("lead", ["four", "diff"])
def test_composed_counts_equal_the_whole_train_four_carts(lead: str) -> None:
    kin = solve(_train(4, lead, False))
    coordinates = len(kin.coordinates)
    whole = chain.whole_counts(kin, CAP)
    assert whole.closure.certain
    assert _counts(chain.composed_counts(kin, CAP), coordinates) == _counts(whole, coordinates)
