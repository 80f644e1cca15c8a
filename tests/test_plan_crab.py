"""Crab turns (issue 22): a train that pivots chooses its hitch angle while the last trailer
turns about its axle centre S, so a turn fits where the rigid pivot's sweep does not. The
turn's states exact (S at rest, the hitch held, the rates the derivatives); a plan with a
crab turn holds every check a plan must (independent collision check, residuals, limits,
goal, re-simulation)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from mecatrail.model.source import as_scenario
from mecatrail.motion.flatness import structure
from mecatrail.planning.crab import Crab, candidates, sampled, swing
from mecatrail.planning.pivot import pivot
from mecatrail.planning.plan import plan
from mecatrail.world.maps import WorldMap
from mecatrail.world.outlines import outlines
from plan_check import smallest_clearance
from plan_replay import holds, resimulated

FOUR = "four-mecanum-trailer"
CLEARANCE = 0.05
#: A closed bay 1.4 m long and 1.3 m wide: the train stands in its middle, lengthwise, and
#: must turn round on the spot (too short to drive the axle anywhere first).
LENGTH, WIDTH = 1.4, 1.3
WALLS = np.array([[0, 0], [LENGTH, 0], [LENGTH, WIDTH], [0, WIDTH]], dtype=float)
BAY = WorldMap((), (), shapely.Polygon(WALLS), source="bay")
START, GOAL = (0.7, 0.65, 0.0), (0.7, 0.65, math.pi)


def _farthest(source: str) -> float:
    """The largest distance from S of any outline point of the straight train (closed
    form from the outlines and the hitch: the lead's corners at ``b_rear + b_front + xi``)."""
    train = as_scenario(source, "test").train
    link = structure(train).links[-1]
    shapes = outlines(train)
    lead = np.asarray(shapes[train.bodies[0].name].exterior.coords)
    trailer = np.asarray(shapes[train.bodies[-1].name].exterior.coords)
    ahead = lead + np.array([link.b_rear + link.b_front, 0.0])
    return float(max(np.hypot(*ahead.T).max(), np.hypot(*trailer.T).max()))


def test_the_bay_is_too_narrow_for_the_rigid_pivot() -> None:
    """A rigid half-turn about S carries the farthest outline point (a lead corner, 0.62 m
    from S) through the direction across the bay: it needs half a width of 0.67 m."""
    far = _farthest(FOUR)
    assert far == pytest.approx(math.hypot(0.12 + 0.25 + 0.22, 0.2), abs=1e-12)
    assert far + CLEARANCE > WIDTH / 2


@pytest.mark.parametrize(("source", "kind"), [(FOUR, 0), (FOUR, 1), (FOUR, 3),
                                              ("two-mecanum-trailer", 1)])  # fmt: skip
def test_a_crab_turn_keeps_the_axle_at_rest_with_exact_rates(source: str, kind: int) -> None:
    """Fold, lag and lead-first turns: S at rest to 1e-9, the trailer's heading and the
    hitch angle along the waypoints, the velocities the derivatives of the positions, the
    hitch point the same seen from either body, from rest to rest."""
    st = structure(as_scenario(source, "test").train)
    link = st.links[-1]
    crab = candidates(pivot((0.4, -0.3, 0.5), (0.4, -0.3, 0.5 + 2.6)), 0.1, 1.3)[kind]
    assert isinstance(crab, Crab)
    w = np.array(crab.waypoints)  # fold: chi held first; lag: psi first; lead first: psi last
    held = {0: w[1, 0] - w[0, 0], 1: (w[1] - w[0]) @ [1, -1], 3: (w[3] - w[2]) @ [1, -1]}
    assert held[kind] == pytest.approx(0.0, abs=1e-12)
    timed = swing(crab, st, 0.8)
    t = np.linspace(0.0, timed.duration, 401)
    h = 1e-6
    at, up, down = timed.at(t), timed.at(t + h), timed.at(t - h)
    assert np.abs(at.P[1] - [0.4, -0.3]).max() <= 1e-9  # the axle centre stays
    assert np.abs(at.V[1]).max() == 0.0
    inner = (np.abs(t[:, None] - timed.starts[None, :]).min(axis=1) > 2 * h) & (t < t[-1] - h)
    assert np.allclose(((up.P - down.P) / (2 * h))[:, inner], at.V[:, inner], atol=1e-7)
    assert np.allclose(((up.theta - down.theta) / (2 * h))[:, inner], at.omega[:, inner],
                       atol=1e-7)  # fmt: skip
    psi, chi = at.theta
    q_lead = at.P[0] - link.b_front * np.stack([np.cos(psi), np.sin(psi)], -1)
    q_trailer = at.P[1] + link.b_rear * np.stack([np.cos(chi), np.sin(chi)], -1)
    assert np.abs(q_lead - q_trailer).max() <= 1e-12
    ends = timed.at(np.concatenate([timed.starts, [timed.duration]]))
    assert np.allclose(ends.theta[1], [w[0] for w in crab.waypoints], atol=1e-12)
    assert np.allclose(ends.theta[1] - ends.theta[0], [w[1] for w in crab.waypoints],
                       atol=1e-12)  # fmt: skip
    assert np.abs(ends.omega).max() == 0.0 and np.abs(ends.V).max() == 0.0
    assert np.abs(at.theta[1] - at.theta[0]).max() <= 1.3 + 1e-12
    assert abs(chi[-1] - chi[0] - crab.turn) < 1e-12


@pytest.fixture(scope="module")
def turned():  # type: ignore[no-untyped-def]
    return plan(FOUR, BAY, START, GOAL, clearance=CLEARANCE, time_limit=20.0, seed=1,
                wheel_limit=12.0, dt=0.01)  # fmt: skip


def test_turning_round_in_a_bay_too_narrow_for_the_pivot_is_a_crab_turn(turned) -> None:  # type: ignore[no-untyped-def]
    """On main the planner found nothing here within 20 s (its rigid pivot does not fit,
    and the bay leaves no room to drive the axle elsewhere); the crab turn needs no
    switch, and S stays where it is for the whole plan."""
    assert turned.info["crabs"] == 1
    assert turned.info["switches"] == 0
    assert np.abs(turned["x_S"] - START[0]).max() <= 1e-9
    assert np.abs(turned["y_S"] - START[1]).max() <= 1e-9


def test_a_plan_with_a_crab_turn_is_collision_free_admissible_and_limited(turned) -> None:  # type: ignore[no-untyped-def]
    found = smallest_clearance(turned, [], WALLS)
    assert found >= CLEARANCE - 1e-9
    assert abs(found - turned.info["clearance"]) < 0.01
    holds(turned, GOAL, 1.4, 12.0)
    assert np.abs(turned["alpha"]).max() > 0.5  # it folded


def test_resimulating_a_plan_with_a_crab_turn_reproduces_it(turned) -> None:  # type: ignore[no-untyped-def]
    run = resimulated(turned, FOUR)
    assert float(np.hypot(run["x_S"] - turned["x_S"], run["y_S"] - turned["y_S"]).max()) <= 1e-6
    assert float(np.abs(run["psi"] - turned["psi"]).max()) <= 1e-6


@pytest.mark.parametrize("source", [FOUR, "two-mecanum-trailer"])
def test_no_outline_point_of_a_sampled_crab_turn_moves_more_than_the_spacing(source: str) -> None:
    """The checker's bound between samples: every vertex of every outline (the lead's swing
    about the hitch point and the trailer's about S included), placed at each sample of
    every candidate, moves at most the spacing to the next sample."""
    train = as_scenario(source, "test").train
    st = structure(train)
    shapes = outlines(train)
    rings = [np.asarray(shapes[b.name].exterior.coords)[:-1] for b in train.bodies]
    radii = np.array([np.hypot(*r.T).max() for r in rings])
    spacing = 0.02
    for crab in candidates(pivot((0.4, -0.3, 0.5), (0.4, -0.3, 0.5 + 2.6)), 0.1, 1.3):
        poses = sampled(crab, st, radii, spacing).poses
        for k, ring in enumerate(rings):
            x, y, th = (poses[k, :, i][:, None] for i in range(3))
            c, s = np.cos(th), np.sin(th)
            world = np.stack([x + c * ring[:, 0] - s * ring[:, 1],
                              y + s * ring[:, 0] + c * ring[:, 1]], axis=-1)  # fmt: skip
            moved = np.hypot(*np.diff(world, axis=0).transpose(2, 0, 1))
            assert moved.max() <= spacing * (1 + 1e-12)
