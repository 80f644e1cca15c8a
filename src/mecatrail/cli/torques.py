"""``mecatrail torques``: inverse dynamics, the wheel torques a trajectory takes.

::

    mecatrail torques [PRESET_OR_FILE] --trajectory IN.csv [--param NAME=VALUE]...
        [--output OUT.csv]

``IN.csv`` is a table of ``mecatrail simulate``, ``follow`` or ``dynamics``; without
``PRESET_OR_FILE`` the train (and the masses of a dynamics run) are those its sidecar or
JSON names. The output has its ``t``, coordinates and rates, then ``T``, ``P``, the
least-norm torques ``tau1`` ..., the accelerations used, the constraint forces
``lambda_...``, ``residual`` (generalized force the torques cannot supply),
``constraint_residual``, ``velocity_residual``, and the reference ``x_ref``, ``y_ref`` of a
``follow`` table; its sidecar carries the train and the hitch limit on.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Any

from mecatrail.cli.common import add_source, load_source
from mecatrail.cli.simulate import number, pairs
from mecatrail.core.errors import MecatrailError


def register(subparsers: Any) -> None:
    """Add the ``torques`` subcommand."""
    parser = subparsers.add_parser(
        "torques",
        help="inverse dynamics: the wheel torques a trajectory takes",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    add_source(parser, optional=True)
    parser.add_argument(
        "--trajectory",
        required=True,
        metavar="FILE",
        help="a trajectory table (CSV, JSON or Parquet)",
    )
    parser.add_argument(
        "--param", action="append", metavar="NAME=VALUE", help="change a mass parameter"
    )
    parser.add_argument(
        "--output", "-o", metavar="FILE", help="FILE.csv or FILE.json; standard output if absent"
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``torques``."""
    from mecatrail.io.readback import read_table
    from mecatrail.io.sidecar import write_table
    from mecatrail.simulation.dynamic.inverse import inverse_dynamics

    if args.output is not None and Path(args.output).suffix.lower() not in (".csv", ".json"):
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    given = None if args.source is None else load_source(args.source)
    parameters = {k: number(v, f"--param {k}") for k, v in pairs(args.param, "--param").items()}
    table = read_table(args.trajectory, None if given is None else given.train)
    source = args.source if given is not None else table.source
    scenario = given if given is not None else load_source(str(source))
    if given is None and table.masses:
        parameters = table.masses | parameters
    result = inverse_dynamics(scenario, table.trajectory, parameters=parameters)
    if table.trajectory.reference is not None:  # a follow table's reference, kept
        result = dataclasses.replace(result, reference=table.trajectory.reference)
    if args.output is None:
        sys.stdout.write(result.to_csv())
    else:
        write_table(args.output, result, source=source, command="torques",
                    hitch_limit=table.hitch_limit, masses=dict(scenario.masses) | parameters,
                    inputs={"trajectory": args.trajectory})  # fmt: skip
    return 0
