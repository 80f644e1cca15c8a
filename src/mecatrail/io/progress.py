"""What a sweep written to disk reports, and what identifies it for resuming."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.sweep import Chunk, Plan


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


def describe(the_plan: Plan, chunk: int) -> dict[str, Any]:
    """What identifies a sweep, for resuming: everything that decides its rows."""
    problem = the_plan.problem
    spec: dict[str, Any] = {
        "samples": the_plan.samples,
        "ranges": [[name, list(bounds)] for name, bounds in the_plan.ranges],
        "seed": the_plan.seed,
        "t_end": the_plan.t_end,
        "chunk": chunk,
        "train": problem.train_text,
        "scenario": problem.scenario_text,
    }
    if (problem.reduce, problem.lift) != (True, True):  # the defaults: specs as before
        spec["integration"] = {"reduce": problem.reduce, "lift": problem.lift}
    return spec


def check_same(found: dict[str, Any], expected: dict[str, Any], where: Path) -> None:
    if found != expected:
        keys = [k for k in expected if found.get(k) != expected[k]]
        raise MecatrailError(
            f"resume: {where} holds another sweep (it differs in {', '.join(keys)}); "
            "remove it or run the same sweep",
            field="resume",
            value=str(where),
            allowed="the same sweep",
        )


def count(chunk: Chunk, failed: int, first: tuple[int, int] | None) -> tuple[int, Any]:
    if chunk.failed.size and first is None:
        first = (int(chunk.failed[0]), int(chunk.status[0]))
    return failed + int(chunk.failed.size), first
