r"""Every body's pose along a run: the position of its reference point and its heading.

The lead body's heading is its coordinate (``psi``); a trailer's is derived,
:math:`\chi = \psi + \sum_k \alpha_k` (eq. 24, summed along the train up to the trailer:
:attr:`~mecatrail.simulation.trajectory.Trajectory.headings`). Used by the swept path and
maps (:mod:`mecatrail.world`) and by the exports (:mod:`mecatrail.export.frames`).
"""

from __future__ import annotations

import numpy as np

from mecatrail.simulation.trajectory import Trajectory

Pose = tuple[np.ndarray, np.ndarray, np.ndarray]
"""``(x, y, heading)`` at every sample [m, m, rad]."""


def poses(trajectory: Trajectory) -> dict[str, Pose]:
    r"""Every body's pose ``(x, y, heading)`` at every sample, by body name [m, m, rad]; a
    trailer's heading :math:`\chi = \psi + \sum_k \alpha_k` (eq. 24)."""
    headings = trajectory.headings
    return {
        body.name: (
            np.asarray(trajectory[body.position[0]], dtype=float),
            np.asarray(trajectory[body.position[1]], dtype=float),
            np.asarray(headings[body.heading], dtype=float),
        )
        for body in trajectory.train.bodies
    }


def velocities(trajectory: Trajectory) -> dict[str, Pose]:
    r"""Every body's velocity ``(x_dot, y_dot, heading_dot)`` at every sample, by body name
    [m/s, m/s, rad/s], from the table's rates; a trailer's heading rate is
    :math:`\dot\chi = \dot\psi + \sum_k \dot\alpha_k` (eq. 24 differentiated)."""
    train = trajectory.train
    result: dict[str, Pose] = {}
    rate = np.zeros(trajectory.t.size)
    for k, body in enumerate(train.bodies):
        rate = rate + np.asarray(trajectory[train.own_angle(k) + "_dot"], dtype=float)
        result[body.name] = (
            np.asarray(trajectory[body.position[0] + "_dot"], dtype=float),
            np.asarray(trajectory[body.position[1] + "_dot"], dtype=float),
            rate,
        )
    return result
