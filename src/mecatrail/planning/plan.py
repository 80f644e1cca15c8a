r"""``plan``: a collision-free motion of a train from a start to a goal pose of its followed
point, forwards, in reverse or both, on a map.

1. The search (:mod:`mecatrail.planning.search`): OMPL's RRT-Connect over the followed
   point's pose with the train's steering curve, every outline held clear of the map by the
   clearance through a conservative distance field, every hitch within its limit.
2. The realisation (:mod:`mecatrail.planning.timed`): each edge driven from rest to rest,
   the followed point's path handed to ``follow``'s exact machinery
   (:class:`~mecatrail.motion.reference.Reference`, :func:`~mecatrail.motion.plan.trajectory`,
   retimed for a wheel limit): every coordinate and rate, the constraints exact. A train that
   is not flat is driven by ``follow``'s closed loop (:func:`~mecatrail.motion.tracking.track`)
   from its straight start along that reference.
3. The check: the plan's fine grid holds the hitch and wheel limits, and the swept area of
   every body (:func:`mecatrail.world.envelope.envelope`, conservative between samples)
   keeps the clearance, exactly (Shapely).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Mapping
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.model.source import Source, as_scenario
from mecatrail.motion.dense import dense
from mecatrail.motion.flatness import structure
from mecatrail.motion.limits import HITCH_LIMIT, check_hitch, check_limit, check_wheels
from mecatrail.motion.path import Path, expression_path
from mecatrail.motion.plan import independent_of, retime, trajectory
from mecatrail.motion.reference import Reference
from mecatrail.motion.tracking import Tracker, track
from mecatrail.planning import inputs
from mecatrail.planning.check import Checker
from mecatrail.planning.field import build, samples
from mecatrail.planning.search import Found, search, unsolved
from mecatrail.planning.timed import SPEED, TURN_RATE, timed
from mecatrail.planning.verify import clearance as realised
from mecatrail.simulation.times import sample_times
from mecatrail.simulation.trajectory import Trajectory
from mecatrail.world.maps import WorldMap, read_map
from mecatrail.world.outlines import outlines
from mecatrail.world.place import placed

#: Spacing of the outlines' sample points in the search [m].
SPACING = 0.02


def _map(value: WorldMap | str | FilePath) -> WorldMap:
    if isinstance(value, WorldMap):
        return value
    if isinstance(value, str | FilePath):
        return read_map(value)
    raise MecatrailError(f"map: {value!r} is not a map or a map file", field="map",
                         allowed="a WorldMap or a map file (.yaml, .toml, .dxf)")  # fmt: skip


def _radius(st: Any) -> float:
    """The search metric's turning radius: the followed point's radius at which a hitch of
    an on-axle or off-axle link stands at half the default limit, at least 0.25 m."""
    links = [k for k in st.links if k.kind != "given"]
    if not links:
        return 0.25
    return max(0.25, max(k.b_rear + k.b_front for k in links) / math.tan(0.5 * HITCH_LIMIT))


def plan(
    source: Source,
    map: WorldMap | str | FilePath,
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    *,
    initial: Mapping[str, float] | None = None,
    direction: str = "both",
    clearance: float = 0.05,
    hitch_limit: float = HITCH_LIMIT,
    wheel_limit: float | None = None,
    time_limit: float = 10.0,
    seed: int = 1,
    speed: float = SPEED,
    dt: float = 0.05,
    parameters: Mapping[str, float] | None = None,
) -> Trajectory:
    r"""Plan a collision-free motion of ``source`` from ``start`` to ``goal``.

    Parameters
    ----------
    source
        A preset name, a train file, a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`, with at least one trailer.
    map
        A :class:`~mecatrail.world.maps.WorldMap` or a map file (ROS ``.yaml``, polygon
        ``.toml``, ``.dxf``).
    start, goal
        Poses ``(x, y, chi)`` of the followed point (the last trailer's axle centre and its
        heading) [m, m, rad]; the train starts straight, the lead's pose at the goal is free.
    initial
        ``{"alpha": value}``: an omnidirectional lead holds its hitch angle at that value
        (default 0); a lead that is not omnidirectional starts there (closed loop).
    direction
        ``"both"`` (switches allowed, at rest), ``"forward"`` or ``"reverse"``.
    clearance
        The distance [m] every body's outline keeps from every obstacle and the walls.
    hitch_limit, wheel_limit
        :math:`|\alpha| \le` ``hitch_limit`` on every hitch; the lead's wheels within
        ``wheel_limit`` [rad/s] (the plan is slowed down where needed).
    time_limit
        The longest search [s] (the simplification included), default 10.
    seed
        The search's random seed (the same seed gives the same plan).
    speed, dt
        Top speed of the followed point [m/s]; sampling interval of the table [s].
    parameters
        Parameter values to change.

    Returns
    -------
    Trajectory
        The plan in ``follow``'s table format (every coordinate and rate, the reference
        ``x_ref``, ``y_ref``), with ``info``: ``switches``, ``length`` [m] of the followed
        point's path, ``clearance`` [m] (exact, of the realised motion), ``planning_time``
        [s] (wall clock, from the map's field to the search's end; ``planning_cpu`` the
        process's CPU time over the same span), ``edges`` tried, ``vertices``, ``mode``.

    Raises
    ------
    MecatrailError
        Bad input; a start or goal outside the map or too close to an obstacle (naming the
        body and the obstacle); no plan within the time limit (saying how far the best
        attempt got).
    """
    began = time.perf_counter()
    scenario = as_scenario(source, "plan")
    base = scenario.train
    train = base.with_parameters(dict(parameters)) if parameters else base
    st = structure(train, base)
    start = inputs.pose(start, "start")
    goal = inputs.pose(goal, "goal")
    inputs.distinct(start, goal)
    direction = inputs.direction(direction)
    clearance = inputs.positive(clearance, "clearance", zero=True)
    time_limit = inputs.positive(time_limit, "time_limit", top=inputs.MAX_TIME)
    speed = inputs.positive(speed, "speed")
    dt = inputs.positive(dt, "dt")
    seed = inputs.seed(seed)
    hitch_limit = check_limit("hitch_limit", hitch_limit)
    if wheel_limit is not None:
        wheel_limit = check_limit("wheel_limit", wheel_limit)
    alpha0, offset = _initial(st, dict(initial or {}))
    world = _map(map)
    shapes = outlines(train)
    names = [b.name for b in train.bodies]
    points = tuple(samples(shapes[n], SPACING) for n in names)
    m = max(2, 1 + sum(1 for k in st.links if k.kind != "given"))
    for where, p in (("start", start), ("goal", goal)):
        inputs.inside(where, p, tuple(world.bounds))
    setup, cpu = time.perf_counter(), time.process_time()
    field = build(world.obstacles, world.walls, tuple(world.bounds), SPACING, world.resolution)
    limit = min(hitch_limit, 3.0) * (0.98 if st.flat else 0.7)
    searched = 0.0
    while True:
        checker = Checker(st, points, field, clearance, limit, direction, m, alpha0, world,
                          tuple(shapes[n] for n in names))  # fmt: skip
        if not searched:
            for where, p in (("start", start), ("goal", goal)):
                straight = checker.straight(p).poses[:, 0, :]
                if where == "start" and offset:  # the lead turned by --initial
                    straight[0] = _lead(st, straight, offset)
                inputs.clear(where, {n: placed(shapes[n], *straight[k])
                                     for k, n in enumerate(names)}, world, clearance)  # fmt: skip
        found = _staged(checker, start, goal, tuple(world.bounds), began + time_limit, seed,
                        _radius(st))  # fmt: skip
        searched += found.seconds
        if not found.solved:
            raise unsolved(found, start, goal, time_limit)
        planning_time = time.perf_counter() - setup
        planning_cpu = time.process_time() - cpu
        try:
            result, grid = _realise(train, base, st, scenario, checker, found.poses, speed,
                                    dt, alpha0, offset, hitch_limit, wheel_limit,
                                    began + time_limit)  # fmt: skip
            break
        except MecatrailError as exc:  # the realisation left a limit: search again, stricter
            if exc.field == "time_limit" or time.perf_counter() - began > time_limit:
                raise MecatrailError(
                    f"plan: no plan within the time limit of {time_limit:g} s: a path was "
                    f"found, but {exc}; give a longer --time-limit",
                    field="time_limit", value=time_limit, allowed="a longer time limit",
                ) from None  # fmt: skip
            if "limit" not in str(exc):
                raise
            seed, limit = seed + 1, 0.8 * limit
    smallest, body, when = realised(grid, world)  # on the fine grid, whatever ``dt``
    if smallest < clearance - 1e-9:
        raise MecatrailError(  # pragma: no cover - the search's field is conservative
            f"plan: the realised plan's {body} comes {smallest:.3g} m from an obstacle at "
            f"t = {when:.3g} s, closer than the clearance {clearance:g} m; try another seed",
            field="clearance", value=smallest, allowed=f">= {clearance:g} m",
        )  # fmt: skip
    curves = [checker.curve(a, b) for a, b in itertools.pairwise(found.poses)]
    signs = [c.sign for c in curves if c is not None]
    result.info.update({
        "switches": int(sum(1 for a, b in itertools.pairwise(signs) if a != b)),
        "length": float(sum(c.length() for c in curves if c is not None)),
        "clearance": smallest,
        "planning_time": planning_time,
        "search_time": searched,
        "planning_cpu": planning_cpu,
        "edges": found.edges,
        "vertices": [list(p) for p in found.poses],
        "seed": seed,
        "direction": direction,
        "start": list(start),
        "goal": list(goal),
        "map": world.source,
    })  # fmt: skip
    return result


def _staged(
    checker: Checker, start: Any, goal: Any, bounds: tuple[float, ...], deadline: float,
    seed: int, radius: float,
) -> Found:  # fmt: skip
    """Search one way first, then the other, then both (see the module doc): a plan that
    needs no switch is found by the one-way search, which is faster."""
    stages = ["forward", "reverse", "both"] if checker.direction == "both" else [checker.direction]
    edges = 0
    for k, way in enumerate(stages):
        left = deadline - time.perf_counter()
        last = k == len(stages) - 1
        budget = left if last else min(0.15 * left, 1.5)
        staged = dataclasses.replace(checker, direction=way, edges=edges)
        found = search(staged, start, goal, bounds, time_limit=max(budget, 0.05), seed=seed,
                       radius=radius, step=1.0)  # fmt: skip
        edges = found.edges
        if found.solved or last:
            return dataclasses.replace(found, seconds=found.seconds)
    raise AssertionError  # pragma: no cover - the last stage returns


def _initial(st: Any, initial: dict[str, float]) -> tuple[float, dict[str, float]]:
    """The lead's held hitch angle (omnidirectional lead) and the start offset (others)."""
    angle = st.train.hitches[0].angle
    for name in initial:
        if name != angle:
            raise MecatrailError(f"initial: {name!r} cannot be given; the start pose fixes the "
                                 f"train but its first hitch angle {angle}", field="initial",
                                 value=name, allowed=angle)  # fmt: skip
    value = float(initial.get(angle, 0.0))
    if st.omnidirectional:
        return value, {}
    return 0.0, ({angle: value} if initial else {})


def _lead(st: Any, straight: np.ndarray, offset: dict[str, float]) -> np.ndarray:
    r"""The lead's start pose ``(x, y, psi)`` with the first hitch at ``offset`` (else
    straight), every body behind it where the straight train at the start puts it, so the
    followed point starts at the start pose: :math:`\psi = \theta_1 - \alpha`,
    :math:`C = Q + b_{front}\,e(\psi)`, :math:`Q = C_0 - b_{front}\,e(\theta_1)` the hitch
    point of the straight train (``straight``: its poses ``(bodies, 3)``)."""
    lead = np.array(straight[0], dtype=float)
    if not offset:
        return lead
    link = next(k for k in st.links if k.index == 0)
    front = link.b_front if link.kind != "on-axle" else 0.0
    theta = float(straight[1, 2])
    psi = theta - float(next(iter(offset.values())))
    q = lead[:2] - front * np.array([math.cos(theta), math.sin(theta)])
    return np.array([*(q + front * np.array([math.cos(psi), math.sin(psi)])), psi])


def _realise(
    train: Any, base: Any, st: Any, scenario: Any, checker: Checker, vertices: tuple[Any, ...],
    speed: float, dt: float, alpha0: float, offset: dict[str, float], hitch_limit: float,
    wheel_limit: float | None, deadline: float,
) -> tuple[Trajectory, Trajectory]:  # fmt: skip
    """The exact plan (or, not flat, the closed loop along it) through ``vertices``, and
    the same motion on its fine grid (where the limits and the clearance are checked)."""
    edges, rates = [], []
    for a, b in itertools.pairwise(vertices):
        e = checker.curve(a, b)
        assert e is not None
        poses = checker.sampled(e, 64)
        s = np.linspace(0.0, 1.0, poses.poses.shape[1])
        rates.append(float(np.abs(np.diff(poses.poses[:, :, 2], axis=1) / np.diff(s)).max()))
        edges.append(e)
    schedule = timed(edges, rates, speed, TURN_RATE)
    path: Path = schedule.path(st.followed)
    if alpha0 and st.omnidirectional:
        extra = expression_path({train.hitches[0].angle: repr(alpha0)})
        path = Path((*path.names, *extra.names), path.functions + extra.functions, path.t_end,
                    path.text)  # fmt: skip
    reference = Reference(st, path, schedule.t_end, schedule.reverse)
    independent = independent_of(base, scenario.drives)
    info: dict[str, Any] = {"path": path.text, "flatness": st.why, "hitch_limit": hitch_limit}
    timing = None
    if wheel_limit is not None:
        info["wheel_limit"] = wheel_limit
        timing = retime(reference, train, wheel_limit, dt, schedule.t_end, base)
        result = trajectory(train, reference, timing.tau, independent, info, timing.rate,
                            timing.t, base)  # fmt: skip
    else:
        result = trajectory(train, reference, sample_times(schedule.t_end, dt), independent,
                            info, base=base)  # fmt: skip
    fine = dense(train, reference, independent, timing, base)
    check_hitch(fine.fine, hitch_limit, "the planned motion folds the train")
    check_wheels(fine.fine, wheel_limit)
    followed = np.column_stack([result[n] for n in st.followed])
    stops = np.append(schedule.starts, schedule.t_end)
    info["stops"] = (timing.t_of(stops)[0] if timing is not None else stops).tolist()
    result.info["stops"] = info["stops"]
    if st.flat:
        result.info["mode"] = "plan"
        result.info.update(fine.largest())
        grid = fine.fine
    else:
        x, y, chi = vertices[0]
        lead = _lead(st, checker.straight((x, y, chi)).poses[:, 0], offset)
        begin = {**dict(zip(train.bodies[0].position, lead[:2], strict=True)),
                 train.bodies[0].heading: float(lead[2]), train.hitches[0].angle: 0.0}
        begin.update(offset)
        if time.perf_counter() >= deadline:
            raise MecatrailError("the time ran out before the closed loop began",
                                 field="time_limit", value=deadline)  # fmt: skip
        run = track(fine, result.t, begin, Tracker(), wheel_limit=wheel_limit, base=base,
                    deadline=deadline)  # fmt: skip
        check_hitch(run.fine, hitch_limit, "the closed loop along the plan folds the train")
        check_wheels(run.fine, wheel_limit, "the tracker's corrections go beyond it")
        result, grid = run.samples, run.fine
        result.info.update(info)
        result.info["mode"] = "closed loop"
    return dataclasses.replace(result, reference=followed), grid
