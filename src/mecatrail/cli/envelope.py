"""``mecatrail envelope``: the swept path of a run, and its clearance on a map.

::

    mecatrail envelope TABLE [--train PRESET_OR_FILE] [--map MAP] [--layers NAME,...]
        [--output R.json] [--plot F.png]

TABLE is a table written by ``simulate``, ``follow`` or any mecatrail command (``.csv``,
``.json``, ``.parquet``); ``--train`` gives its geometry when the table does not name it.
Prints the swept area, the corridor the run needs, each body's off-tracking and overhang,
and with ``--map`` (a ROS map ``.yaml``, a polygon file ``.toml`` or a DXF floor plan
``.dxf``, ``--layers`` choosing the DXF's layers) the smallest clearance, when, by which
body and to which obstacle. ``--output`` writes the figures as JSON, ``--plot`` draws the
swept area over the map.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from mecatrail.core.errors import MecatrailError


def register(subparsers: Any) -> None:
    """Add the ``envelope`` subcommand."""
    parser = subparsers.add_parser(
        "envelope",
        help="the swept path of a run: area, off-tracking, corridor, clearance on a map",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("table", metavar="TABLE", help="a table (.csv, .json, .parquet)")
    parser.add_argument(
        "--train", metavar="PRESET_OR_FILE", help="the table's geometry, if it does not name it"
    )
    parser.add_argument("--map", metavar="MAP", help="obstacles: .yaml (ROS), .toml, .dxf")
    parser.add_argument("--layers", metavar="NAME,...", help="the DXF layers to read")
    parser.add_argument("--output", "-o", metavar="R.json", help="write the figures as JSON")
    parser.add_argument("--plot", metavar="F.png", help="draw the swept area over the map")
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``envelope``; prints the figures (and the files written)."""
    from mecatrail.cli.common import load_source, note_estimated
    from mecatrail.io.readback import read_table
    from mecatrail.world.envelope import envelope
    from mecatrail.world.maps import read_map

    if args.output is not None and Path(args.output).suffix.lower() != ".json":
        raise MecatrailError(
            f"--output: {args.output!r} must end in .json", field="--output",
            value=args.output, allowed="FILE.json",
        )  # fmt: skip
    if args.plot is not None and Path(args.plot).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise MecatrailError(
            f"--plot: {args.plot!r} must end in .png, .pdf or .svg", field="--plot",
            value=args.plot, allowed="FILE.png, FILE.pdf or FILE.svg",
        )  # fmt: skip
    layers = None
    if args.layers is not None:
        if args.map is None:
            raise MecatrailError("--layers: give --map FILE.dxf too", field="--layers")
        layers = [name.strip() for name in args.layers.split(",") if name.strip()]
    world = None if args.map is None else read_map(args.map, layers=layers)
    train = None if args.train is None else load_source(args.train)
    table = read_table(args.table, train, estimate_rates=True)
    note_estimated(table.trajectory, args.table)
    result = envelope(table.trajectory, world)
    data = {"table": str(args.table), "map": args.map, **result.to_dict()}
    print(f"swept area: {result.area:.6g} m^2 (grown by {result.bound:.3g} m between samples)")
    print(f"corridor: {result.corridor:.6g} m")
    for name in result.off_tracking:
        print(f"body {name}: off-tracking {result.off_tracking[name]:.6g} m, "
              f"overhang {result.overhang[name]:.6g} m")  # fmt: skip
    if result.clearance is not None and result.where is not None:
        t, (x, y) = result.where
        what = "collision" if result.clearance == 0.0 else f"clearance {result.clearance:.6g} m"
        print(f"{what}: body {result.body}, {result.obstacle}, near ({x:.6g}, {y:.6g}) "
              f"at t = {t:.6g} s")  # fmt: skip
    if args.output is not None:
        Path(args.output).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
        print(args.output)
    if args.plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from mecatrail.present.sweptpath import plot_envelope

        figure, ax = plt.subplots(figsize=(7.0, 6.0))
        plot_envelope(table.trajectory, result, world, ax=ax)
        figure.savefig(args.plot, dpi=130, bbox_inches="tight")
        plt.close(figure)
        print(args.plot)
    return 0
