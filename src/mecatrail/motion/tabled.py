r"""Tracking a plan given as a table (``mecatrail follow --plan plan.csv``): the closed loop of
:mod:`mecatrail.motion.tracking` from an offset, the executed run checked against a map.

The table (every coordinate and rate at its sample times, as ``plan`` and ``follow``
write it) becomes the reference :math:`z_{ref}(t)`, :math:`u_{ref}(t)` through quintic
splines of its samples (:class:`~mecatrail.motion.grid.Spline`); the run is the closed loop
(or, without feedback, the open loop on the plan's inputs) from ``initial``. Its limits are
checked on the integrator's steps; with a map, its swept area
(:func:`mecatrail.world.envelope.envelope`, conservative between samples) must keep the
clearance from every obstacle, else the run is refused naming the body, the obstacle and
where.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.motion.dense import Dense, largest_info
from mecatrail.motion.grid import Spline
from mecatrail.motion.limits import HITCH_LIMIT, advice, check_hitch, check_limit, check_wheels
from mecatrail.motion.plan import independent_of
from mecatrail.motion.tracking import Tracker, track
from mecatrail.simulation.trajectory import Trajectory
from mecatrail.world.envelope import envelope
from mecatrail.world.maps import WorldMap


def track_table(
    plan: Trajectory,
    *,
    initial: Mapping[str, float] | None = None,
    feedback: Tracker | None = None,
    hitch_limit: float = HITCH_LIMIT,
    wheel_limit: float | None = None,
    world: WorldMap | None = None,
    clearance: float = 0.0,
) -> Trajectory:
    """Drive ``plan.train`` along the plan table ``plan`` from ``initial`` (see the module
    doc); ``feedback`` the tracker (``None``: open loop); ``world``: the map the executed run
    is checked against, keeping ``clearance`` [m]."""
    hitch_limit = check_limit("hitch_limit", hitch_limit)
    if wheel_limit is not None:
        wheel_limit = check_limit("wheel_limit", wheel_limit)
    if plan.t.size < 6:
        raise MecatrailError(f"plan: {plan.t.size} samples; a plan table needs at least 6",
                             field="plan", value=plan.t.size, allowed=">= 6 samples")  # fmt: skip
    if not plan.independent:  # a table read back: the train's default inputs
        plan = dataclasses.replace(plan, independent=independent_of(plan.train))
    both = Spline(plan.t, np.hstack([plan.q, plan.qdot]))
    reference = Dense(plan, None, 0.0, both)
    run = track(reference, plan.t, dict(initial or {}), feedback, wheel_limit=wheel_limit)
    kind = "closed loop" if feedback is not None else "open loop"
    most = float(max((np.abs(plan[h.angle]).max() for h in plan.train.hitches), default=0.0))
    check_hitch(run.fine, hitch_limit, advice(kind, reference=most))
    check_wheels(run.fine, wheel_limit, "the tracker's corrections go beyond it")
    result = run.samples
    info: dict[str, Any] = {**result.info, "mode": kind, "hitch_limit": hitch_limit,
                            "path": "a plan table"}  # fmt: skip
    info.update(largest_info(run.fine))
    if wheel_limit is not None:
        info["wheel_limit"] = wheel_limit
    if world is not None:
        swept = envelope(result, world)
        smallest = math.inf if swept.clearance is None else float(swept.clearance)
        info["clearance"] = smallest
        if smallest < clearance:
            where = swept.where[1] if swept.where is not None else (math.nan, math.nan)
            raise MecatrailError(
                f"map: the executed run's body {swept.body} comes {smallest:.3g} m from "
                f"{swept.obstacle} near ({where[0]:.3g}, {where[1]:.3g}), less than the "
                f"clearance {clearance:g} m; start closer to the plan or plan with a larger "
                "clearance",
                field="map",
                value=smallest,
                allowed=f">= {clearance:g} m",
            )
    followed = np.column_stack([plan[n] for n in plan.train.bodies[-1].position])
    return dataclasses.replace(result, info=info, reference=followed)
