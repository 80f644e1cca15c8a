"""The benchmark of ``mecatrail bench-derivation``: wall time of a first and a second command
on a train, each in a fresh process.

Each measurement is a fresh process (``python -m mecatrail.cli COMMAND SOURCE ...``), as a
user types it: **cold** with an empty cache directory (``MECATRAIL_CACHE_DIR``), so the
constraints are derived, solved, analysed (and, for ``simulate``, the code generated and
compiled); **warm** the same command again with the cache the cold run filled. With a
``baseline`` (the ``src`` folder of an older checkout) the cold run is repeated with
``PYTHONPATH`` set to it in the same session. A run longer than ``timeout`` is stopped and
reported as ``None``. The times include the interpreter's start and the imports.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from mecatrail.core.errors import MecatrailError

#: The trains measured by default: examples beyond the paper whose derivation swelled
#: and the paper's train with a trailer.
DEFAULT_SOURCES = (
    "examples/kiwi-mecanum.toml",
    "examples/six-mecanum.toml",
    "examples/three-trailer.toml",
    "four-mecanum-trailer",
)

#: The command lines timed, by name.
COMMANDS = {
    "analyze": ["analyze", "{source}", "--json"],
    "simulate": ["simulate", "{source}", "--t-end", "1", "--dt", "0.5"],
}


@dataclass(frozen=True)
class Timing:
    """One row: ``source`` and ``command``, cold, warm and baseline-cold wall times [s]
    (``None``: stopped at the timeout, or not measured)."""

    source: str
    command: str
    cold: float | None
    warm: float | None
    baseline: float | None = None


def timed(
    argv: list[str], cache: Path, timeout: float, pythonpath: str | None = None
) -> float | None:
    """Wall time [s] of ``python -m mecatrail.cli *argv`` with ``cache`` as the cache
    directory, or ``None`` if it ran longer than ``timeout``.

    Raises
    ------
    MecatrailError
        If the command fails (its last line of stderr is in the message).
    """
    env = dict(os.environ, MECATRAIL_CACHE_DIR=str(cache))
    if pythonpath is not None:
        env["PYTHONPATH"] = pythonpath
    start = time.perf_counter()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "mecatrail.cli", *argv],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
    except subprocess.TimeoutExpired:
        return None
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise MecatrailError(
            f"bench-derivation: {' '.join(argv)} failed: {last}",
            field="source",
            value=argv[1] if len(argv) > 1 else "",
            allowed="a preset or train file that the command accepts",
        )
    return elapsed


def check_baseline(baseline: str | None) -> None:
    """Refuse a ``baseline`` folder that holds no mecatrail package."""
    if baseline is not None and not Path(baseline, "mecatrail").is_dir():
        raise MecatrailError(
            f"--baseline: {baseline!r} holds no mecatrail package",
            field="--baseline",
            value=baseline,
            allowed="the src folder of a mecatrail checkout",
        )


def measure(
    sources: Sequence[str],
    commands: Sequence[str],
    timeout: float,
    baseline: str | None = None,
) -> Iterator[Timing]:
    """Time each command on each source, cold then warm (and cold on ``baseline``)."""
    check_baseline(baseline)
    for source in sources:
        for command in commands:
            argv = [a.format(source=source) for a in COMMANDS[command]]
            with tempfile.TemporaryDirectory(prefix="mecatrail-bench-") as directory:
                cache = Path(directory)
                cold = timed(argv, cache, timeout)
                warm = timed(argv, cache, timeout) if cold is not None else None
            old = None
            if baseline is not None:
                with tempfile.TemporaryDirectory(prefix="mecatrail-bench-") as directory:
                    old = timed(argv, Path(directory), timeout, baseline)
            yield Timing(source, command, cold, warm, old)
