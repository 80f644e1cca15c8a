"""Raw log tables: CSV and Parquet files parsed into named float columns, every cell checked.

A :class:`RawTable` holds one float array per column and the problems found while parsing
(a cell that is empty, not a number, NaN or infinite), each with its row and column, so the
checks of :mod:`mecatrail.estimation.log` can name them. A well-formed CSV file is read by a
fast vectorised reader (pyarrow's CSV reader where installed, else NumPy); anything it does
not accept is read again cell by cell to say exactly where the problem is. Nothing in a
file is trusted: every failure becomes a :class:`~mecatrail.core.errors.MecatrailError`.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError

#: Files larger than this are refused (a log of a day at 1 kHz is far smaller).
MAX_BYTES = 2**31


@dataclass(frozen=True, eq=False)
class Problem:
    """A bad cell: data row (1-based, header not counted), column name, what is wrong."""

    row: int
    column: str
    what: str


@dataclass(frozen=True, eq=False)
class RawTable:
    """Named float columns of one log, as read, with the cells that could not be read.

    Attributes
    ----------
    source
        The file (for messages).
    columns
        Column name -> values (NaN where a cell is bad), all of one length.
    problems
        Bad cells in row order.
    line_offset
        File line of data row 1 (2 for a CSV file with a header; 0 where lines do not apply).
    """

    source: str
    columns: dict[str, np.ndarray]
    problems: tuple[Problem, ...] = ()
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
    """The whole file as floats in one vectorised pass, or None if any cell is not plain."""
    try:
        names = _header(next(csv.reader([first.decode("utf-8")])), source)
    except (UnicodeDecodeError, csv.Error, StopIteration, MecatrailError):
        return None
    try:
        import pyarrow as pa
        import pyarrow.csv as pacsv
    except ImportError:  # pragma: no cover - pyarrow is installed with the test extra
        return _numpy_csv(path.read_bytes(), names, source)
    try:
        table = pacsv.read_csv(
            path,
            convert_options=pacsv.ConvertOptions(
                column_types={n: pa.float64() for n in names}, strings_can_be_null=False
            ),
        )
    except (pa.ArrowException, ValueError, OSError):
        return None
    if table.column_names != names or any(table.column(n).null_count for n in names):
        return None
    columns = {n: table.column(n).to_numpy() for n in names}
    if not all(np.all(np.isfinite(v)) for v in columns.values()):
        return None
    return RawTable(source, columns, (), 2)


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
    problems: list[Problem] = []
    for i, row in enumerate(rows[1:], start=1):
        if len(row) != len(names):
            if not row or all(not c.strip() for c in row):
                problems.append(Problem(i, names[0], "is an empty line"))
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
                problems.append(Problem(i, names[j], what))
    columns = {n: values[:, j].copy() for j, n in enumerate(names)}
    return RawTable(source, columns, tuple(problems), 2)


def read_parquet(path: str | Path) -> RawTable:
    """Read a Parquet log (needs pyarrow): numeric columns, nulls reported as bad cells."""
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
    problems: list[Problem] = []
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
        values = column.cast(pa.float64()).to_numpy(zero_copy_only=False)
        values = np.array(values, dtype=float)
        for i in np.flatnonzero(~np.isfinite(values))[:100]:
            what = "is empty" if column[int(i)].as_py() is None else "is not finite"
            problems.append(Problem(int(i) + 1, name, what))
        columns[name] = values
    problems.sort(key=lambda p: p.row)
    return RawTable(source, columns, tuple(problems), 0)
