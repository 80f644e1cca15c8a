"""What a sweep written to disk reports, and what identifies it for resuming."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mecatrail.core.errors import MecatrailError
from mecatrail.core.textfile import read_text
from mecatrail.model.catalogue import train_file
from mecatrail.simulation.sweep import SweepPlan


@dataclass(frozen=True)
class Written:
    """What a sweep wrote: rows done (this run and before), failures, where."""

    rows: int
    resumed: int
    failed: int
    first_failure: tuple[int, int] | None
    output: str


class Interrupted(Exception):
    """A sweep stopped before its end (Ctrl-C, SIGTERM, a failed task); ``done`` rows are
    on disk and ``resume=True`` goes on from them."""

    def __init__(self, done: int, total: int, output: str) -> None:
        super().__init__(
            f"interrupted after {done:,} of {total:,} rows; the finished chunks are in "
            f"{output}; run it again with --resume to go on"
        )
        self.done, self.total, self.output = done, total, output


def train_record(source: str | os.PathLike[str]) -> dict[str, str]:
    """What a sweep's description says of its train: ``{"preset": name}``, or
    ``{"file": path, "text": the train file's TOML}`` (enough to run the sweep again)."""
    path = train_file(source)
    if path is None:
        return {"preset": str(source)}
    return {"file": str(path), "text": read_text(path)}


def describe(
    the_plan: SweepPlan, chunk: int, train: dict[str, str] | None = None
) -> dict[str, Any]:
    """What identifies a sweep, for resuming: everything that decides its rows, the train
    and its motion as a digest (``identity``) of what the compiled path was built from;
    ``train`` (:func:`train_record`) says which train it was, for a reader, and is not
    compared on resume (a preset and its file are the same train)."""
    problem = the_plan.problem
    text = f"{problem.train_text}\n{problem.scenario_text}".encode()
    spec: dict[str, Any] = {
        "samples": the_plan.samples,
        "ranges": [[name, list(bounds)] for name, bounds in the_plan.ranges],
        "seed": the_plan.seed,
        "t_end": the_plan.t_end,
        "chunk": chunk,
        "identity": hashlib.sha256(text).hexdigest(),
    }
    if (problem.reduce, problem.lift) != (True, True):  # the defaults: specs as before
        spec["integration"] = {"reduce": problem.reduce, "lift": problem.lift}
    if train is not None:
        spec["train"] = train
    return spec


#: Keys of a sweep's description that say what it is without deciding its rows.
_NOT_COMPARED = ("train",)


def check_same(found: dict[str, Any], expected: dict[str, Any], where: Path) -> None:
    """Refuse to resume ``where``, which holds the sweep ``found``, as the sweep ``expected``
    unless the two decide the same rows."""
    keys = [k for k in expected if k not in _NOT_COMPARED and found.get(k) != expected[k]]
    keys += [k for k in found if k not in expected and k not in _NOT_COMPARED]
    if keys:
        raise MecatrailError(
            f"resume: {where} holds another sweep (it differs in {', '.join(keys)}); "
            "remove it or run the same sweep",
            field="resume",
            value=str(where),
            allowed="the same sweep",
        )

