"""``mecatrail dynamics``: forward dynamics under wheel torques, written as a table.

::

    mecatrail dynamics PRESET_OR_FILE [--torque tau1=EXPR]... [--param NAME=VALUE]...
        [--initial NAME=VALUE]... [--t-end T] [--dt DT] [--output FILE.csv]

Torques are numbers or expressions in ``t`` [N m]; ``--initial`` takes coordinates and rates
(``--initial phi1_dot=2``); ``--param`` geometry and mass parameters (``m_C``, ``J_C``,
``J_wC``, ``c_w`` ...). The table has ``t``, every coordinate, every rate, then ``T``, ``P``,
the torques and the accelerations; its sidecar ``<stem>.meta.json`` names the train and the
masses used, which ``mecatrail torques --trajectory FILE`` then takes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from mecatrail.cli.common import add_source, load_source
from mecatrail.cli.simulate import number, pairs
from mecatrail.core.errors import MecatrailError

_OUTPUTS = (".csv", ".json")


def register(subparsers: Any) -> None:
    """Add the ``dynamics`` subcommand."""
    parser = subparsers.add_parser(
        "dynamics",
        help="forward dynamics under wheel torques (T and P columns)",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    add_source(parser)
    parser.add_argument(
        "--torque",
        action="append",
        metavar="NAME=EXPR",
        help="a wheel torque [N m], a number or an expression in t, e.g. tau1=0.1*sin(t)",
    )
    parser.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        help="change a geometry or mass parameter, e.g. m_C=12 or c_w=0.001",
    )
    parser.add_argument(
        "--initial",
        action="append",
        metavar="NAME=VALUE",
        help="an initial coordinate or rate, e.g. psi=pi/4 or phi1_dot=2",
    )
    parser.add_argument("--t-end", type=float, metavar="T", help="end time [s]")
    parser.add_argument(
        "--dt", type=float, default=0.01, metavar="DT", help="sampling interval [s] (0.01)"
    )
    parser.add_argument("--rtol", type=float, default=1e-10, help="relative tolerance")
    parser.add_argument("--atol", type=float, default=1e-12, help="absolute tolerance")
    parser.add_argument(
        "--output", "-o", metavar="FILE", help="FILE.csv or FILE.json; standard output if absent"
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``dynamics``."""
    from mecatrail.simulation.dynamic.forward import simulate_dynamics

    if args.output is not None and Path(args.output).suffix.lower() not in _OUTPUTS:
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    scenario = load_source(args.source)
    parameters = {k: number(v, f"--param {k}") for k, v in pairs(args.param, "--param").items()}
    initial = {k: number(v, f"--initial {k}") for k, v in pairs(args.initial, "--initial").items()}
    torques: dict[str, Any] = dict(pairs(args.torque, "--torque"))
    trajectory = simulate_dynamics(
        scenario,
        torques,
        initial=initial,
        t_end=args.t_end,
        dt=args.dt,
        parameters=parameters,
        rtol=args.rtol,
        atol=args.atol,
    )
    if args.output is None:
        sys.stdout.write(trajectory.to_csv())
    else:
        from mecatrail.io.sidecar import write_table

        masses = dict(scenario.masses) | {
            k: v for k, v in parameters.items() if k not in trajectory.train.parameter_values
        }
        write_table(args.output, trajectory, source=args.source, command="dynamics",
                    masses=masses)  # fmt: skip
    return 0
