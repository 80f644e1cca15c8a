"""``mecatrail figures``: write the paper's Figs. 4-10 and a top view of each example."""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Any

from mecatrail.core.errors import MecatrailWarning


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
    parser.add_argument(
        "--trajectory",
        metavar="FILE",
        help="instead: a top view and the coordinates of this table (any command's), with "
        "the reference path of a follow table",
    )
    parser.add_argument(
        "--train",
        metavar="PRESET_OR_FILE",
        help="the train of --trajectory (a preset or a train file); default: the one the "
        "table names (its sidecar or JSON)",
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``figures``; prints each file written."""
    from mecatrail.present.figures import write_figures  # lazy: matplotlib only when drawing

    if args.trajectory:
        return _from_file(args)
    with warnings.catch_warnings(record=True) as notes:  # one line each, after the files
        warnings.simplefilter("always", MecatrailWarning)
        written = write_figures(args.out, formats=args.formats or ("png", "pdf"), dpi=args.dpi,
                                dt=args.dt, names=args.only)  # fmt: skip
    for path in written:
        print(path)
    for note in notes:
        print(f"mecatrail figures: {note.message}", file=sys.stderr)
    return 0


def _from_file(args: argparse.Namespace) -> int:
    """``figures --trajectory FILE [--train TRAIN]``: top view and coordinates of a table."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    from mecatrail.cli.common import load_source, note_estimated
    from mecatrail.io.readback import read_table
    from mecatrail.present.figures import Figure, draw

    train = load_source(args.train).train if args.train else None
    table = read_table(args.trajectory, train, estimate_rates=True)
    trajectory = table.trajectory
    note_estimated(trajectory, args.trajectory)
    stem = Path(args.trajectory).stem
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    name = trajectory.train.name
    train = trajectory.train
    for figure in (
        Figure(f"top-{stem}", name, (), f"Top view: {stem}"),
        Figure(f"coordinates-{stem}", name, (*train.bodies[0].position, train.bodies[0].heading,
               *(h.angle for h in train.hitches)), f"Coordinates: {stem}"),
    ):  # fmt: skip
        fig = draw(figure, trajectory, table.reference if not figure.quantities else None)
        for fmt in args.formats or ("png",):
            path = out / f"{figure.name}.{fmt}"
            fig.savefig(path, dpi=args.dpi)  # type: ignore[attr-defined]
            print(path)
        plt.close(fig)  # type: ignore[arg-type]
    return 0
