"""The one table writer (``formats/``): one CSV spelling whichever engine writes it, and every
table read back bit for bit from every format (CSV, JSON, Parquet).

* pyarrow's C++ writer and the Python engine write the same bytes for any doubles (NaN,
  infinities, -0, subnormals, the extremes) and any 64-bit integers (Hypothesis);
* a table written as CSV, JSON and Parquet reads back to the same doubles and integers;
* the same log as CSV and as Parquet reads to identical columns, counters above 2**53 too;
* the comparisons can fail: a value one ulp off, a counter read as a double are caught.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvwriter import ENGINES, csv_bytes, spell
from mecatrail.formats.reader import read_columns
from mecatrail.formats.writer import write_table

SPECIAL = np.array([0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, -5e-324, 2.2250738585072014e-308,
                    1.7976931348623157e308, 0.1, 1 / 3, 2.0**60, 1e22, 1e23, 1e-4, 1e-5, 1e-6,
                    9.99e-7, 1e-7, 9999999999.0, 9999999999.5, 1e10, -1e10, 1e15, 1e16, 1.0,
                    -123456.0, 12345678901234.5])  # fmt: skip


def _same_bits(found: dict[str, np.ndarray], expected: dict[str, np.ndarray]) -> None:
    """Same names in order, same dtype kind, same values bit for bit (any NaN for NaN)."""
    assert list(found) == list(expected)
    for name, want in expected.items():
        got = np.asarray(found[name])
        assert got.dtype.kind == want.dtype.kind and got.shape == want.shape, name
        if want.dtype.kind == "f":
            nan = np.isnan(want)
            assert (np.isnan(got) == nan).all(), name
            bad = np.flatnonzero(got[~nan].view(np.int64) != want[~nan].view(np.int64))
            assert bad.size == 0, f"{name}: {got[~nan][bad[:1]]!r} != {want[~nan][bad[:1]]!r}"
        else:
            assert got.tolist() == want.tolist(), name


@settings(max_examples=80, deadline=None)
@given(
    arrays(np.float64, st.integers(1, 30), elements=st.floats(width=64)),
    st.lists(st.integers(-(2**63), 2**63 - 1), min_size=1, max_size=5),
)
def test_both_engines_write_the_same_bytes(values: np.ndarray, ints: list[int]) -> None:
    x = np.concatenate([values, SPECIAL])
    table = {"n": np.resize(np.array(ints, dtype=np.int64), x.size), "x": x, "y": x[::-1].copy()}
    arrow, python = (csv_bytes(table, engine=e) for e in ENGINES)
    assert arrow == python
    assert [spell(v) for v in x.tolist()] == [r.split(b",")[1].decode() for r in
                                               arrow.splitlines()[1:]]  # fmt: skip


def test_the_spelling_is_shortest_and_reads_back() -> None:
    assert [spell(v) for v in (0.1, 1.0, -0.0, 1e-5, 1e-7, 1e10, 2.5e16)] == [
        "0.1", "1", "-0", "0.00001", "1e-7", "1e+10", "2.5e+16"]  # fmt: skip
    for v in SPECIAL[np.isfinite(SPECIAL)].tolist():
        assert float(spell(v)) == v
        digits = spell(v).lstrip("-").split("e")[0].replace(".", "").strip("0")
        assert len(digits) <= len(repr(v).lstrip("-").split("e")[0].replace(".", "").strip("0"))


@pytest.fixture()
def table() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(12)
    x = np.concatenate([rng.normal(size=200) * 10.0 ** rng.integers(-300, 300, 200), SPECIAL])
    ticks = 2**62 + np.arange(x.size, dtype=np.int64) * 37
    return {"sample": np.arange(x.size), "x": x, "ticks": ticks, "y": np.sin(np.arange(x.size))}


@pytest.mark.parametrize("suffix", [".csv", ".json", ".parquet"])
def test_a_table_round_trips_bit_for_bit_through_every_format(
    tmp_path: Path, table: dict[str, np.ndarray], suffix: str
) -> None:
    path = write_table(tmp_path / f"t{suffix}", table, {"train": "four-mecanum"})
    back = read_columns(path, integers=("sample", "ticks"), finite=False)
    _same_bits(back.values, table)
    assert back.top == ({"train": "four-mecanum"} if suffix == ".json" else {})
    # the check can fail: one ulp off, or the counters read as doubles
    off = dict(table, y=np.nextafter(table["y"], np.inf))
    with pytest.raises(AssertionError, match="y"):
        _same_bits(back.values, off)
    with pytest.raises(AssertionError, match="ticks"):
        _same_bits(read_columns(path, integers=("sample",), finite=False).values, table)


def test_the_same_log_from_csv_and_parquet_gives_identical_columns(tmp_path: Path) -> None:
    """Encoder counters near 2**62 (int64) and near 2**64 (uint64), read exactly from both."""
    rows = 50
    log = {
        "t": np.arange(rows) * 0.01,
        "fl": 2**62 + 37 * np.arange(rows, dtype=np.int64),
        "fr": (2**64 - 40 * 37 + 37 * np.arange(rows, dtype=np.uint64)),
        "psi": np.linspace(0.0, 0.3, rows),
    }
    assert log["fr"].dtype == np.uint64 and int(log["fl"][1]) - int(log["fl"][0]) == 37
    csv = read_columns(write_table(tmp_path / "log.csv", log), integers=True)
    parquet = read_columns(write_table(tmp_path / "log.parquet", log), integers=True)
    for name in log:
        assert csv.values[name].dtype == parquet.values[name].dtype, name
        assert csv.values[name].tolist() == parquet.values[name].tolist() == log[name].tolist()
    assert csv.values["fl"].dtype == np.int64 and csv.values["t"].dtype == np.float64
    # the check can fail: a counter read as a double is not the counter
    assert read_columns(tmp_path / "log.csv").values["fl"].tolist() != log["fl"].tolist()


def test_bad_tables_and_suffixes_are_refused(tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="engine"):
        csv_bytes({"x": np.zeros(2)}, engine="fast")  # type: ignore[arg-type]
    with pytest.raises(MecatrailError, match="1-D"):
        csv_bytes({"x": np.zeros((2, 2))})
    with pytest.raises(MecatrailError, match="identifier"):
        csv_bytes({"a,b": np.zeros(2)})
    with pytest.raises(MecatrailError, match="different lengths"):
        csv_bytes({"a": np.zeros(2), "b": np.zeros(3)})
    assert csv_bytes({"x": np.zeros(0)}) == b"x\n"
    with pytest.raises(MecatrailError, match=r"must end in \.csv, \.json, \.parquet"):
        write_table(tmp_path / "t.txt", {"x": np.zeros(2)})
    assert csv_bytes({"x": np.array([0.1], dtype=np.float32)}) == b"x\n0.10000000149011612\n"


def test_a_trajectory_and_every_command_write_the_one_spelling(tmp_path: Path) -> None:
    """``Trajectory.to_csv``, ``to_json`` and the tables commands write (``io/sidecar``) are
    the writer's: the same bytes as ``csv_bytes`` of the same columns, read back exactly."""
    from mecatrail.io.sidecar import write_table as write_with_sidecar
    from mecatrail.simulation.simulator import simulate

    traj = simulate("four-mecanum", t_end=0.5, dt=0.125)
    columns = {name: traj[name] for name in traj.columns}
    assert traj.to_csv() == csv_bytes(columns).decode()
    assert traj.to_csv().splitlines()[1].startswith("0,0,0,")  # not 0.0 (repr's spelling)
    write_with_sidecar(tmp_path / "run.csv", traj, source="four-mecanum", command="test")
    assert (tmp_path / "run.csv").read_text() == traj.to_csv()
    for suffix in (".csv", ".json"):
        path = tmp_path / f"own{suffix}"
        path.write_text(traj.to_csv() if suffix == ".csv" else traj.to_json())
        _same_bits(read_columns(path).values, columns)
