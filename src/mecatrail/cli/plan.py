"""``mecatrail plan``: a collision-free motion of a train on a map, forwards and in reverse.

::

    mecatrail plan PRESET_OR_FILE --map MAP --start X,Y,HEADING --goal X,Y,HEADING
        [--initial alpha=VALUE] [--reverse | --forward | --both] [--clearance M]
        [--hitch-limit RAD] [--wheel-limit RAD_PER_S] [--time-limit S] [--seed N]
        [--dt DT] (--output plan.csv | --mcap F.mcap | both)

``--start`` and ``--goal`` are poses of the followed point (the last trailer's axle centre
and its heading ``chi``). The table has ``follow``'s columns (``t``, every coordinate, every
rate, ``x_ref``, ``y_ref``): ``mecatrail follow --plan plan.csv --feedback`` tracks it. One
line on stdout says what was found (edges, rigid pivots, crab turns, direction switches,
length, smallest clearance, planning time).
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path
from typing import Any

from mecatrail.cli.common import (
    add_mcap_option,
    add_source,
    check_mcap,
    load_source,
    write_mcap_option,
)
from mecatrail.cli.simulate import number, pairs
from mecatrail.core.errors import MecatrailError


def register(subparsers: Any) -> None:
    """Add the ``plan`` subcommand."""
    parser = subparsers.add_parser(
        "plan",
        help="a collision-free motion on a map, forwards and in reverse (OMPL)",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    # a pose may start with a minus sign (--start -1.5,0.6,0): a value, not an option
    parser._negative_number_matcher = re.compile(r"^-\.?\d")
    add_source(parser)
    parser.add_argument("--map", required=True, metavar="MAP",
                        help="ROS map .yaml, polygon .toml or .dxf")  # fmt: skip
    parser.add_argument("--start", required=True, metavar="X,Y,HEADING",
                        help="the followed point's start pose [m, m, rad]")  # fmt: skip
    parser.add_argument("--goal", required=True, metavar="X,Y,HEADING",
                        help="the followed point's goal pose [m, m, rad]")  # fmt: skip
    parser.add_argument("--initial", action="append", metavar="NAME=VALUE",
                        help="the first hitch angle, e.g. alpha=0.3 (default 0)")  # fmt: skip
    way = parser.add_mutually_exclusive_group()
    way.add_argument("--reverse", dest="direction", action="store_const", const="reverse",
                     help="reverse only")  # fmt: skip
    way.add_argument("--forward", dest="direction", action="store_const", const="forward",
                     help="forwards only")  # fmt: skip
    way.add_argument("--both", dest="direction", action="store_const", const="both",
                     help="both, switching at rest (default)")  # fmt: skip
    parser.add_argument("--clearance", default="0.05", metavar="M",
                        help="distance every outline keeps from obstacles [m] (0.05)")  # fmt: skip
    parser.add_argument("--hitch-limit", metavar="RAD", help="|alpha| limit [rad] (1.4)")
    parser.add_argument("--wheel-limit", metavar="RAD_PER_S", help="|phi_dot| limit [rad/s]")
    parser.add_argument("--time-limit", default="10", metavar="S",
                        help="longest search [s] (10)")  # fmt: skip
    parser.add_argument("--seed", default="1", metavar="N", help="random seed (1)")
    parser.add_argument("--dt", default="0.05", metavar="DT", help="table interval [s] (0.05)")
    parser.add_argument("--output", "-o", metavar="FILE", help="table to write (.csv or .json)")
    add_mcap_option(parser)
    parser.set_defaults(handler=handler, direction="both")


def _pose(text: str, option: str) -> tuple[float, float, float]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 3 or not all(parts):
        raise MecatrailError(f"{option}: {text!r} is not X,Y,HEADING (three numbers)",
                             field=option, value=text, allowed="X,Y,HEADING")  # fmt: skip
    x, y, h = (number(p, option) for p in parts)
    return x, y, h


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise MecatrailError(f"--seed: {text!r} is not an integer", field="--seed",
                             value=text, allowed="an integer >= 0") from None  # fmt: skip
    return value


def handler(args: argparse.Namespace) -> int:
    """Run ``plan``."""
    from mecatrail.io.sidecar import write_table
    from mecatrail.motion.limits import HITCH_LIMIT
    from mecatrail.planning.plan import plan  # lazy: OMPL and Shapely load only here

    if args.output is None and args.mcap is None:
        raise MecatrailError("plan: give --output FILE.csv, --mcap FILE.mcap or both",
                             field="--output", allowed="--output, --mcap")  # fmt: skip
    if args.output is not None and Path(args.output).suffix.lower() not in (".csv", ".json"):
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    check_mcap(args)
    if not Path(args.map).is_file():
        raise MecatrailError(f"--map: {args.map!r} is not a file", field="--map")
    initial = {k: number(v, f"--initial {k}") for k, v in pairs(args.initial, "--initial").items()}
    hitch = args.hitch_limit
    limit = (
        HITCH_LIMIT if hitch is None
        else math.inf if hitch.strip().lower() in ("none", "inf")
        else number(hitch, "--hitch-limit")
    )  # fmt: skip
    traj = plan(
        load_source(args.source),
        args.map,
        _pose(args.start, "--start"),
        _pose(args.goal, "--goal"),
        initial=initial,
        direction=args.direction,
        clearance=number(args.clearance, "--clearance"),
        hitch_limit=limit,
        wheel_limit=None if args.wheel_limit is None else number(args.wheel_limit, "--wheel-limit"),
        time_limit=number(args.time_limit, "--time-limit"),
        seed=_seed(args.seed),
        dt=number(args.dt, "--dt"),
    )
    if args.output is not None:
        used = limit if math.isfinite(limit) else None
        write_table(args.output, traj, source=args.source, command="plan", hitch_limit=used,
                    inputs={"map": args.map})  # fmt: skip
    write_mcap_option(args, traj, "plan")
    info = traj.info
    x, y = traj.train.bodies[-1].position
    heading = traj.train.bodies[-1].heading
    print(
        f"plan: {info['mode']}, {len(info['motions']) - info['pivots']} edges, "
        f"{info['pivots'] - info['crabs']} pivots, {info['crabs']} crab turns, "
        f"{info['switches']} direction switches (a pivot is none), "
        f"{info['length']:.3g} m, smallest clearance {info['clearance']:.3g} m, "
        f"planned in {info['planning_time']:.3g} s; {traj.t.size} samples over "
        f"{traj.t[-1]:.4g} s; the followed point ends at ({traj[x][-1]:.4g}, "
        f"{traj[y][-1]:.4g}, {traj.headings[heading][-1]:.4g})"
    )
    return 0
