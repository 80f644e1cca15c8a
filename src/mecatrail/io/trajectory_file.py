"""Read a trajectory table (CSV, as every command writes it) back, checked.

The header must hold ``t``, every coordinate and every rate of the train (in any order);
other columns (``T``, ``P``, ``tau1``, ``phi1_ddot`` ...) are kept as extras. The file is
hostile until checked: every cell must be a finite number, times strictly increasing, each
column named once.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train
from mecatrail.simulation.dynamic import DynamicTrajectory

_MAX_BYTES = 512 * 1024 * 1024


def read_trajectory(path: str | Path, train: Train) -> DynamicTrajectory:
    """The trajectory in the CSV file ``path`` of a motion of ``train``.

    Raises
    ------
    MecatrailError
        For a missing or unreadable file, a missing or repeated column, a cell that is not a
        finite number, a short row, or times that do not increase.
    """
    path = Path(path)
    where = f"trajectory file {str(path)!r}"
    if not path.is_file():
        raise MecatrailError(f"{where}: does not exist or is not a file", field="trajectory")
    if path.stat().st_size > _MAX_BYTES:
        raise MecatrailError(f"{where}: larger than {_MAX_BYTES >> 20} MiB", field="trajectory")
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise MecatrailError(
            f"{where}: cannot be read as CSV ({exc})", field="trajectory"
        ) from None
    if not rows:
        raise MecatrailError(f"{where}: is empty", field="trajectory")
    header = [name.strip() for name in rows[0]]
    seen: set[str] = set()
    for name in header:
        if name in seen:
            raise MecatrailError(f"{where}: column {name!r} appears twice", field=name)
        seen.add(name)
    needed = ("t", *train.coordinates, *train.rates)
    missing = [name for name in needed if name not in seen]
    if missing:
        raise MecatrailError(
            f"{where}: no column {', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''} "
            f"(a trajectory of {train.name or 'this train'} needs t, every coordinate and "
            "every rate, as mecatrail simulate writes them)",
            field=missing[0],
            allowed=", ".join(needed),
        )
    body = [row for row in rows[1:] if row]
    if not body:
        raise MecatrailError(f"{where}: has a header but no rows", field="trajectory")
    data = np.empty((len(body), len(header)))
    for i, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise MecatrailError(
                f"{where}: line {i} has {len(row)} cells, the header {len(header)}",
                field="trajectory",
                line=i,
            )
        for j, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise MecatrailError(
                    f"{where}: line {i}, column {header[j]}: {cell!r} is not a finite number",
                    field=header[j],
                    value=cell,
                    line=i,
                    column=j + 1,
                )
            data[i - 2, j] = value
    column = {name: data[:, j] for j, name in enumerate(header)}
    t = column["t"]
    if np.any(np.diff(t) <= 0):
        bad = int(np.argmax(np.diff(t) <= 0)) + 3
        raise MecatrailError(
            f"{where}: line {bad}: times must increase strictly", field="t", line=bad
        )
    q = np.column_stack([column[name] for name in train.coordinates])
    qdot = np.column_stack([column[name] for name in train.rates])
    extras = {name: column[name] for name in header if name not in needed}
    return DynamicTrajectory(train, t, q, qdot, (), {"file": str(path)}, extras)
