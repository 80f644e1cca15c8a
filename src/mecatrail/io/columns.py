"""Named float columns from a table file (CSV, JSON, Parquet), every cell checked.

:func:`read_columns` opens a file by its suffix and returns :class:`Columns`: one float
array per name, the file line of each row (CSV) and the other top-level keys of a JSON
table. A file is hostile until checked: a mistake raises
:class:`~mecatrail.core.errors.MecatrailError` with the file, the line (CSV) and the column
named, on one line (over 300 lines: one reader per format and the cell checks they share).
What the columns mean (a trajectory of a train) is
:mod:`mecatrail.io.readback`'s business.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError

#: File types :func:`read_columns` reads, by suffix.
SUFFIXES = (".csv", ".json", ".parquet")

#: Files larger than this are refused [bytes].
MAX_BYTES = 512 * 1024 * 1024


@dataclass(frozen=True)
class Columns:
    """The columns of a table file, as read and checked cell by cell.

    Attributes
    ----------
    values
        Name -> float values, one per row, all of one length (at least one row).
    lines
        The file line of each row (CSV; blank lines are skipped), or ``None`` (JSON,
        Parquet).
    top
        The JSON object's other keys (``train``, ``parameters``...); empty for CSV, Parquet.
    """

    values: dict[str, np.ndarray]
    lines: Sequence[int] | None = None
    top: dict[str, Any] = field(default_factory=dict)

    def where(self, row: int) -> str:
        """``line 8, row 7`` (CSV) or ``row 7``, for messages; ``row`` counts from 0."""
        line = f"line {self.lines[row]}, " if self.lines is not None else ""
        return f"{line}row {row + 1}"

    def line(self, row: int) -> int | None:
        """The file line of ``row`` (from 0), or ``None``."""
        return None if self.lines is None else self.lines[row]


def table_error(path: Path, message: str, **fields: Any) -> MecatrailError:
    """An error about the table at ``path``, with the file as its source."""
    return MecatrailError(f"table {str(path)!r}: {message}", source=str(path), **fields)


def read_columns(path: str | Path) -> Columns:
    """The checked columns of the table file at ``path`` (``.csv``, ``.json``, ``.parquet``).

    Raises
    ------
    MecatrailError
        For a missing file, another suffix, a file over :data:`MAX_BYTES`, text that is not
        UTF-8, an empty file or header, a name given twice, a cell that is not a number, rows
        of different lengths.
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
    size = file.stat().st_size
    if size > MAX_BYTES:
        raise table_error(
            file, f"is {size} bytes, more than {MAX_BYTES >> 20} MiB", field="path", value=size
        )
    if suffix == ".parquet":
        return parquet_columns(file)
    fast = _fast_csv(file) if suffix == ".csv" else None
    if fast is not None:
        return fast
    try:
        text = file.read_text(encoding="utf-8-sig")  # a BOM (Excel) is not part of the header
    except UnicodeDecodeError:
        raise table_error(file, "is not UTF-8 text", field="path") from None
    return csv_columns(file, text) if suffix == ".csv" else json_columns(file, text)


def csv_columns(path: Path, text: str) -> Columns:
    """The columns of CSV ``text`` (a header of names, then rows of numbers) by name."""
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise table_error(
            path, "is empty (no header, no rows)", field="header", line=1, allowed="t,..."
        )
    header = [name.strip() for name in lines[0].split(",")]
    body = [(n, line) for n, line in enumerate(lines[1:], start=2) if line.strip()]
    if not body:
        raise table_error(path, "is empty (a header and no rows)", field="rows", value=0, line=2)
    values: np.ndarray | None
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
                    allowed=f"{len(header)} cells, as the header has",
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
    checked = checked_columns(path, header, list(values.T), header_line=1)
    return Columns(checked, tuple(n for n, _ in body))


def _fast_csv(path: Path) -> Columns | None:
    """The columns of a plain CSV file (a header, then rows of numbers on lines 2, 3, ...:
    no blank line among them) in one vectorised pass of pyarrow's reader, or ``None`` where
    pyarrow is not installed or does not read the file in full; :func:`csv_columns` then
    reads it cell by cell (and names what is wrong)."""
    try:
        import pyarrow as pa
        import pyarrow.csv as pacsv
    except ImportError:  # pragma: no cover - pyarrow is in the view and cluster extras
        return None
    try:
        with path.open("rb") as handle:
            first = handle.readline(1 << 16).decode("utf-8-sig")  # Excel writes a BOM
            header = [n.strip() for n in first.split(",")]
        table = pacsv.read_csv(
            path,
            read_options=pacsv.ReadOptions(column_names=header, skip_rows=1),
            # a blank line gives nulls; no quoting, so "1.5" is refused as the careful path does
            parse_options=pacsv.ParseOptions(ignore_empty_lines=False, quote_char=False),
            convert_options=pacsv.ConvertOptions(
                column_types=dict.fromkeys(header, pa.float64()), strings_can_be_null=False
            ),
        )
    except (pa.ArrowException, ValueError, OSError):  # UnicodeDecodeError is a ValueError
        return None
    if len(set(header)) != len(header) or not all(header) or table.num_rows == 0:
        return None
    if any(c.null_count for c in table.columns):
        return None
    arrays = [c.to_numpy() for c in table.columns]
    return Columns(checked_columns(path, header, arrays, 1), range(2, table.num_rows + 2))


