"""``mecatrail bench``: the fast path against the usual SymPy + lambdify + solve_ivp workflow.

::

    mecatrail bench [PRESET_OR_FILE] [--quick] [--seed S] [--no-extra]

Problem: the source's motion (default ``four-mecanum-trailer``, the Figs. 8-10 problem) at
rtol 1e-10, atol 1e-12, against SymPy + lambdify + solve_ivp DOP853 measured in the same
run; mecatrail's compiled, reduced path for one trajectory and in batches of 1,000, 10,000
and 100,000 (``--quick``: no 100,000), with lengths, inputs and initial angles drawn at
random; then lines for 30-degree rollers and a three-trailer train (``--no-extra``: none).
Prints a table and, last, ``speedup single=<x> batch=<y> worst_error=<e>``. The benchmark
itself is :mod:`mecatrail.bench.kinematics` (``--dynamics``: :mod:`mecatrail.bench.dynamics`);
this module parses and prints.
"""

from __future__ import annotations

import argparse
from typing import Any

from mecatrail.cli.common import add_source, load_source


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand."""
    parser = subparsers.add_parser(
        "bench",
        help="time the fast path against SymPy + lambdify + solve_ivp (a benchmark)",
        description=__doc__,
    )
    add_source(parser)
    parser.set_defaults(source="four-mecanum-trailer")
    for action in parser._actions:
        if action.dest == "source":
            action.nargs = "?"
    parser.add_argument("--quick", action="store_true", help="skip the batch of 100,000")
    parser.add_argument("--seed", type=int, default=1, metavar="S", help="random seed (1)")
    parser.add_argument(
        "--no-extra",
        action="store_true",
        help="skip the lines for 30-degree rollers and the three-trailer train",
    )
    parser.add_argument(
        "--dynamics",
        action="store_true",
        help="bench the forward dynamics instead (see mecatrail.bench.dynamics)",
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    """Run the benchmark and print the table."""
    scenario = load_source(args.source)
    if getattr(args, "dynamics", False):
        return _dynamics(scenario)
    from mecatrail.bench.kinematics import run_bench

    report = run_bench(scenario, quick=args.quick, seed=args.seed, extras=not args.no_extra)
    base = report.baseline
    print(f"{'run':<42} {'N':>8} {'time/traj':>12} {'speedup':>9} {'worst error':>12}")
    for line in report.lines:
        print(
            f"{line.name:<42} {line.n:>8,} {line.seconds * 1e6:>9.1f} us "
            f"{base / line.seconds:>8.0f}x {line.error:>12.1e}"
        )
    print(
        f"reference (rtol 1e-13) vs solve_ivp DOP853 at rtol 1e-13 on 20 samples: "
        f"{report.check:.1e}"
    )
    print(f"integrated: {report.integrated} of {report.coordinates} coordinates (the rest exact)")
    for extra in report.extras:
        print(
            f"{extra.name}: baseline {extra.baseline * 1e3:.1f} ms, single "
            f"{extra.baseline / extra.single:.0f}x, batch of 1,000 "
            f"{extra.baseline / extra.batch:.0f}x, worst error {extra.error:.1e}, integrated "
            f"{extra.integrated} of {extra.coordinates}"
        )
    print(
        f"speedup single={report.single:.0f} batch={report.batch:.0f} "
        f"worst_error={report.worst:.1e}"
    )
    return 0


def _dynamics(scenario: Any) -> int:
    """Run the dynamics benchmark and print its table."""
    from mecatrail.bench.dynamics import run_dynamics

    report = run_dynamics(scenario)
    print(f"problem: {report.train}, 1 s of forward dynamics, rtol 1e-10, atol 1e-12")
    print(f"baseline setup (KanesMethod + lambdify): {report.setup:.1f} s (not in the timings)")
    print(f"{'run':<46} {'time':>12} {'speedup':>9} {'error':>10}")
    for name, seconds, err in report.lines:
        print(
            f"{name:<46} {seconds * 1e3:>9.3f} ms {report.baseline / seconds:>8.0f}x {err:>10.1e}"
        )
    compiled, api = (report.baseline / line[1] for line in report.lines[1:])
    print(f"speedup compiled={compiled:.0f} api={api:.0f}")
    return 0
