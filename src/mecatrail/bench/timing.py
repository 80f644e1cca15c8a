r"""Timing and error helpers shared by every benchmark.

A benchmark measures its baseline and mecatrail in the same run and reports ratios: the
machines are shared and noisy, so the best of several calls is the figure (the least
disturbed run), and errors are relative to the reference's magnitude,

.. math::

    e = \max_i \frac{|q_i - r_i|}{\max(1, |r_i|)}.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def best(run: Callable[[], object], repeat: int) -> float:
    """The shortest of ``repeat`` timed calls of ``run`` [s]."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def error(q: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """:math:`\\max_i |q_i - r_i| / \\max(1, |r_i|)` over the last axis."""
    return np.asarray(np.max(np.abs(q - ref) / np.maximum(1.0, np.abs(ref)), axis=-1))
