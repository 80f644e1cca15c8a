"""``mecatrail follow``: drive the wheels so that the last trailer follows a path.

::

    mecatrail follow PRESET_OR_FILE (--path NAME=EXPR ... | --waypoints FILE.csv --speed V
        | --plan PLAN.csv [--map MAP [--clearance M]])
        [--path alpha=EXPR | --path psi=EXPR] [--reverse] [--initial NAME=VALUE ...]
        [--feedback] [--hitch-limit RAD] [--wheel-limit RAD_PER_S] [--slow-down]
        [--t-end T] [--dt DT] (--output FILE.csv | --mcap FILE.mcap | both)

The table has the columns of ``mecatrail simulate`` (``t``, every coordinate, every rate),
then ``x_ref``, ``y_ref``: the reference of the followed point (the last trailer's axle
centre) at that time. One line on stdout says what was done (exact plan, closed or open
loop; flat or not and why; the largest hitch angle against its limit, the largest wheel rate,
where the followed point ends); a note on stderr when ``--t-end`` ends a waypoint path early.
``--mcap`` writes the run as MCAP for Foxglove, the reference path drawn (docs/export.md).
``--plan`` tracks a plan table (``mecatrail plan``'s output) from ``--initial`` (closed loop
with ``--feedback``); with ``--map`` the executed run's swept area must keep ``--clearance``
(default 0: no contact) from every obstacle.
"""

from __future__ import annotations

