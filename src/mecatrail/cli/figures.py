"""``mecatrail figures``: write the paper's Figs. 4-10 and a top view of each example."""

from __future__ import annotations

import argparse
from typing import Any


def register(subparsers: Any) -> None:
    """Add the ``figures`` subcommand."""
    parser = subparsers.add_parser(
        "figures",
        help="reproduce the paper's Figs. 4-10 (PNG and PDF) and top views",
        description=__doc__,
    )
    parser.add_argument(
        "--out", default="figures", metavar="DIR", help="output directory (default figures)"
    )
    parser.add_argument(
        "--format",
        action="append",
        dest="formats",
        metavar="FMT",
        help="file type, repeatable (default: png and pdf)",
    )
    parser.add_argument(
        "--dpi", type=int, default=200, help="resolution of PNG files (default 200)"
    )
    parser.add_argument(
        "--dt", type=float, default=0.01, help="sampling interval of the curves [s]"
    )
    parser.add_argument(
        "--only",
        action="append",
        metavar="NAME",
        help="only this figure, e.g. fig04-alpha or top-four-mecanum-trailer (repeatable)",
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``figures``; prints each file written."""
    from mecatrail.present.figures import write_figures  # lazy: matplotlib only when drawing

    for path in write_figures(
        args.out,
        formats=args.formats or ("png", "pdf"),
        dpi=args.dpi,
        dt=args.dt,
        names=args.only,
    ):
        print(path)
    return 0
