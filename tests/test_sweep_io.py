"""A sweep's table on disk reads back to exactly the doubles of the in-process result.

* both CSV engines (pyarrow's C++ writer, Python's shortest ``repr``: the same bytes),
  chunked and not, to a file and to a stream; Parquet datasets, chunked and not: every
  double bit for bit, ``sample`` an exact integer column read back as one;
* any double (NaN, infinities, -0, subnormals, the extremes) survives either engine
  (Hypothesis);
* the check can fail: a writer with 15 significant digits is caught;
* at most two chunks are alive while a sweep is written (memory, issue 14 part 6).
"""

from __future__ import annotations

import csv
import gc
import io
import weakref
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvwriter import ENGINES, csv_bytes
from mecatrail.io.dataset import read_sweep, write_csv_sweep, write_sweep
from mecatrail.simulation.sweep import overlapped, plan, run_chunks

RANGES = {"b_S": (0.08, 0.16), "alpha": (1.0, 2.0), "phi1_dot": (4.0, 6.0)}


def _plan(samples: int = 400):  # type: ignore[no-untyped-def]
    return plan("four-mecanum-trailer", samples, RANGES, seed=11, t_end=1.5)


@pytest.fixture(scope="module")
def reference() -> dict[str, np.ndarray]:
    parts = list(run_chunks(_plan(), chunk=400))
    return {k: np.concatenate([p.columns[k] for p in parts]) for k in parts[0].columns}


def _parse(text: bytes) -> dict[str, np.ndarray]:
    """CSV read by Python's ``csv`` and ``float`` (correctly rounded): no library between."""
    rows = list(csv.reader(io.StringIO(text.decode())))
    header, body = rows[0], rows[1:]
    return {
        name: np.array([int(r[j]) for r in body]) if name == "sample"
        else np.array([float(r[j]) for r in body])
        for j, name in enumerate(header)
    }  # fmt: skip


def _assert_exact(found: dict[str, np.ndarray], expected: dict[str, np.ndarray]) -> None:
    """Same names in the same order, the same doubles bit for bit (NaN payloads aside)."""
    assert list(found) == list(expected)
    for name, want in expected.items():
        got = np.asarray(found[name])
        assert got.shape == want.shape, name
        if want.dtype.kind == "f":
            got, want = got.astype(float), want.copy()
            nan = np.isnan(want)
            assert (np.isnan(got) == nan).all(), name
            got[nan] = want[nan] = 0.0
            bad = np.flatnonzero(got.view(np.int64) != want.view(np.int64))
            assert bad.size == 0, f"{name}: row {bad[:1]} {got[bad[:1]]!r} != {want[bad[:1]]!r}"
        else:
            np.testing.assert_array_equal(got, want, err_msg=name)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("chunk", [400, 130])
def test_csv_file_reads_back_to_the_same_doubles(
    tmp_path: Path, reference: dict[str, np.ndarray], engine: str, chunk: int
) -> None:
    out = tmp_path / "s.csv"
    written = write_sweep(_plan(), out, chunk=chunk, engine=engine)  # type: ignore[arg-type]
    assert written.rows == 400 and written.failed == 0
    _assert_exact(_parse(out.read_bytes()), reference)
    _assert_exact(read_sweep(out), reference)
    stream = io.BytesIO()
    write_csv_sweep(_plan(), stream, chunk=chunk, engine=engine)  # type: ignore[arg-type]
    assert stream.getvalue() == out.read_bytes()
    text = io.StringIO()  # a text handle gets the same characters
    write_csv_sweep(_plan(), text, chunk=chunk, engine=engine)  # type: ignore[arg-type]
    assert text.getvalue().encode() == out.read_bytes()


def test_the_engines_write_the_same_bytes(reference: dict[str, np.ndarray]) -> None:
    """One spelling: pyarrow's writer and the Python engine (shortest round trip both)."""
    arrow, python = (csv_bytes(reference, engine=e) for e in ("arrow", "python"))
    assert arrow == python
    _assert_exact(_parse(arrow), reference)


