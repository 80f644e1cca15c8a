"""Sweep results on disk, written chunk by chunk so that an interrupted sweep loses nothing:
a CSV file, or a partitioned Parquet dataset filled in-process or by Dask workers.

* **CSV** (``FILE.csv``): the rows go to ``FILE.csv.partial``; after each chunk the byte
  offset and row count are recorded in ``FILE.csv.partial.json`` (written atomically). A
  finished sweep renames the partial file to ``FILE.csv``. ``resume=True`` truncates the
  partial file to the last recorded chunk and goes on from there.
* **Parquet** (a directory ``DIR.parquet``): one file ``part-<first row>.parquet`` per
  chunk, each written to a temporary name and renamed, and ``_sweep.json`` with the sweep's
  description (samples, ranges, seed, end time, chunk, a digest of the train and motion, and
  the train: its preset name or its train file's text). ``resume=True`` runs only the
  chunks whose part is missing. ``dask`` (an address ``tcp://HOST:PORT`` of a running
  scheduler, or ``"local"`` for a :class:`distributed.LocalCluster` of two worker processes
  on 127.0.0.1) runs the chunks as Dask tasks; each worker loads the train's compiled kernel
  from its cache and writes its parts itself. The table is the same, row for row, however
  it was run (:mod:`mecatrail.simulation.sweep` draws each row's values from the seed and
  its index).

Resuming checks that the sweep is the same one (samples, ranges, seed, end time, chunk size,
the train's structure and parameters); a different one is refused.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.cache import write_atomic
from mecatrail.core.errors import MecatrailError
from mecatrail.io.csvformat import Engine
from mecatrail.io.csvsweep import csv_file, write_csv_sweep
from mecatrail.io.progress import Interrupted, Written, check_same, count, describe
from mecatrail.io.table import is_parquet, require_pyarrow
from mecatrail.simulation.sweep import Chunk, SweepPlan, overlapped, run_chunk

__all__ = ["Interrupted", "Written", "read_table", "write_csv_sweep", "write_part", "write_sweep"]

_MANIFEST = "_sweep.json"


def _part_name(a: int) -> str:
    return f"part-{a:012d}.parquet"


def write_part(directory: Path, chunk: Chunk) -> None:
    """Write one chunk as a Parquet file of the dataset, atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    final = directory / _part_name(chunk.start)
    tmp = directory / f".tmp-{os.getpid()}-{final.name}"
    try:
        # no dictionary encoding: a sweep's drawn and final values are all distinct, so
        # pyarrow's attempt costs 2.4x the time of the write (13.7 against 5.7 ms for a
        # chunk of 20,000 rows) for a larger file (1.70 against 1.42 MB)
        pq.write_table(pa.table(chunk.columns), tmp, use_dictionary=False)
        os.replace(tmp, final)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _task(the_plan: SweepPlan, a: int, b: int, directory: str) -> tuple[int, int, int, int]:
    """One Dask task: integrate rows ``[a, b)`` on one thread, write their part."""
    part = run_chunk(the_plan, a, b, threads=1)
    write_part(Path(directory), part)
    status = int(part.status[0]) if part.status.size else 0
    first = int(part.failed[0]) if part.failed.size else -1
    return b - a, int(part.failed.size), first, status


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
    done, failed, first = resumed, 0, None
    try:
        if dask is None:
            for part in overlapped(the_plan, todo, progress):
                write_part(directory, part)
                done += len(part.columns["sample"])
                failed, first = count(part, failed, first)
        else:
            for rows, n_failed, row, status in _run_on_dask(the_plan, todo, directory, dask):
                done += rows
                failed += n_failed
                if n_failed and first is None:
                    first = (row, status)
                if progress is not None:
                    progress(rows)
    except MecatrailError:
        raise
    except BaseException:
        # count what is on disk: a part may be complete before its count was added
        finished = {int(p.stem.split("-")[1]) for p in directory.glob("part-*.parquet")}
        done = sum(b - a for a, b in the_plan.bounds(chunk) if a in finished)
        raise Interrupted(done, the_plan.samples, str(directory)) from None
    return Written(the_plan.samples, resumed, failed, first, str(directory))


def _run_on_dask(
    the_plan: SweepPlan,
    todo: list[tuple[int, int]],
    directory: Path,
    address: str,
    timeout: float = 10.0,
) -> Any:
    """Yield each task's ``(rows, failed, first failed row, status)`` as it finishes."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise MecatrailError(
            "dask: needs dask[distributed] (pip install 'mecatrail[cluster]')",
            field="dask",
            value=address,
            allowed="dask[distributed] installed",
        ) from None
    cluster = None
    if address == "local":
        import logging

        cluster = LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        )  # fmt: skip
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            raise MecatrailError(
                f"dask: cannot reach the scheduler at {address} ({exc})",
                field="dask",
                value=address,
                allowed="'local' or tcp://HOST:PORT of a running scheduler",
            ) from None
    try:
        futures = [client.submit(_task, the_plan, a, b, str(directory), pure=False)
                   for a, b in todo]  # fmt: skip
        for future in as_completed(futures):
            yield future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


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
    formats a CSV output (:func:`~mecatrail.io.csvformat.csv_bytes`); ``train``
    (:func:`~mecatrail.io.progress.train_record`: a preset name or a train file's text) goes
    into the sweep's description.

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


def read_table(output: str | Path) -> dict[str, np.ndarray]:
    """A sweep's table read back (CSV file or Parquet dataset), rows in order."""
    path = Path(output)
    if is_parquet(path):
        import pyarrow.parquet as pq

        table = pq.read_table(path).sort_by("sample")
        return {name: table.column(name).to_numpy() for name in table.column_names}
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.asarray(data[name]) for name in data.dtype.names or ()}
