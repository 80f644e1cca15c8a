"""Sweeps: many trajectories with values drawn at random, one row each (:func:`sweep`).

Each varied name is a parameter (``b_S``), an independent velocity (``phi1_dot``) or a
coordinate (its initial value, ``alpha``); values are drawn uniformly from ``[low, high]``
with NumPy's default generator seeded by ``seed``, in the order the names are given. The
rows come in chunks (:class:`Chunk`) integrated on the compiled fast path
(:func:`~mecatrail.simulation.batch.simulate_batch`, rtol 1e-10, atol 1e-12); chunk ``k + 1``
is integrated (numba threads, GIL released) while the caller writes chunk ``k``.

Columns: ``sample``; the drawn values (parameters and inputs by name, initial values as
``<name>_0``); the final value of every coordinate; ``max_abs_<angle>``, the largest
``|angle|`` over the accepted steps, for each hitch angle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model.source import Source, as_scenario
from mecatrail.simulation.batch import BatchResult, simulate_batch
from mecatrail.simulation.kernel import load_kernel

#: Trajectories per chunk by default.
CHUNK = 20_000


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


def _roles(source: Source, names: list[str]) -> dict[str, str]:
    """``name -> "parameter" | "input" | "initial"`` for each varied name, checked."""
    scenario = as_scenario(source, "sweep")
    kernel = load_kernel(scenario.train, scenario.drives or None)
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


def sweep(
    source: Source,
    samples: int,
    ranges: Mapping[str, tuple[float, float]],
    *,
    seed: int = 0,
    t_end: float | None = None,
    chunk: int = CHUNK,
    progress: Callable[[int], None] | None = None,
) -> Iterator[Chunk]:
    """Integrate ``samples`` trajectories of ``source`` with the values of ``ranges`` drawn
    uniformly, yielding the table in chunks of ``chunk`` rows (see the module docstring).

    Raises
    ------
    MecatrailError
        For fewer than one sample, an unknown or repeated name, a trailer position, or a
        range that is not finite and ordered -- before anything is integrated.

    Examples
    --------
    >>> rows = list(sweep("four-mecanum-trailer", 4, {"b_S": (0.1, 0.2)}, t_end=1.0))
    >>> rows[0].columns["b_S"].shape, "max_abs_alpha" in rows[0].columns
    ((4,), True)
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise MecatrailError(
            f"samples: {samples!r} must be at least 1", field="samples", value=samples,
            allowed="an integer >= 1",
        )  # fmt: skip
    if chunk < 1:
        raise MecatrailError(f"chunk: {chunk!r} must be at least 1", field="chunk", value=chunk)
    scenario = as_scenario(source, "sweep")
    limits = {name: check_range(name, *bounds) for name, bounds in ranges.items()}
    roles = _roles(scenario, list(limits))
    rng = np.random.default_rng(seed)
    drawn = {name: rng.uniform(low, high, samples) for name, (low, high) in limits.items()}
    groups: dict[str, dict[str, np.ndarray]] = {"parameter": {}, "input": {}, "initial": {}}
    for name, values in drawn.items():
        groups[roles[name]][name] = values

    def run(a: int, b: int) -> BatchResult:
        return simulate_batch(
            scenario,
            b - a,
            parameters={k: v[a:b] for k, v in groups["parameter"].items()},
            inputs={k: v[a:b] for k, v in groups["input"].items()},
            initial={k: v[a:b] for k, v in groups["initial"].items()},
            t_end=t_end,
            progress=progress,
        )

    def rows(a: int, result: BatchResult) -> Chunk:
        failed = np.flatnonzero(~result.ok)
        result.q_end[failed] = np.nan
        b = a + len(result.ok)
        columns: dict[str, np.ndarray] = {"sample": np.arange(a, b)}
        for name, values in drawn.items():
            columns[name + "_0" if roles[name] == "initial" else name] = values[a:b]
        for name in result.coordinates:
            columns[name] = result.end(name)
        for hitch in scenario.train.hitches:
            columns[f"max_abs_{hitch.angle}"] = result.abs_max(hitch.angle)
        return Chunk(a, columns, a + failed, result.status[failed].copy())

    bounds = [(a, min(a + chunk, samples)) for a in range(0, samples, chunk)]
    with ThreadPoolExecutor(max_workers=1) as pool:
        pending = pool.submit(run, *bounds[0])
        for k, (a, _) in enumerate(bounds):
            result = pending.result()
            if k + 1 < len(bounds):
                pending = pool.submit(run, *bounds[k + 1])
            yield rows(a, result)
