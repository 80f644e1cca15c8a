r"""CSV bytes of a table of columns, in one spelling that reads back to the same doubles.

A float is written as the shortest decimal string that parses back to it, in pyarrow's
spelling: positional for :math:`10^{-6} \le |x| < 10^{10}` without a trailing ``.0``
(``0.1``, ``0.000015``, ``1``, ``-0``, ``9876543210.5``), else scientific with an unpadded
exponent (``1e-7``, ``1.5e+10``, ``5e-324``); ``nan``, ``inf``, ``-inf``. Integer columns
are written as integers. For every double :math:`x` written as :math:`s`,

.. math:: \operatorname{float}(s) = x \quad\text{bit for bit (NaN as ``nan``)}.

Two engines write the same bytes (a test compares them on any doubles):

* ``"arrow"``: pyarrow's C++ CSV writer (about four times faster);
* ``"python"``: Python's shortest ``repr`` of each double, respelled where its rules differ
  (``1.0``, ``1e-05``, ``12345678901.0``); used where pyarrow is not installed, and for
  small tables (no pyarrow import).

The names are the header line, unquoted: they must be identifiers, which need no quoting.
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Mapping
from typing import Literal

import numpy as np

from mecatrail.core.errors import MecatrailError

Engine = Literal["arrow", "python"]

#: The engines, fastest first.
ENGINES: tuple[Engine, ...] = ("arrow", "python")

#: Below this many cells the Python engine writes the table, unless pyarrow is imported
#: already (importing it costs more than it saves).
SMALL = 100_000


def default_engine(cells: int = SMALL) -> Engine:
    """``"arrow"`` when pyarrow is installed (and ``cells`` is not small, or pyarrow is
    imported already), else ``"python"``: the bytes are the same either way."""
    if "pyarrow" in sys.modules:
        return "arrow"
    if cells >= SMALL and importlib.util.find_spec("pyarrow") is not None:
        return "arrow"
    return "python"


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


def spell(x: float) -> str:
    """The spelling of the double ``x`` (see the module docstring).

    Examples
    --------
    >>> [spell(v) for v in (0.1, 1.0, -0.0, 1e-5, 1e-7, 12345678901.0, 1e16)]
    ['0.1', '1', '-0', '0.00001', '1e-7', '1.2345678901e+10', '1e+16']
    """
    text = repr(float(x))
    if "e" in text:  # repr: |x| < 1e-4 or |x| >= 1e16
        mantissa, exponent = text.split("e")
        k = int(exponent)
        if k >= -6 and k < 10:  # 1e-6 <= |x| < 1e-4: positional
            sign = "-" if mantissa[0] == "-" else ""
            digits = mantissa.lstrip("-").replace(".", "")
            return f"{sign}0.{'0' * (-k - 1)}{digits}"
        return f"{mantissa}e{'-' if k < 0 else '+'}{abs(k)}"
    if text[-1] in "fn":  # inf, -inf, nan
        return text
    whole, fraction = text.split(".")
    fraction = "" if fraction == "0" else fraction
    unsigned = whole.lstrip("-")
    if len(unsigned) > 10:  # 1e10 <= |x| < 1e16: scientific
        sign = "-" if whole[0] == "-" else ""
        digits = (unsigned + fraction).rstrip("0")
        mantissa = digits[0] + ("." + digits[1:] if len(digits) > 1 else "")
        return f"{sign}{mantissa}e+{len(unsigned) - 1}"
    return f"{whole}.{fraction}" if fraction else whole


def _python_column(values: np.ndarray) -> list[str]:
    """The spellings of a column: ``repr`` (in C) where it is already pyarrow's, a whole
    number's ``.0`` cut, :func:`spell` for the rest."""
    if values.dtype.kind in "iu":
        return list(map(str, values.tolist()))
    v = values.astype(float, copy=False)
    out = list(map(float.__repr__, v.tolist()))
    size = np.abs(v)
    with np.errstate(invalid="ignore"):
        respell = ((size < 1e-4) & (size > 0)) | ((size >= 1e10) & np.isfinite(size))
        whole = (v == np.floor(v)) & ~respell & np.isfinite(v)
    for i in np.flatnonzero(whole).tolist():
        out[i] = out[i][:-2]
    for i in np.flatnonzero(respell).tolist():
        out[i] = spell(v[i])
    return out


def _python(values: list[np.ndarray]) -> bytes:
    spelled = [_python_column(v) for v in values]
    return ("\n".join(map(",".join, zip(*spelled, strict=True))) + "\n").encode()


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

    Raises
    ------
    MecatrailError
        For another engine, a column that is not a 1-D integer or float array, columns of
        different lengths, a name that is not an identifier.

    Examples
    --------
    >>> table = {"sample": np.arange(2), "x": np.array([0.1, -0.0])}
    >>> csv_bytes(table, engine="python") == csv_bytes(table, engine="arrow")
    True
    >>> csv_bytes(table)
    b'sample,x\\n0,0.1\\n1,-0\\n'
    """
    values = [np.asarray(v) for v in columns.values()]
    # float32 and float16 as the doubles they are: one spelling
    values = [v.astype(np.float64, copy=False) if v.dtype.kind == "f" else v for v in values]
    for name, v in zip(columns, values, strict=True):
        if v.ndim != 1 or v.dtype.kind not in "iuf":
            raise MecatrailError(
                f"csv: column {name} is not a 1-D integer or float array ({v.dtype}, {v.ndim}-D)",
                field=f"columns.{name}",
                value=str(v.dtype),
                allowed="1-D integer or float arrays",
            )
    sizes = {v.size for v in values}
    if len(sizes) > 1:
        raise MecatrailError(
            f"csv: columns have different lengths {sorted(sizes)}",
            field="columns",
            value=sorted(sizes),
            allowed="one length for every column",
        )
    rows = values[0].size if values else 0
    chosen = default_engine(rows * len(values)) if engine is None else engine
    if chosen not in ENGINES:
        raise MecatrailError(
            f"csv engine: {chosen!r} is not one",
            field="engine",
            value=chosen,
            allowed=", ".join(ENGINES),
        )
    head = header(list(columns)) if with_header else b""
    if rows == 0:
        return head
    body = _arrow(dict(zip(columns, values, strict=True))) if chosen == "arrow" else _python(values)
    return head + body


def csv_text(columns: Mapping[str, np.ndarray], *, engine: Engine | None = None) -> str:
    """:func:`csv_bytes` with its header, as text."""
    return csv_bytes(columns, engine=engine).decode()
