"""The public sweep (:func:`mecatrail.sweep`): a checked sweep to iterate, gather or write.

:func:`sweep` checks everything first (:func:`mecatrail.simulation.sweep.plan`: the source,
the names and ranges, ``samples``, ``chunk``) and integrates nothing; the :class:`Sweep` it
returns integrates when it is used:

* iterating it yields the table in chunks (:class:`~mecatrail.simulation.sweep.Chunk`, at
  most ``chunk`` rows each; the next one integrates while the caller holds this one);
* :meth:`Sweep.rows` yields one row at a time, :meth:`Sweep.to_arrays` gathers the whole
  table in memory;
* :meth:`Sweep.write` writes it as ``mecatrail sweep --output`` does, through
  :func:`mecatrail.io.dataset.write_sweep` (a CSV file, or a partitioned Parquet dataset
  ``DIR.parquet``, resumable, in process or on Dask) or
  :func:`mecatrail.io.csvsweep.write_csv_sweep` (an open file), so the file is the CLI's
  byte for byte.

Each use integrates the sweep again; a row's values depend only on the seed and its index
(:mod:`mecatrail.simulation.sweep`), so every use gives the same table. The result lives in
``io`` because it writes files; the integration is the simulation layer's.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.io.progress import Written, train_record
from mecatrail.simulation.sweep import CHUNK, Chunk, SweepPlan, check_chunk, plan, run_chunks

if TYPE_CHECKING:  # not at run time: a warm sweep does not import the geometry
    from mecatrail.model.source import Source


@dataclass(frozen=True, eq=False)
class Sweep:
    """A checked sweep, integrated when it is iterated, gathered or written (see the module
    docstring).

    Attributes
    ----------
    plan
        What is drawn and how (:class:`~mecatrail.simulation.sweep.SweepPlan`: samples,
        ranges, seed, end time).
    chunk
        Rows per chunk: the unit integrated at once, yielded and written.
    train
        What the dataset's description says of the train (a preset name or a train file's
        text, :func:`~mecatrail.io.progress.train_record`); ``None`` for a scenario or a
        train given as an object.
    """

    plan: SweepPlan
    chunk: int = CHUNK
    train: dict[str, str] | None = field(default=None, repr=False)

    def __len__(self) -> int:
        """The number of rows, ``samples``."""
        return self.plan.samples

    def __iter__(self) -> Iterator[Chunk]:
        """The table in chunks, integrated one after the other."""
        return self.chunks()

    def chunks(self, progress: Callable[[int], None] | None = None) -> Iterator[Chunk]:
        """The table in chunks of at most :attr:`chunk` rows, in order.

        Parameters
        ----------
        progress
            Called with the number of trajectories done as they finish (a tqdm bar's
            ``update``); ``None``: no report.
        """
        return run_chunks(self.plan, chunk=self.chunk, progress=progress)

    def rows(self) -> Iterator[dict[str, float]]:
        """The table one row at a time: ``column -> value`` (``sample`` as an ``int``)."""
        for part in self.chunks():
            names = list(part.columns)
            for values in zip(*part.columns.values(), strict=True):
                row = dict(zip(names, (float(v) for v in values), strict=True))
                row["sample"] = int(row["sample"])
                yield row

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The whole table in memory, ``column -> values`` (``samples`` each), in the
        order of the CSV file's columns."""
        parts = [part.columns for part in self.chunks()]
        return {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}

    def write(
        self,
        output: str | os.PathLike[str] | IO[Any],
        *,
        resume: bool = False,
        dask: str | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> Written:
        """Write the table as ``mecatrail sweep --output`` does (see the module docstring).

        Parameters
        ----------
        output
            A CSV file (``.csv``; written to ``FILE.partial`` and renamed when complete), a
            Parquet dataset directory (``DIR.parquet``, one part per chunk; needs pyarrow),
            or an open file (binary or text), which gets the CSV text.
        resume
            Go on from the chunks an interrupted write of the same sweep left in
            ``output`` (a path only).
        dask
            Run the chunks on Dask: ``"local"`` (two worker processes on this machine) or
            ``tcp://HOST:PORT`` of a scheduler; needs a ``.parquet`` output.
        progress
            Called with the number of trajectories done as they finish.

        Returns
        -------
        Written
            Rows done (this time and before a resume), failures, where.

        Raises
        ------
        MecatrailError
            For ``dask`` without a Parquet output, ``resume`` of another sweep or of an
            open file, or an output directory that holds other files.
        Interrupted
            When stopped before the end (the finished chunks are kept).
        """
        if isinstance(output, str | os.PathLike):
            from mecatrail.io.dataset import write_sweep

            return write_sweep(
                self.plan, Path(output), chunk=self.chunk, resume=resume, dask=dask,
                progress=progress, train=self.train,
            )  # fmt: skip
        from mecatrail.io.csvsweep import write_csv_sweep

        if resume or dask is not None:
            raise MecatrailError(
                "write: resume and dask need a path (a .csv file or DIR.parquet), not an "
                "open file", field="output", value=type(output).__name__,
                allowed="a path for resume or dask",
            )  # fmt: skip
        return write_csv_sweep(self.plan, output, chunk=self.chunk, progress=progress)


def sweep(
    source: Source,
    samples: int,
    ranges: Mapping[str, tuple[float, float]],
    *,
    seed: int = 0,
    t_end: float | None = None,
    chunk: int = CHUNK,
) -> Sweep:
    """``samples`` trajectories of ``source``, each with the values of ``ranges`` drawn
    uniformly from ``[low, high]``, one row each: a :class:`Sweep` to iterate, gather or
    write (see the module docstring). Nothing is integrated yet.

    Row ``i``'s values are drawn by NumPy's default generator seeded with
    ``[seed, i // 20000]`` (:mod:`mecatrail.simulation.sweep`); the rows are integrated on
    the compiled path at rtol 1e-10, atol 1e-12. Columns: ``sample``; the drawn values
    (parameters and inputs by name, initial values as ``<name>_0``); the final value of
    every coordinate (NaN for a trajectory that did not reach the end); ``max_abs_<angle>``,
    the largest ``|angle|`` over the accepted steps, for each hitch angle.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    samples
        Number of trajectories (rows), at least 1.
    ranges
        ``name -> (low, high)``: a parameter (``b_S``), an independent velocity
        (``phi1_dot``) or a coordinate (its initial value, ``alpha``); values are drawn in
        this order.
    seed
        Seed of the draws.
    t_end
        End time [s] (``None``: the scenario's).
    chunk
        Rows integrated at once, yielded and written as one piece.

    Returns
    -------
    Sweep
        The checked sweep.

    Raises
    ------
    MecatrailError
        For a source that is none of the four kinds, fewer than one sample or row per
        chunk, an unknown or repeated name, a trailer position, or a range that is not
        finite and ordered.

    Examples
    --------
    >>> import mecatrail as mt
    >>> table = mt.sweep("four-mecanum-trailer", 4, {"b_S": (0.1, 0.2)}, t_end=1.0)
    >>> arrays = table.to_arrays()
    >>> arrays["b_S"].shape, "max_abs_alpha" in arrays
    ((4,), True)
    """
    the_plan = plan(source, samples, ranges, seed=seed, t_end=t_end)
    train = train_record(source) if isinstance(source, str | os.PathLike) else None
    return Sweep(the_plan, check_chunk(chunk), train)
