"""Sweep results on disk, written chunk by chunk so that an interrupted sweep loses nothing:
a CSV file, or a partitioned Parquet dataset filled in-process or by Dask workers.

* **CSV** (``FILE.csv``, :mod:`mecatrail.io.csvsweep`): the rows go to ``FILE.csv.partial``;
  after each chunk the byte offset and row count are recorded in
  ``FILE.csv.partial.json`` (written atomically). A finished sweep renames the partial file
  to ``FILE.csv``. ``resume=True`` truncates the partial file to the last recorded chunk and
  goes on from there.
* **Parquet** (a directory ``DIR.parquet``): one file ``part-<first row>.parquet`` per
  chunk, each written to a temporary name and renamed, and ``_sweep.json`` with the sweep's
  description (samples, ranges, seed, end time, chunk, a digest of the train and motion, and
  the train: its preset name or its train file's text). ``resume=True`` runs only the
  chunks whose part is missing. ``dask`` (``"local"`` or ``tcp://HOST:PORT``) runs the
  chunks as Dask tasks (:mod:`mecatrail.simulation.cluster`), each worker writing its parts
  itself (:func:`write_part`). The table is the same, row for row, however it was run.

The chunks are integrated by :func:`mecatrail.simulation.cluster.run_and_write`, which hands
each to the writer here; the tables are written (and read back, :func:`read_sweep`) by
:mod:`mecatrail.formats`. Resuming checks that the sweep is the same one (samples, ranges,
seed, end time, chunk size, the train's structure and parameters); a different one is
refused.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.cache import write_atomic
from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvwriter import Engine
from mecatrail.formats.reader import read_columns
from mecatrail.formats.writer import is_parquet, require_pyarrow, write_parquet
from mecatrail.io.csvsweep import csv_file, write_csv_sweep
from mecatrail.io.progress import Interrupted, Written, check_same, describe
from mecatrail.simulation.cluster import count, run_and_write
from mecatrail.simulation.sweep import Chunk, SweepPlan

__all__ = ["Interrupted", "Written", "read_sweep", "write_csv_sweep", "write_part", "write_sweep"]

_MANIFEST = "_sweep.json"


def _part_name(a: int) -> str:
    return f"part-{a:012d}.parquet"


def write_part(directory: Path, chunk: Chunk) -> None:
    """Write one chunk as a Parquet file of the dataset, atomically (on a Dask worker too)."""
    write_parquet(Path(directory) / _part_name(chunk.start), chunk.columns)


def _prepare_directory(directory: Path, spec: dict[str, Any], resume: bool) -> set[int]:
    """Create or check the dataset directory; the first rows of the parts already there."""
    manifest = directory / _MANIFEST
    if directory.exists() and not directory.is_dir():
        raise MecatrailError(
            f"output {directory}: exists and is not a directory (a .parquet output is a "
            "dataset directory)",
            field="output",
            value=str(directory),
        )
    if directory.exists():
        others = [p.name for p in directory.iterdir()
                  if p.name != _MANIFEST and not p.name.startswith(("part-", ".tmp-"))]  # fmt: skip
        if others:
            raise MecatrailError(
                f"output {directory}: holds files that are not a sweep's ({others[0]}); "
                "choose another directory",
                field="output",
                value=str(directory),
            )
        if resume and manifest.exists():
            check_same(json.loads(manifest.read_text(encoding="utf-8")), spec, directory)
        else:
            for old in directory.glob("part-*.parquet"):
                old.unlink()
    directory.mkdir(parents=True, exist_ok=True)
    for tmp in directory.glob(".tmp-*"):
        tmp.unlink()
    write_atomic(manifest, json.dumps(spec, indent=1).encode())
    return {int(p.stem.split("-")[1]) for p in directory.glob("part-*.parquet")}


def _parquet_dataset(
    the_plan: SweepPlan,
    directory: Path,
    chunk: int,
    resume: bool,
    dask: str | None,
    progress: Callable[[int], None] | None,
    train: dict[str, str] | None = None,
) -> Written:
    require_pyarrow(directory)
    spec = describe(the_plan, chunk, train)
    present = _prepare_directory(directory, spec, resume)
    todo = [(a, b) for a, b in the_plan.bounds(chunk) if a not in present]
    resumed = the_plan.samples - sum(b - a for a, b in todo)
    failed, first = 0, None
    write = functools.partial(write_part, directory)  # pickles: Dask workers write it
    try:
        for ran in run_and_write(the_plan, todo, write, dask=dask, progress=progress):
            failed, first = count(ran, failed, first)
    except MecatrailError:
        raise
    except BaseException:
        # count what is on disk: a part may be complete before its count was added
        finished = {int(p.stem.split("-")[1]) for p in directory.glob("part-*.parquet")}
        done = sum(b - a for a, b in the_plan.bounds(chunk) if a in finished)
        raise Interrupted(done, the_plan.samples, str(directory)) from None
    return Written(the_plan.samples, resumed, failed, first, str(directory))


def write_sweep(
    the_plan: SweepPlan,
    output: str | Path,
    *,
    chunk: int,
    resume: bool = False,
    dask: str | None = None,
    progress: Callable[[int], None] | None = None,
    engine: Engine | None = None,
    train: dict[str, str] | None = None,
) -> Written:
    """Run ``the_plan`` and write it to ``output`` (see the module docstring); ``engine``
    writes a CSV output (:func:`~mecatrail.formats.csvwriter.csv_bytes`: the same bytes
    either way); ``train`` (:func:`~mecatrail.io.progress.train_record`: a preset name or a
    train file's text) goes into the sweep's description.

    Raises
    ------
    MecatrailError
        For ``dask`` with a CSV output, a resume of another sweep, or a directory that
        holds other files -- before anything is integrated.
    Interrupted
        When stopped before the end, with the rows done.
    """
    path = Path(output)
    if is_parquet(path):
        return _parquet_dataset(the_plan, path, chunk, resume, dask, progress, train)
    if dask is not None:
        raise MecatrailError(
            f"dask: writes a partitioned Parquet dataset; give --output DIR.parquet, not {path}",
            field="dask",
            value=dask,
            allowed="an output ending in .parquet",
        )
    return csv_file(the_plan, path, chunk, resume, progress, engine, train)


def read_sweep(output: str | Path) -> dict[str, np.ndarray]:
    """A sweep's table read back (a CSV file, its ``.partial`` file, or a Parquet dataset),
    rows in order of ``sample`` (an exact integer column), every cell checked by
    :func:`mecatrail.formats.reader.read_columns` (NaN is a failed row's value, not an
    error).

    Raises
    ------
    MecatrailError
        For a missing or malformed table, naming the line, row and column.
    """
    path = Path(output)
    columns = read_columns(
        path, suffixes=None, integers=("sample",), finite=False, kind="sweep"
    ).values
    sample = columns.get("sample")
    if sample is not None and sample.size > 1 and (np.diff(sample) < 0).any():
        order = np.argsort(sample, kind="stable")  # a dataset's parts in any order
        columns = {name: values[order] for name, values in columns.items()}
    return columns
