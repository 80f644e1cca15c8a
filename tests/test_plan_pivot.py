"""Pivots (issue 22): the omnidirectional lead turns the last trailer about its axle centre
instead of shunting. Decided from the derived structure; the pivot's states exact; a plan
with pivots holds every check a plan must (independent collision check, residuals, limits,
goal, re-simulation)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from constraint_check import residuals
from mecatrail.model.source import as_scenario
from mecatrail.motion.flatness import structure
from mecatrail.planning.pieces import Turning
from mecatrail.planning.pivot import can_pivot, pivot
from mecatrail.planning.plan import plan
from mecatrail.world.maps import WorldMap
from plan_check import smallest_clearance
from plan_replay import holds, resimulated

FOUR = "four-mecanum-trailer"
#: A corridor 1.5 m wide and 4 m long, closed at both ends: the train must turn round in it.
WALLS = np.array([[0, 0], [4, 0], [4, 1.5], [0, 1.5]], dtype=float)
CORRIDOR = WorldMap((), (), shapely.Polygon(WALLS), source="corridor")
START, GOAL = (3.0, 0.75, 0.0), (1.0, 0.75, math.pi)


@pytest.mark.parametrize(
    ("source", "expected"),
    [(FOUR, True), ("two-mecanum-trailer", True), ("differential-trailer", False),
     ("examples/warehouse-tug.toml", False), ("examples/three-trailer.toml", False)],
)  # fmt: skip
def test_a_pivot_is_decided_from_the_derived_structure(source: str, expected: bool) -> None:
    """Only a last trailer hitched to a lead whose wheels admit every twist pivots: not
    behind a differential drive (its axle forbids the sideways twist), not behind another
    trailer (its hitch point cannot move across it)."""
    st = structure(as_scenario(source, "test").train)
    assert can_pivot(st) is expected
    assert st.omnidirectional is (source != "differential-trailer")


def test_a_pivot_is_decided_from_the_lead_not_from_a_name(tmp_path: Path) -> None:
    """An omni base that is no preset (three omni wheels, 120 deg apart) pivots; the
    four-wheel Mecanum lead with a fifth, conventional wheel (it forbids the sideways
    twist) does not."""
    assert can_pivot(structure(as_scenario("examples/omni-cart.toml", "test").train))
    text = (Path(__file__).parents[1] / "examples" / "four-mecanum-trailer.toml").read_text()
    fifth = ('[[bodies.wheels]]\nname = "phi5"\nkind = "conventional"\nposition = [0, "l_C"]\n'
             'radius = "R_C"\nheading = 0\n\n[bodies.outline]\nlength = 0.44')  # fmt: skip
    (tmp_path / "fixed.toml").write_text(text.replace("[bodies.outline]\nlength = 0.44", fifth, 1))
    assert not can_pivot(structure(as_scenario(str(tmp_path / "fixed.toml"), "test").train))


def test_the_pivot_states_are_a_rigid_rotation_about_the_axle_with_exact_rates() -> None:
    base = np.array([[0.37, 0.2, 0.3], [0.0, 0.2, 0.3]])  # lead, trailer at S = (0, 0.2)
    turning = Turning(pivot((0.0, 0.2, 0.3), (0.0, 0.2, 2.0)), base, 3.0)
    t = np.linspace(0.0, 3.0, 61)
    h = 1e-6
    at, up, down = turning.at(t), turning.at(t + h), turning.at(t - h)
    inner = slice(1, -1)
    assert np.allclose((up.P - down.P)[:, inner] / (2 * h), at.V[:, inner], atol=1e-7)
    assert np.allclose((up.theta - down.theta)[:, inner] / (2 * h), at.omega[:, inner],
                       atol=1e-7)  # fmt: skip
    assert np.allclose(at.P[1], [0.0, 0.2], atol=1e-15)  # the axle centre stays
    assert np.allclose(at.theta[0] - at.theta[1], 0.0, atol=1e-15)  # the hitch holds
    assert at.theta[1, -1] == pytest.approx(2.0, abs=1e-12)
    assert np.abs(at.omega[:, [0, -1]]).max() == 0.0  # from rest to rest
    radius = np.hypot(*(at.P[0] - at.P[1]).T)
    assert np.allclose(radius, 0.37, atol=1e-12)


@pytest.fixture(scope="module")
def turned():  # type: ignore[no-untyped-def]
    return plan(FOUR, CORRIDOR, START, GOAL, clearance=0.05, time_limit=20.0, seed=1,
                wheel_limit=12.0, dt=0.01)  # fmt: skip


def test_turning_round_in_a_closed_corridor_needs_no_switch(turned) -> None:  # type: ignore[no-untyped-def]
    """A corridor too narrow for a U-turn of the rigid train: the old planner shunted (or
    found nothing); the pivot turns the trailer on the spot."""
    assert turned.info["pivots"] >= 1
    assert turned.info["switches"] == 0


def test_a_plan_with_pivots_is_collision_free_admissible_and_limited(turned) -> None:  # type: ignore[no-untyped-def]
    found = smallest_clearance(turned, [], WALLS)
    assert found >= 0.05 - 1e-9
    assert abs(found - turned.info["clearance"]) < 0.01
    holds(turned, GOAL, 1.4, 12.0)


def test_resimulating_a_plan_with_pivots_reproduces_it(turned) -> None:  # type: ignore[no-untyped-def]
    run = resimulated(turned, FOUR)
    assert float(np.hypot(run["x_S"] - turned["x_S"], run["y_S"] - turned["y_S"]).max()) <= 1e-6
    assert float(np.abs(run["psi"] - turned["psi"]).max()) <= 1e-6


def test_a_goal_one_pivot_away_is_reached_by_that_pivot() -> None:
    """Start and goal at the same point, headings 0.5 rad apart, in an empty room: the
    start is in the goal region (one pivot reaches the goal). The search once never asked
    the start and drove 2 m round (two pivots and two edges)."""
    walls = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    room = WorldMap((), (), shapely.Polygon(walls), source="room")
    run = plan(FOUR, room, (2.0, 2.0, 0.0), (2.0, 2.0, 0.5), time_limit=10.0, seed=1)
    assert run.info["motions"] == [[[2.0, 2.0, 0.0], [2.0, 2.0, 0.5], "pivot"]]
    assert run.info["length"] == 0.0 and run.info["switches"] == 0
    assert np.hypot(run["x_S"] - 2.0, run["y_S"] - 2.0).max() <= 1e-9  # the axle stays
    rate, closure = residuals(run)
    assert rate <= 1e-8 and closure <= 1e-8
    chi = run["psi"] + run["alpha"]
    assert abs(chi[-1] - 0.5) <= 1e-9 and smallest_clearance(run, [], walls) >= 0.05


def test_a_pivot_from_a_heading_given_many_turns_round_is_exact() -> None:
    """A start heading of 1e12 rad (finite, so accepted) is the heading -0.6576 rad. A
    pivot from the start as given (the start in the goal region) turned 1e12 + phi, and
    the pieces after it were shifted by some 1e12, whose rounding (1e-4 rad) broke the
    trailer's axle constraint (an error about lateral slip): the headings are taken modulo
    2 pi on input."""
    h = 1e12
    run = plan(FOUR, CORRIDOR, (3.0, 0.75, h), (1.0, 0.75, h + math.pi), clearance=0.05,
               time_limit=20.0, seed=1)  # fmt: skip
    assert run.info["pivots"] >= 1
    rate, closure = residuals(run)
    assert rate <= 1e-8 and closure <= 1e-8
    chi = run["psi"][-1] + run["alpha"][-1]
    assert math.hypot(run["x_S"][-1] - 1.0, run["y_S"][-1] - 0.75) <= 0.02
    assert abs(math.remainder(chi - math.remainder(h + math.pi, 2 * math.pi), 2 * math.pi)) <= 0.02
    assert smallest_clearance(run, [], WALLS) >= 0.05 - 1e-9


def test_a_goal_heading_many_turns_round_gives_an_exact_plan() -> None:
    """A dock parallel to the aisle (the route into it ends with a pivot onto the goal's
    heading), the goal's heading 2 pi k (k ~ 1.6e11, about 1e12 rad): the approach's
    pivot once turned from 1e12 + pi/2, and the plan returned had constraint residuals of
    2e-5 (the rounding of 1e12 rad), a plan that looked right and was not."""
    from mecatrail.world.maps import read_map

    dock = Path(__file__).parents[1] / "benchmarks" / "planning" / "maps" / "parallel-dock-1.4.toml"
    h = 1e12 - math.remainder(1e12, 2 * math.pi)
    run = plan(FOUR, read_map(dock), (0.8, 1.25, 0.0), (3.35, 0.275, h), time_limit=10.0,
               seed=1)  # fmt: skip
    assert run.info["motions"][-1][2] == "pivot"
    rate, closure = residuals(run)
    assert rate <= 1e-8 and closure <= 1e-8
    chi = run["psi"][-1] + run["alpha"][-1]
    assert math.hypot(run["x_S"][-1] - 3.35, run["y_S"][-1] - 0.275) <= 0.02
    assert abs(math.remainder(chi - h, 2 * math.pi)) <= 0.02


def test_a_pillar_inside_the_swept_disc_but_clear_of_both_ends_refuses_the_pivot() -> None:
    """Two thin pillars 0.5 m either side of the axle: the straight train is clear of them
    heading 0 and heading pi, but its lead sweeps through one of them turning either way
    round. The pivot must be refused (its sweep checked, not its ends), a small pivot that
    stops short of the pillar allowed, and the plan found turns elsewhere, clear by the
    tests' own check."""
    from mecatrail.planning.check import Checker
    from mecatrail.planning.field import build, samples
    from mecatrail.world.outlines import outlines

    train = as_scenario(FOUR, "test").train
    walls = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    pillars = [shapely.Point(2.0, 2.0 + d).buffer(0.03, 8) for d in (0.5, -0.5)]
    world = WorldMap(tuple(pillars), (), shapely.Polygon(walls), source="pillars")
    shapes = [outlines(train)[b.name] for b in train.bodies]
    field = build(world.obstacles, world.walls, tuple(world.bounds), 0.02, world.resolution)
    checker = Checker(structure(train), tuple(samples(s, 0.02) for s in shapes), field, 0.05,
                      1.4, "forward", 2, 0.0, world, tuple(shapes), pivots=True)  # fmt: skip
    a, b = (2.0, 2.0, 0.0), (2.0, 2.0, math.pi)
    assert checker.pose_ok(a) and checker.pose_ok(b)
    assert checker.route(a, b) is None
    assert checker.route(a, (2.0, 2.0, -math.pi + 1e-3)) is None  # the other way round
    short = checker.route(a, (2.0, 2.0, 0.3))
    assert short is not None and len(short) == 1 and short[0].turn == pytest.approx(0.3)
    run = plan(FOUR, world, a, b, clearance=0.05, time_limit=20.0, seed=1)
    rings = [np.asarray(p.exterior.coords)[:-1] for p in pillars]
    assert smallest_clearance(run, rings, walls) >= 0.05 - 1e-9
    assert math.hypot(run["x_S"][-1] - 2.0, run["y_S"][-1] - 2.0) <= 0.02
