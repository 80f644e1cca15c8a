"""``mecatrail preset``: list the presets, or write one out as a train file.

Examples::

    mecatrail preset --list
    mecatrail preset four-mecanum-trailer --output four-mecanum-trailer.toml
    mecatrail preset two-mecanum            # the train file on standard output
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from mecatrail.core.errors import MecatrailError
from mecatrail.io import trainfile
from mecatrail.model.presets import PRESETS, preset


def register(subparsers: Any) -> None:
    """Add the ``preset`` subcommand."""
    parser = subparsers.add_parser(
        "preset",
        help="list the presets or write one as a train file",
        description="Write a preset as a train file (TOML; see docs/trainfile.md), or list them.",
    )
    parser.add_argument("name", metavar="NAME", nargs="?", help=f"one of {', '.join(PRESETS)}")
    parser.add_argument(
        "--output", "-o", metavar="FILE.toml", help="write here instead of standard output"
    )
    parser.add_argument("--list", action="store_true", help="list the presets and stop")
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``mecatrail preset``."""
    if args.list:
        if args.name is not None or args.output is not None:
            raise MecatrailError("preset: --list takes no NAME and no --output")
        width = max(len(name) for name in PRESETS)
        for name, scenario in PRESETS.items():
            print(f"{name:<{width}}  {scenario.description}")
        return 0
    if args.name is None:
        raise MecatrailError("preset: give a NAME (one of " + ", ".join(PRESETS) + ") or --list")
    scenario = preset(args.name)
    if args.output is None:
        sys.stdout.write(trainfile.dumps(scenario))
        return 0
    output = Path(args.output)
    if output.suffix != ".toml":
        raise MecatrailError(f"--output: {args.output!r} must end in .toml")
    if output.is_dir():
        raise MecatrailError(f"--output: {args.output!r} is a directory")
    trainfile.write(scenario, output)
    return 0
