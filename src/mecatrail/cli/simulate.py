"""``mecatrail simulate``: integrate a preset or train file and write the trajectory.

::

    mecatrail simulate PRESET [--param NAME=VALUE]... [--input NAME=VALUE]...
        [--initial NAME=VALUE]... [--prescribe NAME=EXPR]... [--t-end T] [--dt DT]
        [--output FILE] [--mcap FILE.mcap]

The trajectory, sampled every ``DT`` from 0 to ``T``, is written as CSV (header ``t``, every
coordinate, every rate) or JSON by the file's extension, to standard output without a file.
A file gets its sidecar ``<stem>.meta.json`` (the train, :mod:`mecatrail.io.sidecar`), so
``view``, ``animate`` and ``figures`` read it back without ``--train``. ``--mcap`` writes the
run as MCAP for Foxglove too (instead of standard output without ``--output``; docs/export.md).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mecatrail.cli.common import (
    add_mcap_option,
    add_source,
    check_mcap,
    load_source,
    write_mcap_option,
)
from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression

if TYPE_CHECKING:
    from mecatrail.simulation.trajectory import Trajectory

_OUTPUTS = (".csv", ".json")


def pairs(items: Sequence[str] | None, option: str) -> dict[str, str]:
    """``["a=1", "b=t"]`` -> ``{"a": "1", "b": "t"}``; each item must be ``NAME=VALUE``."""
    result: dict[str, str] = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise MecatrailError(f"{option}: {item!r} is not NAME=VALUE")
        if name in result:
            raise MecatrailError(f"{option}: {name!r} is given twice")
        result[name] = value
    return result


def number(text: str, field: str) -> float:
    """A constant expression such as ``0.6`` or ``pi/4``, as a float."""
    return float(parse_expression(text, [], field))


def add_motion_options(parser: argparse.ArgumentParser, optional_source: bool = False) -> None:
    """The options ``simulate`` and ``animate`` share (``optional_source``: the train may be
    left out, :func:`~mecatrail.cli.common.add_source`)."""
    add_source(parser, optional_source)
    parser.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        help="change a parameter [m, rad], e.g. delta=0.6 or delta=pi/6",
    )
    parser.add_argument(
        "--input",
        action="append",
        metavar="NAME=VALUE",
        help="an independent velocity [rad/s, m/s], a number or an expression in t, "
        "e.g. phi1_dot=5 or phi1_dot=10*cos(t)",
    )
    parser.add_argument(
        "--initial",
        action="append",
        metavar="NAME=VALUE",
        help="an initial coordinate [m, rad], e.g. alpha=pi/2",
    )
    parser.add_argument(
        "--prescribe",
        action="append",
        metavar="NAME=EXPR",
        help="a coordinate as a function of t, e.g. x_C=0.2*t or psi=0.3*sin(t); "
        "give as many as the degrees of freedom (with --input for the rest)",
    )
    parser.add_argument(
        "--t-end", type=float, metavar="T", help="end time [s] (default: the preset's)"
    )
    parser.add_argument(
        "--dt", type=float, default=0.01, metavar="DT", help="sampling interval [s] (default 0.01)"
    )
    parser.add_argument(
        "--method",
        default="DOP853",
        choices=("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"),
        help="solve_ivp method (default DOP853)",
    )
    parser.add_argument(
        "--rtol", type=float, default=1e-10, help="relative tolerance (default 1e-10)"
    )
    parser.add_argument(
        "--atol", type=float, default=1e-12, help="absolute tolerance (default 1e-12)"
    )


def run_simulation(args: argparse.Namespace) -> Trajectory:
    from mecatrail.simulation.simulator import simulate  # lazy: keeps the CLI's start-up light

    """The trajectory the shared options describe."""
    scenario = load_source(args.source)
    parameters = {k: number(v, f"--param {k}") for k, v in pairs(args.param, "--param").items()}
    initial = {k: number(v, f"--initial {k}") for k, v in pairs(args.initial, "--initial").items()}
    inputs: dict[str, Any] = dict(pairs(args.input, "--input"))
    prescribe: dict[str, Any] = dict(pairs(args.prescribe, "--prescribe"))
    return simulate(
        scenario,
        inputs,
        initial=initial,
        t_end=args.t_end,
        dt=args.dt,
        prescribe=prescribe,
        parameters=parameters,
        method=args.method,
        rtol=args.rtol,
        atol=args.atol,
    )


def register(subparsers: Any) -> None:
    """Add the ``simulate`` subcommand."""
    parser = subparsers.add_parser(
        "simulate",
        help="integrate the kinematics and write the trajectory (CSV or JSON)",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    add_motion_options(parser)
    parser.add_argument(
        "--output",
        "-o",
        metavar="FILE",
        help="write to FILE (.csv or .json); standard output (CSV) when absent and no --mcap",
    )
    add_mcap_option(parser)
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``simulate``."""
    if args.output is not None and Path(args.output).suffix.lower() not in _OUTPUTS:
        raise MecatrailError(f"--output: {args.output!r} must end in .csv or .json")
    check_mcap(args)
    trajectory = run_simulation(args)
    write_mcap_option(args, trajectory, "simulate")
    if args.output is None and args.mcap is None:
        sys.stdout.write(trajectory.to_csv())
    elif args.output is not None:
        from mecatrail.io.sidecar import write_table

        write_table(args.output, trajectory, source=args.source, command="simulate")
    return 0