import argparse
import math
import sys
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
    """Add the ``follow`` subcommand."""
    parser = subparsers.add_parser(
        "follow",
        help="wheel rates that make the trailer follow a path (exact plan or closed loop)",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    add_source(parser)
    parser.add_argument(
        "--path",
        action="append",
        metavar="NAME=EXPR",
        help="the last trailer's axle centre as functions of t (x_S=0.3*t, y_S=0.5*sin(t)); "
        "also psi=EXPR or alpha=EXPR for an omnidirectional lead",
    )
    parser.add_argument("--waypoints", metavar="FILE.csv", help="CSV with columns x, y [m]")
    parser.add_argument("--speed", type=float, metavar="V", help="speed along waypoints [m/s]")
    parser.add_argument("--plan", metavar="PLAN.csv", help="a plan table to track (mecatrail plan)")
    parser.add_argument("--map", metavar="MAP", help="with --plan: check the run against a map")
    parser.add_argument("--clearance", metavar="M", help="with --map: least clearance [m] (0)")
    parser.add_argument("--reverse", action="store_true", help="the trailer leads (backing up)")
    parser.add_argument(
        "--initial",
        action="append",
        metavar="NAME=VALUE",
        help="a start coordinate off the reference, e.g. y_C=0.2 (then simulated)",
    )
    parser.add_argument("--feedback", action="store_true", help="closed-loop LQR tracking")
    parser.add_argument(
        "--hitch-limit",
        metavar="RAD",
        help="|alpha| limit [rad] for the plan and every run, e.g. pi/3 (default 1.4; "
        "'none' for no limit)",
    )
    parser.add_argument("--wheel-limit", metavar="RAD_PER_S", help="|phi_dot| limit [rad/s]")
    parser.add_argument(
        "--slow-down", action="store_true", help="retime the path to keep the wheel limit"
    )
    parser.add_argument("--t-end", metavar="T", help="duration [s]")
    parser.add_argument(
        "--dt",
        default="0.01",
        metavar="DT",
        help="sampling interval of the table [s] (the plan, the run and the limits' checks do "
        "not depend on it)",
    )
    parser.add_argument(
        "--output", "-o", metavar="FILE", help="table to write (.csv or .json)"
    )
    add_mcap_option(parser)
    parser.set_defaults(handler=handler)


def _optional(text: str | None, field: str) -> float | None:
    return None if text is None else number(text, field)


def _hitch_limit(text: str | None) -> float:
    from mecatrail.motion.limits import HITCH_LIMIT

    if text is None:
        return HITCH_LIMIT
    if text.strip().lower() in ("none", "inf"):
        return math.inf
    return number(text, "--hitch-limit")


def handler(args: argparse.Namespace) -> int:
    """Run ``follow``."""
    from mecatrail.io.sidecar import write_table
    from mecatrail.motion.follow import follow  # lazy: keeps the CLI's start-up light
    from mecatrail.motion.summary import notice, summary

    if args.output is None and args.mcap is None:
        raise MecatrailError("follow: give --output FILE.csv, --mcap FILE.mcap or both",
                             field="--output", allowed="--output, --mcap")  # fmt: skip
    if args.output is not None and Path(args.output).suffix.lower() not in (".csv", ".json"):
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    check_mcap(args)
    if args.plan is not None:
        return _tracked(args)
    if args.map is not None or args.clearance is not None:
        raise MecatrailError("--map, --clearance: only with --plan", field="--map")
    if args.waypoints is None and not args.path:
        raise MecatrailError("follow: give --path NAME=EXPR (x and y) or --waypoints FILE.csv")
    if args.speed is not None and args.waypoints is None:
        raise MecatrailError("--speed: only with --waypoints (a --path sets its own speed)")
    initial = {k: number(v, f"--initial {k}") for k, v in pairs(args.initial, "--initial").items()}
    traj = follow(
        load_source(args.source),
        pairs(args.path, "--path"),
        waypoints=args.waypoints,
        speed=args.speed,
        reverse=args.reverse,
        initial=initial,
        feedback=args.feedback,
        hitch_limit=_hitch_limit(args.hitch_limit),
        wheel_limit=_optional(args.wheel_limit, "--wheel-limit"),
        slow_down=args.slow_down,
        t_end=_optional(args.t_end, "--t-end"),
        dt=float(number(args.dt, "--dt")),
    )
    used = traj.info.get("hitch_limit")
    limit = float(used) if isinstance(used, float) and math.isfinite(used) else None
    inputs = {} if args.waypoints is None else {"waypoints": args.waypoints}
    if args.output is not None:
        write_table(args.output, traj, source=args.source, command="follow", hitch_limit=limit,
                    inputs=inputs)  # fmt: skip
    write_mcap_option(args, traj, "follow")
    cut = notice(traj)
    if cut:
        print(cut, file=sys.stderr)
    print(summary(traj))
    return 0


def _tracked(args: argparse.Namespace) -> int:
    """``follow --plan``: track a plan table, check the run against ``--map``."""
    from mecatrail.io.readback import read_table
    from mecatrail.io.sidecar import write_table
    from mecatrail.motion.summary import summary
    from mecatrail.motion.tabled import track_table
    from mecatrail.motion.tracking import Tracker

    if args.path or args.waypoints is not None or args.reverse or args.slow_down:
        raise MecatrailError("--plan: the plan fixes the path; give no --path, --waypoints, "
                             "--reverse or --slow-down with it", field="--plan")  # fmt: skip
    if args.clearance is not None and args.map is None:
        raise MecatrailError("--clearance: only with --map", field="--clearance")
    world = None
    if args.map is not None:
        from mecatrail.world.maps import read_map

        world = read_map(args.map)
    table = read_table(args.plan, load_source(args.source)).trajectory
    initial = {k: number(v, f"--initial {k}") for k, v in pairs(args.initial, "--initial").items()}
    traj = track_table(
        table,
        initial=initial,
        feedback=Tracker() if args.feedback else None,
        hitch_limit=_hitch_limit(args.hitch_limit),
        wheel_limit=_optional(args.wheel_limit, "--wheel-limit"),
        world=world,
        clearance=0.0 if args.clearance is None else number(args.clearance, "--clearance"),
    )
    used = traj.info.get("hitch_limit")
    limit = float(used) if isinstance(used, float) and math.isfinite(used) else None
    if args.output is not None:
        write_table(args.output, traj, source=args.source, command="follow", hitch_limit=limit,
                    inputs={"plan": args.plan})  # fmt: skip
    write_mcap_option(args, traj, "follow")
    line = summary(traj)
    if "clearance" in traj.info:
        line += f"; smallest clearance on the map {traj.info['clearance']:.3g} m"
    print(line)
    return 0
