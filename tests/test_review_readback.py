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

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.formats.csvreader import csv_columns
from mecatrail.formats.reader import read_columns
from mecatrail.io.readback import read_table
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate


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


@pytest.fixture(scope="module")
def run_json(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A four-mecanum run with l_C = 0.3 (the preset's is 0.15), as simulate writes it."""
    traj = simulate("four-mecanum", t_end=0.5, dt=0.25, parameters={"l_C": 0.3})
    path = tmp_path_factory.mktemp("run") / "run.json"
    path.write_text(traj.to_json(), encoding="utf-8")
    return path


def test_the_table_parameters_apply_to_the_named_train(run_json: Path) -> None:
    data = json.loads(run_json.read_text(encoding="utf-8"))
    assert data["train"] == "four-mecanum" and data["parameters"]["l_C"] == 0.3
    for given in (None, "four-mecanum", preset("four-mecanum")):
        train = read_table(run_json, given).trajectory.train  # type: ignore[arg-type]
        assert train.parameter_values["l_C"] == 0.3, given


def test_another_train_is_refused(run_json: Path, tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="four-mecanum") as info:
        read_table(run_json, "two-mecanum")
    assert info.value.field == "train" and info.value.allowed == "four-mecanum"
    # a sidecar naming another train than the table does
    copy = tmp_path / "run.json"
    copy.write_text(run_json.read_text(encoding="utf-8"), encoding="utf-8")
    (tmp_path / "run.meta.json").write_text('{"train": "two-mecanum"}', encoding="utf-8")
    with pytest.raises(MecatrailError, match="sidecar") as info:
        read_table(copy)
    assert info.value.field == "train"


@pytest.mark.parametrize(
    ("sidecar", "field"),
    [("[1, 2]", "sidecar"), ('{"train": 5}', "train"), ('{"train": "four-mecanum", '
     '"parameters": {"l_C": -1.0}}', "parameters"), ('{"train": "four-mecanum", "parameters": '
     '{"nope": 1.0}}', "parameters"), ('{"train": "four-mecanum", "parameters": {"l_C": "1"}}',
     "parameters")],
)  # fmt: skip
def test_bad_sidecars_name_field_value_and_allowed(
    tmp_path: Path, sidecar: str, field: str
) -> None:
    path = tmp_path / "run.csv"
    path.write_text("t,x_C,y_C,psi\n0.0,0.0,0.0,0.0\n1.0,0.1,0.0,0.0\n", encoding="utf-8")
    (tmp_path / "run.meta.json").write_text(sidecar, encoding="utf-8")
    with pytest.raises(MecatrailError) as info:
        read_table(path, estimate_rates=True)
    err = info.value
    assert err.field == field and err.value is not None and err.allowed, str(err)


def test_estimated_rates_are_noted_on_stderr(
    run_json: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = json.loads(run_json.read_text(encoding="utf-8"))
    data["columns"] = {k: v for k, v in data["columns"].items() if not k.endswith("_dot")}
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(data), encoding="utf-8")
    code = main(["figures", "--trajectory", str(bare), "--train", "four-mecanum",
                 "--out", str(tmp_path / "figs")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0 and err.count("\n") == 1 and "estimated" in err
    main(["figures", "--trajectory", str(run_json), "--train", "four-mecanum",
          "--out", str(tmp_path / "figs")])  # fmt: skip
    assert capsys.readouterr().err == ""
