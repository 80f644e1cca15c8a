r"""The search: OMPL's RRT (one way) or RRT-Connect (both ways) over the followed point's
pose, then OMPL's vertex reduction, every edge the steering curve of
:mod:`mecatrail.planning.steer`.

The state space is :math:`SE(2)`, the pose :math:`(x_S, y_S, \chi)` of the last trailer's
axle centre. Driving one way, it has the Dubins metric of a turning radius :math:`r` (in
reverse, of the pose turned by :math:`\pi`: a pose driven backwards is the turned pose
driven forwards) and one tree grows from the start (RRT, a tenth of its samples the goal);
both ways, the Reeds-Shepp metric and two trees (RRT-Connect, the goal's grown backwards).
A train that pivots (:mod:`mecatrail.planning.pivot`) searches one way in :math:`SE(2)`
with its own metric (straight chords: it turns on the spot), and its goal is a region:
every state from which :meth:`~mecatrail.planning.check.Checker.route` reaches the goal.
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
search is reproducible: its random numbers come from a seed, and a search given a
``budget`` stops after that many motions checked (OMPL's termination condition asks a count,
not a clock), so the same seed gives the same plan on a fast or a loaded machine; the time
limit is only the outer guard.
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

#: Motions a one-way stage of the staged search may check before the next stage begins.
STAGE_EDGES = 600
#: Largest share of the time left a one-way stage may take (a machine too slow for
#: :data:`STAGE_EDGES` within it gets another plan, but the last stage keeps its time).
STAGE_SHARE = 1 / 3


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


def _region(base: Any, si: Any, checker: Checker, goal: Pose, turn: float) -> Any:
    """The goal as a region: every state from which :meth:`Checker.route` reaches it (a
    train that pivots; its distance 0 there, else the distance to the goal plus 1 mm)."""

    class Region(base.GoalSampleableRegion):
        def __init__(self) -> None:
            super().__init__(si)
            self.setThreshold(1e-9)

        def distanceGoal(self, state: Any) -> float:
            here = (state.getX(), state.getY(), state.getYaw() + turn)
            if checker.route(here, goal) is not None:
                return 0.0
            return math.hypot(here[0] - goal[0], here[1] - goal[1]) + 1e-3

        def sampleGoal(self, state: Any) -> None:
            state.setX(goal[0])
            state.setY(goal[1])
            state.setYaw(math.remainder(goal[2] - turn, 2 * math.pi))

        def maxSampleCount(self) -> int:
            return 1

    return Region()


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
    budget: int | None = None,
) -> Found:
    """Search from ``start`` to ``goal`` within ``bounds`` for at most ``time_limit``
    seconds (the simplification included) and, given a ``budget``, at most that many
    motions checked; ``radius``: the metric's turning radius, ``step``: RRT-Connect's
    range [m]."""
    base, geometric, _control, util = load()
    util.RNG.setSeed(int(seed))
    one_way = checker.direction != "both"
    # one way: Dubins curves, in reverse those of the pose turned by pi (a pose driven
    # backwards is the turned pose driven forwards)
    turn = math.pi if checker.direction == "reverse" else 0.0
    if one_way and checker.pivots:  # it turns on the spot: straight chords, SE(2)'s metric
        space = base.SE2StateSpace()
    elif one_way:
        space = base.DubinsStateSpace(radius, False)
    else:
        space = base.ReedsSheppStateSpace(radius)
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
    region = None
    if one_way and checker.pivots:  # a state that reaches the goal ends the search
        if checker.route(start, goal) is not None:  # the start is in it (RRT asks no start)
            setup.clear()
            return Found((_pose(start), _pose(goal)), True, 0.0, 0.0, checker.edges,
                         checker.poses)  # fmt: skip
        region = _region(base, si, checker, goal, turn)
        setup.setStartState(a)
        setup.setGoal(region)
    else:
        setup.setStartAndGoalStates(a, b, 1e-6)
    # both ways: two trees (the goal's grows backwards, its edges driven either way);
    # one way: one tree from the start, a tenth of its samples the goal
    planner = geometric.RRT(si) if one_way else geometric.RRTConnect(si)
    planner.setRange(step)
    if one_way:
        planner.setGoalBias(0.1)
    setup.setPlanner(planner)
    began = time.perf_counter()
    deadline = began + max(float(time_limit), 0.05)
    first = checker.edges

    def done() -> bool:
        spent = budget is not None and checker.edges - first >= budget
        return spent or time.perf_counter() >= deadline

    status = setup.solve(base.PlannerTerminationCondition(done))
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
        if solved and region is not None and not _same(poses[-1], goal):
            poses = (*poses, _pose(goal))  # the route from the region's state to the goal
        end = poses[-1]
        gap = 0.0 if solved else math.hypot(end[0] - goal[0], end[1] - goal[1])
        if solved and not all(checker.route(a, b) is not None
                              for a, b in itertools.pairwise(poses)):  # fmt: skip
            solved, gap = False, math.nan  # pragma: no cover - every edge was checked
    seconds = time.perf_counter() - began
    setup.clear()
    return Found(poses, solved, gap, seconds, checker.edges, checker.poses)


def _pose(p: Any) -> Pose:
    return float(p[0]), float(p[1]), float(p[2])


def _same(a: Pose, b: Pose) -> bool:
    """The same pose to rounding: the position, and the heading modulo 2 pi."""
    turn = abs(math.remainder(a[2] - b[2], 2 * math.pi))
    return math.hypot(a[0] - b[0], a[1] - b[1]) < 1e-9 and turn < 1e-9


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
