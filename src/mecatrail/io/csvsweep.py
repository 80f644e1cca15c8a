"""A sweep written as CSV: to standard output, or to a file chunk by chunk with a progress
record, so that an interrupted sweep can be resumed (see :mod:`mecatrail.io.dataset`)."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import IO

from mecatrail.core.errors import MecatrailError
from mecatrail.io.progress import Interrupted, Written, check_same, count, describe
from mecatrail.io.table import write_csv
from mecatrail.numeric.cache import write_atomic
from mecatrail.simulation.sweep import Plan, sweep


def write_csv_sweep(
    the_plan: Plan,
    handle: IO[str],
    *,
    chunk: int,
    progress: Callable[[int], None] | None = None,
) -> Written:
    """Write the sweep as CSV to an open ``handle`` (standard output): not resumable."""
    failed, first = 0, None
    for k, part in enumerate(sweep(the_plan, chunk=chunk, progress=progress)):
        write_csv(part.columns, handle, header=k == 0)
        failed, first = count(part, failed, first)
    return Written(the_plan.samples, 0, failed, first, "<stdout>")


def csv_file(
    the_plan: Plan,
    path: Path,
    chunk: int,
    resume: bool,
    progress: Callable[[int], None] | None,
) -> Written:
    partial = path.with_name(path.name + ".partial")
    state_path = path.with_name(path.name + ".partial.json")
    spec = describe(the_plan, chunk)
    done, offset = 0, 0
    if resume and state_path.exists():
        state = json.loads(state_path.read_text(encoding="utf-8"))
        check_same(state["sweep"], spec, partial)
        done, offset = int(state["rows"]), int(state["bytes"])
    elif resume and path.exists():
        raise MecatrailError(f"resume: {path} is already complete", field="resume", value=str(path))
    failed, first = 0, None
    resumed = done
    mode = "r+" if done else "w"
    with open(partial, mode, encoding="utf-8", newline="") as handle:
        if done:
            handle.seek(offset)
            handle.truncate()
        try:
            for part in sweep(the_plan, chunk=chunk, start=done, progress=progress):
                write_csv(part.columns, handle, header=part.start == 0)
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
