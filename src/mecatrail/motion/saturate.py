"""The tracker's input held within the wheel limit: the nearest admissible input."""

from __future__ import annotations

import numpy as np


def saturate(rows: np.ndarray, u: np.ndarray, du: np.ndarray, limit: float) -> np.ndarray:
    r"""The input nearest :math:`x = u + \delta u` with every lead wheel within the limit:
    :math:`\min_v |v - x|` subject to :math:`|r_i\cdot v| \le L` for each lead wheel's row
    :math:`r_i` of :math:`G(q)` (dependent wheels too). The Euclidean projection onto a
    polytope that holds 0, so it exists and is Lipschitz in the state (the integrator sees a
    continuous law). Primal active set, started from the feasible :math:`x` scaled into the
    polytope: step towards :math:`x` within the active wheels' planes, stop at the first
    blocking wheel, release a wheel whose multiplier is negative."""
    x = u + du
    planes = np.vstack([rows, -rows])
    if float((planes @ x).max()) <= limit:
        return np.asarray(x)
    v = x * (limit / float((planes @ x).max()))
    active = [int(np.argmax(planes @ v))]
    for _ in range(8 * len(planes)):
        a = planes[active]
        inverse = np.linalg.pinv(a @ a.T)
        step = (x - v) - a.T @ (inverse @ (a @ (x - v)))
        if np.abs(step).max() <= 1e-14 * (1.0 + np.abs(x).max()):
            multipliers = inverse @ (a @ (x - v))
            if multipliers.min() >= -1e-14 * (1.0 + np.abs(multipliers).max()):
                break
            active.pop(int(np.argmin(multipliers)))
            continue
        rise = planes @ step
        up = rise > 1e-300
        room = np.where(up, (limit - planes @ v) / np.where(up, rise, 1.0), np.inf)
        room[active] = np.inf
        blocking = int(np.argmin(room))
        if room[blocking] >= 1.0:
            v = v + step
        else:
            v = v + max(room[blocking], 0.0) * step
            active.append(blocking)
    return np.asarray(v)
