r"""The search: OMPL's RRT (one way) or RRT-Connect (both ways) over the followed point's
pose, then OMPL's vertex reduction, every edge the steering curve of
:mod:`mecatrail.planning.steer`.

The state space is :math:`SE(2)`, the pose :math:`(x_S, y_S, \chi)` of the last trailer's
axle centre. Driving one way, it has the Dubins metric of a turning radius :math:`r` (in
reverse, of the pose turned by :math:`\pi`: a pose driven backwards is the turned pose
driven forwards) and one tree grows from the start (RRT, a tenth of its samples the goal);
both ways, the Reeds-Shepp metric and two trees (RRT-Connect, the goal's grown backwards).
Nearest neighbours and the extension step follow curves a train can drive, so the states
come with headings along the motion. The edges OMPL asks about are judged by
:class:`~mecatrail.planning.check.Checker` for the steering curve between the two states (a
custom ``MotionValidator``), in the order OMPL gives them: every edge of the path returned
is a curve the plan will drive. Both are probabilistically complete for this steering (it
connects poses close in the Dubins/Reeds-Shepp sense, the curve converging to the straight
segment; not every pair close in position: a chord across the heading needs a curvature
like 1/L), neither
is asymptotically optimal; OMPL's path simplifier then drops vertices (``reduceVertices``,
``collapseCloseVertices``: every new edge checked). Its other steps (shortcuts between
points inside edges, B-spline smoothing) subdivide edges along the state space's own curves,
assuming that a part of a valid motion is valid -- true for those curves, not for this
steering -- so they are not used; the returned edges are all checked once more. The
search is reproducible: its random numbers come from a seed.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import Any

from mecatrail.core.errors import MecatrailError
from mecatrail.planning.check import Checker
from mecatrail.planning.omplib import load

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class Found:
    """The search's result: the vertices (poses, start to goal), whether they reach the
    goal, the distance of the best attempt's end to the goal (0 when solved), the time
    searched and simplified [s], and the checker's counts."""

    poses: tuple[Pose, ...]
    solved: bool
    gap: float
    seconds: float
    edges: int
    states: int


def _motion_validator(base: Any, si: Any, checker: Checker, turn: float) -> Any:
    class Validator(base.MotionValidator):
        def checkMotion(self, s1: Any, s2: Any, *rest: Any) -> bool:
            a = (s1.getX(), s1.getY(), s1.getYaw() + turn)
            b = (s2.getX(), s2.getY(), s2.getYaw() + turn)
            return checker.edge_ok(a, b)

    return Validator(si)


def search(
    checker: Checker,
    start: Pose,
    goal: Pose,
    bounds: tuple[float, ...],
    *,
    time_limit: float,
    seed: int,
    radius: float,
    step: float,
) -> Found:
    """Search from ``start`` to ``goal`` within ``bounds`` for at most ``time_limit``
    seconds (the simplification included); ``radius``: the metric's turning radius,
    ``step``: RRT-Connect's range [m]."""
    base, geometric, _control, util = load()
    util.RNG.setSeed(int(seed))
    one_way = checker.direction != "both"
    # one way: Dubins curves, in reverse those of the pose turned by pi (a pose driven
    # backwards is the turned pose driven forwards)
    turn = math.pi if checker.direction == "reverse" else 0.0
    space = base.DubinsStateSpace(radius, False) if one_way else base.ReedsSheppStateSpace(radius)
    limits = base.RealVectorBounds(2)
    limits.setLow(0, bounds[0])
    limits.setLow(1, bounds[1])
    limits.setHigh(0, bounds[2])
    limits.setHigh(1, bounds[3])
    space.setBounds(limits)
    si = base.SpaceInformation(space)
    si.setStateValidityChecker(
        lambda s: checker.pose_ok((s.getX(), s.getY(), s.getYaw() + turn))
    )
    validator = _motion_validator(base, si, checker, turn)
    si.setMotionValidator(validator)
    si.setup()
    setup = geometric.SimpleSetup(si)
    a, b = space.allocState(), space.allocState()
    for state, pose in ((a, start), (b, goal)):
        state.setX(pose[0])
        state.setY(pose[1])
        state.setYaw(math.remainder(pose[2] - turn, 2 * math.pi))
    setup.setStartAndGoalStates(a, b, 1e-6)
    # both ways: two trees (the goal's grows backwards, its edges driven either way);
    # one way: one tree from the start, a tenth of its samples the goal
    planner = geometric.RRT(si) if one_way else geometric.RRTConnect(si)
    planner.setRange(step)
    if one_way:
        planner.setGoalBias(0.1)
    setup.setPlanner(planner)
    began = time.perf_counter()
    status = setup.solve(float(time_limit))
    text = str(status)
    solved = "Exact" in text
    poses: tuple[Pose, ...] = ()
    gap = math.inf
    if solved or "Approximate" in text:
        path = setup.getSolutionPath()
        if solved:  # only the steps that keep vertices (see the module doc)
            simplifier = geometric.PathSimplifier(si)
            for _ in range(3):
                if not simplifier.reduceVertices(path) and not simplifier.collapseCloseVertices(
                    path
                ):
                    break
        poses = tuple(
            (path.getState(i).getX(), path.getState(i).getY(), path.getState(i).getYaw() + turn)
            for i in range(path.getStateCount())
        )
        end = poses[-1]
        gap = 0.0 if solved else math.hypot(end[0] - goal[0], end[1] - goal[1])
        if solved and not all(checker.edge_ok(a, b) for a, b in itertools.pairwise(poses)):
            solved, gap = False, math.nan  # pragma: no cover - every edge was checked
    seconds = time.perf_counter() - began
    setup.clear()
    return Found(poses, solved, gap, seconds, checker.edges, checker.poses)


def unsolved(found: Found, start: Pose, goal: Pose, time_limit: float) -> MecatrailError:
    """The error for a search that found no plan: how far its best attempt got."""
    if found.poses and math.isfinite(found.gap):
        end = found.poses[-1]
        best = (
            f"; the best attempt ends {found.gap:.3g} m from the goal, at "
            f"({end[0]:.3g}, {end[1]:.3g}, {end[2]:.3g})"
        )
    else:
        far = math.hypot(goal[0] - start[0], goal[1] - start[1])
        best = f"; no motion left the start, {far:.3g} m from the goal"
    return MecatrailError(
        f"plan: no plan found within the time limit of {time_limit:g} s "
        f"({found.edges} motions tried){best}; give more time (--time-limit), a smaller "
        "clearance, or check that the goal can be reached",
        field="time_limit",
        value=time_limit,
        allowed="a reachable goal",
    )
