"""The ``mecatrail`` command line.

Each subcommand lives in its own module of this package with two functions:
``register(subparsers)`` adds its parser (and sets ``handler``), ``handler(args)`` runs it and
returns the exit status. Bad input raises :class:`~mecatrail.core.errors.MecatrailError`, which
:func:`main` turns into one line on standard error and exit status 2.
"""

from __future__ import annotations

import atexit
import gc
import importlib
import sys
from collections.abc import Sequence

from mecatrail.cli.common import OneLineParser, plain
from mecatrail.core.errors import MecatrailError

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS: tuple[str, ...] = (
    "analyze", "equations", "preset", "simulate", "figures", "animate", "sweep", "bench",
    "dynamics", "torques",
    "validate",
    "odometry",
    "envelope",
    "view",
    "follow",
    "plan",
    "bench_derivation",
    "cache",
    "export",
)  # fmt: skip


def build_parser(only: str | None = None) -> OneLineParser:
    """The argument parser with every subcommand, or with subcommand ``only`` alone (its
    module is the only one imported: ``mecatrail sweep`` need not import what ``analyze``
    does)."""
    parser = OneLineParser(
        prog="mecatrail",
        description=(
            "Kinematics of wheeled mobile robots (Mecanum, omni, conventional wheels) with "
            "trailers: constraints derived from the geometry, their analysis, simulation."
        ),
    )
    subparsers = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=OneLineParser
    )
    subparsers.required = True
    for name in COMMANDS if only is None else (only,):
        importlib.import_module(f"mecatrail.cli.{name}").register(subparsers)
    for sub in subparsers.choices.values():  # the modules' reST, as plain text for --help
        sub.description = plain(sub.description)
        for action in sub._actions:
            action.help = plain(action.help)
    return parser


def _command(argv: Sequence[str]) -> str | None:
    """The module of the subcommand ``argv`` names first, if it names one as registered
    (``bench-derivation``, not ``bench_derivation``: anything else gets the full parser and
    its list of commands)."""
    names = {name.replace("_", "-"): name for name in COMMANDS}
    return names.get(argv[0]) if argv else None


def _exit_without_collecting() -> None:
    """At exit, move every object out of the collector's reach (:func:`gc.freeze`), so that
    the interpreter's last garbage collection does not traverse them: numba's type system
    and compiled code leave enough objects that it takes 0.2-0.4 s after a command has
    finished (a warm ``sweep`` takes about 1 s in all). Every atexit handler still runs and
    every object still freed by reference counting is still finalized; Python does not
    promise to finalize objects that are alive at exit anyway (its data model, ``__del__``)."""
    global _FREEZE_AT_EXIT
    if not _FREEZE_AT_EXIT:
        atexit.register(gc.freeze)
        _FREEZE_AT_EXIT = True


_FREEZE_AT_EXIT = False


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (0 success, 2 bad input)."""
    _exit_without_collecting()
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(_command(argv))
    args = parser.parse_args(argv)
    try:
        status = args.handler(args)
    except MecatrailError as exc:
        print(f"mecatrail: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except OSError as exc:  # unwritable output, a directory given as a file, ...
        name = f" {exc.filename}" if exc.filename else ""
        print(f"mecatrail: error:{name}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
