"""The one table reader (``formats/``): every malformed table of each format refused with
its row, line and column named; the fast and the careful CSV paths alike; exact integers.

Each refusal has its control: the same table without the mistake reads (so the check is
the mistake's, not the file's).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvreader import csv_columns
from mecatrail.formats.reader import read_columns

GOOD = "t,x,n\n0,1.5,3\n0.5,2.5,4\n1,3.5,5\n"

#: name -> (CSV text, message after "table 'FILE': ", the error's fields)
CSV = {
    "ragged": ("t,x,n\n0,1.5,3\n0.5,2.5\n1,3.5,5\n", "line 3 has 2 cells for 3 columns",
               {"field": "row", "line": 3, "value": 2}),
    "text": ("t,x,n\n0,1.5,3\n0.5,2.5,4\n1,oops,5\n", "line 4, row 3, column 'x': 'oops' is "
             "not a number", {"field": "x", "line": 4, "column": 2, "value": "oops"}),
    "empty cell": ("t,x,n\n0,1.5,3\n0.5,,4\n1,3.5,5\n", "line 3, row 2, column 'x': the cell "
                   "is empty", {"field": "x", "line": 3, "column": 2}),
    "nan": ("t,x,n\n0,1.5,3\n0.5,2.5,nan\n1,3.5,5\n", "line 3, row 2, column 'n': nan is not "
            "a finite number", {"field": "n", "line": 3, "column": 3}),
    "inf after a blank line": ("t,x,n\n0,1.5,3\n\n0.5,-inf,4\n1,3.5,5\n", "line 4, row 2, "
                               "column 'x': -inf is not a finite number",
                               {"field": "x", "line": 4, "value": -np.inf}),
    "twice": ("t,x,t\n0,1.5,3\n", "line 1: header: column 't' appears twice",
              {"field": "t", "line": 1, "column": 3}),
    "no name": ("t,,n\n0,1.5,3\n", "line 1: header: column 2 name '' is not a name",
                {"field": "header", "line": 1, "column": 2}),
    "quoted": ('t,x,n\n0,"1.5",3\n', "line 2, row 1, column 'x': '\"1.5\"' is not a number",
               {"field": "x", "line": 2}),
    "underscore": ("t,x,n\n0,1_5,3\n", "line 2, row 1, column 'x': '1_5' is not a "
                   "number", {"field": "x"}),
    "not ascii": ("t,x,n\n0,١٥,3\n", "line 2, row 1, column 'x': '١٥' is not a number",
                  {"field": "x"}),
    "no rows": ("t,x,n\n\n", "is empty (a header and no rows)", {"field": "rows"}),
    "nothing": ("", "is empty (no header, no rows)", {"field": "header", "line": 1}),
    "nul": ("t,x\n0,1\x00\n", "contains NUL bytes", {"field": "path"}),
}  # fmt: skip


@pytest.mark.parametrize("case", CSV, ids=list(CSV))
def test_a_malformed_csv_table_names_its_row_line_and_column(tmp_path: Path, case: str) -> None:
    text, message, fields = CSV[case]
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    for read in (lambda: read_columns(path), lambda: csv_columns(path, text)):
        with pytest.raises(MecatrailError) as info:
            read()
        error = info.value
        assert str(error).startswith(f"table {str(path)!r}: {message}"), str(error)
        assert error.source == str(path) and "\n" not in str(error)
        for key, value in fields.items():
            assert getattr(error, key) == value, (key, getattr(error, key))


def test_the_well_formed_table_reads(tmp_path: Path) -> None:
    path = tmp_path / "good.csv"
    path.write_text(GOOD)
    table = read_columns(path)
    assert table.values["x"].tolist() == [1.5, 2.5, 3.5] and table.values["n"].dtype == float
    assert list(table.lines or ()) == [2, 3, 4] and table.bad == ()


def test_bytes_that_are_not_utf8_and_files_that_are_not_tables(tmp_path: Path) -> None:
    (tmp_path / "latin.csv").write_bytes(b"t,x\n0,\xe9\n")
    with pytest.raises(MecatrailError, match=r"is not UTF-8 text \(byte 6\)"):
        read_columns(tmp_path / "latin.csv")
    (tmp_path / "run.txt").write_text(GOOD)
    with pytest.raises(MecatrailError, match=r"has suffix '\.txt'") as info:
        read_columns(tmp_path / "run.txt")
    assert info.value.allowed == ".csv, .json, .parquet"
    assert read_columns(tmp_path / "run.txt", suffixes=None).values["t"].size == 3
    with pytest.raises(MecatrailError, match="does not exist"):
        read_columns(tmp_path / "nowhere.csv")
    with pytest.raises(MecatrailError, match="more than 0 MiB"):
        read_columns(tmp_path / "run.txt", suffixes=None, max_bytes=10)


JSON = {
    "syntax": ('{"columns": {"t": [0, 1],}}', "line 1, column 26: Expecting property name",
               {"line": 1, "column": 26}),
    "shape": ('{"t": [0, 1]}', 'must be an object with "columns"', {"field": "columns"}),
    "strings": ('{"columns": {"t": [0, 1], "x": ["0", "1"]}}', "column 'x' holds '0', not "
                "numbers", {"field": "x"}),
    "nan": ('{"columns": {"t": [0, 1], "x": [0.5, NaN]}}', "row 2, column 'x': nan is not a "
            "finite number", {"field": "x", "line": None, "column": 2}),
    "lengths": ('{"columns": {"t": [0, 1], "x": [0.5]}}', "columns have different lengths "
                "[1, 2]", {"field": "columns", "value": {"t": 2, "x": 1}}),
}  # fmt: skip


@pytest.mark.parametrize("case", JSON, ids=list(JSON))
def test_a_malformed_json_table_names_the_row_and_column(tmp_path: Path, case: str) -> None:
    text, message, fields = JSON[case]
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(MecatrailError) as info:
        read_columns(path)
    assert str(info.value).startswith(f"table {str(path)!r}: {message}"), str(info.value)
    for key, value in fields.items():
        assert getattr(info.value, key) == value, key
    path.write_text('{"columns": {"t": [0, 1], "x": [0.5, 1]}, "train": "four-mecanum"}')
    read = read_columns(path)
    assert read.values["x"].tolist() == [0.5, 1.0] and read.top == {"train": "four-mecanum"}


def test_a_malformed_parquet_table_names_the_row_and_column(tmp_path: Path) -> None:
    path = tmp_path / "bad.parquet"
    pq.write_table(pa.table({"t": [0.0, 1.0], "x": pa.array(["a", "b"])}), path)
    with pytest.raises(MecatrailError, match="column 'x' holds string, not numbers") as info:
        read_columns(path)
    assert info.value.field == "x"
    pq.write_table(pa.table({"t": [0.0, 1.0, 2.0], "x": pa.array([1.0, None, 2.0])}), path)
    with pytest.raises(MecatrailError, match=r": row 2, column 'x': the cell is empty$") as info:
        read_columns(path)
    assert (info.value.line, info.value.column) == (None, 2)
    pq.write_table(pa.table({"t": [0.0, 1.0, 2.0], "x": [1.0, 2.0, np.inf]}), path)
    with pytest.raises(MecatrailError, match="row 3, column 'x': inf is not a finite number"):
        read_columns(path)
    assert read_columns(path, finite=False).values["x"][2] == np.inf
    (tmp_path / "junk.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(MecatrailError, match="is not a readable Parquet file"):
        read_columns(tmp_path / "junk.parquet")


def test_bad_cells_kept_for_a_reader_that_skips_rows(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t,a,b\n0,1,2\n0.1,,nan\n\n0.2,x,3\n0.3,4,inf\n")
    table = read_columns(path, integers=True, keep_bad=True)
    found = [(c.row, c.column, c.kind, table.line(c.row)) for c in table.bad]
    assert found == [(1, "a", "empty", 3), (1, "b", "nan", 3), (2, "a", "text", 5),
                     (3, "b", "inf", 6)]  # fmt: skip
    assert table.values["a"].dtype == np.int64 and table.values["a"].tolist() == [1, 0, 0, 4]
    assert [c.what for c in table.bad][:3] == ["is empty", "is NaN", "is not a number ('x')"]
    with pytest.raises(MecatrailError, match="line 3, row 2, column 'a': the cell is empty"):
        read_columns(path, integers=True)


def test_whole_numbers_stay_exact_where_asked_and_only_there(tmp_path: Path) -> None:
    big = 2**62 + 1  # not a double
    path = tmp_path / "ticks.csv"
    path.write_text(f"t,n,u,f\n0,{big},{2**64 - 1},1\n0.5,{big + 3},{2**63},2.0\n")
    table = read_columns(path, integers=True)
    assert table.values["n"].dtype == np.int64 and table.values["n"].tolist() == [big, big + 3]
    assert table.values["u"].dtype == np.uint64 and table.values["u"][0] == 2**64 - 1
    assert table.values["f"].dtype == float  # 2.0 is not written as a whole number
    assert table.values["t"].dtype == float
    only = read_columns(path, integers=("u",))
    assert only.values["n"].dtype == float and only.values["u"].dtype == np.uint64
    # the check can fail: as doubles the counters lose their last ticks
    assert read_columns(path).values["n"].tolist() != [big, big + 3]


def test_the_fast_and_the_careful_csv_paths_agree(tmp_path: Path) -> None:
    """pyarrow's pass (a plain file) and the reader here (a blank line sends it there) give
    the same values, types and bad cells, exact integers too."""
    rng = np.random.default_rng(4)
    x = rng.normal(size=300) * 10.0 ** rng.integers(-8, 12, 300)
    n = 2**62 + rng.integers(0, 1000, 300)
    rows = [f"{k * 0.01!r},{float(x[k])!r},{n[k]},+{k},{k:03d}" for k in range(300)]
    rows[7] = rows[7].replace(f"{float(x[7])!r}", "nan")
    plain, gappy = tmp_path / "plain.csv", tmp_path / "gappy.csv"
    plain.write_text("\n".join(["t,x,n,plus,zero", *rows]) + "\n")
    gappy.write_text("\n".join(["t,x,n,plus,zero", *rows[:3], "", *rows[3:]]) + "\n")
    fast = read_columns(plain, integers=True, keep_bad=True)
    careful = read_columns(gappy, integers=True, keep_bad=True)
    assert isinstance(fast.lines, range) and not isinstance(careful.lines, range)
    assert list(fast.values) == list(careful.values)
    for name in fast.values:
        assert fast.values[name].dtype == careful.values[name].dtype, name
        np.testing.assert_array_equal(fast.values[name], careful.values[name], err_msg=name)
    assert [(c.row, c.column) for c in fast.bad] == [(c.row, c.column) for c in careful.bad]
    assert fast.values["plus"].dtype == float and fast.values["zero"].dtype == np.int64
    assert fast.where(4) == "line 6, row 5" and careful.where(4) == "line 7, row 5"
