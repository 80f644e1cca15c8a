"""Trajectory tables read back: a CSV file written by ``simulate``, ``odometry`` (or any
table with the same columns) as a :class:`~mecatrail.simulation.trajectory.Trajectory`.

The file must have ``t`` and every coordinate of the train; every rate (``_dot``) is read
where present and otherwise estimated by second-order finite differences. Extra columns are
ignored. Cells are parsed and checked by :mod:`mecatrail.estimation.table` (a bad cell is an
error naming its row and column).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation.table import read_csv
from mecatrail.estimation.trailers import gradient
from mecatrail.model.source import Source, as_train
from mecatrail.simulation.trajectory import Trajectory


def read_trajectory(path: str | Path, source: Source) -> Trajectory:
    """The trajectory of train ``source`` in the CSV file at ``path``.

    Raises
    ------
    MecatrailError
        For a file that cannot be read, a missing column, a bad cell, or times that do not
        increase.
    """
    train = as_train(source)
    raw = read_csv(path)
    where = str(path)
    if raw.problems:
        p = raw.problems[0]
        raise MecatrailError(
            f"{where}: {raw.where(p.row)}, column {p.column!r} {p.what}", field=p.column
        )
    missing = [n for n in ("t", *train.coordinates) if n not in raw.columns]
    if missing:
        raise MecatrailError(
            f"{where}: no column {missing[0]!r}; a trajectory of {train.name or 'this train'} "
            f"needs t and {', '.join(train.coordinates)}",
            field=missing[0],
            source=where,
        )
    t = raw.columns["t"]
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise MecatrailError(f"{where}: column 't' must hold at least 2 increasing times")
    q = np.column_stack([raw.columns[n] for n in train.coordinates])
    if all(r in raw.columns for r in train.rates):
        qdot = np.column_stack([raw.columns[r] for r in train.rates])
    else:
        qdot = gradient(q, t)
    return Trajectory(train, t, q, qdot, (), {"file": where})
