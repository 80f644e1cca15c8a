"""``mecatrail sweep``: many trajectories with values drawn at random, one row each.

::

    mecatrail sweep PRESET_OR_FILE --samples N --vary NAME=LOW:HIGH [--vary ...]
        [--seed S] [--t-end T] [--output FILE] [--resume] [--dask local|tcp://HOST:PORT]

Each ``NAME`` is a parameter (``b_S``), an independent velocity (``phi1_dot``) or a
coordinate (its initial value, ``alpha``); values are drawn uniformly from ``[LOW, HIGH]``.
Columns: ``sample``; the drawn values (parameters and inputs by name, initial values as
``<name>_0``); the final value of every coordinate; ``max_abs_<angle>``, the largest
``|angle|`` over the accepted steps, for each hitch angle. CSV to standard output, or to
``FILE``; a partitioned Parquet dataset when ``FILE`` ends in ``.parquet`` (needs pyarrow).
Runs on the compiled fast path, at rtol 1e-10, atol 1e-12, in process or, with ``--dask``,
on a Dask cluster. Finished chunks survive an interruption; ``--resume`` goes on from them.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import signal
import sys
from collections.abc import Callable, Iterator

from mecatrail.cli.common import add_source, load_problem
from mecatrail.core.errors import MecatrailError
from mecatrail.io.progress import Interrupted, train_record
from mecatrail.io.sweepresult import Sweep
from mecatrail.simulation.compiled.batch import status_message
from mecatrail.simulation.sweep import CHUNK, plan


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand."""
    parser = subparsers.add_parser(
        "sweep",
        help="run N trajectories with values drawn uniformly from ranges, one row each",
        description=__doc__,
    )
    add_source(parser)
    parser.add_argument("--samples", type=int, required=True, metavar="N", help="trajectories")
    parser.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="NAME=LOW:HIGH",
        help="draw NAME (parameter, input or initial coordinate) uniformly; repeatable",
    )
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (0)")
    parser.add_argument("--t-end", type=float, metavar="T", help="end time [s] (the source's)")
    parser.add_argument(
        "--output",
        metavar="FILE",
        help="CSV file, or DIR.parquet (a partitioned dataset) (default: CSV to stdout)",
    )
    parser.add_argument(
        "--chunk",
        type=int,
        default=CHUNK,
        metavar="ROWS",
        help=f"rows per chunk, the unit written to disk and run as one task ({CHUNK:,})",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="go on from the chunks an interrupted run of the same sweep left in --output",
    )
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run the chunks on Dask: 'local' (two worker processes on this machine) or "
        "tcp://HOST:PORT of a scheduler; needs --output DIR.parquet",
    )
    parser.set_defaults(handler=handler)


def parse_vary(item: str) -> tuple[str, float, float]:
    """``"b_S=0.1:0.2"`` -> ``("b_S", 0.1, 0.2)``."""
    name, sep, rest = item.partition("=")
    low_text, colon, high_text = rest.partition(":")
    name = name.strip()
    if not sep or not colon or not name:
        raise MecatrailError(f"--vary: {item!r} is not NAME=LOW:HIGH")
    try:
        low, high = float(low_text), float(high_text)
    except ValueError:
        raise MecatrailError(f"--vary {name}: {rest!r} is not LOW:HIGH with numbers") from None
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise MecatrailError(f"--vary {name}: need finite LOW <= HIGH, got {low!r}:{high!r}")
    return name, low, high


@contextlib.contextmanager
def _progress(total: int) -> Iterator[Callable[[int], None] | None]:
    """A tqdm bar's ``update`` on a terminal; ``None`` (no bar, tqdm not imported) else."""
    if not sys.stderr.isatty():
        yield None
        return
    from tqdm import tqdm

    with tqdm(total=total, file=sys.stderr, unit="traj", delay=1.5) as bar:
        yield bar.update


#: The signals received (SIGTERM through :func:`_terminate`), for the exit status.
_RECEIVED: list[int] = []


def _terminate(signum: int, frame: object) -> None:
    _RECEIVED.append(signum)
    raise KeyboardInterrupt(f"signal {signum}")


def handler(args: argparse.Namespace) -> int:
    """Run the sweep (:class:`mecatrail.io.sweepresult.Sweep`, what ``mt.sweep`` returns) and
    write the table; exit status 128 + the signal when interrupted (130 for Ctrl-C, 143 for
    SIGTERM; the finished chunks are kept)."""
    if args.samples < 1:
        raise MecatrailError(f"--samples: {args.samples} must be at least 1")
    if args.chunk < 1:
        raise MecatrailError(f"--chunk: {args.chunk} must be at least 1")
    the_problem = load_problem(args.source)
    ranges: dict[str, tuple[float, float]] = {}
    for item in args.vary:
        name, low, high = parse_vary(item)
        if name in ranges:
            raise MecatrailError(f"--vary {name}: given twice")
        ranges[name] = (low, high)
    if args.output is None and (args.resume or args.dask):
        raise MecatrailError("--resume and --dask need --output (a .csv file or DIR.parquet)")
    the_plan = plan(the_problem, args.samples, ranges, seed=args.seed, t_end=args.t_end)
    table = Sweep(the_plan, args.chunk, train_record(args.source))  # what mt.sweep returns
    signal.signal(signal.SIGTERM, _terminate)
    with _progress(args.samples) as update:
        try:
            if args.output is None:
                sys.stdout.flush()
                out = getattr(sys.stdout, "buffer", sys.stdout)  # bytes where it can
                written = table.write(out, progress=update)
                out.flush()
            else:
                written = table.write(
                    args.output, resume=args.resume, dask=args.dask, progress=update
                )
        except Interrupted as stop:
            print(f"mecatrail sweep: {stop}", file=sys.stderr)
            return 128 + (_RECEIVED[-1] if _RECEIVED else signal.SIGINT)  # 143, 130
    if written.failed and written.first_failure is not None:
        row, status = written.first_failure
        print(
            f"mecatrail sweep: warning: {written.failed} of {args.samples} trajectories did "
            f"not reach the end time ({status_message(status)}, first: sample {row}); their "
            "final values are NaN",
            file=sys.stderr,
        )
    if written.resumed:
        print(
            f"mecatrail sweep: resumed: {written.resumed:,} rows were done, "
            f"{args.samples - written.resumed:,} added",
            file=sys.stderr,
        )
    return 0
