r"""Planar poses from body-frame increments: the SE(2) exponential, its inverse, and Euler.

Over a sample interval a body moves by the increment :math:`d = (d_\xi, d_\eta, d_\theta)`
of its own frame (the twist times the interval). With the twist constant over the interval
the pose follows exactly from the exponential of SE(2):

.. math:: \begin{pmatrix}\Delta x\\ \Delta y\end{pmatrix}
          = R(\theta_k)\,V(d_\theta)\begin{pmatrix}d_\xi\\ d_\eta\end{pmatrix},\qquad
          V(\theta) = \begin{pmatrix} \frac{\sin\theta}{\theta} & -\frac{1-\cos\theta}{\theta}\\
          \frac{1-\cos\theta}{\theta} & \frac{\sin\theta}{\theta}\end{pmatrix},\qquad
          \theta_{k+1} = \theta_k + d_\theta .

``euler`` is the semi-implicit scheme of ros2_controllers' mecanum controller: the heading
first, then the position with the new heading,
:math:`(\Delta x, \Delta y) = R(\theta_{k+1})\,(d_\xi, d_\eta)`; first order in the interval.

Both are vectorised: headings by a cumulative sum, positions by a cumulative sum of the
rotated increments. :func:`relative` is the inverse map (the logarithm): the constant-twist
increment that carries one pose into the next.
"""

from __future__ import annotations

import numpy as np

from mecatrail.core.errors import MecatrailError

METHODS = ("exact", "euler")

#: Below this |theta| [rad] the entries of V come from their Taylor series.
_SMALL = 1e-4


def v_entries(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r""":math:`a = \sin\theta/\theta` and :math:`b = (1-\cos\theta)/\theta`, exact near 0."""
    theta = np.asarray(theta, dtype=float)
    small = np.abs(theta) < _SMALL
    safe = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 1.0 - t2 / 6.0 + t2 * t2 / 120.0, np.sin(safe) / safe)
    series = theta / 2.0 - theta * t2 / 24.0 + theta * t2 * t2 / 720.0
    b = np.where(small, series, (1.0 - np.cos(safe)) / safe)
    return a, b


def integrate(
    start: tuple[float, float, float],
    increments: np.ndarray,
    method: str = "exact",
    headings: np.ndarray | None = None,
) -> np.ndarray:
    r"""Poses ``(N + 1, 3)`` = ``(x, y, theta)`` from a start pose and ``N`` body-frame
    increments ``(N, 3)``.

    ``headings`` (``N + 1``), when given, replaces the cumulative sum of the increments'
    :math:`d_\theta` (a gyro); the increments' :math:`d_\theta` must then be its differences.

    Examples
    --------
    >>> import numpy as np
    >>> integrate((0.0, 0.0, 0.0), np.array([[1.0, 0.0, np.pi / 2]])).round(6).tolist()[-1]
    [0.63662, 0.63662, 1.570796]
    """
    if method not in METHODS:
        raise MecatrailError(
            f"method: {method!r} is not one of {', '.join(METHODS)}",
            field="method",
            value=method,
            allowed=", ".join(METHODS),
        )
    d = np.asarray(increments, dtype=float).reshape(-1, 3)
    x0, y0, theta0 = (float(v) for v in start)
    if headings is None:
        theta = np.concatenate([[theta0], theta0 + np.cumsum(d[:, 2])])
    else:
        theta = np.asarray(headings, dtype=float)
    if method == "exact":
        a, b = v_entries(d[:, 2])
        lx = a * d[:, 0] - b * d[:, 1]
        ly = b * d[:, 0] + a * d[:, 1]
        angle = theta[:-1]
    else:
        lx, ly = d[:, 0], d[:, 1]
        angle = theta[1:]
    c, s = np.cos(angle), np.sin(angle)
    x = np.concatenate([[x0], x0 + np.cumsum(c * lx - s * ly)])
    y = np.concatenate([[y0], y0 + np.cumsum(s * lx + c * ly)])
    return np.column_stack([x, y, theta])


def relative(poses: np.ndarray) -> np.ndarray:
    r"""The body-frame increments ``(N - 1, 3)`` of constant twist that carry each pose of
    ``poses`` ``(N, 3)`` into the next: the inverse of :func:`integrate` (``exact``).

    .. math:: d_\theta = \theta_{k+1} - \theta_k,\qquad
              (d_\xi, d_\eta) = V(d_\theta)^{-1} R(\theta_k)^{\mathsf T} (\Delta x, \Delta y)
    """
    p = np.asarray(poses, dtype=float)
    dx, dy, dtheta = np.diff(p[:, 0]), np.diff(p[:, 1]), np.diff(p[:, 2])
    c, s = np.cos(p[:-1, 2]), np.sin(p[:-1, 2])
    bx, by = c * dx + s * dy, -s * dx + c * dy
    a, b = v_entries(dtheta)
    det = a * a + b * b
    return np.column_stack([(a * bx + b * by) / det, (-b * bx + a * by) / det, dtheta])
