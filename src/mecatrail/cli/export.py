"""``mecatrail export``: the derived model as C code, the train as URDF, a run as MCAP.

::

    mecatrail export TRAIN --c DIR [--prefix NAME]
    mecatrail export TRAIN --urdf FILE.urdf
    mecatrail export RUN.csv [--train TRAIN] --mcap FILE.mcap

``--c`` writes ``DIR/NAME.h`` and ``DIR/NAME.c`` (C99, libm only, no allocation, no
globals) generated from the train's derivation; ``--urdf`` one link per body and wheel, a
continuous joint per wheel and a revolute joint per hitch; ``--mcap`` a table written by a
mecatrail command as Foxglove frame transforms, outlines and plottable coordinates. See
docs/export.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mecatrail.core.errors import MecatrailError

TABLE_SUFFIXES = (".csv", ".json", ".parquet")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``export`` subcommand."""
    parser = subparsers.add_parser(
        "export",
        help="write the derived model as C code, the train as URDF, or a run as MCAP",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "source",
        metavar="SOURCE",
        help="a preset or train file (.toml); with --mcap, a table (.csv, .json, .parquet) "
        "written by a mecatrail command",
    )
    parser.add_argument("--c", metavar="DIR", help="write DIR/NAME.h and DIR/NAME.c")
    parser.add_argument(
        "--prefix",
        metavar="NAME",
        help="the C names' prefix and the files' stem (default: the train's name as a C "
        "identifier)",
    )
    parser.add_argument("--urdf", metavar="FILE.urdf", help="write the train as URDF")
    parser.add_argument("--mcap", metavar="FILE.mcap", help="write the run SOURCE as MCAP")
    parser.add_argument(
        "--train",
        metavar="PRESET_OR_FILE",
        help="with --mcap: the geometry of a table that does not name its train",
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``export``."""
    chosen = [name for name in ("c", "urdf", "mcap") if getattr(args, name) is not None]
    if not chosen:
        raise MecatrailError(
            "export: say what to write: --c DIR, --urdf FILE.urdf or --mcap FILE.mcap",
            field="export",
            allowed="--c, --urdf, --mcap",
        )
    is_table = Path(args.source).suffix.lower() in TABLE_SUFFIXES
    if args.mcap is not None and not is_table:
        raise MecatrailError(
            f"--mcap: {args.source!r} is not a table (.csv, .json, .parquet); write one with "
            "simulate, follow or odometry first, or pass --mcap to that command",
            field="source",
            value=args.source,
            allowed="a table for --mcap",
        )
    if (args.c is not None or args.urdf is not None) and is_table:
        raise MecatrailError(
            f"--c/--urdf: {args.source!r} is a table; give a preset or a train file",
            field="source",
            value=args.source,
            allowed="a preset or train file",
        )
    if args.prefix is not None and args.c is None:
        raise MecatrailError(
            "--prefix: only with --c", field="--prefix", value=args.prefix, allowed="with --c"
        )
    if args.train is not None and args.mcap is None:
        raise MecatrailError(
            "--train: only with --mcap", field="--train", value=args.train, allowed="with --mcap"
        )
    if args.c is not None:
        from mecatrail.export.c import write_c

        for path in write_c(args.source, args.c, prefix=args.prefix):
            print(f"wrote {path}")
    if args.urdf is not None:
        from mecatrail.export.urdf import write_urdf

        print(f"wrote {write_urdf(args.source, args.urdf)}")
    if args.mcap is not None:
        from mecatrail.export.mcap import mcap_path, require_libraries, write_mcap
        from mecatrail.io.readback import read_table

        mcap_path(args.mcap)
        require_libraries()
        table = read_table(args.source, args.train)
        meta = {"command": "export", "source": str(args.source)}
        print(f"wrote {write_mcap(table, args.mcap, metadata=meta)}")
    return 0
