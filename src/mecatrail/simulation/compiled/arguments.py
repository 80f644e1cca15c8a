"""The arguments of the compiled integrator besides the rows of a batch: the kernel's
:func:`layout`, the run's :data:`Settings` (end time, tolerances, step guard, step limit)
and the :data:`Outputs` it fills.

Every rendering of the integrator template (:mod:`mecatrail.simulation.compiled.dop853`)
takes them the same way::

    simulate_rows(kern, lay, q0, p, u, t_eval, settings, out, start, stop)

(``kern`` left out by the inlined rendering). The settings and the outputs are plain
tuples, made by :func:`settings` and :func:`outputs`: numba's dispatcher types a plain tuple
of numbers or arrays in its compiled fast path (a named tuple goes through Python on every
call), and :func:`settings` coerces the values to ``float`` and ``int``, so that the
integrators shared by every train are compiled for one signature.

The integrator advances the *active* part ``y`` of the full state ``q``: the coordinates it
integrates, then ``cos, sin`` of each lifted angle. Coordinates whose rate is a
per-trajectory constant ``c_k`` and on which ``G`` does not depend are advanced exactly,
``q_i(t) = q_i(0) + c_k t``; the kernel's ``complete`` sets the rest (closed-form poses,
recovered coordinates).
"""

from __future__ import annotations

import numpy as np

#: What every module rendered from the integrator template is produced by and imports (part
#: of the cache key of each: kernels, dynamics kernels, shared integrators).
TEMPLATE_SOURCES = (
    "simulation/compiled/dop853.py", "simulation/compiled/tableau.py",
    "simulation/compiled/twist.py", "simulation/compiled/arguments.py",
)  # fmt: skip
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


def layout(
    n_const: int,
    active: list[int],
    linear: list[int],
    linear_const: list[int],
    guarded: list[int],
    lifted: list[int] | None = None,
) -> np.ndarray:
    """Pack a kernel's layout into one int64 vector for the compiled functions.

    ``[n_const, n_active, n_linear, n_guard, *active, *linear, *linear_const, *guarded,
    *lifted, n_lifted]``: ``active`` are the indices in ``q`` of the integrated coordinates
    (in ``y`` order), ``linear`` those advanced exactly with rates ``c[linear_const]``,
    ``guarded`` the indices in ``y`` of the coordinates the step guard watches, ``lifted``
    the indices in ``y`` of the angles lifted onto the unit circle: ``y`` holds
    ``cos, sin`` of the ``m``-th at ``n_active + 2 m`` and ``n_active + 2 m + 1``, set from
    the angle at the start and integrated with it (see :mod:`mecatrail.numeric.kernel`).
    """
    head = [n_const, len(active), len(linear), len(guarded)]
    tail = [*(lifted or []), len(lifted or [])]
    return np.array(head + active + linear + linear_const + guarded + tail, dtype=np.int64)


def settings(t_end: float, rtol: float, atol: float, guard: float, max_steps: int) -> Settings:
    """The :data:`Settings` of a run, with the values coerced to ``float`` and ``int``."""
    return float(t_end), float(rtol), float(atol), float(guard), int(max_steps)


def outputs(rows: int, times: int, n: int) -> Outputs:
    """Empty :data:`Outputs` for ``rows`` rows, ``times`` output times and ``n`` coordinates
    (C-ordered; ``info`` zeroed)."""
    return np.empty((rows, times, n)), np.empty((rows, n)), np.zeros((rows, 3), dtype=np.int64)
