"""CSV text of a table of columns that reads back to exactly the same doubles.

Two engines give the same numbers, in two spellings:

* ``"arrow"`` (when pyarrow is installed): pyarrow's C++ CSV writer, which formats a double
  as the shortest decimal string that parses back to it (``0.1``, ``0.3333333333333333``,
  ``1e-300``); 3-5 times faster than the Python engine (``docs/performance.md``, issue 14).
* ``"python"``: ``%.17g`` for floats (17 significant digits always round-trip), ``%d``
  for integers, through Python's ``%`` operator.

Either way, for every double :math:`x` written as the string :math:`s`,

.. math:: \\operatorname{float}(s) = x \\quad\\text{bit for bit (NaN as ``nan``, } \\pm\\infty
   \\text{ as ``inf``, ``-inf``, } -0 \\text{ as ``-0``)},

which ``tests/test_sweep_io.py`` checks for both engines against the in-process table.
Integer columns are written as integers. The names are the header line, unquoted: they are
identifiers (checked), so they need no quoting.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping
from typing import Literal

import numpy as np

from mecatrail.core.errors import MecatrailError

Engine = Literal["arrow", "python"]

#: The engines, fastest first.
ENGINES: tuple[Engine, ...] = ("arrow", "python")

_BLOCK = 8192


def default_engine() -> Engine:
    """``"arrow"`` when pyarrow is installed, else ``"python"``."""
    return "arrow" if importlib.util.find_spec("pyarrow") is not None else "python"


def header(names: list[str]) -> bytes:
    """The header line of ``names``, checked to need no quoting."""
    for name in names:
        if not name.isidentifier():
            raise MecatrailError(
                f"csv: column name {name!r} is not an identifier",
                field="columns",
                value=name,
                allowed="identifiers (letters, digits, '_')",
            )
    return (",".join(names) + "\n").encode()


def _python(values: list[np.ndarray]) -> bytes:
    row_format = ",".join("%d" if v.dtype.kind in "iu" else "%.17g" for v in values)
    rows = np.column_stack([v.astype(float) for v in values]).tolist()
    blocks = []
    for a in range(0, len(rows), _BLOCK):
        block = rows[a : a + _BLOCK]
        blocks.append("\n".join([row_format % tuple(row) for row in block]) + "\n")
    return "".join(blocks).encode()


def _arrow(columns: Mapping[str, np.ndarray]) -> bytes:
    import pyarrow as pa
    import pyarrow.csv as pacsv

    sink = pa.BufferOutputStream()
    options = pacsv.WriteOptions(include_header=False, quoting_style="none")
    pacsv.write_csv(pa.table(dict(columns)), sink, options)
    return sink.getvalue().to_pybytes()


def csv_bytes(
    columns: Mapping[str, np.ndarray], *, with_header: bool = True, engine: Engine | None = None
) -> bytes:
    """The rows of ``columns`` (1-D arrays of one length, integer or float) as CSV bytes,
    with the header line first if ``with_header`` (see the module docstring).

    Examples
    --------
    >>> table = {"sample": np.arange(2), "x": np.array([0.1, -0.0])}
    >>> csv_bytes(table, engine="python")
    b'sample,x\\n0,0.10000000000000001\\n1,-0\\n'
    >>> csv_bytes(table, engine="arrow")
    b'sample,x\\n0,0.1\\n1,-0\\n'
    """
    chosen = default_engine() if engine is None else engine
    if chosen not in ENGINES:
        raise MecatrailError(
            f"csv engine: {chosen!r} is not one",
            field="engine",
            value=chosen,
            allowed=", ".join(ENGINES),
        )
    values = [np.asarray(v) for v in columns.values()]
    for name, v in zip(columns, values, strict=True):
        if v.ndim != 1 or v.dtype.kind not in "iuf":
            raise MecatrailError(
                f"csv: column {name} is not a 1-D integer or float array ({v.dtype}, {v.ndim}-D)",
                field=f"columns.{name}",
                value=str(v.dtype),
                allowed="1-D integer or float arrays",
            )
    head = header(list(columns)) if with_header else b""
    if not values or values[0].size == 0:
        return head
    body = _arrow(columns) if chosen == "arrow" else _python(values)
    return head + body
