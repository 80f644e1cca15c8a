"""Tables of columns (one NumPy array per name) written as CSV or Parquet.

CSV floats are written as ``%.17g`` (round-trip exact), integer columns as integers.
Parquet needs pyarrow (the ``cluster`` or ``parquet`` extra); asking for it without pyarrow
is a :class:`~mecatrail.core.errors.MecatrailError` that says how to get it.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.io.csvformat import csv_bytes


def is_parquet(path: str | Path | None) -> bool:
    """Whether ``path`` names a Parquet file (by its extension)."""
    return path is not None and Path(path).suffix.lower() == ".parquet"


def write_csv(columns: Mapping[str, np.ndarray], handle: IO[str], header: bool = True) -> None:
    """Write ``columns`` as CSV rows to ``handle``, with a header line if ``header``
    (``%.17g`` floats: :func:`mecatrail.io.csvformat.csv_bytes`, engine ``"python"``)."""
    handle.write(csv_bytes(columns, with_header=header, engine="python").decode())


def require_pyarrow(path: str | Path) -> None:
    """Refuse a Parquet output when pyarrow is not installed, saying how to get it."""
    if importlib.util.find_spec("pyarrow") is None:
        raise MecatrailError(
            f"output {path}: Parquet needs pyarrow, which is not installed "
            "(pip install 'mecatrail[cluster]'), or write .csv",
            field="output",
            value=str(path),
            allowed="a .csv file, or .parquet with pyarrow installed",
        )


def parquet_writer(path: str | Path, columns: Mapping[str, np.ndarray]) -> Any:
    """A pyarrow ``ParquetWriter`` for tables with ``columns``' names and types."""
    require_pyarrow(path)
    import pyarrow as pa
    import pyarrow.parquet as pq

    return pq.ParquetWriter(str(path), pa.table(dict(columns)).schema)


def write_parquet_rows(writer: Any, columns: Mapping[str, np.ndarray]) -> None:
    """Append ``columns`` as a row group to ``writer`` (:func:`parquet_writer`)."""
    import pyarrow as pa

    writer.write_table(pa.table(dict(columns)))
