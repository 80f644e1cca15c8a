"""Read back a table that a mecatrail command wrote (CSV, JSON or Parquet) as a trajectory.

Every table has the columns ``t``, every coordinate, every rate (``_dot``), then extras
(``T``, ``P``, ``tau1``, ``x_ref``...). The geometry comes from the caller (a train, a
scenario, a preset name or a train file), or else from the table itself: a JSON table
written by :meth:`~mecatrail.simulation.trajectory.Trajectory.to_json` names its train and
parameter values. A sidecar ``<stem>.meta.json`` beside any table may add, as JSON keys,

* ``train``: a preset name or a train file (relative to the sidecar), and ``parameters``;
* ``reference``: ``{"x": [...], "y": [...]}``, the reference path of a ``follow`` run [m];
* ``hitch_limit``: the hitch-angle limit [rad].

A JSON table may carry the same keys at its top level; columns ``x_ref`` and ``y_ref`` are
read as the reference path too. The file is hostile until checked: every mistake raises
:class:`~mecatrail.core.errors.MecatrailError` naming the file, the row and the column.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.io.columns import (
    checked_columns,
    csv_columns,
    json_columns,
    parquet_columns,
    read_reference,
    table_error,
)
from mecatrail.model.geometry import Train
from mecatrail.model.presets import PRESETS, preset
from mecatrail.model.scenario import Scenario
from mecatrail.simulation.trajectory import Trajectory

#: File types this module reads, by suffix.
SUFFIXES = (".csv", ".json", ".parquet")

#: Extra columns read as the reference path.
REFERENCE_COLUMNS = ("x_ref", "y_ref")


@dataclass(frozen=True)
class Table:
    """A table read back: the trajectory, the extra columns and what a sidecar adds.

    Attributes
    ----------
    trajectory
        ``t``, the coordinates and the rates, on the train's geometry.
    extras
        Every other column, by name, one value per row.
    reference
        ``(x, y)`` of the reference path [m], or ``None``.
    hitch_limit
        The hitch-angle limit [rad], or ``None``.
    path
        The file read.
    """

    trajectory: Trajectory
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    reference: tuple[np.ndarray, np.ndarray] | None = None
    hitch_limit: float | None = None
    path: Path | None = None


def _sidecar(path: Path) -> tuple[dict[str, Any], Path | None]:
    meta = path.with_name(path.name.rsplit(".", 1)[0] + ".meta.json")
    if not meta.is_file():
        return {}, None
    try:
        data = json.loads(meta.read_text())
    except json.JSONDecodeError as exc:
        raise MecatrailError(
            f"sidecar {str(meta)!r}: line {exc.lineno}, column {exc.colno}: {exc.msg}",
            source=str(meta),
            line=exc.lineno,
            column=exc.colno,
        ) from None
    if not isinstance(data, dict):
        raise MecatrailError(f"sidecar {str(meta)!r}: must be a JSON object", source=str(meta))
    return data, meta


def _train(
    path: Path, given: Train | Scenario | str | None, meta: dict[str, Any], base: Path
) -> Train:
    if isinstance(given, Scenario):
        return given.train
    if isinstance(given, Train):
        return given
    name = given if given is not None else meta.get("train")
    if name is None or name == "":
        raise table_error(
            path,
            "does not name its train (missing geometry); give the train "
            f"(--train PRESET_OR_FILE: {', '.join(PRESETS)} or a .toml file)",
            field="train",
            allowed="a preset or a train file",
        )
    if not isinstance(name, str):
        raise table_error(path, f"train {name!r} is not a preset name or a file", field="train")
    if name in PRESETS:
        train = preset(name).train
    elif name.endswith(".toml") or "/" in name:
        from mecatrail.io.trainfile import read

        file = Path(name) if given is not None or Path(name).is_absolute() else base / name
        if not file.is_file():
            raise table_error(path, f"train file {str(file)!r} does not exist", field="train")
        train = read(file).train
    elif given is None:
        raise table_error(
            path,
            f"names the train {name!r}, which is not a preset; give its train file "
            "(--train FILE.toml)",
            field="train",
            value=name,
            allowed=", ".join(PRESETS),
        )
    else:
        train = preset(name).train  # raises with "did you mean"
    parameters = meta.get("parameters") if given is None else None
    if parameters:
        if not isinstance(parameters, dict):
            raise table_error(
                path, "parameters must be an object {name: value}", field="parameters"
            )
        train = train.with_parameters(parameters)
    return train


def _limit(path: Path, value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise table_error(
            path,
            f"hitch_limit {value!r} must be a positive angle [rad]",
            field="hitch_limit",
            value=value,
            allowed="a positive number [rad]",
        )
    if not math.isfinite(value):
        raise table_error(path, f"hitch_limit {value!r} is not finite", field="hitch_limit")
    return float(value)


def read_table(path: str | Path, train: Train | Scenario | str | None = None) -> Table:
    """Read the table at ``path`` (``.csv``, ``.json``, ``.parquet``) on ``train``'s geometry.

    Parameters
    ----------
    path
        The file.
    train
        The geometry: a train, a scenario, a preset name or a train file; default: the
        one the table or its sidecar names.

    Returns
    -------
    Table
        The trajectory, the extra columns, and a reference path and hitch limit where the
        table or its sidecar gives them.

    Raises
    ------
    MecatrailError
        For a missing or empty file, a cell that is not a finite number, times that do
        not increase, a table whose columns are not the train's, no geometry.
    """
    file = Path(path)
    if not file.exists():
        raise table_error(file, "does not exist", field="path", value=str(file))
    if not file.is_file():
        raise table_error(file, "is not a file", field="path", value=str(file))
    suffix = file.suffix.lower()
    if suffix not in SUFFIXES:
        raise table_error(
            file, f"has suffix {suffix or 'none'!r}", field="path", allowed=", ".join(SUFFIXES)
        )
    meta, meta_path = _sidecar(file)
    base = (meta_path or file).parent
    if suffix == ".parquet":
        columns = parquet_columns(file)
    else:
        try:
            text = file.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise table_error(file, "is not UTF-8 text", field="path") from None
        if suffix == ".csv":
            columns = csv_columns(file, text)
        else:
            columns, top = json_columns(file, text)
            meta = {k: top[k] for k in ("train", "parameters", "reference", "hitch_limit")
                    if k in top} | meta  # fmt: skip
    geometry = _train(file, train, meta, base)
    return _assemble(file, geometry, columns, meta)


def _assemble(
    file: Path, train: Train, columns: dict[str, np.ndarray], meta: dict[str, Any]
) -> Table:
    if "t" not in columns:
        raise table_error(file, "has no column 't'", field="t", allowed="t, then the coordinates")
    wanted = [*train.coordinates, *train.rates]
    missing = [n for n in wanted if n not in columns]
    if missing:
        found = [n for n in wanted if n in columns]
        what = "are not a train's" if not found else f"are not those of {train.name or 'the train'}"
        raise table_error(
            file,
            f"columns {what}: missing {', '.join(missing[:8])}"
            + (f" and {len(missing) - 8} more" if len(missing) > 8 else ""),
            field="columns",
            value=missing,
            allowed=", ".join(["t", *wanted]),
        )
    foreign = [n for n in columns if n + "_dot" in columns and n not in train.coordinates]
    if foreign:
        raise table_error(
            file,
            f"columns {', '.join(foreign)} (with their rates) are coordinates, but not of "
            f"{train.name or 'the train'}; is it the right train?",
            field="columns",
            value=foreign,
            allowed=", ".join(["t", *wanted]),
        )
    t = columns["t"]
    for name, values in columns.items():
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argmax(bad))
            raise table_error(
                file,
                f"row {k + 1}, column {name!r}: {values[k]} is not a finite number",
                field=name,
                value=float(values[k]),
                allowed="a finite number",
            )
    steps = np.diff(t)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise table_error(
            file,
            f"row {k + 1}: t = {t[k]:g} s does not increase (after {t[k - 1]:g} s)",
            field="t",
            value=float(t[k]),
            allowed="strictly increasing times",
        )
    q = np.column_stack([columns[n] for n in train.coordinates])
    qdot = np.column_stack([columns[n] for n in train.rates])
    extras = {n: v for n, v in columns.items() if n != "t" and n not in wanted}
    reference = None
    if all(n in extras for n in REFERENCE_COLUMNS):
        reference = (extras["x_ref"], extras["y_ref"])
    ref = meta.get("reference")
    if ref is not None:
        if not (isinstance(ref, dict) and "x" in ref and "y" in ref):
            raise table_error(file, 'reference must be {"x": [...], "y": [...]}', field="reference")
        arrays = checked_columns(file, ["x", "y"], [ref["x"], ref["y"]])
        reference = (arrays["x"], arrays["y"])
    limit = _limit(file, meta.get("hitch_limit"))
    trajectory = Trajectory(train, t, q, qdot, info={"source": str(file)})
    return Table(trajectory, extras, reference, limit, file)


__all__ = ["REFERENCE_COLUMNS", "SUFFIXES", "Table", "read_reference", "read_table"]
