"""``mecatrail cache``: what the cache directory holds, and pruning it.

::

    mecatrail cache info
    mecatrail cache prune [--older-than DAYS] [--max-mb MB] [--all]

The cache holds what a first command derived and compiled (kernels, numba's machine code,
derivations); removing an entry costs only that work again on next use. Without options,
``prune`` brings the cache within its size bound (``$MECATRAIL_CACHE_MAX_MB``, default
2000 MB), least recently used entries first. See :mod:`mecatrail.core.prune`.
"""

from __future__ import annotations

import argparse

from mecatrail.core.errors import MecatrailError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``cache`` subcommand."""
    parser = subparsers.add_parser(
        "cache",
        help="show or prune the cache of derived and compiled trains",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("action", choices=("info", "prune"), help="what to do")
    parser.add_argument(
        "--older-than", type=float, metavar="DAYS", help="prune entries unused for DAYS days"
    )
    parser.add_argument("--max-mb", type=float, metavar="MB", help="prune down to MB megabytes")
    parser.add_argument("--all", action="store_true", help="prune every entry")
    parser.set_defaults(handler=handler)


def _mb(size: int) -> str:
    return f"{size / 1e6:.1f} MB"


def handler(args: argparse.Namespace) -> int:
    """Run ``cache``."""
    from mecatrail.core.prune import max_bytes, prune, summary

    for name in ("older_than", "max_mb"):
        value = getattr(args, name)
        if value is not None and not 0 <= value < 1e9:
            raise MecatrailError(
                f"--{name.replace('_', '-')}: {value:g} must be a number >= 0 and < 1e9",
                field=f"--{name.replace('_', '-')}",
                value=value,
                allowed=">= 0 and < 1e9",
            )
    if args.action == "info":
        bound = max_bytes()  # a bad bound is refused before anything is printed
        found = summary()
        print(f"cache: {found.root}")
        for kind, (n, size) in found.by_kind().items():
            print(f"  {kind or '.':<16} {n:>6} entries {_mb(size):>12}")
        print(f"total: {len(found.entries)} entries, {_mb(found.size)} (bound {_mb(bound)})")
        return 0
    if args.action == "prune" and args.older_than is None and args.max_mb is None:
        limit: int | None = max_bytes() if not args.all else None
    else:
        limit = None if args.max_mb is None else int(args.max_mb * 1e6)
    n, size = prune(limit=limit, older_than=args.older_than, everything=args.all)
    print(f"cache: removed {n} entries, {_mb(size)}")
    return 0
