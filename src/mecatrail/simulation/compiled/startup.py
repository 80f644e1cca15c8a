"""numba's one-time start in a process, without importing SciPy (:func:`start_numba`).

The first call of any compiled function, cached or not, initialises numba's CPU target: it
imports numba's implementations of NumPy (``numba.np.arraymath`` and others). One of them
probes for a BLAS by importing ``scipy.linalg.cython_blas``, which imports most of
``scipy.linalg`` (a sizeable part of a warm sweep's start), for a module flag
(``numba.np.arraymath._HAVE_BLAS``) that only picks the implementation of ``np.correlate``
and ``np.convolve`` when such code is compiled. The kernels use neither, nor any linear
algebra.

:func:`start_numba` therefore

1. loads numba's extension entry points first (``numba.core.entrypoints.init_all``, once per
   process), so no third-party extension is loaded while SciPy is refused;
2. initialises the CPU target while a finder at the front of ``sys.meta_path`` refuses
   ``scipy.linalg`` -- to this thread only, so another thread importing SciPy meanwhile gets
   it as usual;
3. sets the flag as the probe would have where SciPy is installed (``scipy.linalg`` can be
   found; the probe's import and its check of LAPACK's integer width are left to numba's
   ``ensure_blas`` when BLAS code is first compiled), so ``np.correlate`` compiled later
   uses the BLAS as it would have, and ``np.dot`` and ``np.linalg`` import SciPy's BLAS
   when they are compiled, as always.

Where ``scipy.linalg`` is already imported, nothing is refused and nothing saved. Checked in
``tests/test_warm.py``.
"""

from __future__ import annotations

import importlib.util
import sys
import threading
from collections.abc import Sequence
from types import ModuleType

_REFUSED = "scipy.linalg"
_lock = threading.Lock()
_started = False


class _Refuse:
    """A meta-path finder refusing :data:`_REFUSED` (and its submodules) to one thread."""

    def __init__(self, thread: int) -> None:
        self.thread = thread

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> None:
        if threading.get_ident() == self.thread and (
            fullname == _REFUSED or fullname.startswith(_REFUSED + ".")
        ):
            raise ModuleNotFoundError(f"{fullname} refused while numba starts", name=fullname)
        return None


def start_numba() -> None:
    """Initialise numba's CPU target now, once per process, without its BLAS probe's import
    of SciPy (see the module docstring); a no-op after the first call."""
    global _started
    if _started:
        return
    with _lock:
        if _started:
            return
        from numba.core import entrypoints
        from numba.core.registry import cpu_target

        entrypoints.init_all()
        refuse = _REFUSED not in sys.modules
        finder = _Refuse(threading.get_ident())
        if refuse:
            sys.meta_path.insert(0, finder)
        try:
            cpu_target.target_context.refresh()
        finally:
            if refuse:
                sys.meta_path.remove(finder)
        if refuse:
            from numba.np import arraymath

            arraymath._HAVE_BLAS = importlib.util.find_spec(_REFUSED) is not None
        _started = True
