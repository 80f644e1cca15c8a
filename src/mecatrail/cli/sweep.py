"""``mecatrail sweep``: many trajectories with values drawn at random, one row each.

::

    mecatrail sweep PRESET_OR_FILE --samples N --vary NAME=LOW:HIGH [--vary ...]
        [--seed S] [--t-end T] [--output FILE]

Each ``NAME`` is a parameter (``b_S``), an independent velocity (``phi1_dot``) or a
coordinate (its initial value, ``alpha``); values are drawn uniformly from ``[LOW, HIGH]``.
Columns: ``sample``; the drawn values (parameters and inputs by name, initial values as
``<name>_0``); the final value of every coordinate; ``max_abs_<angle>``, the largest
``|angle|`` over the accepted steps, for each hitch angle. CSV to standard output, or to
``FILE``; Parquet when ``FILE`` ends in ``.parquet`` (needs pyarrow). Runs on the compiled
fast path (:func:`mecatrail.simulation.sweep.sweep`), at rtol 1e-10, atol 1e-12.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import IO

from mecatrail.cli.common import add_source, load_source
from mecatrail.core.errors import MecatrailError
from mecatrail.io.table import is_parquet, parquet_writer, write_csv, write_parquet_rows
from mecatrail.simulation.batch import status_message
from mecatrail.simulation.sweep import CHUNK, Chunk, sweep


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand."""
    parser = subparsers.add_parser(
        "sweep",
        help="run N trajectories with values drawn uniformly from ranges, one row each",
        description=__doc__.split("\n\n")[2].replace("\n", " "),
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
        "--output", metavar="FILE", help="CSV file, or .parquet (default: CSV to stdout)"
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


@contextmanager
def _open(output: str | None) -> Iterator[IO[str]]:
    """The output file, or standard output when there is none."""
    if output is None:
        yield sys.stdout
        return
    with open(output, "w", encoding="utf-8", newline="") as handle:
        yield handle


def handler(args: argparse.Namespace) -> int:
    """Run the sweep (:func:`mecatrail.simulation.sweep.sweep`) and write the table."""
    from tqdm import tqdm

    if args.samples < 1:
        raise MecatrailError(f"--samples: {args.samples} must be at least 1")
    scenario = load_source(args.source)
    ranges: dict[str, tuple[float, float]] = {}
    for item in args.vary:
        name, low, high = parse_vary(item)
        if name in ranges:
            raise MecatrailError(f"--vary {name}: given twice")
        ranges[name] = (low, high)
    parquet = is_parquet(args.output)
    n = args.samples
    with tqdm(
        total=n, file=sys.stderr, unit="traj", delay=1.5, disable=not sys.stderr.isatty()
    ) as bar:
        # CSV: the next chunk integrates while this one is formatted; Parquet: row groups
        chunks = sweep(
            scenario, n, ranges, seed=args.seed, t_end=args.t_end,
            chunk=n if parquet else CHUNK, progress=bar.update,
        )  # fmt: skip
        failed, first = 0, None
        if parquet:
            writer = None
            try:
                for part in chunks:
                    writer = writer or parquet_writer(args.output, part.columns)
                    write_parquet_rows(writer, part.columns)
                    failed, first = _count(part, failed, first)
            finally:
                if writer is not None:
                    writer.close()
        else:
            with _open(args.output) as handle:
                for k, part in enumerate(chunks):
                    write_csv(part.columns, handle, header=k == 0)
                    failed, first = _count(part, failed, first)
    if failed and first is not None:
        print(
            f"mecatrail sweep: warning: {failed} of {n} trajectories did not reach the "
            f"end time ({status_message(first[1])}, first: sample {first[0]}); their final "
            "values are NaN",
            file=sys.stderr,
        )
    return 0


def _count(
    part: Chunk, failed: int, first: tuple[int, int] | None
) -> tuple[int, tuple[int, int] | None]:
    if part.failed.size and first is None:
        first = (int(part.failed[0]), int(part.status[0]))
    return failed + int(part.failed.size), first
