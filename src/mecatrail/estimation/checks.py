"""Row checks of a log: times increase, no gap is too long, no wheel jumps further than it
can turn in one sample (:math:`|\\Delta\varphi| \\le \\dot\varphi_{\\max}\\,\\Delta t`).

Each failure names the row and column; with ``skip_bad_rows`` the first row after each run
of bad intervals is dropped and the check repeated, so a one-row spike costs one row.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation.table import RawTable

if TYPE_CHECKING:  # pragma: no cover
    from mecatrail.estimation.log import LogOptions


def plain(value: object) -> str:
    """A number as a message prints it: ``0.15``, never ``np.float64(0.15)``; the shortest
    text that reads back to the same float (epoch times keep their digits)."""
    if isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool):
        return repr(float(value))
    return repr(value)


def check_steps(
    data: dict[str, np.ndarray],
    rows: np.ndarray,
    raw: RawTable,
    options: LogOptions,
    wheels: list[str],
    label: Callable[[str], str] = repr,
) -> np.ndarray:
    """Rows (1-based) kept: each time after the last kept one, each wheel step possible.

    ``label`` names a coordinate's column in messages (``'fr_ticks' (phi2)``)."""
    kept = np.arange(len(rows))
    for _ in range(1000):
        t = data["t"][kept]
        dt = np.diff(t)
        bad_t = ~(dt > 0)
        limit = options.max_wheel_rate * np.where(bad_t, 0.0, dt)
        jump = np.zeros(dt.size, dtype=bool)
        first_jump: dict[int, str] = {}
        for name in wheels:
            step = np.abs(np.diff(data[name][kept]))
            over = (step > limit) & ~bad_t
            if over.any():
                k = int(np.argmax(over))
                first_jump.setdefault(k, name)
                jump |= over
        bad = bad_t | jump
        if not bad.any():
            return rows[kept]
        k = int(np.argmax(bad))
        if not options.skip_bad_rows:
            where = raw.where(int(rows[kept[k + 1]]))
            if bad_t[k]:
                what = "repeats the time before it" if dt[k] == 0 else "goes back in time"
                raise MecatrailError(
                    f"{raw.source}: {where}, column {label('t')} {what} ({plain(t[k + 1])} s "
                    f"after {plain(t[k])} s); times must increase",
                    field="t",
                    value=float(t[k + 1]),
                    allowed="increasing times",
                    source=raw.source,
                )
            name = first_jump.get(k) or next(
                n for n in wheels if abs(data[n][kept[k + 1]] - data[n][kept[k]]) > limit[k]
            )
            size = float(data[name][kept[k + 1]] - data[name][kept[k]])
            raise MecatrailError(
                f"{raw.source}: {where}, column {label(name)} jumps by {size:.6g} rad in "
                f"{dt[k]:.6g} s, faster than max_wheel_rate = {options.max_wheel_rate:g} rad/s "
                "(check --ticks-per-rev, --wrap and --max-wheel-rate)",
                field=name,
                value=size,
                allowed=f"at most {options.max_wheel_rate:g} rad/s",
                source=raw.source,
            )
        # the first row after each run of bad intervals: a spike is one row, not two
        starts = bad & ~np.concatenate([[False], bad[:-1]])
        kept = np.delete(kept, np.flatnonzero(starts) + 1)
    raise MecatrailError(
        f"{raw.source}: too many bad rows in a row to skip (a wheel angle or the time stays "
        "off); check the log",
        source=raw.source,
    )


def check_gaps(
    t: np.ndarray,
    rows: np.ndarray,
    raw: RawTable,
    options: LogOptions,
    label: Callable[[str], str] = repr,
) -> None:
    """No interval longer than ``options.max_gap``."""
    dt = np.diff(t)
    over = np.flatnonzero(dt > options.max_gap)
    if over.size:
        k = int(over[0])
        raise MecatrailError(
            f"{raw.source}: {raw.where(int(rows[k + 1]))}, column {label('t')}: a gap of "
            f"{dt[k]:.6g} s after t = {plain(t[k])} s, longer than max_gap = "
            f"{options.max_gap:g} s; "
            "nothing is interpolated (split the log or raise --max-gap)",
            field="t",
            value=float(dt[k]),
            allowed=f"intervals up to {options.max_gap:g} s",
            source=raw.source,
        )
