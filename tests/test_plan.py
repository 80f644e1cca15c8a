"""The planner (issue 22, item 4): collision-free for real, admissible, the goal reached,
reproducible, unsolvable cases refused in time with a clear message."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.motion.follow import follow
from mecatrail.planning.plan import plan
from mecatrail.world.maps import WorldMap
from plan_check import smallest_clearance
from plan_replay import resimulated

FOUR = "four-mecanum-trailer"
#: An L-shaped corridor 1.2 m wide, legs 3 m long, and a box in the corner.
WALLS = np.array([[0, 0], [3, 0], [3, 1.2], [1.2, 1.2], [1.2, 3], [0, 3]], dtype=float)
BOX = np.array([[0.0, 0.0], [0.25, 0.0], [0.25, 0.25], [0.0, 0.25]])
L_MAP = WorldMap((shapely.Polygon(BOX),), ("box",), shapely.Polygon(WALLS), source="L")
START, GOAL = (0.6, 2.5, -math.pi / 2), (2.2, 0.6, 0.0)


@pytest.fixture(scope="module")
def turn():  # type: ignore[no-untyped-def]
    return plan(FOUR, L_MAP, START, GOAL, clearance=0.05, time_limit=20.0, seed=3,
                wheel_limit=12.0, dt=0.02)  # fmt: skip


def test_collision_free_by_an_independent_check(turn) -> None:  # type: ignore[no-untyped-def]
    found = smallest_clearance(turn, [BOX], WALLS)
    assert found >= 0.05 - 1e-9
    assert turn.info["clearance"] >= 0.05
    # the planner's own exact figure and the independent one agree to the 5 mm outlines
    assert abs(found - turn.info["clearance"]) < 0.01


def test_a_motion_through_a_wall_fails_the_check() -> None:
    through = follow(FOUR, {"x_S": "0.6", "y_S": "2.5 - 0.3*t"}, t_end=10.0, dt=0.05)
    assert smallest_clearance(through, [BOX], WALLS) <= 0.0
    clipped = follow(FOUR, {"x_S": "0.6", "y_S": "2.5 - 0.3*t"}, t_end=3.0, dt=0.05)
    assert smallest_clearance(clipped, [BOX], WALLS) > 0.05  # the same leg, inside


def test_admissible_and_limited(turn) -> None:  # type: ignore[no-untyped-def]
    rate, closure = residuals(turn)
    assert rate <= 1e-8 and closure <= 1e-8
    assert np.abs(turn["alpha"]).max() <= 1.4
    wheels = np.column_stack([turn[w.name + "_dot"] for w in turn.train.bodies[0].wheels])
    assert np.abs(wheels).max() <= 12.0 * (1 + 1e-9)


def test_goal_reached(turn) -> None:  # type: ignore[no-untyped-def]
    chi = turn["psi"][-1] + turn["alpha"][-1]
    assert math.hypot(turn["x_S"][-1] - GOAL[0], turn["y_S"][-1] - GOAL[1]) <= 0.02
    assert abs(math.remainder(chi - GOAL[2], 2 * math.pi)) <= 0.02
    assert (turn["x_S"][0], turn["y_S"][0]) == pytest.approx(START[:2], abs=1e-12)


def test_resimulating_the_wheel_rates_reproduces_the_plan() -> None:
    forward = plan(FOUR, L_MAP, START, GOAL, direction="forward", time_limit=20.0, seed=2,
                   dt=0.01)  # fmt: skip
    run = resimulated(forward, FOUR)
    assert float(np.hypot(run["x_S"] - forward["x_S"], run["y_S"] - forward["y_S"]).max()) <= 1e-6


def test_the_same_seed_gives_the_same_plan() -> None:
    a = plan(FOUR, L_MAP, START, GOAL, time_limit=20.0, seed=5)
    b = plan(FOUR, L_MAP, START, GOAL, time_limit=20.0, seed=5)
    assert a.info["vertices"] == b.info["vertices"]
    assert np.array_equal(a.q, b.q)


def test_no_solution_ends_within_its_time_limit_with_a_clear_message() -> None:
    room = [shapely.box(1.5, 1.5, 3.0, 1.6), shapely.box(1.5, 2.9, 3.0, 3.0),
            shapely.box(1.5, 1.6, 1.6, 2.9), shapely.box(2.9, 1.6, 3.0, 2.9)]  # fmt: skip
    closed = WorldMap(tuple(room), walls=shapely.box(0, 0, 4, 4), source="closed")
    with pytest.raises(MecatrailError, match=r"no plan found within the time limit of 1 s"
                       r".*(the best attempt ends|no motion left the start,) [0-9.]+ m from the "
                       r"goal"):  # fmt: skip
        plan(FOUR, closed, (0.6, 0.6, 0.0), (2.2, 2.25, 0.0), time_limit=1.0)


def test_start_in_collision_names_the_body_and_the_obstacle() -> None:
    with pytest.raises(MecatrailError, match=r"start: body S collides with box"):
        plan(FOUR, L_MAP, (0.35, 0.2, math.pi / 2), GOAL, time_limit=1.0)
    with pytest.raises(MecatrailError, match=r"goal: body C is 0.21 m from walls"):
        plan(FOUR, L_MAP, START, GOAL, clearance=0.3, time_limit=1.0)


def test_goal_outside_the_map() -> None:
    with pytest.raises(MecatrailError, match=r"goal: \(7, 0.6\) is outside the map"):
        plan(FOUR, L_MAP, START, (7.0, 0.6, 0.0), time_limit=1.0)


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [("direction", "sideways", "direction: 'sideways' is not one of both, forward, reverse"),
     ("time_limit", 0.0, "time_limit: 0 must be a number > 0"),
     ("clearance", -1.0, "clearance: -1 must be a number >= 0"),
     ("seed", 1.5, "seed: 1.5 is not an integer >= 0")],
)  # fmt: skip
def test_bad_options(option: str, value: object, message: str) -> None:
    with pytest.raises(MecatrailError, match=message.replace("(", r"\(").replace(")", r"\)")):
        plan(FOUR, L_MAP, START, GOAL, **{option: value})  # type: ignore[arg-type]


def test_backing_into_a_bay_is_collision_free() -> None:
    """The figure's manoeuvre (seed 1): its search once kept edges OMPL's B-spline smoothing
    had made by subdividing along Reeds-Shepp curves, never checked; this run then backed
    the robot into the rack (-0.01 m)."""
    import tomllib

    from mecatrail.present.figures import PARKING_GOAL, PARKING_START, WAREHOUSE, parking

    data = tomllib.loads(WAREHOUSE.read_text())
    racks = [np.array(o["polygon"], dtype=float) for o in data["obstacles"]]
    walls = np.array(data["walls"]["polygon"], dtype=float)
    run = parking(0.05)
    assert smallest_clearance(run, racks, walls) >= 0.05 - 1e-9
    # the trailer backs into the bay; the omnidirectional lead pivots it about its axle
    # instead of shunting (it once drove forwards along the aisle and switched)
    assert run.info["motions"][-1][2] == -1
    assert run.info["switches"] == 0 and run.info["pivots"] >= 1
    chi = run["psi"][-1] + run["alpha"][-1]
    assert math.hypot(run["x_S"][-1] - PARKING_GOAL[0], run["y_S"][-1] - PARKING_GOAL[1]) < 0.02
    assert abs(math.remainder(chi - PARKING_GOAL[2], 2 * math.pi)) < 0.02
    assert (run["x_S"][0], run["y_S"][0]) == pytest.approx(PARKING_START[:2])


def test_a_goal_that_is_the_start_is_refused_with_a_clear_message() -> None:
    """Review of issue 22: the goal equal to the start once ended in an AssertionError (a
    traceback from the CLI) in the realisation of a zero-length edge."""
    with pytest.raises(MecatrailError, match=r"goal: \(0.6, 2.5, -1.5708\) is the start"):
        plan(FOUR, L_MAP, START, START, time_limit=1.0)


def test_a_coarse_table_interval_keeps_the_plan_and_its_clearance() -> None:
    """Review of issue 22: the realised motion's clearance was bounded from the table's own
    samples, so ``dt=0.4`` refused a valid plan through the benchmark's 0.8 m doorway
    ("closer than the clearance ... try another seed") that ``dt=0.02`` accepts: the same
    motion, only sampled more coarsely."""
    from pathlib import Path

    from mecatrail.world.maps import read_map

    door = read_map(Path(__file__).parents[1] / "benchmarks/planning/maps/doorway-0.8.dxf")
    ends = (1.0, 2.3, 0.0), (5.0, 0.8, 0.0)
    fine = plan(FOUR, door, *ends, time_limit=20.0, seed=1, dt=0.02)
    coarse = plan(FOUR, door, *ends, time_limit=20.0, seed=1, dt=0.4)
    assert coarse.info["vertices"] == fine.info["vertices"]
    assert coarse.info["clearance"] >= 0.05
    assert fine.info["clearance"] >= 0.05


def test_a_straight_plan_along_an_axis() -> None:
    """Review of issue 22: a plan whose edge keeps one coordinate constant (straight along
    x) once ended in a ValueError from numpy (its polynomial in time trimmed to a constant
    for that axis, of another length than the other's)."""
    aisle = WorldMap((), walls=shapely.box(0.0, 1.0, 6.0, 2.0), source="aisle")
    run = plan("differential-trailer", aisle, (1.5, 1.45, 0.0), (4.5, 1.45, 0.0),
               time_limit=5.0)  # fmt: skip
    assert run["x_S"][-1] == pytest.approx(4.5, abs=0.02)
    assert np.abs(run["y_S"] - 1.45).max() < 0.02
