r"""Default thresholds of the slip report, from the sensors' resolution: the largest residual a
row can show without slip when every reading is off by up to one step of its sensor.

A reading off by up to one step :math:`s` puts up to :math:`2s` into the difference of two
readings, so into a rate over the log's median interval :math:`\tilde{\Delta t}` up to
:math:`2s/\tilde{\Delta t}`; each bound below carries that error through the row, by
absolute values (the worst case of the signs).

* **Lead wheel rows** (encoders of :math:`N` ticks per revolution, :math:`s = 2\pi/N`): the
  residual of the least-squares fit is :math:`r = M b`, :math:`M = A A^+ - I`,
  :math:`b_i = -c_i\,\dot\varphi_i`, so row :math:`j` moves by at most

  .. math:: \bar r_j = \frac{2s}{\tilde{\Delta t}} \sum_w \Bigl|\sum_{i \in w} M_{ji}\,c_i\Bigr|

  (the inner sum over the rows of wheel :math:`w`). Without ``ticks_per_rev`` the log's
  resolution is unknown and :data:`SLIP_THRESHOLD` is the default.
* **Trailer rows** (:data:`TRAILER_FLOOR` for the interval's twist not being constant, plus):
  with logged hitch angles, sensors of resolution :math:`\varepsilon` (:data:`HITCH_RESOLUTION`
  by default): turning hitch :math:`i` by :math:`\delta` moves trailer :math:`k`'s wheels by
  at most :math:`\delta\,(L_{ik} + \lvert r_w\rvert)`, :math:`L_{ik}` the length of the chain
  from joint :math:`i` to the trailer's axle centre (:math:`\lvert b_{\mathrm{rear},i}\rvert +
  \sum_{i<m\le k} \lvert b_{\mathrm{front},m}\rvert + \lvert b_{\mathrm{rear},m}\rvert`), and
  turns its heading by at most :math:`k\varepsilon`, which tilts a velocity :math:`v` by
  :math:`v k\varepsilon`. A row :math:`a\cdot\nu + c\,\dot\theta` then moves by at most

  .. math:: (\lvert a_\xi\rvert + \lvert a_\eta\rvert)\Bigl(\frac{2\varepsilon}{\tilde{\Delta t}}
            \sum_{i\le k} L_{ik} + v_{\max} k\varepsilon\Bigr)
            + \lvert a_\omega\rvert\,\frac{2k\varepsilon}{\tilde{\Delta t}}

  (:math:`a_\omega` carries the wheel's offset :math:`r_w`), and with logged trailer wheel
  encoders by :math:`2s\lvert c\rvert/\tilde{\Delta t}` more. The encoder noise of the lead
  body that reaches integrated trailers is not in the bound.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: Lead wheel rows' threshold [m/s] where the log's resolution is unknown (radians logged).
SLIP_THRESHOLD = 0.005
#: The part of every trailer row's threshold [m/s] the model leaves: a trailer's twist is not
#: constant over an interval (at most 5e-5 m/s at 100 Hz, 3.7e-3 m/s at 10 Hz on the
#: Figs. 8-10 motion).
TRAILER_FLOOR = 0.005
#: Default resolution [rad] of a hitch-angle sensor: one step of a 14-bit angle sensor.
HITCH_RESOLUTION = 2 * math.pi / 2**14
#: Steps of error in the difference of two readings, each off by up to one step.
STEPS = 2.0


def lead_bounds(
    design: np.ndarray,
    c: np.ndarray,
    wheel_of_row: np.ndarray,
    ticks_per_rev: float | None,
    dt: float,
) -> np.ndarray:
    """Per lead row of the fit with matrix ``design`` (``A``, or its first two columns where
    a gyro fixes the rotation), the threshold [m/s] (the module docstring's
    :math:`\\bar r_j`; :data:`SLIP_THRESHOLD` without ``ticks_per_rev``)."""
    rows = design.shape[0]
    if ticks_per_rev is None:
        return np.full(rows, SLIP_THRESHOLD)
    m = design @ np.linalg.pinv(design) - np.eye(rows)
    step = 2 * math.pi / ticks_per_rev
    per_wheel = np.zeros((rows, int(wheel_of_row.max()) + 1))
    for i in range(rows):
        per_wheel[:, wheel_of_row[i]] += m[:, i] * c[i]
    return STEPS * step / dt * np.abs(per_wheel).sum(axis=1)


def trailer_bounds(
    a: np.ndarray,
    c: np.ndarray,
    k: int,
    lengths: Sequence[tuple[float, float]],
    dt: float,
    speed: float,
    hitch_resolution: float | None,
    ticks_per_rev: float | None,
) -> np.ndarray:
    """Per row of trailer ``k`` (body index, 1 for the first trailer) with coefficients
    ``a`` (rows x 3) and ``c``, the threshold [m/s] (the module docstring's trailer bound).

    ``lengths``: ``(b_front, b_rear)`` of each hitch, front to back; ``speed``: the
    trailer's largest speed in the log [m/s]; ``hitch_resolution``: the hitch sensors' step
    [rad] where the hitch angles are logged, else ``None``; ``ticks_per_rev``: where the
    trailer's wheel angles are logged as ticks."""
    bound = np.full(a.shape[0], TRAILER_FLOOR)
    if hitch_resolution is not None:
        eps = hitch_resolution
        chain = 0.0
        for i in range(1, k + 1):
            chain += abs(lengths[i - 1][1]) + sum(
                abs(lengths[m - 1][0]) + abs(lengths[m - 1][1]) for m in range(i + 1, k + 1)
            )
        position = STEPS * eps / dt * chain + speed * k * eps
        rotation = STEPS * k * eps / dt
        bound += (np.abs(a[:, 0]) + np.abs(a[:, 1])) * position + np.abs(a[:, 2]) * rotation
    if ticks_per_rev is not None:
        bound += STEPS * (2 * math.pi / ticks_per_rev) / dt * np.abs(c)
    return bound
