"""A table of columns (one 1-D integer or float array per name) written by its suffix.

* ``.csv``: :func:`~mecatrail.formats.csvwriter.csv_bytes`, the one spelling (shortest
  round-trip decimals);
* ``.json``: ``{...top, "columns": {name: [values]}}``, each double as Python writes it
  (shortest round trip; NaN and infinities as ``NaN``, ``Infinity``);
* ``.parquet``: one Parquet file (needs pyarrow), without dictionary encoding.

A Parquet file is written through a temporary name and renamed (a sweep's dataset never
holds half a part). Asking for Parquet without pyarrow is a
:class:`~mecatrail.core.errors.MecatrailError` that says how to get it.
:func:`~mecatrail.formats.reader.read_columns` reads each back to the same values, bit for
bit.
"""

from __future__ import annotations

import importlib.util
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvwriter import csv_bytes

#: The suffixes :func:`write_table` writes.
WRITTEN = (".csv", ".json", ".parquet")


def is_parquet(path: str | Path | None) -> bool:
    """Whether ``path`` names a Parquet file or dataset (by its suffix)."""
    return path is not None and Path(path).suffix.lower() == ".parquet"


def require_pyarrow(path: str | Path) -> None:
    """Refuse a Parquet output when pyarrow is not installed, saying how to get it."""
    if importlib.util.find_spec("pyarrow") is None:
        raise MecatrailError(
            f"output {path}: Parquet needs pyarrow, which is not installed "
            "(pip install 'mecatrail[parquet]'), or write .csv",
            field="output",
            value=str(path),
            allowed="a .csv file, or .parquet with pyarrow installed",
        )


def json_text(columns: Mapping[str, np.ndarray], top: Mapping[str, Any] | None = None) -> str:
    """The JSON table of ``columns``, after the keys of ``top``."""
    data = {**(top or {}), "columns": {name: np.asarray(v).tolist() for name, v in columns.items()}}
    return json.dumps(data, indent=1)


def write_parquet(path: str | Path, columns: Mapping[str, np.ndarray]) -> None:
    """Write ``columns`` as one Parquet file at ``path``, atomically."""
    require_pyarrow(path)
    import pyarrow as pa
    import pyarrow.parquet as pq

    final = Path(path)
    tmp = final.with_name(f".tmp-{os.getpid()}-{final.name}")
    try:
        # no dictionary encoding: a sweep's drawn and final values are all distinct, so
        # pyarrow's attempt costs 2.4 times the time of the write for a larger file
        pq.write_table(pa.table(dict(columns)), tmp, use_dictionary=False)
        os.replace(tmp, final)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_table(
    path: str | Path, columns: Mapping[str, np.ndarray], top: Mapping[str, Any] | None = None
) -> Path:
    """Write ``columns`` to ``path`` by its suffix (see the module docstring); ``top`` are
    the JSON table's other keys (ignored by CSV and Parquet). Returns the path.

    Raises
    ------
    MecatrailError
        For another suffix, Parquet without pyarrow, or a file that cannot be written.
    """
    file = Path(path)
    suffix = file.suffix.lower()
    if suffix not in WRITTEN:
        raise MecatrailError(
            f"output {str(path)!r}: must end in {', '.join(WRITTEN)}", field="output",
            value=str(path), allowed=", ".join(WRITTEN),
        )  # fmt: skip
    try:
        if suffix == ".parquet":
            write_parquet(file, columns)
        elif suffix == ".json":
            file.write_text(json_text(columns, top), encoding="utf-8")
        else:
            file.write_bytes(csv_bytes(columns))
    except OSError as exc:
        raise MecatrailError(
            f"{str(file)!r}: cannot write it: {exc}", field="output", value=str(file)
        ) from None
    return file
