"""``mecatrail odometry``: replay a log of wheel angles (hitch angles, gyro) and write the
poses of every body.

::

    mecatrail odometry PRESET_OR_FILE --log LOG [--initial NAME=VALUE]...
        [--method exact|euler] [--ticks-per-rev N] [--wrap BITS] [--column NAME=COLUMN]...
        [--flip NAME]... [--max-gap S] [--max-wheel-rate W] [--skip-bad-rows]
        [--topic TOPIC] [--imu-topic TOPIC] [--joint NAME=JOINT]...
        [--slip-threshold V] [--trailer-threshold V] [--hitch-resolution RAD]
        [--gyro-threshold W] (--output POSES.csv | --mcap POSES.mcap | both)
        [--report REPORT.json]

The poses are written with the columns of ``simulate`` (``t``, every coordinate, every
rate), so ``animate`` and ``figures`` read them back; the slip report's summary goes to
standard output (the first ten flagged stretches, and how many more), and as JSON, every
stretch, to ``--report``. The lead body's wheel rows and the trailers' rows have thresholds
of their own, by default from the sensors' resolution (``--ticks-per-rev``,
``--hitch-resolution``; docs/odometry.md). ``--mcap`` writes the poses as MCAP for Foxglove
(docs/export.md).
"""

from __future__ import annotations

import argparse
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

_OUTPUTS = (".csv", ".json")


def register(subparsers: Any) -> None:
    """Add the ``odometry`` subcommand."""
    parser = subparsers.add_parser(
        "odometry",
        help="poses of the robot and its trailers from a log of wheel angles; slip report",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    add_source(parser)
    parser.add_argument(
        "--log", required=True, metavar="LOG", help="the log: .csv, .parquet, .bag, .mcap, dir"
    )
    parser.add_argument(
        "--initial", action="append", metavar="NAME=VALUE", help="initial coordinate [m, rad]"
    )
    parser.add_argument(
        "--method",
        default="exact",
        choices=("exact", "euler"),
        help="exact: SE(2) exponential (default); euler: semi-implicit Euler as ros2_controllers",
    )
    parser.add_argument(
        "--ticks-per-rev", type=float, metavar="N", help="wheel columns count N ticks per rev"
    )
    parser.add_argument("--wrap", type=int, metavar="BITS", help="tick counters of BITS bits")
    parser.add_argument(
        "--column",
        action="append",
        metavar="NAME=COLUMN",
        help="read coordinate NAME from the log's COLUMN, e.g. phi1=fl_enc",
    )
    parser.add_argument(
        "--flip", action="append", metavar="NAME", help="reverse the sign of NAME, e.g. phi2"
    )
    parser.add_argument(
        "--max-gap", type=float, default=0.5, metavar="S", help="longest gap [s] (default 0.5)"
    )
    parser.add_argument(
        "--max-wheel-rate",
        type=float,
        default=200.0,
        metavar="W",
        help="fastest wheel [rad/s]; a larger jump in one sample is an error (default 200)",
    )
    parser.add_argument(
        "--skip-bad-rows", action="store_true", help="drop bad rows (counted) instead of failing"
    )
    parser.add_argument(
        "--topic", default="/joint_states", help="bags: JointState topic (default /joint_states)"
    )
    parser.add_argument("--imu-topic", metavar="TOPIC", help="bags: Imu topic for the heading")
    parser.add_argument(
        "--joint",
        action="append",
        metavar="NAME=JOINT",
        help="bags: coordinate NAME is joint JOINT, e.g. phi1=front_left_wheel_joint",
    )
    parser.add_argument(
        "--slip-threshold",
        type=float,
        metavar="V",
        help="lead wheel rows [m/s] (default: 2 ticks at the median interval with "
        "--ticks-per-rev, else 0.005)",
    )
    parser.add_argument(
        "--trailer-threshold",
        type=float,
        metavar="V",
        help="trailer rows [m/s] (default: 0.005 + what the hitch sensors' and trailer "
        "encoders' resolution allows)",
    )
    parser.add_argument(
        "--hitch-resolution",
        type=float,
        metavar="RAD",
        help="hitch sensors' reading error: their step or ~3 sigma of their noise "
        "(default 3.8e-4, a 14-bit sensor)",
    )
    parser.add_argument(
        "--gyro-threshold", type=float, default=0.05, metavar="W", help="[rad/s] (default 0.05)"
    )
    parser.add_argument(
        "--substeps", type=int, default=1, help="RK4 steps per interval for unlogged trailers"
    )
    parser.add_argument(
        "--output", "-o", metavar="FILE", help="poses (.csv or .json)"
    )
    add_mcap_option(parser)
    parser.add_argument("--report", metavar="FILE", help="write the slip report as JSON")
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``odometry``."""
    from mecatrail.estimation import LogOptions, odometry  # lazy: light CLI start-up

    if args.output is None and args.mcap is None:
        raise MecatrailError("odometry: give --output FILE.csv, --mcap FILE.mcap or both",
                             field="--output", allowed="--output, --mcap")  # fmt: skip
    if args.output is not None and Path(args.output).suffix.lower() not in _OUTPUTS:
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    check_mcap(args)
    scenario = load_source(args.source)
    initial = {k: number(v, f"--initial {k}") for k, v in pairs(args.initial, "--initial").items()}
    options = LogOptions(
        columns=pairs(args.column, "--column"),
        ticks_per_rev=args.ticks_per_rev,
        wrap=args.wrap,
        flip=tuple(args.flip or ()),
        max_gap=args.max_gap,
        max_wheel_rate=args.max_wheel_rate,
        skip_bad_rows=args.skip_bad_rows,
        topic=args.topic,
        imu_topic=args.imu_topic,
        joints=pairs(args.joint, "--joint"),
    )
    log = Path(args.log)
    if not log.exists():
        raise MecatrailError(f"--log: {args.log!r} does not exist", field="log", value=args.log)
    result = odometry(
        scenario,
        log,
        initial=initial,
        method=args.method,
        options=options,
        slip_threshold=args.slip_threshold,
        trailer_threshold=args.trailer_threshold,
        gyro_threshold=args.gyro_threshold,
        **({} if args.hitch_resolution is None else {"hitch_resolution": args.hitch_resolution}),
        substeps=args.substeps,
    )
    from mecatrail.io.sidecar import write_table  # the table and its sidecar (train, log)

    if args.output is not None:
        write_table(args.output, result, source=args.source, command="odometry",
                    inputs={"log": log})  # fmt: skip
    write_mcap_option(args, result, "odometry")
    assert result.report is not None
    if args.report:
        result.report.to_json(args.report)
    more = f"all in {args.report}" if args.report else "see --report FILE.json"
    print(result.report.text(more=more))
    return 0
