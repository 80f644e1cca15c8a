"""The arguments of the compiled integrator, grouped: the :data:`Settings` (end time,
tolerances, step guard, step limit) and the :data:`Outputs` (the arrays it fills).

Every rendering of the integrator template (:mod:`mecatrail.simulation.compiled.dop853`)
takes them the same way::

    simulate_rows(kern, lay, q0, p, u, t_eval, settings, out, start, stop)

(``kern`` left out by the inlined rendering). Both are plain tuples, made by
:func:`settings` and :func:`outputs`: numba's dispatcher types a plain tuple of numbers or
arrays in its compiled fast path (a named tuple goes through Python on every call), and
:func:`settings` coerces the values to ``float`` and ``int``, so that the integrators shared
by every train are compiled for one signature.
"""

from __future__ import annotations

import numpy as np

#: ``(t_end, rtol, atol, guard, max_steps)``: the end time [s] (every trajectory starts at
#: ``t = 0``), the tolerances of the error estimate, the largest turn [rad] of a guarded
#: coordinate in one step (``<= 0``: none) and the largest number of steps (accepted and
#: rejected) of one trajectory.
Settings = tuple[float, float, float, float, int]
#: ``(q, q_max, info)`` for ``N`` rows of ``n`` coordinates and ``k`` output times: the
#: states at the output times ``(N, k, n)``, the largest ``|q_i|`` of each row ``(N, n)``
#: (see the template's ``integrate``), and per row (status, accepted steps, rejected steps)
#: ``(N, 3)`` ``int64``.
Outputs = tuple[np.ndarray, np.ndarray, np.ndarray]


def settings(t_end: float, rtol: float, atol: float, guard: float, max_steps: int) -> Settings:
    """The :data:`Settings` of a run, with the values coerced to ``float`` and ``int``."""
    return float(t_end), float(rtol), float(atol), float(guard), int(max_steps)


def outputs(rows: int, times: int, n: int) -> Outputs:
    """Empty :data:`Outputs` for ``rows`` rows, ``times`` output times and ``n`` coordinates
    (C-ordered; ``info`` zeroed)."""
    return np.empty((rows, times, n)), np.empty((rows, n)), np.zeros((rows, 3), dtype=np.int64)
