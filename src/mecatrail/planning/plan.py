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
from mecatrail.planning.crab import Crab, Swing
from mecatrail.planning.field import build, samples
from mecatrail.planning.pieces import Pieces, Turning, turned
from mecatrail.planning.pivot import Pivot, can_pivot
from mecatrail.planning.search import STAGE_EDGES, STAGE_SHARE, Found, search, unsolved
from mecatrail.planning.steer import Edge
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
    # headings modulo 2 pi: a heading many turns round (1e12) keeps its rounding otherwise
    start = _wrapped(inputs.pose(start, "start"))
    goal = _wrapped(inputs.pose(goal, "goal"))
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
                          tuple(shapes[n] for n in names), pivots=can_pivot(st),
                          goal=goal)  # fmt: skip
        if not searched:
            for where, p in (("start", start), ("goal", goal)):
                straight = checker.straight(p).poses[:, 0, :]
                if where == "start" and offset:  # the lead turned by --initial
                    straight[0] = _lead(st, straight, offset)
                inputs.clear(where, {n: placed(shapes[n], *straight[k])
                                     for k, n in enumerate(names)}, world, clearance)  # fmt: skip
        found, staged = _staged(checker, start, goal, tuple(world.bounds), began + time_limit,
                                seed, _radius(st))  # fmt: skip
        searched += found.seconds
        if not found.solved:
            raise unsolved(found, start, goal, time_limit)
        motions = staged.expand(found.poses)
        planning_time = time.perf_counter() - setup
        planning_cpu = time.process_time() - cpu
        try:
            result, grid = _realise(train, base, st, scenario, checker, motions, speed,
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
    # a switch: two successive curves driven opposite ways (a pivot drives neither way)
    signs = [c.sign for c in motions if isinstance(c, Edge)]
    result.info.update({
        "switches": int(sum(1 for a, b in itertools.pairwise(signs) if a != b)),
        "pivots": int(sum(1 for c in motions if isinstance(c, Pivot))),
        "crabs": int(sum(1 for c in motions if isinstance(c, Crab))),
        "length": float(sum(c.length() for c in motions)),
        "clearance": smallest,
        "planning_time": planning_time,
        "search_time": searched,
        "planning_cpu": planning_cpu,
        "edges": found.edges,
        "vertices": [list(p) for p in found.poses],
        "motions": [[list(c.a), list(c.b), "pivot" if isinstance(c, Pivot) else int(c.sign)]
                    for c in motions],
        "seed": seed,
        "direction": direction,
        "start": list(start),
        "goal": list(goal),
        "map": world.source,
    })  # fmt: skip
    return result


def _wrapped(p: tuple[float, float, float]) -> tuple[float, float, float]:
    r"""The pose with its heading in :math:`[-\pi, \pi]` (exact: ``math.remainder``)."""
    return p[0], p[1], math.remainder(p[2], 2 * math.pi)


def _staged(
    checker: Checker, start: Any, goal: Any, bounds: tuple[float, ...], deadline: float,
    seed: int, radius: float,
) -> tuple[Found, Checker]:  # fmt: skip
    """Search one way first, then the other, then both (see the module doc): a plan that
    needs no switch is found by a one-way search, which is faster. Each one-way stage may
    check at most :data:`~mecatrail.planning.search.STAGE_EDGES` motions (a count, not a
    time, so a seed gives the same plan on any machine) and, on a machine too slow for
    that, at most :data:`~mecatrail.planning.search.STAGE_SHARE` of the time left, so the
    last stage (both ways, the only one that finds a plan needing a switch) keeps most of
    the time limit; only the time limit is a clock."""
    stages = ["forward", "reverse", "both"] if checker.direction == "both" else [checker.direction]
    edges = 0
    for k, way in enumerate(stages):
        last = k == len(stages) - 1
        staged = dataclasses.replace(checker, direction=way, edges=edges)
        left = deadline - time.perf_counter()
        found = search(staged, start, goal, bounds,
                       time_limit=left if last else STAGE_SHARE * left,
                       seed=seed, radius=radius, step=1.0,
                       budget=None if last else STAGE_EDGES)  # fmt: skip
        edges = found.edges
        if found.solved or last:
            return found, staged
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


def _runs(motions: list[Edge | Pivot]) -> list[list[Edge] | Pivot]:
    """The motions as runs of successive curves and single pivots."""
    out: list[list[Edge] | Pivot] = []
    for c in motions:
        if isinstance(c, Pivot):
            out.append(c)
        elif out and isinstance(out[-1], list):
            out[-1].append(c)
        else:
            out.append([c])
    return out


def _reference(
    train: Any, st: Any, checker: Checker, motions: list[Edge | Pivot], speed: float,
    alpha0: float,
) -> tuple[Any, float, np.ndarray, str]:  # fmt: skip
    """The reference through ``motions`` (a :class:`~mecatrail.motion.reference.Reference`,
    or with pivots :class:`~mecatrail.planning.pieces.Pieces`), its horizon, the times of
    its stops and its text."""
    pieces: list[Reference | Turning | Swing] = []
    piece: Reference | Turning | Swing
    starts, stops, t = [], [], 0.0
    for run in _runs(motions):
        starts.append(t)
        if isinstance(run, Pivot):  # rigid, or a crab turn (stops between its legs)
            piece, local = turned(run, st, checker.straight(run.a).poses[:, 0, :], TURN_RATE)
            stops.extend((t + local).tolist())
            t += piece.duration
        else:
            rates = []
            for e in run:
                poses = checker.sampled(e, 64).poses
                s = np.linspace(0.0, 1.0, poses.shape[1])
                rates.append(float(np.abs(np.diff(poses[:, :, 2], axis=1) / np.diff(s)).max()))
            schedule = timed(run, rates, speed, TURN_RATE)
            path: Path = schedule.path(st.followed)
            if alpha0 and st.omnidirectional:
                extra = expression_path({train.hitches[0].angle: repr(alpha0)})
                path = Path((*path.names, *extra.names), path.functions + extra.functions,
                            path.t_end, path.text)  # fmt: skip
            piece = Reference(st, path, schedule.t_end, schedule.reverse)
            stops.extend((t + schedule.starts).tolist())
            t += schedule.t_end
        pieces.append(piece)
    count = sum(1 for c in motions if isinstance(c, Pivot))
    text = f"{len(motions) - count} planned edges" + (f", {count} pivots" if count else "")
    if len(pieces) == 1 and isinstance(pieces[0], Reference):
        return pieces[0], t, np.append(stops, t), pieces[0].path.text
    return Pieces(tuple(pieces), np.array(starts), t, text), t, np.append(stops, t), text


def _realise(
    train: Any, base: Any, st: Any, scenario: Any, checker: Checker, motions: list[Any],
    speed: float, dt: float, alpha0: float, offset: dict[str, float], hitch_limit: float,
    wheel_limit: float | None, deadline: float,
) -> tuple[Trajectory, Trajectory]:  # fmt: skip
    """The exact plan (or, not flat, the closed loop along it) through ``motions``, and
    the same motion on its fine grid (where the limits and the clearance are checked)."""
    reference, t_end, stops, text = _reference(train, st, checker, motions, speed, alpha0)
    independent = independent_of(base, scenario.drives)
    info: dict[str, Any] = {"path": text, "flatness": st.why, "hitch_limit": hitch_limit}
    timing = None
    if wheel_limit is not None:
        info["wheel_limit"] = wheel_limit
        timing = retime(reference, train, wheel_limit, dt, t_end, base)
        result = trajectory(train, reference, timing.tau, independent, info, timing.rate,
                            timing.t, base)  # fmt: skip
    else:
        result = trajectory(train, reference, sample_times(t_end, dt), independent,
                            info, base=base)  # fmt: skip
    fine = dense(train, reference, independent, timing, base)
    check_hitch(fine.fine, hitch_limit, "the planned motion folds the train")
    check_wheels(fine.fine, wheel_limit)
    followed = np.column_stack([result[n] for n in st.followed])
    info["stops"] = (timing.t_of(stops)[0] if timing is not None else stops).tolist()
    result.info["stops"] = info["stops"]
    if st.flat:
        result.info["mode"] = "plan"
        result.info.update(fine.largest())
        grid = fine.fine
    else:
        x, y, chi = motions[0].a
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
