"""CSV text to checked columns: a header line of names, then one row of numbers per line.

The dialect is the one every mecatrail table is written in: cells separated by commas, no
quoting (a quoted cell is not a number), spaces around a cell ignored, blank lines skipped
(each row keeps its file line), a UTF-8 byte-order mark (Excel) ignored. A number is what
Python's ``float`` reads from an ASCII cell without ``_`` (``1.5``, ``-2e-3``, ``nan``,
``inf``); a whole number written as one (``-?[0-9]+``) stays an exact integer in a column
asked for as such.

A plain file (rows on lines 2, 3, ... with no blank line among them) is read in one pass of
pyarrow's reader where pyarrow is installed; anything it does not take in full, or any file
without pyarrow, is read column by column here, which also names a bad cell's row, line and
column. Both give the same values (a test).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.formats.cells import (
    BadCell,
    Columns,
    Integers,
    check_names,
    integer_array,
    settle,
    table_error,
    wants_integers,
)

#: A column of whole numbers written as such, joined by commas.
_WHOLE = re.compile(r"\s*-?[0-9]+\s*(?:,\s*-?[0-9]+\s*)*")


def csv_columns(
    path: Path,
    text: str | None = None,
    *,
    integers: Integers = False,
    finite: bool = True,
    keep_bad: bool = False,
    kind: str = "table",
) -> Columns:
    """The columns of the CSV file at ``path`` (or of its ``text``, already decoded); see
    :func:`mecatrail.formats.reader.read_columns` for the options."""
    if text is None:
        fast = _fast(path, integers, kind)
        if fast is not None:
            return settle(path, *fast, finite=finite, keep_bad=keep_bad, kind=kind)
        data = path.read_bytes()
        try:
            text = data.decode("utf-8-sig")  # a BOM (Excel) is not part of the header
        except UnicodeDecodeError as exc:
            raise table_error(
                path, f"is not UTF-8 text (byte {exc.start})", kind, field="path",
                value=str(path), allowed="UTF-8 text",
            ) from None  # fmt: skip
    text = text.removeprefix("\ufeff")
    if "\x00" in text:
        raise table_error(
            path, "contains NUL bytes; it is not a CSV text file", kind, field="path",
            value=str(path), allowed="CSV text",
        )  # fmt: skip
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    if not lines[0].strip():
        raise table_error(
            path, "is empty (no header, no rows)", kind, field="header", line=1,
            allowed="a header line of names, then rows of numbers",
        )  # fmt: skip
    names = check_names(path, [name.strip() for name in lines[0].split(",")], 1, kind)
    body = [(n, line) for n, line in enumerate(lines[1:], start=2) if line.strip()]
    if not body:
        raise table_error(path, "is empty (a header and no rows)", kind, field="rows",
                          value=0, line=2)  # fmt: skip
    for n, line in body:
        if line.count(",") != len(names) - 1:
            cells = line.count(",") + 1
            raise table_error(
                path, f"line {n} has {cells} cells for {len(names)} columns", kind,
                field="row", line=n, value=cells,
                allowed=f"{len(names)} cells, as the header has",
            )  # fmt: skip
    rows = [line.split(",") for _, line in body]
    values: dict[str, np.ndarray] = {}
    bad: list[BadCell] = []
    for j, name in enumerate(names):
        values[name] = _column(name, [r[j] for r in rows], wants_integers(integers, name), bad)
    lines_of = tuple(n for n, _ in body)
    return settle(path, values, lines_of, None, bad, finite=finite, keep_bad=keep_bad, kind=kind)


def _column(name: str, cells: list[str], exact: bool, bad: list[BadCell]) -> np.ndarray:
    """One column's cells as numbers; the bad ones appended to ``bad`` (NaN, or 0 in an
    integer column)."""
    joined = ",".join(cells)
    if exact and _WHOLE.fullmatch(joined):
        found = integer_array([int(c) for c in cells])
        if found is not None:
            return found
    values = None
    if joined.isascii() and "_" not in joined:
        try:
            values = np.array(cells, dtype=float)
        except ValueError:
            values = None
    if values is None:
        values = np.empty(len(cells))
        for i, cell in enumerate(cells):
            text = cell.strip()
            try:
                if not text.isascii() or "_" in text:
                    raise ValueError(text)
                values[i] = float(text)
            except ValueError:
                values[i] = np.nan
                bad.append(BadCell(i, name, "text" if text else "empty", text))
    if exact:  # whole numbers among bad cells: exact, the bad ones 0
        rows = {cell.row for cell in bad if cell.column == name}
        good = [c for i, c in enumerate(cells) if i not in rows]
        if rows and good and _WHOLE.fullmatch(",".join(good)):
            found = integer_array([0 if i in rows else int(c) for i, c in enumerate(cells)])
            if found is not None:
                return found
    return values


def _fast(path: Path, integers: Integers, kind: str) -> tuple[dict[str, np.ndarray], range] | None:
    """The columns of a plain CSV file in one vectorised pass of pyarrow's reader, with the
    lines of its rows, or ``None`` where pyarrow is not installed or does not take the file
    in full (then :func:`csv_columns` reads it here, and names what is wrong)."""
    try:
        import pyarrow as pa
        import pyarrow.csv  # read by _arrow
    except ImportError:  # pragma: no cover - pyarrow is in the view, cluster, parquet extras
        return None
    try:
        with path.open("rb") as handle:
            names = [n.strip() for n in handle.readline(1 << 16).decode("utf-8-sig").split(",")]
    except (UnicodeDecodeError, OSError):
        return None
    if len(set(names)) != len(names) or not all(names):
        return None
    exact = [n for n in names if wants_integers(integers, n)]
    floats = {n: pa.float64() for n in names if n not in exact}
    table = _arrow(path, names, floats)  # the exact ones' types inferred: int64 or double
    if table is None:
        return None
    # whole numbers beyond int64 are inferred as doubles: read them again as uint64
    wide = {n: pa.uint64() for n in exact if _wide(table.column(n))}
    if wide:
        table = _arrow(path, names, floats | wide)
        if table is None:
            return None
    values: dict[str, np.ndarray] = {}
    for name, column in zip(names, table.columns, strict=True):
        if pa.types.is_integer(column.type):
            values[name] = column.to_numpy()
        elif pa.types.is_floating(column.type):
            values[name] = column.to_numpy().astype(float, copy=False)
        else:
            return None  # text, dates, booleans: the careful reader names the cell
    if table.num_rows == 0:
        return None
    return values, range(2, table.num_rows + 2)


def _arrow(path: Path, names: list[str], types: dict[str, Any]) -> Any:
    """pyarrow's reader of ``path`` (the types of the columns not in ``types`` inferred),
    or ``None`` where it does not read every cell."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    try:
        table = pacsv.read_csv(
            path,
            read_options=pacsv.ReadOptions(column_names=names, skip_rows=1),
            # a blank line gives nulls, as does an empty cell; no quoting: "1.5" is text
            parse_options=pacsv.ParseOptions(ignore_empty_lines=False, quote_char=False),
            convert_options=pacsv.ConvertOptions(
                column_types=types, null_values=[""], strings_can_be_null=False
            ),
        )
    except (pa.ArrowException, ValueError, OSError):  # UnicodeDecodeError is a ValueError
        return None
    if any(column.null_count for column in table.columns):
        return None
    return table


def _wide(column: Any) -> bool:
    """Whether a float column holds whole numbers at or beyond 2**63 (a uint64 counter)."""
    import pyarrow as pa

    if not pa.types.is_floating(column.type):
        return False
    values = np.asarray(column.to_numpy(), dtype=np.float64)
    finite = values[np.isfinite(values)]
    return bool(finite.size and np.all(finite == np.floor(finite)) and finite.max() >= 2.0**63)
