"""``mt.sweep``: the CLI's table, byte for byte, from Python.

* written to a CSV file, to an open binary or text file, and as a Parquet dataset, the API's
  output is the bytes ``mecatrail sweep`` writes for the same arguments (file, standard
  output, every part and the dataset's description);
* iterating (chunks), :meth:`~mecatrail.io.sweepresult.Sweep.rows` and
  :meth:`~mecatrail.io.sweepresult.Sweep.to_arrays` give the same doubles as the CLI's file,
  parsed by Python's own ``float``;
* every check is made when ``mt.sweep`` is called, before anything is integrated.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest

import mecatrail as mt
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError

NAME = "four-mecanum-trailer"
RANGES = {"b_S": (0.08, 0.16), "alpha": (-0.3, 0.3), "phi1_dot": (4.0, 6.0)}
SAMPLES, SEED, T_END, CHUNK = 7, 5, 0.5, 3


def _cli(output: Path | None = None) -> list[str]:
    argv = ["sweep", NAME, "--samples", str(SAMPLES), "--seed", str(SEED), "--t-end", str(T_END),
            "--chunk", str(CHUNK)]  # fmt: skip
    for name, (low, high) in RANGES.items():
        argv += ["--vary", f"{name}={low}:{high}"]
    return argv + (["--output", str(output)] if output is not None else [])


def _api() -> mt.Sweep:
    return mt.sweep(NAME, SAMPLES, RANGES, seed=SEED, t_end=T_END, chunk=CHUNK)


def _parse(text: bytes) -> dict[str, np.ndarray]:
    """CSV read by Python's ``csv`` and ``float`` (correctly rounded)."""
    rows = list(csv.reader(io.StringIO(text.decode())))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[j]) for r in body]) for j, name in enumerate(header)}


def _same_doubles(found: dict[str, np.ndarray], expected: dict[str, np.ndarray]) -> None:
    assert list(found) == list(expected)
    for name, want in expected.items():
        got = np.asarray(found[name], dtype=float)
        assert got.shape == want.shape, name
        assert (got.view(np.int64) == np.asarray(want, dtype=float).view(np.int64)).all(), name


def test_a_csv_file_and_standard_output_are_the_clis(
    tmp_path: Path, capsysbinary: pytest.CaptureFixture[bytes]
) -> None:
    assert main(_cli(tmp_path / "cli.csv")) == 0
    expected = (tmp_path / "cli.csv").read_bytes()
    written = _api().write(tmp_path / "api.csv")
    assert (tmp_path / "api.csv").read_bytes() == expected
    assert (written.rows, written.resumed, written.failed) == (SAMPLES, 0, 0)
    binary, text = io.BytesIO(), io.StringIO()
    _api().write(binary)
    _api().write(text)
    assert binary.getvalue() == expected and text.getvalue().encode() == expected
    capsysbinary.readouterr()
    assert main(_cli()) == 0
    assert capsysbinary.readouterr().out == expected


def test_a_parquet_dataset_is_the_clis(tmp_path: Path) -> None:
    assert main(_cli(tmp_path / "cli.parquet")) == 0
    _api().write(tmp_path / "api.parquet")
    cli = sorted(p.name for p in (tmp_path / "cli.parquet").iterdir())
    assert cli == sorted(p.name for p in (tmp_path / "api.parquet").iterdir())
    assert len(cli) == 1 + -(-SAMPLES // CHUNK)  # the parts and _sweep.json
    for name in cli:  # the description too: the same train record, {"preset": NAME}
        assert (tmp_path / "api.parquet" / name).read_bytes() == (
            tmp_path / "cli.parquet" / name
        ).read_bytes(), name


def test_chunks_rows_and_arrays_are_the_clis_doubles(tmp_path: Path) -> None:
    assert main(_cli(tmp_path / "cli.csv")) == 0
    expected = _parse((tmp_path / "cli.csv").read_bytes())
    result = _api()
    assert len(result) == SAMPLES
    chunks = list(result)
    assert [c.start for c in chunks] == [0, 3, 6]
    assert [len(c.columns["sample"]) for c in chunks] == [3, 3, 1]
    gathered = {k: np.concatenate([c.columns[k] for c in chunks]) for k in chunks[0].columns}
    _same_doubles(gathered, expected)
    _same_doubles(result.to_arrays(), expected)
    rows = list(result.rows())
    assert [row["sample"] for row in rows] == list(range(SAMPLES))
    assert all(isinstance(row["sample"], int) for row in rows)
    _same_doubles({k: np.array([row[k] for row in rows]) for k in expected}, expected)


def test_a_file_or_a_scenario_gives_the_same_table(tmp_path: Path) -> None:
    reference = _api().to_arrays()
    file = tmp_path / "train.toml"
    mt.write(NAME, file)
    for source in (file, str(file), mt.preset(NAME)):
        found = mt.sweep(source, SAMPLES, RANGES, seed=SEED, t_end=T_END, chunk=5).to_arrays()
        _same_doubles(found, reference)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"samples": 0}, "samples"),
        ({"chunk": 0}, "chunk"),
        ({"chunk": 2.5}, "chunk"),
        ({"ranges": {"nonesuch": (0.0, 1.0)}}, "vary"),
        ({"ranges": {"b_S": (0.2, 0.1)}}, "vary.b_S"),
        ({"ranges": {"x_S": (0.0, 1.0)}}, "vary.x_S"),
    ],
    ids=repr,
)
def test_everything_is_checked_when_called(kwargs: dict[str, object], field: str) -> None:
    arguments: dict[str, object] = {"samples": SAMPLES, "ranges": RANGES, "chunk": CHUNK} | kwargs
    with pytest.raises(MecatrailError) as info:
        mt.sweep(NAME, arguments.pop("samples"), arguments.pop("ranges"), **arguments)  # type: ignore[arg-type]
    assert info.value.field == field


def test_an_open_file_cannot_be_resumed_or_run_on_dask() -> None:
    for kwargs in ({"resume": True}, {"dask": "local"}):
        with pytest.raises(MecatrailError, match="need a path") as info:
            _api().write(io.BytesIO(), **kwargs)  # type: ignore[arg-type]
        assert info.value.field == "output"
