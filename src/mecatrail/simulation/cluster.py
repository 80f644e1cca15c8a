"""Running a sweep's chunks, in this process or as Dask tasks, each chunk handed to a writer.

:func:`run_and_write` integrates the rows ``[a, b)`` of each of a plan's chunks
(:func:`~mecatrail.simulation.sweep.run_chunk`) and hands each :class:`~mecatrail.simulation.
sweep.Chunk` to ``write`` -- a function of the layer that owns the output (the writers of
:mod:`mecatrail.io.dataset` and :mod:`mecatrail.io.csvsweep`) -- then yields what the chunk
did (:class:`Ran`), so that the caller counts rows and failures (:func:`count`) without
holding the table.

* In this process (``dask=None``) the chunks run in order, chunk ``k + 1`` integrating on
  numba's threads while chunk ``k`` is written
  (:func:`~mecatrail.simulation.sweep.overlapped`): an ordered writer (a CSV file) gets
  them in order.
* On Dask (``dask="local"``: a :class:`distributed.LocalCluster` of two worker processes on
  127.0.0.1; or ``tcp://HOST:PORT`` of a running scheduler) each chunk is one task that
  integrates on one thread and writes its chunk itself (``write`` pickles: a module-level
  function or a ``functools.partial`` of one); the results come as the tasks finish. Each
  worker loads the train's compiled kernel from its cache, or writes the one the plan
  carries.

The rows do not depend on where they ran: each row's values are drawn from the seed and its
index (:func:`~mecatrail.simulation.sweep.draw`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.sweep import Chunk, SweepPlan, overlapped, run_chunk

#: A writer of chunks: called once per chunk, in this process or on a worker.
Write = Callable[[Chunk], None]


@dataclass(frozen=True, eq=False)
class Ran:
    """What one chunk did: rows ``start`` to ``start + rows``, the indices (in the sweep) of
    the rows that did not reach the end time and the integrator's status of each."""

    start: int
    rows: int
    failed: np.ndarray
    status: np.ndarray


def count(
    ran: Ran, failed: int, first: tuple[int, int] | None
) -> tuple[int, tuple[int, int] | None]:
    """The failures counted so far and the first ``(row, status)``, after the chunk ``ran``."""
    if ran.failed.size and first is None:
        first = (int(ran.failed[0]), int(ran.status[0]))
    return failed + int(ran.failed.size), first


def _ran(part: Chunk) -> Ran:
    return Ran(part.start, len(part.columns["sample"]), part.failed, part.status)


def bounds_from(the_plan: SweepPlan, chunk: int, start: int = 0) -> list[tuple[int, int]]:
    """The chunks of ``chunk`` rows from row ``start`` on (the first one cut at ``start``)."""
    bounds = [(a, b) for a, b in the_plan.bounds(chunk) if b > start]
    if bounds and bounds[0][0] < start:
        bounds[0] = (start, bounds[0][1])
    return bounds


def run_and_write(
    the_plan: SweepPlan,
    bounds: list[tuple[int, int]],
    write: Write,
    *,
    dask: str | None = None,
    progress: Callable[[int], None] | None = None,
    timeout: float = 10.0,
) -> Iterator[Ran]:
    """Integrate the chunks ``bounds`` of ``the_plan``, hand each to ``write``, yield what
    each did (see the module docstring); ``progress(rows)`` as rows finish.

    Raises
    ------
    MecatrailError
        For ``dask`` without dask[distributed] installed, or a scheduler that cannot be
        reached within ``timeout`` seconds.
    """
    if dask is None:
        for part in overlapped(the_plan, bounds, progress):
            write(part)
            ran = _ran(part)
            del part  # at most two chunks alive: this one's writing is done
            yield ran
        return
    client, cluster = _client(dask, timeout)
    try:
        from distributed import as_completed

        futures = [client.submit(_task, the_plan, a, b, write, pure=False) for a, b in bounds]
        for future in as_completed(futures):
            ran = future.result()
            if progress is not None:
                progress(ran.rows)
            yield ran
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _task(the_plan: SweepPlan, a: int, b: int, write: Write) -> Ran:
    """One Dask task: integrate rows ``[a, b)`` on one thread, write them."""
    part = run_chunk(the_plan, a, b, threads=1)
    write(part)
    return _ran(part)


def _client(address: str, timeout: float) -> tuple[Any, Any]:
    """A Dask client of ``address`` (``"local"``: a cluster of its own), and that cluster."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise MecatrailError(
            "dask: needs dask[distributed] (pip install 'mecatrail[cluster]')",
            field="dask",
            value=address,
            allowed="dask[distributed] installed",
        ) from None
    if address == "local":
        import logging

        cluster = LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        )  # fmt: skip
        return Client(cluster), cluster
    try:
        return Client(address, timeout=timeout), None
    except (OSError, TimeoutError) as exc:
        raise MecatrailError(
            f"dask: cannot reach the scheduler at {address} ({exc})",
            field="dask",
            value=address,
            allowed="'local' or tcp://HOST:PORT of a running scheduler",
        ) from None
