"""Raw log tables: a log file's columns as read, with the cells that could not be read.

A :class:`RawTable` holds one array per column -- ``int64`` (or ``uint64`` above
:math:`2^{63}`) where every cell is a whole number written as one (encoder counters, read
exactly), else ``float64`` -- and the bad cells found while reading (a cell that is empty,
not a number, NaN or infinite), each with its row and line, so that the checks of
:mod:`mecatrail.estimation.log` can name them or, with ``skip_bad_rows``, drop their rows.
A CSV, JSON or Parquet log is read by the one table reader
(:func:`mecatrail.formats.reader.read_columns`); a ROS bag by
:mod:`mecatrail.estimation.bag`. Nothing in a file is trusted: every failure becomes a
:class:`~mecatrail.core.errors.MecatrailError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mecatrail.formats.cells import BadCell
from mecatrail.formats.reader import read_columns

#: Files larger than this are refused (a log of a day at 1 kHz is far smaller).
MAX_BYTES = 2**31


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
        Bad cells in row order (:class:`~mecatrail.formats.cells.BadCell`: rows from 0).
    lines
        The file line of each data row (CSV), or ``None`` where lines do not apply.
    info
        What the reader adds (a bag's first stamp ``t0``).
    """

    source: str
    columns: dict[str, np.ndarray]
    problems: tuple[BadCell, ...] = ()
    lines: Sequence[int] | None = None
    info: dict[str, object] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        """Number of data rows."""
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def line(self, row: int) -> int | None:
        """The file line of data row ``row`` (1-based), or ``None``."""
        return None if self.lines is None else self.lines[row - 1]

    def where(self, row: int) -> str:
        """``row 7 (line 8)`` for messages (``row`` is 1-based)."""
        line = self.line(row)
        return f"row {row}" if line is None else f"row {row} (line {line})"


def read_file(path: str | Path) -> RawTable:
    """Read a log file: CSV (``.csv`` or any text file), JSON or Parquet (``.parquet``,
    ``.pq``), every column of whole numbers kept exact, every bad cell kept."""
    columns = read_columns(
        path, suffixes=None, integers=True, keep_bad=True, max_bytes=MAX_BYTES, kind="log"
    )
    return RawTable(str(path), columns.values, columns.bad, columns.lines)
