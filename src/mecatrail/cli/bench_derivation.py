"""``mecatrail bench-derivation``: wall time of a first and a second command on a train.

Each measurement is a fresh process (``python -m mecatrail.cli COMMAND SOURCE ...``), as a
user types it: **cold** with an empty cache directory (``MECATRAIL_CACHE_DIR``), so the
constraints are derived, solved, analysed (and, for ``simulate``, the code generated and
compiled); **warm** the same command again with the cache the cold run filled. With
``--baseline SRC`` the cold run is repeated with ``PYTHONPATH=SRC`` (the ``src`` folder of
an older checkout, e.g. ``git archive v0.1 src | tar -x -C /tmp/old``) in the same session,
stopped after ``--timeout`` seconds and then reported as ``>T``. The times include the
interpreter's start and the imports. Prints a table and, last,
``derivation <train> cold=<s> warm=<s>`` for the first train.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mecatrail.core.errors import MecatrailError

#: The trains measured by default: examples beyond the paper whose derivation swelled
#: (issue 14, part 3) and the paper's train with a trailer.
DEFAULT_SOURCES = (
    "examples/kiwi-mecanum.toml",
    "examples/six-mecanum.toml",
    "examples/three-trailer.toml",
    "four-mecanum-trailer",
)

_COMMANDS = {
    "analyze": ["analyze", "{source}", "--json"],
    "simulate": ["simulate", "{source}", "--t-end", "1", "--dt", "0.5"],
}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bench-derivation",
        help="time a first (cold cache) and a second command on trains, in fresh processes",
        description=__doc__.split("\n\n")[1] if __doc__ else None,
    )
    parser.add_argument(
        "sources",
        nargs="*",
        metavar="PRESET_OR_FILE",
        help="presets or train files (default: " + ", ".join(DEFAULT_SOURCES) + ")",
    )
    parser.add_argument(
        "--command",
        choices=sorted(_COMMANDS),
        action="append",
        help="the commands to time (default: analyze and simulate)",
    )
    parser.add_argument(
        "--baseline", metavar="SRC", help="the src folder of an older checkout to time too"
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=120.0,
        metavar="S",
        help="stop a run after S seconds (default 120)",
    )
    parser.set_defaults(handler=handler)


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


def _text(seconds: float | None, timeout: float) -> str:
    return f">{timeout:.0f}" if seconds is None else f"{seconds:.2f}"


def handler(args: argparse.Namespace) -> int:
    sources = args.sources or list(DEFAULT_SOURCES)
    commands = args.command or ["analyze", "simulate"]
    header = f"{'train':<22} {'command':<9} {'cold [s]':>9} {'warm [s]':>9}"
    if args.baseline:
        if not Path(args.baseline, "mecatrail").is_dir():
            raise MecatrailError(
                f"--baseline: {args.baseline!r} holds no mecatrail package",
                field="--baseline",
                value=args.baseline,
                allowed="the src folder of a mecatrail checkout",
            )
        header += f" {'baseline cold [s]':>18}"
    print(header)
    first: tuple[str, float | None, float | None] | None = None
    for source in sources:
        name = Path(source).stem
        for command in commands:
            argv = [a.format(source=source) for a in _COMMANDS[command]]
            with tempfile.TemporaryDirectory(prefix="mecatrail-bench-") as directory:
                cache = Path(directory)
                cold = timed(argv, cache, args.timeout)
                warm = timed(argv, cache, args.timeout) if cold is not None else None
            line = f"{name:<22} {command:<9} {_text(cold, args.timeout):>9} "
            line += f"{_text(warm, args.timeout):>9}"
            if args.baseline:
                with tempfile.TemporaryDirectory(prefix="mecatrail-bench-") as directory:
                    old = timed(argv, Path(directory), args.timeout, args.baseline)
                line += f" {_text(old, args.timeout):>18}"
            print(line, flush=True)
            if first is None:
                first = (name, cold, warm)
    if first is not None:
        name, cold, warm = first
        print(
            f"derivation {name} cold={_text(cold, args.timeout)} warm={_text(warm, args.timeout)}"
        )
    return 0
