"""The counts composed along the chain of hitches against the whole-train computation.

The composition (``mecatrail.analysis.report.composed_counts``, ``docs/analysis.md``,
"Long trains"): the equations add trailer by trailer (block-triangular Pfaffian) and the
closure rank adds the increment of each hitch's local two-body train. For N <= 3 carts the
composed counts equal the whole-train counts (Pfaffian rank and Lie closure of the whole
``G``). For larger N the test checks the pattern the composition proves: every cart of one
hitch kind adds the same increment (5 equations, 2 to the closure rank, 3 holonomic), the
increment measured on the short trains here.
"""

from __future__ import annotations

import warnings

import pytest

from mecatrail.analysis import report
from mecatrail.analysis.chain import counts as chain
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.liealgebra import RankUncertainWarning
from mecatrail.cli.analyze import report as analyze_report
from mecatrail.constraints.derive import derive
from mecatrail.model import parts
from mecatrail.model.geometry import Hitch, Train

CAP = 24


def _train(n: int, lead: str, on_axle: bool) -> Train:
    if lead == "four":
        body = parts.four_mecanum(roller_angle="delta")
        values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": 0.7853981633974483}
    else:
        body = parts.axle("C", "psi", wheels=("phi1", "phi2"), half_track="l_C", radius="R_C")
        values = {"l_C": 0.15, "R_C": 0.05}
    hitched = parts.trailers(n)
    suffix = [""] if n == 1 else [str(k) for k in range(1, n + 1)]
    for k, s in enumerate(suffix, start=1):
        values |= {f"l_S{s}": 0.1, f"R_S{s}": 0.04, f"b_S{s}": 0.25}
        if not on_axle:
            values[f"b_T{k}" if k > 1 else "b_C"] = 0.12 if k > 1 else 0.3
    if on_axle:
        hitched = [(Hitch(0, h.b_rear, h.angle), b) for h, b in hitched]
    return parts.train(body, hitched, values, f"{lead}-{n}")


def _counts(counts: chain.Counts, n: int) -> tuple[int, int, int]:
    return counts.equations, counts.closure.rank, n - counts.closure.rank


def _honest(counts: chain.Counts, carts: int) -> None:
    """One cart: the composed count is the whole-train count (the local train of hitch 1 is
    the train), certain. Two or more: the composition is proved an upper bound only
    (``docs/analysis.md``), so it must not claim certainty, and must say why."""
    found = counts.closure
    if carts == 1:
        assert found.certain and found.reason == ""
    else:
        assert not found.certain and found.bound == "upper"
        assert found.reason == chain.COMPOSED_REASON


# the lead alone: (equations, closure rank) and its coordinates
LEADS = {"four": (4, 5, 7), "diff": (3, 4, 5)}
CASES = [("four", False), ("four", True), ("diff", False), ("diff", True)]


@pytest.mark.parametrize(("lead", "on_axle"), CASES)
@pytest.mark.parametrize("n", [1, 2])
def test_composed_counts_equal_the_whole_train(lead: str, on_axle: bool, n: int) -> None:
    kin = solve(_train(n, lead, on_axle))
    coordinates = len(kin.coordinates)
    composed, whole = chain.composed_counts(kin, CAP), chain.whole_counts(kin, CAP)
    assert whole.closure.certain
    assert _counts(composed, coordinates) == _counts(whole, coordinates)
    _honest(composed, n)


@pytest.mark.slow
@pytest.mark.parametrize(("lead", "on_axle"), CASES)
def test_composed_counts_equal_the_whole_train_three_carts(lead: str, on_axle: bool) -> None:
    kin = solve(_train(3, lead, on_axle))
    coordinates = len(kin.coordinates)
    whole = chain.whole_counts(kin, CAP)
    assert whole.closure.certain
    composed = chain.composed_counts(kin, CAP)
    assert _counts(composed, coordinates) == _counts(whole, coordinates)
    _honest(composed, 3)