@pytest.mark.parametrize("chunk", [400, 130])
def test_parquet_dataset_reads_back_to_the_same_doubles(
    tmp_path: Path, reference: dict[str, np.ndarray], chunk: int
) -> None:
    out = tmp_path / "s.parquet"
    write_sweep(_plan(), out, chunk=chunk)
    assert len(list(out.glob("part-*.parquet"))) == -(-400 // chunk)
    _assert_exact(read_sweep(out), reference)


_SPECIAL = [0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, -5e-324, 2.2250738585072014e-308,
            1.7976931348623157e308, 0.1, 1 / 3, 2.0**60, 123456789.0, 1e22, 1e-7]  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.integers(1, 40), elements=st.floats(width=64)))
def test_any_double_survives_either_engine(values: np.ndarray) -> None:
    values = np.concatenate([values, _SPECIAL])
    table = {"sample": np.arange(values.size), "x": values, "y": values[::-1].copy()}
    for engine in ENGINES:
        _assert_exact(_parse(csv_bytes(table, engine=engine)), table)  # type: ignore[arg-type]


def test_a_writer_that_rounds_is_caught(reference: dict[str, np.ndarray]) -> None:
    """The check fails for a table written with 15 significant digits (``%.15g``)."""
    names = list(reference)
    lines = [",".join(names)]
    for i in range(len(reference["sample"])):
        lines.append(",".join(
            str(reference[n][i]) if n == "sample" else f"{reference[n][i]:.15g}" for n in names
        ))  # fmt: skip
    rounded = ("\n".join(lines) + "\n").encode()
    with pytest.raises(AssertionError, match="row"):
        _assert_exact(_parse(rounded), reference)


def test_bad_columns_and_engine_are_refused() -> None:
    with pytest.raises(MecatrailError, match="engine"):
        csv_bytes({"x": np.zeros(2)}, engine="fast")  # type: ignore[arg-type]
    with pytest.raises(MecatrailError, match="1-D"):
        csv_bytes({"x": np.zeros((2, 2))})
    with pytest.raises(MecatrailError, match="identifier"):
        csv_bytes({"a,b": np.zeros(2)})
    assert csv_bytes({"x": np.zeros(0)}) == b"x\n"


def test_at_most_two_chunks_are_alive_while_writing() -> None:
    """Chunk k is freed once the caller lets go of it: the sweep's memory does not grow
    with the number of rows (issue 14, part 6)."""
    the_plan = plan("four-mecanum-trailer", 60, RANGES, t_end=0.2)
    alive: list[weakref.ref[object]] = []
    for k, part in enumerate(overlapped(the_plan, the_plan.bounds(10))):
        alive.append(weakref.ref(part))
        del part
        gc.collect()
        assert sum(r() is not None for r in alive) <= 1, k
    assert len(alive) == 6


def test_a_malformed_sweep_table_is_refused_with_its_line(tmp_path: Path) -> None:
    """A sweep is read by the one checked reader: a word, or a row cut short (a copy that
    stopped half-way), is named by line, row and column, never read as NaN."""
    out = tmp_path / "s.csv"
    write_sweep(_plan(20), out, chunk=20)
    lines = out.read_text().splitlines()
    cells = lines[5].split(",")
    cells[2] = "oops"
    out.write_text("\n".join([*lines[:5], ",".join(cells), *lines[6:]]) + "\n")
    with pytest.raises(MecatrailError, match="line 6, row 5, column 'alpha_0': 'oops' is not"):
        read_sweep(out)
    short = ",".join(lines[-1].split(",")[:3])
    out.write_text("\n".join([*lines[:-1], short]) + "\n")
    with pytest.raises(MecatrailError, match=f"line {len(lines)} has 3 cells for 17") as info:
        read_sweep(out)
    assert info.value.line == len(lines) and str(info.value).startswith("sweep ")
    out.write_text("\n".join(lines) + "\n")
    assert read_sweep(out)["sample"].dtype == np.int64
