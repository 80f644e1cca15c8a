"""``mecatrail bench-derivation``: wall time of a first and a second command on a train.

::

    mecatrail bench-derivation [PRESET_OR_FILE ...] [--command analyze|simulate]
        [--baseline SRC] [--timeout S]

Each measurement is a fresh process, as a user types it: cold with an empty cache, warm with
the cache the cold run filled; ``--baseline SRC`` repeats the cold run on the ``src`` folder
of an older checkout. Prints a table and, last, ``derivation <train> cold=<s> warm=<s>`` for
the first train. The benchmark itself is :mod:`mecatrail.bench.derivation`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mecatrail.bench.derivation import COMMANDS, DEFAULT_SOURCES, check_baseline, measure


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bench-derivation",
        help="time a first (cold cache) and a second command on trains, in fresh processes",
        description=__doc__.split("\n\n")[2] if __doc__ else None,
    )
    parser.add_argument(
        "sources",
        nargs="*",
        metavar="PRESET_OR_FILE",
        help="presets or train files (default: " + ", ".join(DEFAULT_SOURCES) + ")",
    )
    parser.add_argument(
        "--command",
        choices=sorted(COMMANDS),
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


def _text(seconds: float | None, timeout: float) -> str:
    return f">{timeout:.0f}" if seconds is None else f"{seconds:.2f}"


def handler(args: argparse.Namespace) -> int:
    sources = args.sources or list(DEFAULT_SOURCES)
    commands = args.command or ["analyze", "simulate"]
    check_baseline(args.baseline)
    header = f"{'train':<22} {'command':<9} {'cold [s]':>9} {'warm [s]':>9}"
    if args.baseline:
        header += f" {'baseline cold [s]':>18}"
    print(header)
    first = None
    for row in measure(sources, commands, args.timeout, args.baseline):
        name = Path(row.source).stem
        line = f"{name:<22} {row.command:<9} {_text(row.cold, args.timeout):>9} "
        line += f"{_text(row.warm, args.timeout):>9}"
        if args.baseline:
            line += f" {_text(row.baseline, args.timeout):>18}"
        print(line, flush=True)
        first = first or (name, row.cold, row.warm)
    if first is not None:
        name, cold, warm = first
        print(
            f"derivation {name} cold={_text(cold, args.timeout)} warm={_text(warm, args.timeout)}"
        )
    return 0