@pytest.mark.slow
@pytest.mark.parametrize(("lead", "on_axle"), CASES)
def test_counts_for_one_to_eight_carts_follow_the_pattern(lead: str, on_axle: bool) -> None:
    # the pattern: each cart adds 5 coordinates, 5 equations, 2 to the closure rank (so 3
    # holonomic: its hitch closure twice, its heading from its wheels); the increments are
    # those the whole-train comparison above confirms for N <= 3
    equations, rank, coordinates = LEADS[lead]
    for n in range(1, 9):
        constraints = derive(_train(n, lead, on_axle))
        counts = chain.composed_counts(constraints, CAP)
        assert len(constraints.coordinates) == coordinates + 5 * n
        _honest(counts, n)
        assert (counts.equations, counts.closure.rank) == (equations + 5 * n, rank + 2 * n)


def test_one_increment_per_hitch_kind() -> None:
    # the local trains of hitches 2 and 3 are the same up to names: computed once
    train = _train(3, "four", False)
    assert chain._kind(chain._local(train, 2)) == chain._kind(chain._local(train, 3))
    assert chain._kind(chain._local(train, 1)) != chain._kind(chain._local(train, 2))


def _pivot_train(n: int) -> Train:
    # a lead on two fixed conventional wheels with crossing axles: it can only turn about
    # its centre (1 degree of freedom), so the whole train moves along one vector field and
    # its closure rank is 1 for any number of carts (the whole-train count below)
    from mecatrail.model.geometry import Body, conventional

    lead = Body(
        "C",
        "psi",
        (
            conventional("phi1", (0, "l_C"), "R_C"),
            conventional("phi2", ("rho", 0), "R_C", "pi/2"),
        ),
    )
    values = {"l_C": 0.15, "R_C": 0.05, "rho": 0.2, "b_C": 0.3}
    for k in range(1, n + 1):
        values |= {f"l_S{k}": 0.1, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
        if k > 1:
            values[f"b_T{k}"] = 0.12
    return parts.train(lead, parts.trailers(n), values, f"pivot-{n}")


def test_composed_counts_of_a_lead_that_cannot_move_freely() -> None:
    # the local two-body train of hitch 2 drives cart 1 by any twist its wheels admit; in
    # this train cart 1 only swings with the lead, so the local increment (2) is wrong:
    # the composed rank must not be 3 where the whole train's is 1
    kin = solve(_pivot_train(2))
    coordinates = len(kin.coordinates)
    whole = chain.whole_counts(kin, CAP)
    assert whole.closure.rank == 1
    composed = chain.composed_counts(kin, CAP)  # computed whole: certain
    assert _counts(composed, coordinates) == _counts(whole, coordinates)
    assert composed.closure.certain


def test_a_composed_rank_says_it_is_an_upper_bound_once(monkeypatch, tmp_path) -> None:
    # the analysis of two on-axle carts behind a differential drive: the closure rank (the
    # whole-train count, 8) composed, so not certain; one warning that says why, computed
    # and again loaded from the cache; one cart: certain, no warning
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    for _ in range(2):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            found = report.analyze(_train(2, "diff", True))
        uncertain = [w for w in caught if issubclass(w.category, RankUncertainWarning)]
        assert len(uncertain) == 1
        assert (
            str(uncertain[0].message)
            == f"closure rank 8 is an upper bound: {chain.COMPOSED_REASON}"
        )
        assert (found.closure_rank, found.rank_certain, found.rank_bound) == (8, False, "upper")
        data = found.to_dict()
        assert (data["rank_certain"], data["rank_bound"]) == (False, "upper")
        assert data["rank_reason"] == chain.COMPOSED_REASON
    text = analyze_report(found).splitlines()
    assert f"closure rank:    8 (an upper bound: {chain.COMPOSED_REASON})" in text
    with warnings.catch_warnings():
        warnings.simplefilter("error", RankUncertainWarning)
        one = report.analyze(_train(1, "diff", True))
    assert one.rank_certain and one.rank_bound == "" and one.closure_rank == 6
