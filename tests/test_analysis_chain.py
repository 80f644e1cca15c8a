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

import pytest

from mecatrail.analysis import report as chain
from mecatrail.analysis.kinematics import solve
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


def _counts(counts: chain.Counts, n: int) -> tuple[int, int, int, bool]:
    return counts.equations, counts.closure.rank, n - counts.closure.rank, counts.closure.certain


# the lead alone: (equations, closure rank) and its coordinates
LEADS = {"four": (4, 5, 7), "diff": (3, 4, 5)}
CASES = [("four", False), ("four", True), ("diff", False), ("diff", True)]


@pytest.mark.parametrize(("lead", "on_axle"), CASES)
@pytest.mark.parametrize("n", [1, 2])
def test_composed_counts_equal_the_whole_train(lead: str, on_axle: bool, n: int) -> None:
    kin = solve(_train(n, lead, on_axle))
    coordinates = len(kin.coordinates)
    assert _counts(chain.composed_counts(kin, CAP), coordinates) == _counts(
        chain.whole_counts(kin, CAP), coordinates
    )


@pytest.mark.slow
@pytest.mark.parametrize(("lead", "on_axle"), CASES)
def test_composed_counts_equal_the_whole_train_three_carts(lead: str, on_axle: bool) -> None:
    kin = solve(_train(3, lead, on_axle))
    coordinates = len(kin.coordinates)
    whole = chain.whole_counts(kin, CAP)
    assert whole.closure.certain
    assert _counts(chain.composed_counts(kin, CAP), coordinates) == _counts(whole, coordinates)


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
        assert counts.closure.certain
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
    assert _counts(chain.composed_counts(kin, CAP), coordinates) == _counts(whole, coordinates)
