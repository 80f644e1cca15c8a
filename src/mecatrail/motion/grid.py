r"""The internal time grid of a reference: fine enough for the path, independent of ``dt``.

Headings are continued, hitch ODEs integrated and wheel angles summed on this grid, never on
the output samples, so a plan does not depend on which times were asked for. It starts
uniform, :math:`h_0 = \min(T/1024,\ \max(0.05\ \mathrm{s},\ T/10^5))`, and each interval
:math:`[a, b]` is split into :math:`k` equal parts until, at :math:`a`, its midpoint and
:math:`b`,

.. math:: k \ge h\,\max r / \Delta,\qquad r = \max_k|\dot\theta_k| + |\ddot S|/V

(every continued heading turns, and the followed point's velocity changes, by at most
:math:`\Delta` = 0.5 rad or half its top speed :math:`V` per interval), plus any criterion
of the caller (the hitch ODE's spline accuracy). The grid is refused beyond
:data:`MAX_GRID` intervals, with the reason, instead of exhausting memory.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from mecatrail.core.errors import MecatrailError

#: Largest number of intervals of the internal grid.
MAX_GRID = 200_000
#: Most samples a ``follow`` result has.
MAX_SAMPLES = 1_000_000
#: Largest heading change [rad] (and relative velocity change) per interval.
TURN = 0.5
_PASSES = 12


def check_samples(count: int, t_end: float, dt: float) -> None:
    """Refuse ``count`` output samples over ``t_end`` beyond :data:`MAX_SAMPLES`."""
    if count > MAX_SAMPLES:
        raise MecatrailError(
            f"dt: {dt:g} s gives {count:,} samples over {t_end:g} s; follow writes at most "
            f"{MAX_SAMPLES:,}: choose a larger dt",
            field="dt",
            value=dt,
            allowed=f"at most {MAX_SAMPLES:,} samples",
        )


def base_grid(t_end: float, marks: tuple[float, ...] = ()) -> np.ndarray:
    """The uniform start grid on ``[0, t_end]`` (see module doc), with ``marks`` (times where
    the path has a kink, e.g. the end of waypoints) added."""
    h = min(t_end / 1024, max(0.05, t_end / 100_000))
    n = max(1, math.ceil(t_end / h - 1e-9))
    grid = np.linspace(0.0, t_end, n + 1)
    inside = [m for m in marks if 0.0 < m < t_end]
    return np.unique(np.concatenate([grid, inside])) if inside else grid


def split(grid: np.ndarray, parts: np.ndarray) -> np.ndarray:
    """``grid`` with interval ``i`` split into ``parts[i]`` equal pieces."""
    parts = np.maximum(np.asarray(parts, dtype=int), 1)
    if np.all(parts == 1):
        return grid
    starts, widths = grid[:-1], np.diff(grid)
    pieces = [grid[-1:]]
    for k in np.unique(parts):
        chosen = parts == k
        frac = np.arange(k) / k
        pieces.append((starts[chosen, None] + widths[chosen, None] * frac).ravel())
    return np.unique(np.concatenate(pieces))


def refine(
    t_end: float,
    marks: tuple[float, ...],
    need: Callable[[np.ndarray], tuple[np.ndarray, float]],
) -> np.ndarray:
    """The refined grid: ``need(points)`` gets the grid's points interleaved with its
    midpoints (``2 n + 1``) and returns the parts each of the ``n`` intervals must be split
    into, and the largest rate :math:`r` seen (for the message). Returns the last
    interleaved points (every criterion holds on them, with room to spare)."""
    grid = base_grid(t_end, marks)
    for _ in range(_PASSES):
        both = np.empty(2 * grid.size - 1)
        both[0::2], both[1::2] = grid, 0.5 * (grid[1:] + grid[:-1])
        parts, rate = need(both)
        if np.all(parts <= 1):
            return both
        total = int(np.sum(np.maximum(parts, 1)))
        if total > MAX_GRID:
            raise MecatrailError(
                f"follow: the path needs more than {MAX_GRID:,} internal samples over "
                f"{t_end:g} s (its headings turn at up to {rate:.3g} rad/s); shorten t_end "
                "or smooth the path",
                field="t_end",
                value=t_end,
                allowed=f"a horizon the path covers in at most {MAX_GRID:,} grid intervals",
            )
        grid = split(grid, parts)
    raise MecatrailError(  # pragma: no cover - each pass at least doubles the resolution
        "follow: the internal grid does not settle; the path has a feature too fine to resolve",
        field="path",
    )


def parts_for(rate_max: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Parts per interval so that ``width * rate_max / parts <= TURN`` (``rate_max`` per
    interval); a non-finite rate asks for the most the cap allows."""
    need = np.where(np.isfinite(rate_max), widths * rate_max / TURN, float(MAX_GRID))
    return np.ceil(np.minimum(need, float(MAX_GRID))).astype(int)


def interval_max(values: np.ndarray) -> np.ndarray:
    """Per interval, the largest of ``values`` at its start, midpoint and end (``values`` on
    the interleaved points)."""
    return np.maximum(np.maximum(values[0:-1:2], values[1::2]), values[2::2])


class Spline:
    """Quintic interpolating splines of ``values`` ``(N, ...)`` on ``grid``, one per span
    between the ``breaks`` (kinks of the path, e.g. the end of waypoints), so that a kink
    does not ring through the whole horizon; called with times, returns ``(M, ...)``."""

    def __init__(self, grid: np.ndarray, values: np.ndarray, breaks: tuple[float, ...] = ()):
        from scipy.interpolate import make_interp_spline

        inner = sorted(b for b in breaks if grid[0] < b < grid[-1])
        self.edges = np.array([grid[0], *inner, grid[-1]])
        self.parts = []
        for a, b in zip(self.edges[:-1], self.edges[1:], strict=True):
            chosen = (grid >= a) & (grid <= b)
            k = 5 if chosen.sum() > 5 else 1
            self.parts.append(make_interp_spline(grid[chosen], values[chosen], k=k))

    def __call__(self, t: np.ndarray | float, nu: int = 0) -> np.ndarray:
        """The values (``nu = 0``) or the ``nu``-th derivative at the times ``t``."""
        if len(self.parts) == 1:
            return np.asarray(self.parts[0](t, nu))
        times = np.asarray(t, dtype=float)
        last = len(self.parts) - 1
        index = np.clip(np.searchsorted(self.edges, times, side="right") - 1, 0, last)
        if times.ndim == 0:
            return np.asarray(self.parts[int(index)](times, nu))
        out = np.empty((times.size, *self.parts[0].c.shape[1:]))
        for k in np.unique(index):
            out[index == k] = self.parts[k](times[index == k], nu)
        return out
