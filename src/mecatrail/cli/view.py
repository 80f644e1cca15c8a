"""``mecatrail view``: an interactive viewer of a motion, as one self-contained HTML file.

::

    mecatrail view SOURCE [--train PRESET_OR_FILE] [--columns NAME,...]
        [--reference FILE.csv] [--hitch-limit RAD] [--every N] [--map MAP] --output FILE.html

SOURCE is a preset or a train file (its scenario is simulated, with the options of
``mecatrail simulate``) or a table written by any mecatrail command (``.csv``, ``.json``,
``.parquet``); ``--train`` gives the geometry when the table does not name it. The page
opens from disk in any current browser and fetches nothing.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from mecatrail.cli.simulate import add_motion_options, run_simulation
from mecatrail.core.errors import MecatrailError

_TABLES = (".csv", ".json", ".parquet")

#: Options of a simulation, which make no sense for a table; with their defaults.
_MOTION = {
    "param": None,
    "input": None,
    "initial": None,
    "prescribe": None,
    "t_end": None,
    "dt": 0.01,
    "method": "DOP853",
    "rtol": 1e-10,
    "atol": 1e-12,
}


def register(subparsers: Any) -> None:
    """Add the ``view`` subcommand."""
    parser = subparsers.add_parser(
        "view",
        help="write an interactive viewer of a motion (one self-contained HTML file)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_motion_options(parser)
    for action in parser._actions:  # the shared positional takes tables here too
        if action.dest == "source":
            action.metavar = "SOURCE"
            action.help = (
                "a preset or train file (.toml), simulated; or a table (.csv, .json, .parquet) "
                "written by a mecatrail command"
            )
    parser.add_argument(
        "--train",
        metavar="PRESET_OR_FILE",
        help="the geometry of a table that does not name its train",
    )
    parser.add_argument(
        "--columns",
        metavar="NAME,...",
        help="columns to plot against time (default: hitch angles and the lead's wheel rates)",
    )
    parser.add_argument(
        "--reference",
        metavar="FILE.csv",
        help="a reference path to draw: CSV with columns x,y [m] (as follow's --waypoints)",
    )
    parser.add_argument(
        "--hitch-limit", type=float, metavar="RAD", help="hitch-angle limit to show [rad]"
    )
    parser.add_argument(
        "--every",
        type=int,
        default=1,
        metavar="N",
        help="keep every N-th sample (and the last) to make a long run's page smaller",
    )
    parser.add_argument("--title", help="the page's title (default: the train's name)")
    parser.add_argument(
        "--map", metavar="MAP", help="obstacles to draw: .yaml (ROS map), .toml, .dxf"
    )
    parser.add_argument("--output", "-o", required=True, metavar="FILE.html", help="the page")
    parser.set_defaults(handler=handler)


def _reference(text: str | None) -> tuple[Any, Any] | None:
    if text is None:
        return None
    from mecatrail.io.readback import read_reference

    return read_reference(text)


def handler(args: argparse.Namespace) -> int:
    """Run ``view``; prints the file written."""
    from mecatrail.present.viewer import thin, write_page  # lazy: matplotlib when drawing

    if Path(args.output).suffix.lower() not in (".html", ".htm"):
        raise MecatrailError(f"--output: {args.output!r} must end in .html", field="--output")
    columns = None
    if args.columns is not None:
        columns = [c.strip() for c in args.columns.split(",") if c.strip()]
        if not columns:
            raise MecatrailError("--columns: give at least one name", field="--columns")
    extras: dict[str, Any] = {}
    reference = _reference(args.reference)
    limit = args.hitch_limit
    if Path(args.source).suffix.lower() in _TABLES:
        given = ["--" + k.replace("_", "-") for k, v in _MOTION.items() if getattr(args, k) != v]
        if given:
            raise MecatrailError(
                f"{', '.join(given)}: simulation options do not apply to a table ({args.source!r})",
                field=given[0],
            )
        from mecatrail.cli.common import load_source
        from mecatrail.io.readback import read_table

        train = load_source(args.train) if args.train is not None else None
        table = read_table(args.source, train)
        trajectory = table.trajectory
        extras = table.extras
        reference = reference if reference is not None else table.reference
        limit = limit if limit is not None else table.hitch_limit
    else:
        if args.train is not None:
            raise MecatrailError(
                f"--train: {args.source!r} is a preset or train file already; --train is "
                "for tables",
                field="--train",
            )
        trajectory = run_simulation(args)
    if args.every < 1:
        raise MecatrailError(
            f"--every: {args.every} must be a whole number >= 1",
            field="--every",
            value=args.every,
            allowed="1, 2, 3, ...",
        )
    if args.every > 1:
        trajectory, extras = thin(trajectory, extras, args.every)
    world = None
    if args.map is not None:
        from mecatrail.world.maps import read_map

        world = read_map(args.map)
    path = write_page(
        trajectory,
        args.output,
        columns=columns,
        extras=extras,
        reference=reference,
        hitch_limit=limit,
        title=args.title,
        map=world,
    )
    print(path)
    return 0
