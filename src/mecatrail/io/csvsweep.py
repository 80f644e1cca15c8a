"""A sweep written as CSV: to standard output, or to a file chunk by chunk with a progress
record, so that an interrupted sweep can be resumed (see :mod:`mecatrail.io.dataset`).

Each chunk is formatted by :func:`mecatrail.io.csvformat.csv_bytes` (pyarrow's C++ writer
when installed, exact ``%.17g`` otherwise; both read back to the same doubles) while the next
chunk integrates, and written as bytes: the progress record holds exact byte offsets."""

from __future__ import annotations

import io
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from mecatrail.core.cache import write_atomic
from mecatrail.core.errors import MecatrailError
from mecatrail.io.csvformat import Engine, csv_bytes
from mecatrail.io.progress import Interrupted, Written, check_same, count, describe
from mecatrail.simulation.sweep import SweepPlan, run_chunks


def write_csv_sweep(
    the_plan: SweepPlan,
    handle: IO[Any],
    *,
    chunk: int,
    progress: Callable[[int], None] | None = None,
    engine: Engine | None = None,
) -> Written:
    """Write the sweep as CSV to an open ``handle``, binary (standard output's buffer) or
    text: not resumable. ``engine``: see :func:`~mecatrail.io.csvformat.csv_bytes`."""
    failed, first = 0, None
    text = isinstance(handle, io.TextIOBase)
    for k, part in enumerate(run_chunks(the_plan, chunk=chunk, progress=progress)):
        data = csv_bytes(part.columns, with_header=k == 0, engine=engine)
        handle.write(data.decode() if text else data)
        failed, first = count(part, failed, first)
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
    mode = "r+b" if done else "wb"
    with open(partial, mode) as handle:
        if done:
            handle.seek(offset)
            handle.truncate()
        try:
            for part in run_chunks(the_plan, chunk=chunk, start=done, progress=progress):
                handle.write(csv_bytes(part.columns, with_header=part.start == 0, engine=engine))
                handle.flush()
                os.fsync(handle.fileno())
                done = part.start + len(part.columns["sample"])
                state = {"sweep": spec, "rows": done, "bytes": handle.tell()}
                write_atomic(state_path, json.dumps(state).encode())
                failed, first = count(part, failed, first)
        except MecatrailError:
            raise
        except BaseException:
            raise Interrupted(done, the_plan.samples, str(partial)) from None
    os.replace(partial, path)
    state_path.unlink(missing_ok=True)
    return Written(the_plan.samples, resumed, failed, first, str(path))
