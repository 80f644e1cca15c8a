"""``mecatrail sweep``: output shape and columns, files, errors on one line with status 2."""

from __future__ import annotations

import csv
import importlib.util
import io
from pathlib import Path

import numpy as np
import pytest

import mecatrail.cli as cli
from mecatrail.model.presets import preset

COORDINATES = preset("four-mecanum-trailer").train.coordinates


@pytest.fixture(autouse=True)
def _only_sweep(monkeypatch: pytest.MonkeyPatch) -> None:
    """Register only this command, so the test does not depend on the others' modules."""
    monkeypatch.setattr(cli, "COMMANDS", ("sweep",))


def _sweep(*args: str) -> int:
    return cli.main(["sweep", "four-mecanum-trailer", *args])


def test_csv_to_stdout_has_one_row_per_sample_and_the_columns(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status = _sweep("--samples", "7", "--vary", "b_S=0.1:0.2", "--vary", "alpha=1:2",
                    "--vary", "phi1_dot=4:6", "--seed", "3", "--t-end", "5")  # fmt: skip
    captured = capsys.readouterr()
    assert status == 0 and captured.err == ""
    rows = list(csv.reader(io.StringIO(captured.out)))
    header, body = rows[0], rows[1:]
    assert header == ["sample", "b_S", "alpha_0", "phi1_dot", *COORDINATES, "max_abs_alpha"]
    assert len(body) == 7
    table = np.array(body, dtype=float)
    assert (table[:, 1] >= 0.1).all() and (table[:, 1] <= 0.2).all()
    assert np.isfinite(table).all()
    # max |alpha| along the way is at least |alpha| at the start and at the end
    alpha0, alpha_end, amax = table[:, 2], table[:, header.index("alpha")], table[:, -1]
    assert (amax >= np.abs(alpha0) - 1e-12).all() and (amax >= np.abs(alpha_end) - 1e-12).all()
    # wheel phi1 at a constant rate for 5 s
    np.testing.assert_allclose(table[:, header.index("phi1")], 5 * table[:, 3], rtol=1e-12)


def test_same_seed_same_table_and_file_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sweep.csv"
    assert _sweep("--samples", "4", "--vary", "b_C=0.2:0.3", "--output", str(out)) == 0
    assert capsys.readouterr().out == ""
    assert _sweep("--samples", "4", "--vary", "b_C=0.2:0.3") == 0
    assert capsys.readouterr().out == out.read_text()


@pytest.mark.parametrize(
    ("vary", "message"),
    [
        ("b_S=0.1", "NAME=LOW:HIGH"),
        ("b_S=a:b", "numbers"),
        ("b_S=0.3:0.1", "LOW <= HIGH"),
        ("b_X=0.1:0.2", "did you mean 'b_S'"),
        ("x_S=0:1", "hitch closure"),
    ],
)
def test_bad_vary_is_one_line_on_stderr_and_status_2(
    vary: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _sweep("--samples", "3", "--vary", vary) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]


def test_parquet(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep.parquet"
    status = _sweep("--samples", "3", "--vary", "b_S=0.1:0.2", "--output", str(out))
    if importlib.util.find_spec("pyarrow") is None:
        assert status == 2
        assert "pyarrow" in capsys.readouterr().err
    else:  # pragma: no cover - pyarrow is optional
        import pyarrow.parquet as pq

        assert status == 0
        assert pq.read_table(out).num_rows == 3


def test_chunked_run_writes_the_same_table(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Integrating chunk k + 1 while writing chunk k must not change a single row."""
    from mecatrail.cli import sweep

    args = ("--samples", "7", "--vary", "b_S=0.1:0.2", "--vary", "alpha=1:2", "--t-end", "2")
    assert _sweep(*args) == 0
    whole = capsys.readouterr().out
    monkeypatch.setattr(sweep, "CHUNK", 3)
    assert _sweep(*args) == 0
    chunked = capsys.readouterr().out
    assert chunked == whole and len(whole.splitlines()) == 8
