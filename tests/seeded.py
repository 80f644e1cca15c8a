"""A cache directory that holds only the shared integrators: what a machine has after
``precompile()``, so that a test of a train's first run pays for that train alone."""

from __future__ import annotations

import shutil
from pathlib import Path

from mecatrail.core.cache import cache_dir


def seed_integrators(directory: Path) -> None:
    """Copy the default cache's integrators, compiled there first if they are not (numba's
    files beside them, their times kept: numba checks the module's time and size), into
    ``directory / "integrators"``."""
    from mecatrail.simulation.compiled.paths import precompile

    precompile()
    shutil.copytree(cache_dir() / "integrators", directory / "integrators", dirs_exist_ok=True)
