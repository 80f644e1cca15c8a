"""Writing a table so that a later command needs nothing else: the table (CSV or JSON, by its
suffix) and its sidecar ``<stem>.meta.json``, which :mod:`mecatrail.io.tablemeta` reads.

The sidecar names

* ``train``: the preset name, or the train file's path relative to the sidecar's folder (so
  the two move together), and ``parameters``, the values the run used;
* ``hitch_limit`` [rad] when the run had one, ``masses`` when the run used them (dynamics);
* ``command``, the mecatrail command that wrote the table, and ``inputs``, the files it read
  (a log, a table), relative to the sidecar's folder like the train file.

A JSON table carries the same keys at its top level (its ``train`` is then a preset name or
a train file too, never a bare train name that no command could find). The sidecar is
written even then, so that a stale sidecar of a table with the same stem cannot contradict
the new table.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.formats import writer as formats
from mecatrail.model.catalogue import train_file
from mecatrail.simulation.trajectory import Trajectory

__all__ = ["meta_path", "table_meta", "train_entry", "write_table"]

#: The table formats a command writes.
WRITTEN = (".csv", ".json")


def meta_path(table: str | Path) -> Path:
    """The sidecar of ``table``: ``run.csv`` -> ``run.meta.json``."""
    path = Path(table)
    return path.with_name(path.name.rsplit(".", 1)[0] + ".meta.json")


def _relative(file: str | os.PathLike[str], folder: Path) -> str:
    """``file`` relative to ``folder`` (absolute where no relative path exists)."""
    absolute = Path(file).resolve()
    try:
        return Path(os.path.relpath(absolute, folder.resolve())).as_posix()
    except ValueError:  # another drive (Windows)
        return str(absolute)


def train_entry(source: str | os.PathLike[str], folder: Path) -> str:
    """What a sidecar in ``folder`` names for the train ``source``: a preset name itself, a
    train file by its path relative to ``folder``."""
    file = train_file(source)
    if file is None:
        return str(source)
    return _relative(file, folder)


def table_meta(
    trajectory: Trajectory,
    table: str | Path,
    *,
    source: str | os.PathLike[str] | None,
    command: str,
    hitch_limit: float | None = None,
    masses: Mapping[str, float] | None = None,
    inputs: Mapping[str, str | os.PathLike[str]] | None = None,
) -> dict[str, Any]:
    """The keys the sidecar of ``table`` holds for ``trajectory`` (module docstring);
    ``source`` is the preset name or train file the run was given (``None``: not known,
    then the sidecar names no train)."""
    folder = Path(table).parent
    meta: dict[str, Any] = {}
    if source is not None:
        meta["train"] = train_entry(source, folder)
    meta["parameters"] = trajectory.train.parameter_values
    if hitch_limit is not None:
        meta["hitch_limit"] = float(hitch_limit)
    if masses:
        meta["masses"] = {k: float(v) for k, v in masses.items()}
    meta["command"] = command
    if inputs:
        meta["inputs"] = {k: _relative(v, folder) for k, v in inputs.items()}
    return meta


def write_table(
    path: str | Path,
    trajectory: Trajectory,
    *,
    source: str | os.PathLike[str] | None,
    command: str,
    hitch_limit: float | None = None,
    masses: Mapping[str, float] | None = None,
    inputs: Mapping[str, str | os.PathLike[str]] | None = None,
    columns: Sequence[str] | None = None,
    values: np.ndarray | None = None,
) -> Path:
    """Write ``trajectory`` to ``path`` (``.csv`` or ``.json``) and its sidecar; returns the
    sidecar's path.

    ``columns`` and ``values`` replace the trajectory's own (:attr:`Trajectory.table_columns`,
    which end in ``x_ref``, ``y_ref`` when it has a reference). The table is written by
    :func:`mecatrail.formats.writer.write_table`, as :meth:`Trajectory.to_csv` and
    :meth:`Trajectory.to_json` write theirs (the same spelling), the JSON table with the
    sidecar's keys at its top.
    The other arguments are those of :func:`table_meta`.

    Raises
    ------
    MecatrailError
        For another suffix, or a file that cannot be written.
    """
    file = Path(path)
    suffix = file.suffix.lower()
    if suffix not in WRITTEN:
        raise MecatrailError(
            f"--output: {str(path)!r} must end in .csv or .json", field="output",
            value=str(path), allowed=".csv, .json",
        )  # fmt: skip
    names = tuple(trajectory.table_columns if columns is None else columns)
    rows = trajectory.table() if values is None else values
    meta = table_meta(
        trajectory, file, source=source, command=command, hitch_limit=hitch_limit,
        masses=masses, inputs=inputs,
    )  # fmt: skip
    top = {
        **meta,
        "independent": list(trajectory.independent),
        "info": {k: v for k, v in trajectory.info.items() if isinstance(v, str | int | float)},
    }
    write = {name: rows[:, j] for j, name in enumerate(names)}
    formats.write_table(file, write, top)
    sidecar = meta_path(file)
    try:
        sidecar.write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
    except OSError as exc:
        raise MecatrailError(
            f"{str(sidecar)!r}: cannot write it: {exc}", field="output", value=str(sidecar)
        ) from None
    return sidecar

