"""Times of a simulation, checked by one set of functions for every path (single runs,
batches, sweeps): the end time, output times, sample steps. No SymPy here, so the compiled
path imports it without the derivation."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.core.limits import MAX_T_END

_DEFAULT_SAMPLES = 1000
_MAX_SAMPLES = 10_000_000


def check_end(t_end: object, field: str = "t_end") -> float:
    """``t_end`` as a float, refused unless it is a finite number of seconds in
    ``[0, MAX_T_END]`` (``0`` gives the initial state alone; the bound,
    :data:`~mecatrail.model.values.MAX_T_END` = 1e6 s, refuses a horizon no run could
    finish before any work starts)."""
    if isinstance(t_end, bool) or not isinstance(t_end, int | float | np.floating):
        raise MecatrailError(f"{field}: {t_end!r} is not a number", field=field, value=t_end)
    try:
        end = float(t_end)
    except OverflowError:  # an int beyond the doubles
        end = math.inf
    if not (math.isfinite(end) and end >= 0):
        raise MecatrailError(
            f"{field}: {_plain(t_end)} s must be a finite time >= 0",
            field=field,
            value=t_end,
            allowed=f"a time in [0, {MAX_T_END:g}] s",
        )
    if end > MAX_T_END:
        raise MecatrailError(
            f"{field}: {_plain(end)} s is longer than the longest run, "
            f"{_plain(float(MAX_T_END))} s (11.6 days); simulate a shorter horizon",
            field=field,
            value=end,
            allowed=f"a time in [0, {MAX_T_END:g}] s",
        )
    return end


def _plain(value: object) -> str:
    """A number for a message (``1e+308``, never ``np.float64(...)`` or 400 digits)."""
    text = repr(float(value)) if isinstance(value, np.floating) else repr(value)
    return text if len(text) <= 24 else f"{text[:6]}... ({len(text)} digits)"


def check_eval(t_eval: object, t_end: float) -> np.ndarray:
    """Output times: a non-empty, strictly increasing sequence in ``[0, t_end]``."""
    times = np.asarray(t_eval, dtype=float)
    if times.ndim != 1 or times.size == 0 or np.any(np.diff(times) <= 0):
        raise MecatrailError(
            "t_eval: must be a non-empty increasing sequence of times",
            field="t_eval",
            allowed="strictly increasing times",
        )
    if not np.all(np.isfinite(times)) or times[0] < 0 or times[-1] > t_end * (1 + 1e-12):
        raise MecatrailError(
            f"t_eval: times must lie in [0, t_end = {t_end:g}] s",
            field="t_eval",
            allowed=f"times in [0, {t_end:g}] s",
        )
    return np.minimum(times, t_end)


def sample_times(
    t_end: float, dt: float | None = None, t_eval: Sequence[float] | None = None
) -> np.ndarray:
    """Sample times: ``t_eval`` as given, else ``0, dt, 2 dt, ...`` up to ``t_end`` (and
    ``t_end`` itself), default ``dt = t_end / 1000``."""
    t_end = check_end(t_end)
    if t_eval is not None:
        return check_eval(t_eval, t_end)
    if t_end == 0:
        return np.zeros(1)
    if dt is None:
        dt = t_end / _DEFAULT_SAMPLES
    if not (math.isfinite(dt) and dt > 0):
        raise MecatrailError(
            f"dt: {dt!r} s must be a positive number", field="dt", value=dt, allowed="dt > 0"
        )
    n = math.floor(t_end / dt + 1e-9)
    if n > _MAX_SAMPLES:
        raise MecatrailError(
            f"dt: {dt:g} s gives {n} samples over {t_end:g} s; choose a larger dt",
            field="dt",
            value=dt,
            allowed=f"at most {_MAX_SAMPLES:,} samples",
        )
    times = dt * np.arange(n + 1)
    if t_end - times[-1] > 1e-9 * dt:
        times = np.append(times, t_end)
    return np.minimum(times, t_end)
