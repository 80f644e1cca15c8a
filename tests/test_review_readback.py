"""Fixes of the review of the table reader: only numbers, both CSV paths alike, a BOM.

Each test failed before its fix (strings, bools, nested lists and a string reference were
read as numbers; the pyarrow path took quoted cells; a BOM hid the column ``t``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.io.columns import csv_columns, read_columns
from mecatrail.io.readback import read_table


def _json(tmp_path: Path, columns: dict[str, object], **top: object) -> Path:
    path = tmp_path / "run.json"
    path.write_text(json.dumps({"columns": columns, **top}), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "bad", [["0", "1"], [True, False], [[0.0, 1.0], [2.0, 3.0]], [0.0, None], "01", {"a": 1}]
)
def test_json_columns_must_be_flat_lists_of_numbers(tmp_path: Path, bad: object) -> None:
    path = _json(tmp_path, {"t": [0.0, 1.0], "x_C": bad})
    with pytest.raises(MecatrailError, match="not numbers") as info:
        read_columns(path)
    assert info.value.field == "x_C" and info.value.allowed


def test_json_integers_are_numbers(tmp_path: Path) -> None:
    table = read_columns(_json(tmp_path, {"t": [0, 1], "x_C": [0.5, 2]}))
    assert table.values["t"].tolist() == [0.0, 1.0]


def test_a_string_reference_is_refused(tmp_path: Path) -> None:
    path = _json(
        tmp_path, {"t": [0.0, 1.0], "x_C": [0.0, 0.1], "y_C": [0.0, 0.0], "psi": [0.0, 0.0],
                   "phi1": [0.0, 0.0], "phi2": [0.0, 0.0]},
        train="differential", reference={"x": "01", "y": "23"},
    )  # fmt: skip
    with pytest.raises(MecatrailError, match="not numbers"):
        read_table(path, estimate_rates=True)


@pytest.mark.parametrize("array", [pa.array(["0", "1"]), pa.array([True, False])])
def test_parquet_columns_must_be_numeric(tmp_path: Path, array: pa.Array) -> None:
    path = tmp_path / "run.parquet"
    pq.write_table(pa.table({"t": [0.0, 1.0], "x_C": array}), path)
    with pytest.raises(MecatrailError, match="not numbers") as info:
        read_columns(path)
    assert info.value.field == "x_C"


def test_both_csv_paths_refuse_a_quoted_number(tmp_path: Path) -> None:
    text = 't,x_C\n0.0,"1.5"\n1.0,2.0\n'
    path = tmp_path / "run.csv"
    path.write_text(text, encoding="utf-8")
    for read in (lambda: read_columns(path), lambda: csv_columns(path, text)):
        with pytest.raises(MecatrailError, match="not a number") as info:
            read()
        assert info.value.field == "x_C" and info.value.line == 2


def test_a_csv_with_a_bom_reads(tmp_path: Path) -> None:
    path = tmp_path / "excel.csv"
    path.write_bytes("t,x_C\n0.0,1.0\n1.0,2.0\n".encode("utf-8-sig"))
    assert read_columns(path).values["t"].tolist() == [0.0, 1.0]
    blank = tmp_path / "blank.csv"  # the careful path (a blank line) as well
    blank.write_bytes("t,x_C\n0.0,1.0\n\n1.0,2.0\n".encode("utf-8-sig"))
    assert read_columns(blank).values["t"].tolist() == [0.0, 1.0]


def test_columns_of_different_lengths_name_them(tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="different lengths") as info:
        read_columns(_json(tmp_path, {"t": [0.0, 1.0], "x_C": [0.0]}))
    assert info.value.field == "columns" and info.value.value == {"t": 2, "x_C": 1}
    assert info.value.allowed
