"""A sweep written as CSV: to standard output, or to a file chunk by chunk with a progress
record, so that an interrupted sweep can be resumed (see :mod:`mecatrail.io.dataset`).

Each chunk is integrated by :func:`mecatrail.simulation.cluster.run_and_write` (the next one
while this one is written) and written as the bytes of
:func:`mecatrail.formats.csvwriter.csv_bytes` (one spelling that reads back to the same
doubles), so that the progress record holds exact byte offsets."""

from __future__ import annotations

import io
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from mecatrail.core.cache import write_atomic
from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvwriter import Engine, csv_bytes
from mecatrail.io.progress import Interrupted, Written, check_same, describe
from mecatrail.simulation.cluster import bounds_from, count, run_and_write
from mecatrail.simulation.sweep import Chunk, SweepPlan


def write_csv_sweep(
    the_plan: SweepPlan,
    handle: IO[Any],
    *,
    chunk: int,
    progress: Callable[[int], None] | None = None,
    engine: Engine | None = None,
) -> Written:
    """Write the sweep as CSV to an open ``handle``, binary (standard output's buffer) or
    text: not resumable. ``engine``: see :func:`~mecatrail.formats.csvwriter.csv_bytes`."""
    text = isinstance(handle, io.TextIOBase)

    def write(part: Chunk) -> None:
        data = csv_bytes(part.columns, with_header=part.start == 0, engine=engine)
        handle.write(data.decode() if text else data)

    failed, first = 0, None
    for ran in run_and_write(the_plan, the_plan.bounds(chunk), write, progress=progress):
        failed, first = count(ran, failed, first)
    return Written(the_plan.samples, 0, failed, first, "<stdout>")


def csv_file(
    the_plan: SweepPlan,
    path: Path,
    chunk: int,
    resume: bool,
    progress: Callable[[int], None] | None,
    engine: Engine | None = None,
    train: dict[str, str] | None = None,
) -> Written:
    """Write the sweep to the CSV file ``path`` through its partial file and progress
    record, resuming from them if ``resume`` (see :mod:`mecatrail.io.dataset`)."""
    partial = path.with_name(path.name + ".partial")
    state_path = path.with_name(path.name + ".partial.json")
    spec = describe(the_plan, chunk, train)
    done, offset = 0, 0
    if resume and state_path.exists():
        state = json.loads(state_path.read_text(encoding="utf-8"))
        check_same(state["sweep"], spec, partial)
        done, offset = int(state["rows"]), int(state["bytes"])
    elif resume and path.exists():
        raise MecatrailError(f"resume: {path} is already complete", field="resume", value=str(path))
    failed, first = 0, None
    resumed = done
    with open(partial, "r+b" if done else "wb") as handle:
        if done:
            handle.seek(offset)
            handle.truncate()

        def write(part: Chunk) -> None:
            """Append the chunk, on disk before its rows are recorded as done."""
            nonlocal done
            handle.write(csv_bytes(part.columns, with_header=part.start == 0, engine=engine))
            handle.flush()
            os.fsync(handle.fileno())
            done = part.start + len(part.columns["sample"])
            state = {"sweep": spec, "rows": done, "bytes": handle.tell()}
            write_atomic(state_path, json.dumps(state).encode())

        try:
            for ran in run_and_write(the_plan, bounds_from(the_plan, chunk, done), write,
                                  progress=progress):  # fmt: skip
                failed, first = count(ran, failed, first)
        except MecatrailError:
            raise
        except BaseException:
            raise Interrupted(done, the_plan.samples, str(partial)) from None
    os.replace(partial, path)
    state_path.unlink(missing_ok=True)
    return Written(the_plan.samples, resumed, failed, first, str(path))
