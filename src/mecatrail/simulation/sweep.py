"""Sweeps: many trajectories with values drawn at random, one row each (:func:`run_chunks`;
the public verb is :func:`mecatrail.sweep`, :mod:`mecatrail.io.sweepresult`).

Each varied name is a parameter (``b_S``), an independent velocity (``phi1_dot``) or a
coordinate (its initial value, ``alpha``); values are drawn uniformly from ``[low, high]``.
The draws come in blocks of :data:`BLOCK` rows: block ``j`` is drawn by NumPy's default
generator seeded with ``[seed, j]``, each name in the order given (:func:`draw`), so a row's
values depend only on the seed and its index -- never on how the rows are split into chunks,
processes or cluster workers, and no more than a chunk's values are ever in memory.

The rows are integrated in chunks (:func:`run_chunk`, a :class:`Chunk` each) on the compiled
fast path (:func:`~mecatrail.simulation.compiled.batch.simulate_batch`, rtol 1e-10, atol 1e-12);
:func:`run_chunks` integrates chunk ``k + 1`` (numba threads, GIL released) while the caller
writes chunk ``k``. :func:`mecatrail.simulation.cluster.run_and_write` runs the same chunks
in process or on Dask workers, handing each to a writer (:mod:`mecatrail.io.dataset`).

Columns: ``sample``; the drawn values (parameters and inputs by name, initial values as
``<name>_0``); the final value of every coordinate; ``max_abs_<angle>``, the largest
``|angle|`` over the accepted steps, for each hitch angle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.loader import FastKernel, kernel_sources
from mecatrail.simulation.compiled.paths import Compiled, choose_path
from mecatrail.simulation.compiled.problem import Problem, problem
from mecatrail.simulation.flags import check_reduce

if TYPE_CHECKING:
    from mecatrail.model.source import Source

#: Trajectories per chunk by default.
CHUNK = 20_000

#: Rows per draw block (see the module docstring); part of what a seed means.
BLOCK = 20_000


@dataclass(frozen=True, eq=False)
class Chunk:
    """Rows ``start`` to ``start + len`` of a sweep.

    Attributes
    ----------
    start
        Index of the first row.
    columns
        The table's columns for these rows, by name (see the module docstring); the final
        values of a trajectory that failed are NaN.
    failed
        Indices (in the sweep) of the rows that did not reach the end time.
    status
        The integrator's status code of each failed row.
    """

    start: int
    columns: dict[str, np.ndarray]
    failed: np.ndarray
    status: np.ndarray


def _roles(kernel: FastKernel, names: list[str]) -> dict[str, str]:
    """``name -> "parameter" | "input" | "initial"`` for each varied name, checked."""
    known = {name: "parameter" for name in kernel.parameters}
    known |= {name: "input" for name in kernel.independent}
    known |= {name: "initial" for name in kernel.coordinates if name not in kernel.hitched}
    seen: set[str] = set()
    for name in names:
        if name in kernel.hitched:
            raise MecatrailError(
                f"vary {name}: a trailer position follows from the hitch closure (eq. 23)",
                field=f"vary.{name}",
                allowed="parameters, inputs and coordinates other than trailer positions",
            )
        if name not in known:
            raise unknown_name("vary", name, known)
        if name in seen:
            raise MecatrailError(f"vary {name}: given twice", field=f"vary.{name}")
        seen.add(name)
    return {name: known[name] for name in names}


def check_range(name: str, low: float, high: float) -> tuple[float, float]:
    """A range ``[low, high]`` of finite numbers with ``low <= high``."""
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise MecatrailError(
            f"vary {name}: need finite LOW <= HIGH, got {low!r}:{high!r}",
            field=f"vary.{name}",
            value=(low, high),
            allowed="finite LOW <= HIGH",
        )
    return float(low), float(high)


@dataclass(frozen=True)
class SweepPlan:
    """A checked sweep: what to vary and how, ready to run chunk by chunk anywhere (it
    pickles, so Dask workers get it whole).

    Attributes
    ----------
    problem
        The train and its motion, as the compiled path sees it
        (:class:`~mecatrail.simulation.compiled.problem.Problem`).
    samples
        Number of rows.
    ranges
        ``name -> (low, high)``, in the order values are drawn.
    roles
        ``name -> "parameter" | "input" | "initial"``.
    seed, t_end
        The seed of the draws; the end time (``None``: the scenario's).
    hitch_angles
        The hitch angles, whose largest ``|angle|`` each row reports.
    kernel_text, kernel_sources
        The generated kernel module and the digest of what generated it, so that a worker
        whose cache lacks it writes it, if it runs the same mecatrail
        (:func:`~mecatrail.simulation.compiled.loader.cached_kernel`).
    """

    problem: Problem
    samples: int
    ranges: tuple[tuple[str, tuple[float, float]], ...]
    roles: tuple[tuple[str, str], ...]
    seed: int
    t_end: float | None
    hitch_angles: tuple[str, ...]
    kernel_text: str = field(repr=False, compare=False)
    kernel_sources: str = field(repr=False, compare=False)

    @property
    def reduce(self) -> bool:
        """Reduced integration (default) or the full one (see
        :func:`~mecatrail.simulation.compiled.batch.simulate_batch`)."""
        return self.problem.reduce

    def bounds(self, chunk: int) -> list[tuple[int, int]]:
        """Row ranges ``[a, b)`` of chunks of ``chunk`` rows."""
        return [(a, min(a + chunk, self.samples)) for a in range(0, self.samples, chunk)]


def plan(
    source: Source | Problem,
    samples: int,
    ranges: Mapping[str, tuple[float, float]],
    *,
    seed: int = 0,
    t_end: float | None = None,
    reduce: bool | None = None,
) -> SweepPlan:
    """Check a sweep before anything is integrated (see :func:`run_chunks`); ``source`` may be
    a :class:`~mecatrail.simulation.compiled.problem.Problem` (then ``reduce``, if given,
    must be its own)."""
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise MecatrailError(
            f"samples: {samples!r} must be at least 1", field="samples", value=samples,
            allowed="an integer >= 1",
        )  # fmt: skip
    reduce = check_reduce(reduce)
    if isinstance(source, Problem):
        if reduce is not None and source.reduce != reduce:
            raise MecatrailError(
                f"reduce: {reduce!r} differs from the problem's {source.reduce!r}",
                field="reduce", value=reduce, allowed=repr(source.reduce),
            )  # fmt: skip
        the_problem, kernel = source, source.kernel()
    else:
        from mecatrail.model.source import as_scenario

        the_problem, kernel = problem(as_scenario(source, "sweep"), reduce=reduce is not False)
    limits = {name: check_range(name, *bounds) for name, bounds in ranges.items()}
    roles = _roles(kernel, list(limits))
    return SweepPlan(
        the_problem, samples, tuple(limits.items()), tuple(roles.items()), int(seed), t_end,
        kernel.hitch_angles, kernel.path.read_text(encoding="utf-8"), kernel_sources(),
    )  # fmt: skip


def draw(the_plan: SweepPlan, a: int, b: int) -> dict[str, np.ndarray]:
    """The drawn values of rows ``[a, b)``, by name (see the module docstring)."""
    names = [name for name, _ in the_plan.ranges]
    parts: dict[str, list[np.ndarray]] = {name: [] for name in names}
    for j in range(a // BLOCK, (b - 1) // BLOCK + 1):
        rng = np.random.default_rng([the_plan.seed, j])
        lo, hi = max(a - j * BLOCK, 0), min(b - j * BLOCK, BLOCK)
        for name, (low, high) in the_plan.ranges:  # always a whole block: rows do not
            parts[name].append(rng.uniform(low, high, BLOCK)[lo:hi])  # depend on samples
    return {name: np.concatenate(values) for name, values in parts.items()}


def run_chunk(
    the_plan: SweepPlan,
    a: int,
    b: int,
    progress: Callable[[int], None] | None = None,
    threads: int | None = None,
) -> Chunk:
    """Integrate rows ``[a, b)`` of a sweep and make their table (on ``threads`` threads,
    default all cores)."""
    drawn = draw(the_plan, a, b)
    roles = dict(the_plan.roles)
    groups: dict[str, dict[str, np.ndarray]] = {"parameter": {}, "input": {}, "initial": {}}
    for name, values in drawn.items():
        groups[roles[name]][name] = values
    # a worker whose cache lacks the kernel writes it first
    kernel = the_plan.problem.kernel(the_plan.kernel_text, the_plan.kernel_sources)
    # the path by the sweep's size, not the chunk's
    path = choose_path(kernel, the_plan.samples)
    result = simulate_batch(
        the_plan.problem,
        b - a,
        parameters=groups["parameter"],
        inputs=groups["input"],
        initial=groups["initial"],
        t_end=the_plan.t_end,
        progress=progress,
        reduce=the_plan.problem.reduce,
        options=Compiled(path=path, lift=the_plan.problem.lift, threads=threads),
    )
    failed = np.flatnonzero(~result.ok)
    result.q_end[failed] = np.nan
    columns: dict[str, np.ndarray] = {"sample": np.arange(a, b)}
    for name, values in drawn.items():
        columns[name + "_0" if roles[name] == "initial" else name] = values
    for name in result.coordinates:
        columns[name] = result.end(name)
    for angle in the_plan.hitch_angles:
        columns[f"max_abs_{angle}"] = result.abs_max(angle)
    return Chunk(a, columns, a + failed, result.status[failed].copy())


def check_chunk(chunk: int) -> int:
    """``chunk``, the rows per chunk, checked: an integer of at least 1."""
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise MecatrailError(
            f"chunk: {chunk!r} must be at least 1", field="chunk", value=chunk,
            allowed="an integer >= 1",
        )  # fmt: skip
    return chunk


def run_chunks(
    source: Source | Problem | SweepPlan,
    samples: int | None = None,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    *,
    seed: int = 0,
    t_end: float | None = None,
    chunk: int = CHUNK,
    start: int = 0,
    progress: Callable[[int], None] | None = None,
    reduce: bool | None = None,
) -> Iterator[Chunk]:
    """Integrate ``samples`` trajectories of ``source`` with the values of ``ranges`` drawn
    uniformly, yielding the table in chunks of ``chunk`` rows from row ``start`` on (see the
    module docstring). ``source`` may be a :class:`SweepPlan` instead (then ``samples``,
    ``ranges``, ``seed``, ``t_end`` and ``reduce`` are its own). ``reduce=False``: the full
    integration instead of the reduced one.

    Raises
    ------
    MecatrailError
        For fewer than one sample, an unknown or repeated name, a trailer position, or a
        range that is not finite and ordered -- before anything is integrated.

    Examples
    --------
    >>> rows = list(run_chunks("four-mecanum-trailer", 4, {"b_S": (0.1, 0.2)}, t_end=1.0))
    >>> rows[0].columns["b_S"].shape, "max_abs_alpha" in rows[0].columns
    ((4,), True)
    """
    check_chunk(chunk)
    if isinstance(source, SweepPlan):
        the_plan = source
    else:
        if samples is None or ranges is None:
            raise MecatrailError("sweep: give samples and ranges, or a SweepPlan", field="samples")
        the_plan = plan(source, samples, ranges, seed=seed, t_end=t_end, reduce=reduce)
    bounds = [(a, b) for a, b in the_plan.bounds(chunk) if b > start]
    if bounds and bounds[0][0] < start:
        bounds[0] = (start, bounds[0][1])
    yield from overlapped(the_plan, bounds, progress)


def overlapped(
    the_plan: SweepPlan,
    bounds: list[tuple[int, int]],
    progress: Callable[[int], None] | None = None,
) -> Iterator[Chunk]:
    """Integrate the rows ``[a, b)`` of each of ``bounds`` in turn, yielding each chunk while
    the next one integrates (numba's threads release the GIL, so the caller's writing of
    chunk ``k`` overlaps the integration of chunk ``k + 1``). At most two chunks are alive."""
    if not bounds:
        return
    with ThreadPoolExecutor(max_workers=1) as pool:
        pending = pool.submit(run_chunk, the_plan, *bounds[0], progress)
        for k in range(len(bounds)):
            result = pending.result()
            if k + 1 < len(bounds):
                pending = pool.submit(run_chunk, the_plan, *bounds[k + 1], progress)
            yield result
            del result
