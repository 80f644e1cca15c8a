r"""The naive baseline of the planning benchmark: OMPL's control-based RRT in the train's
full configuration space, the exact kinematics as its propagator, no flat outputs.

The state is the reduced configuration :math:`z` (lead ``x, y``, heading, every hitch
angle), the control the train's independent velocities :math:`u` (its wheel rates, each
within :math:`\pm` ``rate``), the propagator :math:`\dot z = G_z(z)\,u` (mecatrail's derived
:math:`G`, classic Runge-Kutta steps of 0.05 s). A state is valid when every hitch is within
its limit and every body (placed by the hitch closures, eq. 23) is clear of the map by the
clearance through the planner's own field (:mod:`mecatrail.planning.field`). The goal is the
straight train at the goal pose, reached within 0.15 (Euclidean in :math:`z`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from mecatrail.analysis.kinematics import solve
from mecatrail.model.source import Source, as_scenario
from mecatrail.motion.flatness import structure
from mecatrail.numeric.evaluate import compiled
from mecatrail.planning.check import Checker
from mecatrail.planning.field import build, samples
from mecatrail.planning.omplib import load
from mecatrail.planning.plan import SPACING
from mecatrail.planning.poses import Poses
from mecatrail.world.maps import WorldMap
from mecatrail.world.outlines import outlines


@dataclass(frozen=True)
class Naive:
    """Whether the baseline reached the goal, its time [s] and the length of its lead's
    path [m]."""

    solved: bool
    seconds: float
    length: float


def naive(
    source: Source,
    world: WorldMap,
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    *,
    clearance: float = 0.05,
    hitch_limit: float = 1.4,
    time_limit: float = 10.0,
    rate: float = 15.0,
    seed: int = 1,
) -> Naive:
    """Plan with the baseline (see the module doc)."""
    base, _geometric, control, util = load()
    scenario = as_scenario(source, "plan")
    train = scenario.train
    st = structure(train)
    kinematics = solve(train, scenario.drives)
    nk = compiled(kinematics)
    p = np.array([train.parameter_values[n] for n in nk.parameters])
    coords = list(train.coordinates)
    lead = train.bodies[0]
    reduced = [*lead.position, lead.heading, *(h.angle for h in train.hitches)]
    zi = [coords.index(n) for n in reduced]
    shapes = outlines(train)
    points = tuple(samples(shapes[b.name], SPACING) for b in train.bodies)
    field = build(world.obstacles, world.walls, tuple(world.bounds), SPACING, world.resolution)
    checker = Checker(st, points, field, clearance, hitch_limit, "both", 2)
    nz, nu = len(zi), len(scenario.drives)

    def poses_of(z: np.ndarray) -> Poses:
        out = np.zeros((len(train.bodies), 1, 3))
        out[0, 0] = z[0], z[1], z[2]
        for link in st.links:
            x, y, th = out[link.index, 0]
            rear = th + z[3 + link.index]
            qx, qy = x - link.b_front * math.cos(th), y - link.b_front * math.sin(th)
            sx, sy = qx - link.b_rear * math.cos(rear), qy - link.b_rear * math.sin(rear)
            out[link.index + 1, 0] = sx, sy, rear
        return Poses(out, np.array(z[3:])[:, None], 1.0)

    def full(z: np.ndarray) -> np.ndarray:
        q = np.zeros(len(coords))
        q[zi] = z
        poses = poses_of(z).poses[:, 0]
        for k, body in enumerate(train.bodies[1:], start=1):
            q[coords.index(body.position[0])], q[coords.index(body.position[1])] = poses[k, :2]
        return q

    def valid(z: np.ndarray) -> bool:
        if np.abs(z[3:]).max(initial=0.0) > hitch_limit:
            return False
        return bool(checker.margin(poses_of(z))[0] >= clearance)

    space = base.RealVectorStateSpace(nz)
    bounds = base.RealVectorBounds(nz)
    x0, y0, x1, y1 = world.bounds
    for k, (lo, hi) in enumerate([(x0, x1), (y0, y1), (-4 * math.pi, 4 * math.pi)]
                                 + [(-hitch_limit, hitch_limit)] * (nz - 3)):  # fmt: skip
        bounds.setLow(k, lo)
        bounds.setHigh(k, hi)
    space.setBounds(bounds)
    controls = control.RealVectorControlSpace(space, nu)
    cb = base.RealVectorBounds(nu)
    cb.setLow(-rate)
    cb.setHigh(rate)
    controls.setBounds(cb)
    setup = control.SimpleSetup(controls)
    util.RNG.setSeed(int(seed))

    def is_valid(state: Any) -> bool:
        return valid(np.array([state[i] for i in range(nz)]))

    def propagate(state: Any, u: Any, duration: float, result: Any) -> None:
        z = np.array([state[i] for i in range(nz)])
        v = np.array([u[i] for i in range(nu)])
        steps = max(1, math.ceil(duration / 0.05))
        h = duration / steps
        for _ in range(steps):
            def f(zz: np.ndarray) -> np.ndarray:
                return np.asarray(nk.qdot(full(zz), v, p))[zi]
            k1 = f(z)
            k2 = f(z + 0.5 * h * k1)
            k3 = f(z + 0.5 * h * k2)
            k4 = f(z + h * k3)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        for i in range(nz):
            result[i] = float(z[i])

    setup.setStateValidityChecker(is_valid)
    setup.setStatePropagator(propagate)
    si = setup.getSpaceInformation()
    si.setPropagationStepSize(0.2)
    si.setMinMaxControlDuration(1, 10)
    a, b = space.allocState(), space.allocState()
    for state, pose in ((a, start), (b, goal)):
        lead = checker.straight(pose).poses[0, 0]
        z = [lead[0], lead[1], lead[2]] + [0.0] * (nz - 3)
        for i in range(nz):
            state[i] = float(z[i])
    setup.setStartAndGoalStates(a, b, 0.15)
    setup.setPlanner(control.RRT(si))
    began = time.perf_counter()
    status = setup.solve(float(time_limit))
    seconds = time.perf_counter() - began
    solved = "Exact" in str(status)
    length = 0.0
    if solved:
        path = setup.getSolutionPath().asGeometric()
        xy = np.array([[path.getState(i)[0], path.getState(i)[1]]
                       for i in range(path.getStateCount())])  # fmt: skip
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    setup.clear()
    return Naive(solved, seconds, length)
