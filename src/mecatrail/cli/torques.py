"""``mecatrail torques``: inverse dynamics, the wheel torques a trajectory takes.

::

    mecatrail torques PRESET_OR_FILE --trajectory IN.csv [--param NAME=VALUE]...
        [--output OUT.csv]

``IN.csv`` is a table of ``mecatrail simulate``, ``follow`` or ``dynamics``. The output has
its ``t``, coordinates and rates, then ``T``, ``P``, the least-norm torques ``tau1`` ...,
the accelerations used, the constraint forces ``lambda_...``, ``residual`` (generalized
force the torques cannot supply), ``constraint_residual`` and ``velocity_residual``.
"""

from __future__ import annotations

import argparse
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
    add_source(parser)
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
    from mecatrail.io.readback import read_trajectory
    from mecatrail.simulation.dynamic.inverse import inverse_dynamics

    if args.output is not None and Path(args.output).suffix.lower() not in (".csv", ".json"):
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    scenario = load_source(args.source)
    parameters = {k: number(v, f"--param {k}") for k, v in pairs(args.param, "--param").items()}
    trajectory = read_trajectory(args.trajectory, scenario.train)
    result = inverse_dynamics(scenario, trajectory, parameters=parameters)
    if args.output is None:
        sys.stdout.write(result.to_csv())
    elif Path(args.output).suffix.lower() == ".json":
        result.to_json(args.output)
    else:
        result.to_csv(args.output)
    return 0
