"""One line that says what ``follow`` did, and a notice when the horizon cuts a path short.

The line names the kind of motion (the exact plan, a closed-loop or open-loop run), whether
the train is flat and why, the largest hitch angle against its limit, the largest lead wheel
rate (against its limit where one was given), and how far the followed point ends from its
reference at the last sample. The largest hitch angle and wheel rate are those ``follow``
found on its fine grid (``info["largest_alpha"]``, ``info["largest_wheel_rate"]``: the
plan's grid, or a simulated run's own steps and that grid), so they do not depend on the
output samples; a trajectory without them is read at its samples.
"""

from __future__ import annotations

import math

import numpy as np

from mecatrail.motion.limits import largest
from mecatrail.simulation.trajectory import Trajectory


def summary(traj: Trajectory) -> str:
    """The one-line report of a ``follow`` result (see the module doc)."""
    info = traj.info
    mode = info.get("mode", "plan")
    if mode == "plan":
        what = "exact plan" + (f" (retimed {info['retimed']})" if "retimed" in info else "")
    elif mode == "closed loop":
        failures = int(info.get("riccati_failures", 0))
        held = (
            f", {failures} of {info.get('riccati_solves', 0)} Riccati solves failed (gain held)"
            if failures
            else ""
        )
        what = f"closed loop (LQR{held})"
    else:
        what = "open loop on the plan's inputs"
    if "largest_alpha" in info:
        hitch, alpha = str(info["largest_hitch"]), float(info["largest_alpha"])
        wheel, rate = str(info["largest_wheel"]), float(info["largest_wheel_rate"])
    else:
        hitch, alpha, wheel, rate = largest(traj)
    limit = info.get("hitch_limit")
    bound = "no limit" if limit is None or limit == math.inf else f"limit {limit:g} rad"
    wheels = f"largest |{wheel}| {rate:.4g} rad/s"
    if info.get("wheel_limit") is not None:
        wheels += f" (limit {info['wheel_limit']:g} rad/s)"
    reference = traj.reference
    if reference is not None:
        x, y = traj.train.bodies[-1].position
        end = float(np.hypot(traj[x][-1] - reference[-1, 0], traj[y][-1] - reference[-1, 1]))
        ends = f"the followed point ends {end:.3g} m from its reference"
    else:
        ends = "no reference"
    flatness = f"{info['flatness']}; " if info.get("flatness") else ""  # a read plan has none
    return (
        f"follow: {what}, {traj.t.size} samples over {traj.t[-1]:g} s; "
        f"{flatness}largest |{hitch}| {alpha:.4g} rad ({bound}); {wheels}; {ends}"
    )


def notice(traj: Trajectory) -> str | None:
    """A notice when the horizon ends before the path does (waypoints), else ``None``."""
    natural, horizon = traj.info.get("path_t_end"), traj.info.get("horizon")
    if natural is None or horizon is None or horizon >= natural * (1 - 1e-9):
        return None
    speed = traj.info.get("speed")
    short = f" {speed * (natural - horizon):.4g} m" if speed else ""
    return (
        f"note: t_end {horizon:g} s ends the path before its last waypoint ({natural:.4g} s "
        f"at {speed:g} m/s): the followed point stops{short} short of it"
        if speed
        else f"note: t_end {horizon:g} s ends the path before it ends ({natural:.4g} s)"
    )
