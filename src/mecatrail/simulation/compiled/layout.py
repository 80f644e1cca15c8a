"""The layout of a kernel's state, packed into one ``int64`` vector for the compiled
integrator (:mod:`mecatrail.simulation.compiled.dop853`).

The integrator advances the *active* part ``y`` of the full state ``q``: the coordinates it
integrates, then ``cos, sin`` of each lifted angle. Coordinates whose rate is a
per-trajectory constant ``c_k`` and on which ``G`` does not depend are advanced exactly,
``q_i(t) = q_i(0) + c_k t``; the kernel's ``complete`` sets the rest (closed-form poses,
recovered coordinates).
"""

from __future__ import annotations

import numpy as np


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
