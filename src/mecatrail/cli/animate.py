"""``mecatrail animate``: a top-view animation (GIF, or MP4 where ffmpeg exists).

Takes the options of ``mecatrail simulate`` and ``--output FILE.gif``; with
``--trajectory FILE`` it animates a table written by any command instead (the train is then
the one the table names, unless given), with the reference path of a ``follow`` table.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from mecatrail.cli.simulate import add_motion_options, run_simulation
from mecatrail.core.errors import MecatrailError

if TYPE_CHECKING:
    from mecatrail.simulation.trajectory import Trajectory


def register(subparsers: Any) -> None:
    """Add the ``animate`` subcommand."""
    parser = subparsers.add_parser(
        "animate",
        help="animate the motion seen from above (GIF or MP4)",
        description=__doc__,
    )
    add_motion_options(parser, optional_source=True)
    parser.add_argument(
        "--output", "-o", required=True, metavar="FILE", help="FILE.gif or FILE.mp4"
    )
    parser.add_argument("--fps", type=int, default=20, help="frames per second (default 20)")
    parser.add_argument(
        "--speed", type=float, default=1.0, help="seconds of motion per second of film"
    )
    parser.add_argument("--max-frames", type=int, default=400, help="at most this many frames")
    parser.add_argument("--dpi", type=int, default=100, help="resolution (default 100)")
    parser.add_argument(
        "--map", metavar="MAP", help="obstacles to draw: .yaml (ROS map), .toml, .dxf"
    )
    parser.add_argument(
        "--trajectory",
        metavar="FILE",
        help="animate this table (from any command) instead of simulating",
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``animate``; prints the file written."""
    from mecatrail.present.animation import animate  # lazy: matplotlib only when drawing

    trajectory: Trajectory
    reference = None
    if args.trajectory:
        from mecatrail.cli.common import load_source, note_estimated
        from mecatrail.io.readback import read_table

        train = None if args.source is None else load_source(args.source).train
        table = read_table(args.trajectory, train, estimate_rates=True)
        trajectory, reference = table.trajectory, table.reference
        note_estimated(trajectory, args.trajectory)
    elif args.source is None:
        raise MecatrailError(
            "animate: give PRESET_OR_FILE to simulate, or --trajectory FILE", field="source",
            allowed="a preset, a train file, or --trajectory FILE",
        )  # fmt: skip
    else:
        trajectory = run_simulation(args)
    world = None
    if args.map is not None:
        from mecatrail.world.maps import read_map

        world = read_map(args.map)
    path = animate(
        trajectory,
        args.output,
        fps=args.fps,
        speed=args.speed,
        max_frames=args.max_frames,
        dpi=args.dpi,
        reference=reference,
        map=world,
    )
    print(path)
    return 0
