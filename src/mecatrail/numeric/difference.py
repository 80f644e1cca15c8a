r"""Rates of sampled coordinates: second-order finite differences on an uneven time grid.

For samples :math:`q_i` at times :math:`t_i` with steps :math:`h_0 = t_i - t_{i-1}`,
:math:`h_1 = t_{i+1} - t_i`, the interior rates are the derivative of the parabola through
three neighbours,

.. math:: \dot q_i \approx -\frac{h_1}{h_0(h_0+h_1)} q_{i-1}
          + \frac{h_1-h_0}{h_0h_1} q_i + \frac{h_0}{h_1(h_0+h_1)} q_{i+1},

and the two ends the one-sided second-order forms -- the numbers of
``numpy.gradient(q, t, axis=0, edge_order=2)``, compiled with numba. With two samples the one
difference quotient (first order) is both rates. Odometry's rates of its poses and the rates
a trajectory table lacks (:mod:`mecatrail.io.readback`) are both this.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _gradient(t: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    n, m = q.shape
    if n == 2:
        for j in range(m):
            out[0, j] = out[1, j] = (q[1, j] - q[0, j]) / (t[1] - t[0])
        return
    for i in range(1, n - 1):
        h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
        a, b, c = -h1 / (h0 * (h0 + h1)), (h1 - h0) / (h0 * h1), h0 / (h1 * (h0 + h1))
        for j in range(m):
            out[i, j] = a * q[i - 1, j] + b * q[i, j] + c * q[i + 1, j]
    h0, h1 = t[1] - t[0], t[2] - t[1]
    a, b, c = -(2 * h0 + h1) / (h0 * (h0 + h1)), (h0 + h1) / (h0 * h1), -h0 / (h1 * (h0 + h1))
    for j in range(m):
        out[0, j] = a * q[0, j] + b * q[1, j] + c * q[2, j]
    h0, h1 = t[n - 2] - t[n - 3], t[n - 1] - t[n - 2]
    a, b, c = h1 / (h0 * (h0 + h1)), -(h0 + h1) / (h0 * h1), (2 * h1 + h0) / (h1 * (h0 + h1))
    for j in range(m):
        out[n - 1, j] = a * q[n - 3, j] + b * q[n - 2, j] + c * q[n - 1, j]


def gradient(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    r"""Rates ``(N, n)`` of samples ``q`` ``(N, n)`` at increasing times ``t`` ``(N,)``,
    ``N >= 2`` (see the module docstring)."""
    out = np.empty_like(q, dtype=float)
    _gradient(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(q, dtype=float), out)
    return out
