r"""The ``follow`` motions: the last trailer along a path, planned exactly, started from rest.

``reverse-follow`` backs the last trailer's axle centre S along :data:`PATH` (the parking
manoeuvre of the figures at two thirds of its size: 1 m straight back, a quarter circle of
1 m radius, 0.5 m straight), ``follow`` drives the same path forwards, and
``reverse-track`` is ``reverse-follow`` with the tracker of
:mod:`mecatrail.motion.tracking` closed around the *contact* model's measured pose (the
fair comparison for a reversing trailer, which is open-loop unstable). The plan is
:func:`mecatrail.motion.follow.follow`'s exact one, at the trailer speed that puts the lead
body's fastest wheel centre at ``speed``.

Like every validation motion it starts from rest: the plan :math:`q_p(\tau)` is retimed by
the ramp :math:`s` of :mod:`~mecatrail.validation.motions`,

.. math:: \tau(t) = \int_0^t s(t'/T)\,dt', \qquad q(t) = q_p(\tau(t)), \qquad
          \dot q(t) = s(t/T)\,\dot q_p(\tau(t)),

which is again a solution of the ideal kinematics (they are linear in the velocities), so
it is the ideal model's motion and needs no open-loop integration -- which in reverse would
itself leave the plan by about :math:`e^{L/b_S}` times its rounding (docs/motion.md).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import make_interp_spline

from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import Scenario
from mecatrail.motion.follow import follow
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory
from mecatrail.validation.motions import RAMP, MotionPlan, ramp, wheel_speed

FOLLOW = ("follow", "reverse-follow", "reverse-track")

_ARC = np.radians(np.arange(5.0, 91.0, 5.0))
PATH = np.vstack(
    [
        np.column_stack([-np.linspace(0.0, 1.0, 11), np.zeros(11)]),
        np.column_stack([-1.0 - np.sin(_ARC), -1.0 + np.cos(_ARC)]),
        np.column_stack([np.full(5, -2.0), -1.0 - np.linspace(0.1, 0.5, 5)]),
    ]
)
"""Waypoints of S in the trailer's start frame (reverse: backwards along its axis) [m],
every 0.1 m on the lines and 5 degrees on the arc, so that the quintic spline through them
keeps to the lines (heading within 2e-4 rad of the line's)."""


def elapsed(t: np.ndarray | float) -> np.ndarray:
    r"""The plan's time :math:`\tau(t)` (module docstring): :math:`T(x^3 - x^4/2)` with
    :math:`x = t/T` during the ramp, :math:`T/2 + (t - T)` after it."""
    t = np.asarray(t, dtype=float)
    x = np.clip(t / RAMP, 0.0, 1.0)
    result: np.ndarray = np.where(t < RAMP, RAMP * (x**3 - x**4 / 2), RAMP / 2 + (t - RAMP))
    return result


def _waypoints(scenario: Scenario, reverse: bool) -> np.ndarray:
    start = simulate(scenario, t_end=0.01, dt=0.01)
    train = scenario.train
    last = train.bodies[-1]
    chi = float(start.headings[last.heading][0])
    x, y = (float(start[n][0]) for n in last.position)
    local = PATH if reverse else PATH * np.array([-1.0, 1.0])
    c, s = math.cos(chi), math.sin(chi)
    return np.column_stack([x + c * local[:, 0] - s * local[:, 1],
                            y + s * local[:, 0] + c * local[:, 1]])  # fmt: skip


def follow_plan(
    scenario: Scenario, motion: str, *, speed: float = 0.2, t_end: float | None = None
) -> MotionPlan:
    """The plan of a ``follow`` motion (:data:`FOLLOW`) for a train with a trailer.

    ``t_end`` cuts the path short (default: all of it, plus half the ramp).
    """
    if not scenario.train.hitches:
        raise MecatrailError(
            f"motion {motion}: {scenario.train.name or 'this train'} has no trailer to follow "
            "a path with", field="motion", value=motion, allowed="a train with a trailer",
        )  # fmt: skip
    reverse = motion != "follow"
    points = _waypoints(scenario, reverse)
    probe = follow(scenario, waypoints=points, speed=speed, reverse=reverse, dt=0.05)
    trailer = speed * speed / float(np.max(wheel_speed(probe)))
    full = float(probe.t[-1]) * speed / trailer
    horizon = full if t_end is None else min(full, float(elapsed(t_end)))
    if horizon <= 0.5:
        raise MecatrailError(
            f"t_end: {t_end!r} s is too short for {motion}", field="t_end", value=t_end,
            allowed=f"more than {RAMP + 0.5:g} s",
        )  # fmt: skip
    path = follow(scenario, waypoints=points, speed=trailer, reverse=reverse, t_end=horizon,
                  dt=0.01)  # fmt: skip
    duration = horizon + RAMP / 2
    how = "closed loop on the contact model" if motion == "reverse-track" else "open loop"
    what = "backed along" if reverse else "along"
    description = (f"trailer {what} 1 m, a 1 m quarter circle and 0.5 m at {trailer:.3g} m/s "
                   f"(wheel centres {speed:g} m/s), {how}")  # fmt: skip
    feedback = motion == "reverse-track"
    return MotionPlan(motion, (), duration, trailer / speed, description, path, feedback)


def along(plan: Trajectory, times: np.ndarray) -> Trajectory:
    """The plan retimed from rest (module docstring) at ``times`` [s]."""
    tau = np.clip(elapsed(times), float(plan.t[0]), float(plan.t[-1]))
    q = make_interp_spline(plan.t, plan.q, k=5)(tau)
    qdot = (
        make_interp_spline(plan.t, plan.qdot, k=5)(tau)
        * np.array([ramp(t) for t in times])[:, None]
    )
    info = dict(plan.info, retimed="from rest, ramp 3x^2 - 2x^3")
    return Trajectory(plan.train, np.asarray(times, float), q, qdot, plan.independent, info)
