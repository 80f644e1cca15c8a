"""The columns of a table file as read, the cells that are not numbers, and the checks every
format shares: names, numbers, lengths, finiteness.

Columns hold ``float64`` values; a column the caller asks to keep exact holds ``int64`` (or
``uint64`` beyond it) where every cell is a whole number written as one (an encoder counter
above :math:`2^{53}` keeps every tick). A bad cell -- empty, not a number, NaN or infinite
where finite numbers are asked for -- is an error naming its row, its line (CSV) and its
column, or, for a reader that decides row by row what to do with it (odometry's
``skip_bad_rows``), a :class:`BadCell` kept in :attr:`Columns.bad`.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from mecatrail.core.errors import MecatrailError

#: Which columns a reader keeps as exact integers where they are whole: none, all, or these.
Integers = bool | Collection[str]


def table_error(path: Path, message: str, kind: str = "table", **fields: Any) -> MecatrailError:
    """An error about the file at ``path`` (a ``kind``: table, log, sweep), with the file
    as its source: ``table 'run.csv': message``."""
    return MecatrailError(f"{kind} {str(path)!r}: {message}", source=str(path), **fields)


def wants_integers(integers: Integers, name: str) -> bool:
    """Whether column ``name`` is kept exact where whole (see :data:`Integers`)."""
    return integers if isinstance(integers, bool) else name in integers


@dataclass(frozen=True)
class BadCell:
    """A cell that is not a number, or not a finite one.

    Attributes
    ----------
    row
        The row, from 0 (the header not counted).
    column
        The column's name.
    kind
        ``"empty"``, ``"text"`` (not a number), ``"nan"``, ``"inf"``, or ``"missing"`` (a
        reader of another source found no value: a ROS bag's message without the joint).
    text
        The cell as written, stripped (``""`` for an empty cell); for a missing one, what
        is missing, as :attr:`what` says it (``has no position in this message``).
    """

    row: int
    column: str
    kind: Literal["empty", "text", "nan", "inf", "missing"]
    text: str = ""

    @property
    def what(self) -> str:
        """What is wrong, to follow the column in a message: ``is empty``, ``is not a
        number ('12O4')``, ``is NaN``, ``is infinite``."""
        if self.kind == "empty":
            return "is empty"
        if self.kind == "nan":
            return "is NaN"
        if self.kind == "inf":
            return "is infinite"
        if self.kind == "missing":
            return self.text
        shown = self.text if len(self.text) <= 20 else self.text[:20] + "..."
        return f"is not a number ({shown!r})"


@dataclass(frozen=True, eq=False)
class Columns:
    """The columns of a table file, as read and checked cell by cell.

    Attributes
    ----------
    source
        The file read.
    values
        Name -> values, one per row, all of one length (at least one row), in the file's
        order: ``float64``, or ``int64`` / ``uint64`` where exact integers were asked for.
    lines
        The file line of each row (CSV; blank lines are skipped), or ``None`` (JSON,
        Parquet).
    top
        The JSON object's other keys (``train``, ``parameters``...); empty for CSV, Parquet.
    bad
        The bad cells, in row order, where the reader was asked to keep them (their values
        are NaN, or 0 in an integer column); else empty: a bad cell is an error.
    kind
        What the file is, for messages (``table``, ``log``, ``sweep``).
    """

    source: Path
    values: dict[str, np.ndarray]
    lines: Sequence[int] | None = None
    top: dict[str, Any] = field(default_factory=dict)
    bad: tuple[BadCell, ...] = ()
    kind: str = "table"

    @property
    def rows(self) -> int:
        """The number of rows."""
        return next(iter(self.values.values())).size

    def where(self, row: int) -> str:
        """``line 8, row 7`` (CSV) or ``row 7``, for messages; ``row`` counts from 0."""
        line = f"line {self.lines[row]}, " if self.lines is not None else ""
        return f"{line}row {row + 1}"

    def line(self, row: int) -> int | None:
        """The file line of ``row`` (from 0), or ``None``."""
        return None if self.lines is None else self.lines[row]


def check_names(
    path: Path, names: Sequence[Any], header_line: int | None = None, kind: str = "table"
) -> list[str]:
    """``names`` checked: each a non-empty string, none twice."""
    at = f"line {header_line}: " if header_line is not None else ""
    seen: set[str] = set()
    for k, name in enumerate(names):
        if not isinstance(name, str) or not name:
            raise table_error(
                path, f"{at}header: column {k + 1} name {name!r} is not a name", kind,
                field="header", value=name, line=header_line, column=k + 1,
                allowed="a non-empty name such as t, x_C, phi1_dot",
            )  # fmt: skip
        if name in seen:
            raise table_error(
                path, f"{at}header: column {name!r} appears twice", kind, field=name,
                value=name, line=header_line, column=k + 1, allowed="each name once",
            )  # fmt: skip
        seen.add(name)
    return list(names)


def integer_array(values: Sequence[int]) -> np.ndarray | None:
    """Python integers as ``int64``, else ``uint64``, else ``None`` (beyond 64 bits)."""
    for dtype in (np.int64, np.uint64):
        info = np.iinfo(dtype)
        if all(info.min <= v <= info.max for v in values):
            return np.array(values, dtype=dtype)
    return None


def numbers(
    path: Path, name: str, array: Any, exact: bool = False, kind: str = "table"
) -> np.ndarray:
    """``array`` as a flat array of numbers: a flat list of JSON numbers (``int`` or
    ``float``, not ``bool``) or a one-dimensional integer or float array; ``float64``, or an
    integer array if ``exact`` and every value is an integer. Anything else is refused."""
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
            path, f"column {name!r} holds {bad[:40]}, not numbers", kind, field=name,
            value=bad[:40], allowed="a flat list of numbers",
        )  # fmt: skip
    if exact:
        if isinstance(array, np.ndarray) and array.dtype.kind in "iu":
            return array.astype(np.uint64 if array.dtype.kind == "u" else np.int64, copy=False)
        if isinstance(array, list) and all(isinstance(v, int) for v in array):
            found = integer_array(array)
            if found is not None:
                return found
    return np.asarray(array, dtype=float).reshape(-1)


def checked_columns(
    path: Path,
    names: Sequence[Any],
    arrays: Sequence[Any],
    header_line: int | None = None,
    integers: Integers = False,
    kind: str = "table",
) -> dict[str, np.ndarray]:
    """Columns by name: names unique, values numbers (see :func:`numbers`), one length,
    at least one row."""
    checked = check_names(path, names, header_line, kind)
    result = {
        name: numbers(path, name, array, wants_integers(integers, name), kind)
        for name, array in zip(checked, arrays, strict=True)
    }
    sizes = {a.size for a in result.values()}
    if len(sizes) > 1:
        lengths = {name: a.size for name, a in result.items()}
        raise table_error(
            path, f"columns have different lengths {sorted(sizes)}", kind, field="columns",
            value=lengths, allowed="one length for every column",
        )  # fmt: skip
    if not result or sizes == {0}:
        raise table_error(path, "is empty (no rows)", kind, field="rows", value=0)
    return result


def settle(
    path: Path,
    values: dict[str, np.ndarray],
    lines: Sequence[int] | None = None,
    top: dict[str, Any] | None = None,
    bad: Sequence[BadCell] = (),
    *,
    finite: bool = True,
    keep_bad: bool = False,
    kind: str = "table",
) -> Columns:
    """The columns read, with the bad cells the format's reader found (``bad``) and, where
    ``finite``, every NaN or infinite value besides: refused (the first, in row order) or,
    with ``keep_bad``, kept in :attr:`Columns.bad`."""
    found = list(bad)
    if finite:
        flagged: dict[str, set[int]] = {}
        for cell in bad:
            flagged.setdefault(cell.column, set()).add(cell.row)
        for name, v in values.items():
            if v.dtype.kind != "f":
                continue
            rows = np.flatnonzero(~np.isfinite(v))
            # to refuse, the first of each column is enough: a flagged one is in ``found``
            for row in (rows if keep_bad else rows[:1]).tolist():
                if row not in flagged.get(name, ()):
                    found.append(BadCell(row, name, "nan" if np.isnan(v[row]) else "inf"))
    order = {name: k for k, name in enumerate(values)}
    found.sort(key=lambda c: (c.row, order[c.column]))
    columns = Columns(path, values, lines, top or {}, tuple(found) if keep_bad else (), kind)
    if found and not keep_bad:
        raise cell_error(columns, found[0], order[found[0].column] + 1)
    return columns


def cell_error(columns: Columns, cell: BadCell, column: int) -> MecatrailError:
    """The error of a bad cell, naming its line (CSV), row and column."""
    at = f"{columns.where(cell.row)}, column {cell.column!r}"
    value: object
    if cell.kind in ("nan", "inf"):
        value = float(columns.values[cell.column][cell.row])
        message, allowed = f"{at}: {value} is not a finite number", "a finite number"
    elif cell.kind in ("empty", "missing"):
        value, message, allowed = "", f"{at}: the cell is empty", "a number"
    else:
        value, message, allowed = cell.text, f"{at}: {cell.text!r} is not a number", "a number"
    return table_error(
        columns.source, message, columns.kind, field=cell.column, value=value,
        line=columns.line(cell.row), column=column, allowed=allowed,
    )  # fmt: skip
