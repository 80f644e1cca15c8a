"""Raw log tables: CSV and Parquet files parsed into named columns, every cell checked.

A :class:`RawTable` holds one array per column -- ``int64`` (or ``uint64`` above
:math:`2^{63}`) where every cell is a whole number written as one (encoder counters, read
exactly), else ``float64`` -- and the problems found while parsing (a cell that is empty,
not a number, NaN or infinite), each with its row and column, so the checks of
:mod:`mecatrail.estimation.log` can name them. A well-formed CSV file is read by a fast
vectorised reader (pyarrow's CSV reader where installed, else NumPy); anything it does not
accept is read again cell by cell to say exactly where the problem is. Nothing in a file is
trusted: every failure becomes a :class:`~mecatrail.core.errors.MecatrailError`.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError

#: Files larger than this are refused (a log of a day at 1 kHz is far smaller).
MAX_BYTES = 2**31


@dataclass(frozen=True, eq=False)
class BadCell:
    """A bad cell: data row (1-based, header not counted), column name, what is wrong."""

    row: int
    column: str
    what: str


@dataclass(frozen=True, eq=False)
class RawTable:
    """Named columns of one log, as read, with the cells that could not be read.

    Attributes
    ----------
    source
        The file (for messages).
    columns
        Column name -> values, all of one length: ``int64`` or ``uint64`` for a column of
        whole numbers (0 where a cell is bad), else ``float64`` (NaN where a cell is bad).
    problems
        Bad cells in row order.
    line_offset
        File line of data row 1 (2 for a CSV file with a header; 0 where lines do not apply).
    """

    source: str
    columns: dict[str, np.ndarray]
    problems: tuple[BadCell, ...] = ()
    line_offset: int = 0
    info: dict[str, object] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        """Number of data rows."""
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def where(self, row: int) -> str:
        """``row 7 (line 8)`` for messages."""
        line = f" (line {row + self.line_offset - 1})" if self.line_offset else ""
        return f"row {row}{line}"


def _error(source: str, message: str, **fields: object) -> MecatrailError:
    return MecatrailError(f"{source}: {message}", source=source, **fields)  # type: ignore[arg-type]


def _header(names: list[str], source: str) -> list[str]:
    clean = [n.strip() for n in names]
    if not clean or all(not n for n in clean):
        raise _error(source, "has no header line (expected t and the coordinates' names)")
    for j, name in enumerate(clean):
        if not name:
            raise _error(source, f"header: column {j + 1} has no name", field="header")
        if clean.index(name) != j:
            raise _error(source, f"header: column {name!r} appears twice", field=name)
    return clean


def read_csv(path: str | Path) -> RawTable:
    """Read a CSV log: a header line of names, then one row of numbers per sample."""
    source = str(path)
    try:
        size = Path(path).stat().st_size
        if size > MAX_BYTES:
            raise _error(source, f"is {size} bytes, more than the {MAX_BYTES} a log may have")
        with open(path, "rb") as f:
            first = f.readline(1 << 16)
        fast = _fast_csv(Path(path), first, source)
        return fast if fast is not None else _careful_csv(Path(path).read_bytes(), source)
    except OSError as exc:
        raise _error(source, f"cannot be read ({exc.strerror or exc})", field="log") from None


def _fast_csv(path: Path, first: bytes, source: str) -> RawTable | None:
    """The whole file in one vectorised pass (whole-number columns as integers, the others
    as floats), or None if any cell is not plain."""
    try:
        names = _header(next(csv.reader([first.decode("utf-8")])), source)
    except (UnicodeDecodeError, csv.Error, StopIteration, MecatrailError):
        return None
    try:
        import pyarrow as pa
        import pyarrow.csv  # read by _arrow_csv
    except ImportError:  # pragma: no cover - pyarrow is installed with the test extra
        return _numpy_csv(path.read_bytes(), names, source)
    table = _arrow_csv(path, names, {})
    if table is None:  # e.g. whole numbers first, fractions further down: floats throughout
        table = _arrow_csv(path, names, {n: pa.float64() for n in names})
    if table is None:
        return None
    # whole numbers beyond int64 are inferred as doubles: read them again as uint64
    wide = {
        n: pa.uint64()
        for n in names
        if pa.types.is_floating(table.column(n).type) and _wide_whole(table.column(n))
    }
    if wide:
        table = _arrow_csv(path, names, wide)
        if table is None:
            return None
    columns = {}
    for n in names:
        column = table.column(n)
        if pa.types.is_integer(column.type):
            columns[n] = column.to_numpy()
        elif pa.types.is_floating(column.type):
            columns[n] = column.to_numpy().astype(float, copy=False)
        else:
            return None  # text, dates, booleans: the careful reader names the cell
    if not all(np.all(np.isfinite(v)) for v in columns.values() if v.dtype.kind == "f"):
        return None
    return RawTable(source, columns, (), 2)


def _arrow_csv(path: Path, names: list[str], types: dict[str, Any]) -> Any:
    """pyarrow's CSV reader (column types inferred but those in ``types``), or None."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    try:
        table = pacsv.read_csv(
            path,
            convert_options=pacsv.ConvertOptions(column_types=types, strings_can_be_null=False),
        )
    except (pa.ArrowException, ValueError, OSError):
        return None
    if table.column_names != names or any(table.column(n).null_count for n in names):
        return None
    return table


