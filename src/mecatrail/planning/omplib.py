"""OMPL, imported quietly: its log off, its bindings' reference-leak report at exit kept
off stderr.

OMPL 2.0's Python bindings (nanobind) log through OMPL's output handler (to stdout) and, at
interpreter exit, report the instances their cycles keep alive on stderr. :func:`load`
switches the log off (:func:`ompl.util.setLogLevel`, :func:`ompl.util.noOutputHandler`) and
registers, once, an exit handler that points the process's stderr at ``/dev/null`` after
every Python-level message has been written (atexit handlers run before the extension
modules are torn down, where the report is printed).
"""

from __future__ import annotations

import atexit
import contextlib
import os
import sys
from types import ModuleType
from typing import Any

from mecatrail.core.errors import MecatrailError

_DONE: list[bool] = []


def _silence() -> None:  # pragma: no cover - runs at interpreter exit
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):
            stream.flush()
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 2)
    except OSError:
        pass


def load() -> tuple[ModuleType, ModuleType, ModuleType, Any]:
    """``(ompl.base, ompl.geometric, ompl.control, ompl.util)``, quiet.

    Raises
    ------
    MecatrailError
        If OMPL is not installed (the ``[planning]`` extra).
    """
    try:
        from ompl import base, control, geometric, util
    except ImportError:
        raise MecatrailError(
            "plan: needs OMPL (pip install 'mecatrail[planning]')",
            field="ompl",
            allowed="the [planning] extra installed",
        ) from None
    if not _DONE:
        util.setLogLevel(util.LogLevel.LOG_NONE)
        util.noOutputHandler()
        atexit.register(_silence)
        _DONE.append(True)
    return base, geometric, control, util
