"""The one reader of trajectory tables: a table that a mecatrail command wrote (CSV, JSON or
Parquet) read back, checked, as a trajectory of a train.

Every table has the columns ``t``, every coordinate, every rate (``_dot``), then extras
(``T``, ``P``, ``tau1``, ``phi1_ddot``, ``x_ref``...). :func:`read_table` returns a
:class:`Table`: the trajectory, the extras, a reference path and a hitch limit;
:func:`read_trajectory` is the same read as one
:class:`~mecatrail.simulation.dynamic.forward.DynamicTrajectory` (extras as its columns), for the
commands that take a trajectory (``animate``, ``figures``, ``torques``).

The geometry comes from the caller (a train, a scenario, a preset name or a train file), or
else from the table itself (:mod:`mecatrail.io.tablemeta`: a JSON table's keys or a sidecar
``<stem>.meta.json``). A table without every rate can still be read with
``estimate_rates=True``: the rates are then finite differences of the coordinates,
second order with three rows or more (with exactly two rows, the one difference quotient:
first order),

.. math:: \\dot q(t_k) \\approx \\frac{h_{k-1}}{h_k (h_{k-1} + h_k)} q_{k+1}
          + \\frac{h_k - h_{k-1}}{h_{k-1} h_k} q_k
          - \\frac{h_k}{h_{k-1} (h_{k-1} + h_k)} q_{k-1},
          \\quad h_k = t_{k+1} - t_k

(:func:`mecatrail.numeric.difference.gradient`). The file is hostile until checked (every
cell by :func:`mecatrail.formats.reader.read_columns`, the meaning here): a cell that is not
a finite number, a missing ``t``, a coordinate or rate missing, a column that is a
coordinate or rate of another train, times that do not increase, each raises
:class:`~mecatrail.core.errors.MecatrailError` naming the file, the column, the value, what
is allowed and, in a CSV file, the line.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

import numpy as np

from mecatrail.core.symbols import DOT
from mecatrail.formats.cells import Columns, table_error
from mecatrail.formats.reader import SUFFIXES, read_columns
from mecatrail.io.tablemeta import Meta, read_meta, read_reference
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source
from mecatrail.simulation.dynamic.forward import DynamicTrajectory
from mecatrail.simulation.trajectory import REFERENCE_COLUMNS, Trajectory


@dataclass(frozen=True)
class Table:
    """A table read back: the trajectory, the extra columns and what a sidecar adds.

    Attributes
    ----------
    trajectory
        ``t``, the coordinates and the rates, on the train's geometry.
    extras
        Every other column, by name, one value per row, in the file's order.
    reference
        ``(x, y)`` of the reference path [m], or ``None``.
    hitch_limit
        The hitch-angle limit [rad], or ``None``.
    path
        The file read.
    source
        The preset name or the train file (a path) the table or its sidecar names; ``None``
        when the caller gave the train.
    masses
        The mass parameters the table's sidecar names (a dynamics run), or ``None``.
    """

    trajectory: Trajectory
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    reference: tuple[np.ndarray, np.ndarray] | None = None
    hitch_limit: float | None = None
    path: Path | None = None
    source: str | Path | None = None
    masses: dict[str, float] | None = None

    def with_extras(self) -> DynamicTrajectory:
        """The trajectory with the extras as its columns after the rates."""
        traj = self.trajectory
        return DynamicTrajectory(
            traj.train, traj.t, traj.q, traj.qdot, traj.independent, traj.info, self.extras
        )


def read_table(
    path: str | Path, train: Source | None = None, *, estimate_rates: bool = False
) -> Table:
    """Read the table at ``path`` (``.csv``, ``.json``, ``.parquet``) on ``train``'s geometry.

    Parameters
    ----------
    path
        The file.
    train
        The geometry: a train, a scenario, a preset name or a train file; default: the
        one the table or its sidecar names.
    estimate_rates
        Where the table lacks some rate: estimate every rate from the coordinates by finite
        differences (see the module docstring) instead of refusing it.

    Returns
    -------
    Table
        The trajectory, the extra columns, and a reference path and hitch limit where the
        table or its sidecar gives them.

    Raises
    ------
    MecatrailError
        For a missing or empty file, a bad header, a cell that is not a finite number, times
        that do not increase, a table whose columns are not the train's, no geometry.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mecatrail.simulation.simulator import simulate
    >>> traj = simulate("four-mecanum", t_end=1.0, dt=0.5)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> _ = traj.to_csv(path)
    >>> back = read_table(path, "four-mecanum").trajectory
    >>> bool((back.table() == traj.table()).all())
    True
    """
    return _read(Path(path), train, estimate_rates, with_extras=False)


def read_trajectory(
    path: str | Path, train: Source | None = None, *, estimate_rates: bool = False
) -> DynamicTrajectory:
    """The trajectory in the table at ``path``, its extras as columns (:func:`read_table`)."""
    table = _read(Path(path), train, estimate_rates, with_extras=True)
    return cast(DynamicTrajectory, table.trajectory)


def _read(file: Path, train: Source | None, estimate_rates: bool, with_extras: bool) -> Table:
    columns = read_columns(file)
    meta = read_meta(file, train, columns.top)
    return _assemble(file, meta, columns, estimate_rates, with_extras)


def _check_names(file: Path, train: Train, names: list[str], estimate_rates: bool) -> None:
    if "t" not in names:
        raise table_error(
            file,
            "has no column 't'",
            field="t",
            line=1 if file.suffix.lower() == ".csv" else None,
            allowed="t, then the coordinates",
        )
    present = set(names)
    wanted = [*train.coordinates, *train.rates]
    needed = train.coordinates if estimate_rates else wanted
    missing = [n for n in needed if n not in present]
    if missing:
        found = [n for n in wanted if n in present]
        what = "are not a train's" if not found else f"are not those of {train.name or 'the train'}"
        raise table_error(
            file,
            f"has no column {missing[0]!r}; its columns {what}: missing {', '.join(missing[:8])}"
            + (f" and {len(missing) - 8} more" if len(missing) > 8 else ""),
            field=missing[0],
            value=missing,
            allowed=", ".join(["t", *wanted]),
        )
    foreign = [n for n in names if n + DOT in present and n not in train.coordinates]
    if foreign:
        raise table_error(
            file,
            f"columns {', '.join(foreign)} (with their rates) are coordinates, but not of "
            f"{train.name or 'the train'}; is it the right train?",
            field="columns",
            value=foreign,
            allowed=", ".join(["t", *wanted]),
        )
    rates = [n for n in names if n.endswith(DOT) and n not in train.rates]
    if rates:
        close = difflib.get_close_matches(rates[0], train.rates, n=1, cutoff=0.6)
        raise table_error(
            file,
            f"column {rates[0]!r} is a rate, but not of {train.name or 'the train'}"
            + (f"; did you mean {close[0]!r}?" if close else "; is it the right train?"),
            field=rates[0],
            value=rates[0],
            allowed=", ".join(train.rates),
        )


def _assemble(
    file: Path, meta: Meta, columns: Columns, estimate_rates: bool, with_extras: bool
) -> Table:
    train = meta.train
    values = columns.values
    names = list(values)
    _check_names(file, train, names, estimate_rates)
    t = values["t"]
    steps = np.diff(t)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise table_error(
            file,
            f"{columns.where(k)}: t = {t[k]:g} s does not increase (after {t[k - 1]:g} s)",
            field="t",
            value=float(t[k]),
            line=columns.line(k),
            allowed="strictly increasing times",
        )
    q = np.column_stack([values[n] for n in train.coordinates])
    read_rates = all(n in values for n in train.rates)
    if read_rates:
        qdot = np.column_stack([values[n] for n in train.rates])
    elif t.size < 2:
        raise table_error(
            file,
            f"has {t.size} row and not every rate; estimating the rates needs 2 rows or more",
            field="rows",
            value=int(t.size),
            allowed="at least 2 rows, or every rate",
        )
    else:
        from mecatrail.numeric.difference import gradient  # lazy: numba on first use

        qdot = gradient(q, t)
    own = {"t", *train.coordinates, *train.rates}
    extras = {n: v for n, v in values.items() if n not in own}
    followed = None  # a follow table's reference columns: the trajectory's reference
    if all(n in extras for n in REFERENCE_COLUMNS):
        followed = np.column_stack([extras[n] for n in REFERENCE_COLUMNS])
    reference = meta.reference
    if reference is None and followed is not None:
        reference = (followed[:, 0], followed[:, 1])
    info: dict[str, object] = {"source": str(file)}
    if not read_rates:
        info["rates"] = "estimated by finite differences"
    others = {n: v for n, v in extras.items() if followed is None or n not in REFERENCE_COLUMNS}
    trajectory = (
        DynamicTrajectory(train, t, q, qdot, (), info, others, reference=followed)
        if with_extras
        else Trajectory(train, t, q, qdot, info=info, reference=followed)
    )
    return Table(trajectory, extras, reference, meta.hitch_limit, file, meta.source, meta.masses)


__all__ = [
    "REFERENCE_COLUMNS",
    "SUFFIXES",
    "Table",
    "read_reference",
    "read_table",
    "read_trajectory",
]