def _wide_whole(column: Any) -> bool:
    """Whether a float column holds whole numbers at or beyond 2**63 (a uint64 counter)."""
    values = np.asarray(column.to_numpy(), dtype=np.float64)
    finite = values[np.isfinite(values)]
    return bool(finite.size and np.all(finite == np.floor(finite)) and finite.max() >= 2.0**63)


def _numpy_csv(data: bytes, names: list[str], source: str) -> RawTable | None:  # pragma: no cover
    try:
        values = np.loadtxt(io.BytesIO(data), delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        return None
    if values.shape[1] != len(names) or not np.all(np.isfinite(values)):
        return None
    return RawTable(source, {n: values[:, j].copy() for j, n in enumerate(names)}, (), 2)


def _cell(text: str) -> tuple[float, str]:
    """A cell's value and, if bad, what is wrong with it."""
    stripped = text.strip()
    if not stripped:
        return math.nan, "is empty"
    try:
        value = float(stripped)
    except ValueError:
        shown = stripped if len(stripped) <= 20 else stripped[:20] + "..."
        return math.nan, f"is not a number ({shown!r})"
    if "_" in stripped:
        return math.nan, f"is not a number ({stripped!r})"
    if math.isnan(value):
        return math.nan, "is NaN"
    if math.isinf(value):
        return math.nan, "is infinite"
    return value, ""


#: A cell that is a whole number written as one (kept exactly, as an integer).
_WHOLE = re.compile(r"[+-]?[0-9]+")


def _careful_csv(data: bytes, source: str) -> RawTable:
    """Cell by cell, recording every bad cell with its row and column."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _error(source, f"is not UTF-8 text (byte {exc.start})") from None
    if "\x00" in text:
        raise _error(source, "contains NUL bytes; it is not a CSV text file")
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise _error(source, f"is not valid CSV ({exc})") from None
    if not rows:
        raise _error(source, "is empty (expected a header line and rows of numbers)")
    names = _header(rows[0], source)
    values = np.full((len(rows) - 1, len(names)), math.nan)
    whole: list[list[int] | None] = [[] for _ in names]  # exact values while all are whole
    problems: list[BadCell] = []
    for i, row in enumerate(rows[1:], start=1):
        if len(row) != len(names):
            if not row or all(not c.strip() for c in row):
                problems.append(BadCell(i, names[0], "is an empty line"))
                for exact in whole:
                    if exact is not None:
                        exact.append(0)
                continue
            raise _error(
                source,
                f"row {i} (line {i + 1}) has {len(row)} cells, the header {len(names)}",
                line=i + 1,
            )
        for j, cell in enumerate(row):
            value, what = _cell(cell)
            values[i - 1, j] = value
            if what:
                problems.append(BadCell(i, names[j], what))
            exact = whole[j]
            if exact is not None:
                stripped = cell.strip()
                if what:
                    exact.append(0)
                elif _WHOLE.fullmatch(stripped):
                    exact.append(int(stripped))
                else:
                    whole[j] = None
    columns: dict[str, np.ndarray] = {}
    for j, n in enumerate(names):
        exact = whole[j]
        integers = _integers(exact) if exact else None
        columns[n] = integers if integers is not None else values[:, j].copy()
    return RawTable(source, columns, tuple(problems), 2)


def _integers(values: list[int]) -> np.ndarray | None:
    """``values`` as ``int64``, else ``uint64``, else None (beyond 64 bits)."""
    for dtype in (np.int64, np.uint64):
        info = np.iinfo(dtype)
        if all(info.min <= v <= info.max for v in values):
            return np.array(values, dtype=dtype)
    return None


def read_parquet(path: str | Path) -> RawTable:
    """Read a Parquet log (needs pyarrow): numeric columns (integer columns kept as
    integers, exactly), nulls reported as bad cells."""
    source = str(path)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - pyarrow is installed with the test extra
        raise _error(source, "reading Parquet needs pyarrow (pip install pyarrow)") from None
    try:
        table = pq.read_table(source)
    except (pa.ArrowException, OSError, ValueError) as exc:
        raise _error(source, f"is not a readable Parquet file ({exc})") from None
    names = _header(list(table.column_names), source)
    columns: dict[str, np.ndarray] = {}
    problems: list[BadCell] = []
    for name in names:
        column = table.column(name)
        if not (pa.types.is_integer(column.type) or pa.types.is_floating(column.type)):
            raise _error(
                source,
                f"column {name!r} holds {column.type}, not numbers",
                field=name,
                value=str(column.type),
                allowed="integer or floating-point columns",
            )
        if pa.types.is_integer(column.type):
            wide = pa.types.is_unsigned_integer(column.type) and column.type.bit_width == 64
            target = pa.uint64() if wide else pa.int64()
            nulls = np.asarray(column.is_null().to_numpy(zero_copy_only=False), dtype=bool)
            filled = column.fill_null(0).cast(target).to_numpy(zero_copy_only=False)
            for i in np.flatnonzero(nulls)[:100]:
                problems.append(BadCell(int(i) + 1, name, "is empty"))
            columns[name] = np.array(filled, dtype=np.uint64 if wide else np.int64)
            continue
        values = column.cast(pa.float64()).to_numpy(zero_copy_only=False)
        values = np.array(values, dtype=float)
        for i in np.flatnonzero(~np.isfinite(values))[:100]:
            what = "is empty" if column[int(i)].as_py() is None else "is not finite"
            problems.append(BadCell(int(i) + 1, name, what))
        columns[name] = values
    problems.sort(key=lambda p: p.row)
    return RawTable(source, columns, tuple(problems), 0)
