"""The one reader of table files: CSV, JSON or Parquet to named, checked columns.

:func:`read_columns` opens a file by its suffix and returns
:class:`~mecatrail.formats.cells.Columns`. The file is hostile until checked: a missing
file, another suffix, a file too large, text that is not UTF-8, an empty file or header, a
name given twice, rows of different lengths, a cell that is empty, not a number or (where
finite numbers are asked for) NaN or infinite each raise
:class:`~mecatrail.core.errors.MecatrailError` naming the file, the field, the value, what
is allowed and, in a CSV file, the line (and the column where one cell is wrong).

* CSV: :mod:`mecatrail.formats.csvreader` (the dialect is described there);
* JSON: an object ``{"columns": {name: [numbers]}, ...}``; its other keys are kept
  (:attr:`~mecatrail.formats.cells.Columns.top`);
* Parquet: a file or a dataset directory (needs pyarrow) of integer and float columns; a
  null is an empty cell.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.formats.cells import (
    BadCell,
    Columns,
    Integers,
    check_names,
    checked_columns,
    settle,
    table_error,
    wants_integers,
)
from mecatrail.formats.csvreader import csv_columns

#: File types :func:`read_columns` reads by default, by suffix.
SUFFIXES = (".csv", ".json", ".parquet")

#: Files larger than this are refused by default [bytes].
MAX_BYTES = 512 * 1024 * 1024

_PARQUET = (".parquet", ".pq")


def read_columns(
    path: str | Path,
    *,
    suffixes: tuple[str, ...] | None = SUFFIXES,
    integers: Integers = False,
    finite: bool = True,
    keep_bad: bool = False,
    max_bytes: int = MAX_BYTES,
    kind: str = "table",
) -> Columns:
    """The checked columns of the table file at ``path``.

    Parameters
    ----------
    path
        A ``.csv``, ``.json`` or ``.parquet`` file (``.parquet`` may be a dataset directory).
    suffixes
        The suffixes accepted; ``None``: any, a file that is not JSON or Parquet by its
        suffix being read as CSV.
    integers
        The columns (``True``: every column) kept as exact ``int64`` / ``uint64`` where each
        cell is a whole number written as one; the others are ``float64``.
    finite
        Refuse NaN and infinite values (``False``: they are values, as in a sweep's failed
        rows).
    keep_bad
        Keep the bad cells in :attr:`~mecatrail.formats.cells.Columns.bad` instead of
        refusing the first (a reader that skips bad rows).
    max_bytes
        The largest file accepted.
    kind
        What the file is, for messages: ``table 'run.csv': ...``.

    Raises
    ------
    MecatrailError
        See the module docstring.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> _ = path.write_text("t,x\\n0,1.5\\n0.1,nan\\n")
    >>> try:
    ...     read_columns(path)
    ... except MecatrailError as error:
    ...     print(str(error).split(": ", 1)[1], error.line, error.column)
    line 3, row 2, column 'x': nan is not a finite number 3 2
    >>> read_columns(path, finite=False).values["x"].tolist()
    [1.5, nan]
    """
    file = Path(path)
    suffix = file.suffix.lower()
    if not file.exists():
        raise table_error(file, "does not exist", kind, field="path", value=str(file))
    if suffixes is not None and suffix not in suffixes:
        raise table_error(
            file, f"has suffix {suffix or 'none'!r}", kind, field="path",
            allowed=", ".join(suffixes),
        )  # fmt: skip
    if suffix in _PARQUET and file.is_dir():
        return settle(file, *_parquet(file, integers, kind), finite=finite,
                      keep_bad=keep_bad, kind=kind)  # fmt: skip
    if not file.is_file():
        raise table_error(file, "is not a file", kind, field="path", value=str(file))
    size = file.stat().st_size
    if size > max_bytes:
        raise table_error(
            file, f"is {size} bytes, more than {max_bytes >> 20} MiB", kind, field="path",
            value=size, allowed=f"at most {max_bytes} bytes",
        )  # fmt: skip
    options: dict[str, Any] = {"finite": finite, "keep_bad": keep_bad, "kind": kind}
    if suffix in _PARQUET:
        return settle(file, *_parquet(file, integers, kind), **options)
    if suffix != ".json":
        return csv_columns(file, integers=integers, **options)
    try:
        text = file.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise table_error(file, "is not UTF-8 text", kind, field="path") from None
    values, top = json_columns(file, text, integers, kind)
    return settle(file, values, None, top, **options)


def parse_json(path: Path, text: str, what: str = "table") -> Any:
    """The JSON value of ``text``; a syntax error names the line and column."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise MecatrailError(
            f"{what} {str(path)!r}: line {exc.lineno}, column {exc.colno}: {exc.msg}",
            source=str(path),
            line=exc.lineno,
            column=exc.colno,
        ) from None


def json_columns(
    path: Path, text: str, integers: Integers = False, kind: str = "table"
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The columns of a JSON table ``{"columns": {name: [...]}, ...}`` and its other keys."""
    if not text.strip():
        raise table_error(path, "is empty", kind, field="rows", value=0)
    data = parse_json(path, text, kind)
    if not isinstance(data, dict) or not isinstance(data.get("columns"), dict):
        raise table_error(
            path, 'must be an object with "columns": {name: [values]} (as simulate writes it)',
            kind, field="columns",
        )  # fmt: skip
    columns = data["columns"]
    top = {k: v for k, v in data.items() if k != "columns"}
    values = checked_columns(path, list(columns), list(columns.values()), None, integers, kind)
    return values, top


def _parquet(
    path: Path, integers: Integers, kind: str
) -> tuple[dict[str, np.ndarray], None, None, list[BadCell]]:
    """The columns of a Parquet file or dataset (needs pyarrow); nulls are empty cells."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - pyarrow is in the view, cluster, parquet extras
        raise table_error(
            path, "reading Parquet needs pyarrow (pip install 'mecatrail[parquet]')", kind,
            field="path", value=str(path), allowed="pyarrow installed",
        ) from None  # fmt: skip
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own types for broken files
        raise table_error(
            path, f"is not a readable Parquet file ({exc})", kind, field="path",
            value=str(path), allowed="a Parquet file",
        ) from None  # fmt: skip
    names = check_names(path, list(table.column_names), None, kind)
    values: dict[str, np.ndarray] = {}
    bad: list[BadCell] = []
    for name, column in zip(names, table.columns, strict=True):
        kind_of = column.type
        integer = pa.types.is_integer(kind_of)
        if not (integer or pa.types.is_floating(kind_of)):
            raise table_error(
                path, f"column {name!r} holds {kind_of}, not numbers", kind, field=name,
                value=str(kind_of), allowed="integer or floating-point columns",
            )  # fmt: skip
        if column.null_count:
            nulls = np.flatnonzero(column.is_null().to_numpy(zero_copy_only=False))
            bad += [BadCell(int(row), name, "empty") for row in nulls.tolist()]
        if integer and wants_integers(integers, name):
            wide = pa.types.is_unsigned_integer(kind_of) and kind_of.bit_width == 64
            target = pa.uint64() if wide else pa.int64()
            filled = column.fill_null(0).cast(target).to_numpy(zero_copy_only=False)
            values[name] = np.asarray(filled, dtype=np.uint64 if wide else np.int64)
        else:
            # nulls: NaN; integers not asked for exactly become the nearest doubles
            values[name] = np.array(column.to_numpy(zero_copy_only=False), dtype=float)
    if not values or table.num_rows == 0:
        raise table_error(path, "is empty (no rows)", kind, field="rows", value=0)
    return values, None, None, bad
