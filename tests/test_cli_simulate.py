"""The ``simulate``, ``figures`` and ``animate`` commands."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import mecatrail.cli as cli
from mecatrail.model.presets import preset


@pytest.fixture(autouse=True)
def only_these_commands(monkeypatch: pytest.MonkeyPatch) -> None:
    """Build the CLI from these commands only, independent of the others' progress."""
    monkeypatch.setattr(cli, "COMMANDS", ("simulate", "figures", "animate"))


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def table(text: str) -> tuple[list[str], np.ndarray]:
    header, *rows = text.strip().splitlines()
    return header.split(","), np.array([[float(v) for v in r.split(",")] for r in rows])


def test_csv_to_stdout(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "simulate", "two-mecanum-trailer", "--t-end", "1", "--dt", "0.25")
    assert status == 0
    header, data = table(out)
    train = preset("two-mecanum-trailer").train
    assert header == ["t", *train.coordinates, *train.rates]
    assert np.allclose(data[:, 0], [0, 0.25, 0.5, 0.75, 1.0])
    assert np.allclose(data[:, header.index("phi1_dot")], 10.0)
    assert data[0, header.index("alpha")] == pytest.approx(np.pi / 2)


def test_json_file_and_changed_parameter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "out.json"
    status, out, _ = run(
        capsys,
        "simulate",
        "four-mecanum-trailer",
        "--param",
        "delta=pi/6",
        "--input",
        "phi3_dot=5*cos(t)",
        "--initial",
        "alpha=0.3",
        "--t-end",
        "2",
        "--dt",
        "0.5",
        "--output",
        str(path),
    )
    assert status == 0 and out == ""
    data = json.loads(path.read_text())
    assert data["parameters"]["delta"] == pytest.approx(np.pi / 6)
    columns = data["columns"]
    assert columns["alpha"][0] == 0.3
    assert columns["phi3_dot"] == pytest.approx(list(5 * np.cos(np.array(columns["t"]))))
    assert columns["phi1_dot"][0] == 5.0  # the preset's value kept


def test_csv_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "out.csv"
    assert run(capsys, "simulate", "two-mecanum-trailer", "--t-end", "0.5", "-o", str(path))[0] == 0
    header, data = table(path.read_text())
    assert header[0] == "t" and data.shape == (51, 21)


def test_prescribe(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(
        capsys,
        "simulate",
        "two-mecanum-trailer",
        "--prescribe",
        "x_C=0.2*t",
        "--prescribe",
        "y_C=0",
        "--prescribe",
        "psi=0.3*sin(t)",
        "--t-end",
        "1",
        "--dt",
        "0.5",
    )
    assert status == 0
    header, data = table(out)
    assert np.allclose(data[:, header.index("x_C")], 0.2 * data[:, 0])
    assert np.allclose(data[:, header.index("psi_dot")], 0.3 * np.cos(data[:, 0]))
    assert np.all(np.isfinite(data[:, header.index("phi1_dot")]))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--param", "dleta=0.5"], "did you mean 'delta'"),
        (["--param", "delta"], "is not NAME=VALUE"),
        (["--input", "phi1_dot=__import__('os')"], "unknown name '__import__'"),
        (["--initial", "alpha=t"], "unknown name 't'"),
        (
            ["--prescribe", "x_S=t", "--prescribe", "y_S=0", "--prescribe", "psi=0"],
            "do not determine",
        ),
        (["--output", "out.xlsx"], "must end in .csv or .json"),
        (["--dt", "0"], "dt"),
    ],
)
def test_bad_input_is_one_line_and_status_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    status, out, err = run(capsys, "simulate", "two-mecanum-trailer", "--t-end", "1", *argv)
    assert status == 2 and out == ""
    assert message in err and err.count("\n") == 1 and err.startswith("mecatrail: error:")


def test_unknown_preset(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "simulate", "two-mecanum-trialer")
    assert status == 2 and "did you mean 'two-mecanum-trailer'" in err


def test_figures_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(
        capsys,
        "figures",
        "--out",
        str(tmp_path),
        "--format",
        "png",
        "--dpi",
        "30",
        "--dt",
        "0.5",
        "--only",
        "fig08-angles",
    )
    assert status == 0
    assert out.split() == [str(tmp_path / "fig08-angles.png")]
    assert (tmp_path / "fig08-angles.png").stat().st_size > 0


def test_animate_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "movie.gif"
    status, out, _ = run(
        capsys,
        "animate",
        "two-mecanum-trailer",
        "--t-end",
        "1",
        "--dt",
        "0.1",
        "--output",
        str(path),
        "--fps",
        "4",
        "--max-frames",
        "3",
        "--dpi",
        "30",
    )
    assert status == 0 and out.strip() == str(path)
    assert path.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
