"""Named float columns from a table file (CSV, JSON, Parquet), every cell checked.

A file is hostile until checked: a mistake raises
:class:`~mecatrail.core.errors.MecatrailError` with the file, the line (CSV) and the column
named, on one line.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError


def table_error(path: Path, message: str, **fields: Any) -> MecatrailError:
    """An error about the table at ``path``, with the file as its source."""
    return MecatrailError(f"table {str(path)!r}: {message}", source=str(path), **fields)


def csv_columns(path: Path, text: str) -> dict[str, np.ndarray]:
    """The columns of CSV ``text`` (a header of names, then rows of numbers) by name."""
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise table_error(path, "is empty (no header, no rows)", field="header", allowed="t,...")
    header = [name.strip() for name in lines[0].split(",")]
    body = [(n, line) for n, line in enumerate(lines[1:], start=2) if line.strip()]
    if not body:
        raise table_error(path, "is empty (a header and no rows)", field="rows", value=0)
    try:
        values = np.loadtxt(io.StringIO("\n".join(line for _, line in body)), delimiter=",")
        values = values.reshape(len(body), -1)
    except ValueError:
        values = None
    if values is None or values.shape[1] != len(header):
        for n, line in body:
            cells = line.split(",")
            if len(cells) != len(header):
                raise table_error(
                    path,
                    f"line {n} has {len(cells)} cells for {len(header)} columns",
                    field="row",
                    line=n,
                    value=len(cells),
                )
            for k, cell in enumerate(cells):
                try:
                    float(cell)
                except ValueError:
                    raise table_error(
                        path,
                        f"line {n}, column {header[k]!r}: {cell.strip()!r} is not a number",
                        field=header[k],
                        value=cell.strip(),
                        line=n,
                        column=k + 1,
                        allowed="a number",
                    ) from None
        raise table_error(path, "could not be read as numbers")  # pragma: no cover
    return checked_columns(path, header, list(values.T))


def checked_columns(path: Path, names: list[str], arrays: list[Any]) -> dict[str, np.ndarray]:
    """Columns by name as float arrays: names unique, values numbers, lengths equal, rows."""
    result: dict[str, np.ndarray] = {}
    for name, array in zip(names, arrays, strict=True):
        if not isinstance(name, str) or not name:
            raise table_error(path, f"column name {name!r} is not a name", field="header")
        if name in result:
            raise table_error(path, f"column {name!r} appears twice", field=name)
        try:
            result[name] = np.asarray(array, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise table_error(
                path, f"column {name!r} holds values that are not numbers", field=name
            ) from None
    sizes = {a.size for a in result.values()}
    if len(sizes) > 1:
        raise table_error(path, f"columns have different lengths {sorted(sizes)}", field="columns")
    if not result or sizes == {0}:
        raise table_error(path, "is empty (no rows)", field="rows", value=0)
    return result


def json_columns(path: Path, text: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The columns of a JSON table ``{"columns": {name: [...]}, ...}`` and the whole object."""
    if not text.strip():
        raise table_error(path, "is empty", field="rows", value=0)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MecatrailError(
            f"table {str(path)!r}: line {exc.lineno}, column {exc.colno}: {exc.msg}",
            source=str(path),
            line=exc.lineno,
            column=exc.colno,
        ) from None
    if not isinstance(data, dict) or not isinstance(data.get("columns"), dict):
        raise table_error(
            path,
            'must be an object with "columns": {name: [values]} (as simulate writes it)',
            field="columns",
        )
    columns = data["columns"]
    return checked_columns(path, list(columns), list(columns.values())), data


def parquet_columns(path: Path) -> dict[str, np.ndarray]:
    """The columns of a Parquet file (needs pyarrow, in the ``view`` extra)."""
    try:
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - pyarrow is in the view extra
        raise table_error(
            path, "reading Parquet needs pyarrow (pip install 'mecatrail[view]')"
        ) from None
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own types for broken files
        raise table_error(path, f"is not a readable Parquet file ({exc})") from None
    return checked_columns(
        path, list(table.column_names), [c.to_numpy(zero_copy_only=False) for c in table.columns]
    )


def read_reference(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """A reference path from a CSV file with columns ``x`` and ``y`` [m] (the waypoint
    format of ``mecatrail follow``), checked like any table."""
    file = Path(path)
    if not file.is_file():
        raise table_error(file, "is not a file", field="reference", value=str(file))
    columns = csv_columns(file, file.read_text(encoding="utf-8"))
    if "x" not in columns or "y" not in columns:
        raise table_error(
            file,
            f"needs columns x and y (has {', '.join(columns)})",
            field="reference",
            allowed="x, y",
        )
    for name in ("x", "y"):
        bad = ~np.isfinite(columns[name])
        if bad.any():
            k = int(np.argmax(bad))
            raise table_error(file, f"row {k + 1}, column {name!r} is not finite", field=name)
    return columns["x"], columns["y"]
