"""The staged search is reproducible on a loaded machine (issue 22): its one-way stages end
after a number of motions checked, not after a number of seconds, so a seed gives the same
plan however slow the machine is; only the time limit is a clock."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from mecatrail.planning import check
from mecatrail.planning.plan import plan

MAP = Path(__file__).parents[1] / "benchmarks" / "planning" / "maps" / "aisles-1.3.toml"
START, GOAL = (0.65, 4.0, -math.pi / 2), (4.45, 4.0, math.pi / 2)


def _plan() -> dict:
    run = plan("four-mecanum-trailer", MAP, START, GOAL, time_limit=60.0, seed=1)
    return {k: run.info[k] for k in ("vertices", "motions", "switches", "edges")}


@pytest.mark.slow
def test_a_slow_machine_gives_the_same_plan(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every motion check made 5 ms slower (a loaded machine): the same plan. With the
    stages' wall-clock budgets (1.5 s at most each) the forward stage, which finds this
    plan after some 670 checks on a quiet machine, ran out and a later stage returned
    another plan."""
    quiet = _plan()
    checked = check.Checker.edge_ok

    def slow(self: check.Checker, a: tuple[float, ...], b: tuple[float, ...]) -> bool:
        time.sleep(0.005)
        return checked(self, a, b)

    monkeypatch.setattr(check.Checker, "edge_ok", slow)
    assert _plan() == quiet


TURNED = Path(__file__).parents[1] / "benchmarks" / "planning" / "maps" / "corner-1.0.toml"


@pytest.mark.slow
def test_the_one_way_stages_leave_the_search_both_ways_its_time(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A clock that advances 10 ms per motion checked and stands still otherwise (a slow
    machine, made exact): with 8 s, 800 motions in all. This corner needs a switch, which
    only the last stage (both ways, some 150 motions here) finds; the one-way stages, each
    allowed 600 motions, may take only a share of the time left, else the forward stage
    took 600, the reverse the other 200 and the last stage got nothing (no plan)."""
    from types import SimpleNamespace

    from mecatrail.planning import plan as planning
    from mecatrail.planning import search

    now = [0.0]
    clock = SimpleNamespace(perf_counter=lambda: now[0], process_time=lambda: now[0])
    checked = check.Checker.edge_ok

    def tick(self: check.Checker, a: tuple[float, ...], b: tuple[float, ...]) -> bool:
        now[0] += 0.01
        return checked(self, a, b)

    monkeypatch.setattr(check.Checker, "edge_ok", tick)
    monkeypatch.setattr(search, "time", clock)
    monkeypatch.setattr(planning, "time", clock)
    run = plan("four-mecanum-trailer", TURNED, (0.5, 4.0, math.pi / 2), (4.0, 0.5, 0.0),
               time_limit=8.0, seed=1)  # fmt: skip
    assert run.info["switches"] == 1  # found by the last stage
    assert run.info["edges"] * 0.01 <= 8.0 + 1e-9  # within the (simulated) time limit
