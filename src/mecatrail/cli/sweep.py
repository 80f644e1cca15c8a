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
fast path (:mod:`mecatrail.simulation.batch`), at rtol 1e-10, atol 1e-12.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import IO

import numpy as np

from mecatrail.cli.common import add_source, load_source
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.simulation.batch import BatchResult, simulate_batch, status_message
from mecatrail.simulation.kernel import load_kernel

#: Trajectories per chunk: one is integrated while the one before is written.
_CHUNK = 20_000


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


def _write(columns: dict[str, np.ndarray], output: str | None) -> None:
    if output is not None and Path(output).suffix.lower() == ".parquet":
        if importlib.util.find_spec("pyarrow") is None:
            raise MecatrailError(
                f"--output {output}: Parquet needs pyarrow, which is not installed "
                "(pip install pyarrow), or write .csv"
            )
        import pyarrow as pa
        import pyarrow.parquet as pq

        pq.write_table(pa.table(columns), output)
        return
    if output is None:
        _write_csv(columns, sys.stdout)
    else:
        with open(output, "w", encoding="utf-8", newline="") as handle:
            _write_csv(columns, handle)


@contextmanager
def _open(output: str | None) -> Iterator[IO[str]]:
    """The output file, or standard output when there is none."""
    if output is None:
        yield sys.stdout
        return
    with open(output, "w", encoding="utf-8", newline="") as handle:
        yield handle


def _write_csv(columns: dict[str, np.ndarray], handle: IO[str], header: bool = True) -> None:
    """One row per trajectory; floats as ``%.17g`` (round-trip exact), integers as such."""
    if header:
        handle.write(",".join(columns) + "\n")
    values = list(columns.values())
    row_format = ",".join("%d" if np.asarray(v).dtype.kind == "i" else "%.17g" for v in values)
    rows = np.column_stack([np.asarray(v, dtype=float) for v in values]).tolist()
    block = 8192
    for a in range(0, len(rows), block):
        chunk = rows[a : a + block]
        handle.write("\n".join([row_format % tuple(row) for row in chunk]) + "\n")


def handler(args: argparse.Namespace) -> int:
    """Run the sweep and write the table."""
    if args.samples < 1:
        raise MecatrailError(f"--samples: {args.samples} must be at least 1")
    scenario = load_source(args.source)
    train = scenario.train
    varied = [parse_vary(item) for item in args.vary]
    kernel = load_kernel(train, scenario.independent or None)
    known = {name: "parameter" for name in kernel.parameters}
    known |= {name: "input" for name in kernel.independent}
    known |= {name: "initial" for name in kernel.coordinates if name not in kernel.hitched}
    seen: set[str] = set()
    for name, _, _ in varied:
        if name in kernel.hitched:
            raise MecatrailError(
                f"--vary {name}: a trailer position follows from the hitch closure (eq. 23)"
            )
        if name not in known:
            raise unknown_name("--vary", name, known)
        if name in seen:
            raise MecatrailError(f"--vary {name}: given twice")
        seen.add(name)
    rng = np.random.default_rng(args.seed)
    n = args.samples
    drawn = {name: rng.uniform(low, high, n) for name, low, high in varied}
    groups: dict[str, dict[str, np.ndarray]] = {"parameter": {}, "input": {}, "initial": {}}
    for name, values in drawn.items():
        groups[known[name]][name] = values

    from tqdm import tqdm

    def run(a: int, b: int) -> BatchResult:
        return simulate_batch(
            scenario,
            b - a,
            parameters={k: v[a:b] for k, v in groups["parameter"].items()},
            inputs={k: v[a:b] for k, v in groups["input"].items()},
            initial={k: v[a:b] for k, v in groups["initial"].items()},
            t_end=args.t_end,
            progress=bar.update,
        )

    def table(a: int, result: BatchResult) -> dict[str, np.ndarray]:
        failed = np.flatnonzero(~result.ok)
        if failed.size:
            failures.append((int(failed.size), int(result.status[failed[0]]), a + int(failed[0])))
            result.q_end[failed] = np.nan
        b = a + len(result.ok)
        columns: dict[str, np.ndarray] = {"sample": np.arange(a, b)}
        for name, values in drawn.items():
            columns[name + "_0" if known[name] == "initial" else name] = values[a:b]
        for name in result.coordinates:
            columns[name] = result.end(name)
        for hitch in train.hitches:
            columns[f"max_abs_{hitch.angle}"] = result.abs_max(hitch.angle)
        return columns

    failures: list[tuple[int, int, int]] = []
    parquet = args.output is not None and Path(args.output).suffix.lower() == ".parquet"
    # CSV: integrate chunk k + 1 (numba threads, GIL released) while chunk k is formatted
    size = n if parquet or n <= _CHUNK else _CHUNK
    bounds = [(a, min(a + size, n)) for a in range(0, n, size)]
    with tqdm(
        total=n, file=sys.stderr, unit="traj", delay=1.5, disable=not sys.stderr.isatty()
    ) as bar:
        if parquet:
            _write(table(0, run(0, n)), args.output)
        else:
            with (
                ThreadPoolExecutor(max_workers=1) as pool,
                _open(args.output) as handle,
            ):
                pending = pool.submit(run, *bounds[0])
                for k, (a, _) in enumerate(bounds):
                    result = pending.result()
                    if k + 1 < len(bounds):
                        pending = pool.submit(run, *bounds[k + 1])
                    _write_csv(table(a, result), handle, header=k == 0)
    if failures:
        count = sum(f[0] for f in failures)
        print(
            f"mecatrail sweep: warning: {count} of {n} trajectories did not reach the "
            f"end time ({status_message(failures[0][1])}, first: sample "
            f"{failures[0][2]}); their final values are NaN",
            file=sys.stderr,
        )
    return 0