def checked_columns(
    path: Path, names: list[Any], arrays: list[Any], header_line: int | None = None
) -> dict[str, np.ndarray]:
    """Columns by name as float arrays: names unique, values numbers, lengths equal, rows."""
    result: dict[str, np.ndarray] = {}
    at = f"line {header_line}: " if header_line is not None else ""
    for k, (name, array) in enumerate(zip(names, arrays, strict=True)):
        if not isinstance(name, str) or not name:
            raise table_error(
                path,
                f"{at}header: column {k + 1} name {name!r} is not a name",
                field="header",
                value=name,
                line=header_line,
                column=k + 1,
                allowed="a non-empty name such as t, x_C, phi1_dot",
            )
        if name in result:
            raise table_error(
                path,
                f"{at}header: column {name!r} appears twice",
                field=name,
                value=name,
                line=header_line,
                column=k + 1,
                allowed="each name once",
            )
        result[name] = _numbers(path, name, array)
    sizes = {a.size for a in result.values()}
    if len(sizes) > 1:
        lengths = {name: a.size for name, a in result.items()}
        raise table_error(
            path,
            f"columns have different lengths {sorted(sizes)}",
            field="columns",
            value=lengths,
            allowed="one length for every column",
        )
    if not result or sizes == {0}:
        raise table_error(path, "is empty (no rows)", field="rows", value=0)
    return result


def _numbers(path: Path, name: str, array: Any) -> np.ndarray:
    """``array`` as a flat float array: a flat list of JSON numbers (``int`` or ``float``, not
    ``bool``) or a one-dimensional integer or float array; anything else is refused."""
    if isinstance(array, np.ndarray):
        good = array.ndim == 1 and array.dtype.kind in "iuf"
        bad = None if good else f"{array.dtype} values"
    elif isinstance(array, list):
        bad_cells = [v for v in array if isinstance(v, bool) or not isinstance(v, int | float)]
        bad = repr(bad_cells[0]) if bad_cells else None
    else:
        bad = repr(array)
    if bad is not None:
        raise table_error(
            path,
            f"column {name!r} holds {bad[:40]}, not numbers",
            field=name,
            value=bad[:40],
            allowed="a flat list of numbers",
        )
    return np.asarray(array, dtype=float).reshape(-1)


def check_finite(path: Path, table: Columns, names: Sequence[str] | None = None) -> None:
    """Refuse the first cell of ``names`` (default: every column) that is NaN or infinite,
    naming its row, line (CSV), column and value."""
    order = list(table.values)
    for name in order if names is None else names:
        values = table.values[name]
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argmax(bad))
            raise table_error(
                path,
                f"{table.where(k)}, column {name!r}: {values[k]} is not a finite number",
                field=name,
                value=float(values[k]),
                line=table.line(k),
                column=order.index(name) + 1,
                allowed="a finite number",
            )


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


def json_columns(path: Path, text: str) -> Columns:
    """The columns of a JSON table ``{"columns": {name: [...]}, ...}`` and its other keys."""
    if not text.strip():
        raise table_error(path, "is empty", field="rows", value=0)
    data = parse_json(path, text)
    if not isinstance(data, dict) or not isinstance(data.get("columns"), dict):
        raise table_error(
            path,
            'must be an object with "columns": {name: [values]} (as simulate writes it)',
            field="columns",
        )
    columns = data["columns"]
    top = {k: v for k, v in data.items() if k != "columns"}
    return Columns(checked_columns(path, list(columns), list(columns.values())), None, top)


def parquet_columns(path: Path) -> Columns:
    """The columns of a Parquet file (needs pyarrow, in the ``view`` extra)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - pyarrow is in the view extra
        raise table_error(
            path, "reading Parquet needs pyarrow (pip install 'mecatrail[view]')",
            field="path", value=str(path), allowed="pyarrow installed",
        ) from None  # fmt: skip
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own types for broken files
        raise table_error(
            path, f"is not a readable Parquet file ({exc})", field="path",
            value=str(path), allowed="a Parquet file",
        ) from None  # fmt: skip
    for name, column in zip(table.column_names, table.columns, strict=True):
        kind = column.type
        if not (pa.types.is_integer(kind) or pa.types.is_floating(kind)):
            raise table_error(
                path, f"column {name!r} has type {kind}, not numbers", field=name,
                value=str(kind), allowed="integer or float columns",
            )  # fmt: skip
    arrays = [c.to_numpy(zero_copy_only=False) for c in table.columns]
    return Columns(checked_columns(path, list(table.column_names), arrays))
