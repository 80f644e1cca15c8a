"""numba's one-time start in a process, without importing SciPy (:func:`start_numba`).

The first call of any compiled function, cached or not, initialises numba's CPU target: it
imports numba's implementations of NumPy (``numba.np.arraymath`` and others). One of them
probes for a BLAS by importing ``scipy.linalg.cython_blas``, which imports most of
``scipy.linalg``: about 0.17 s of a warm sweep's 1-2 s (issue 14), for a flag that only
picks the implementation of ``np.correlate`` and ``np.convolve`` inside compiled code
(``numba/np/arraymath.py``, ``_HAVE_BLAS``). The kernels use neither, nor any linear
algebra. :func:`start_numba` initialises the target with that one import refused, then
lets it be: ``np.dot`` and ``np.linalg`` in code compiled later in the process import
SciPy's BLAS as usual when they are compiled (``tests/test_startup.py``). Where SciPy is
already imported, nothing is saved and the target starts as usual.
"""

from __future__ import annotations

import sys

_PROBE = "scipy.linalg.cython_blas"
_started = False


def start_numba() -> None:
    """Initialise numba's CPU target now, once per process, without the BLAS probe (see the
    module docstring); a no-op after the first call."""
    global _started
    if _started:
        return
    from numba.core.registry import cpu_target

    refuse = _PROBE not in sys.modules
    if refuse:
        sys.modules[_PROBE] = None  # type: ignore[assignment]  # import raises ImportError
    try:
        cpu_target.target_context.refresh()
    finally:
        if refuse and sys.modules.get(_PROBE, 0) is None:
            del sys.modules[_PROBE]
    _started = True
