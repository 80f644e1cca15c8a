"""``mecatrail follow``: the table's columns, waypoints from a file, one-line errors."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.model.presets import preset


def _read(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


def test_follow_writes_the_simulate_columns_then_the_reference(tmp_path: Path) -> None:
    out = tmp_path / "plan.csv"
    path = ["--path", "x_S=0.3*t", "--path", "y_S=0.5*sin(0.4*t)"]
    status = main(["follow", "four-mecanum-trailer", *path, "--t-end", "4", "--dt", "0.1", "-o",
                   str(out)])  # fmt: skip
    assert status == 0
    header, values = _read(out)
    train = preset("four-mecanum-trailer").train
    assert header == ["t", *train.coordinates, *train.rates, "x_ref", "y_ref"]
    assert values.shape == (41, len(header)) and np.all(np.isfinite(values))
    t = values[:, 0]  # the columns against the path's expressions, evaluated here
    path = np.column_stack([0.3 * t, 0.5 * np.sin(0.4 * t)])
    for x, y in (("x_S", "y_S"), ("x_ref", "y_ref")):
        xy = values[:, [header.index(x), header.index(y)]]
        np.testing.assert_allclose(xy, path, atol=1e-12)


def test_follow_from_a_waypoint_file_in_reverse(tmp_path: Path) -> None:
    points = tmp_path / "bay.csv"
    s = np.linspace(0.0, np.pi, 9)
    points.write_text("x,y\n" + "".join(f"{-2 * a},{0.5 * np.sin(a)}\n" for a in s))
    out = tmp_path / "back.json"
    status = main(["follow", "two-mecanum-trailer", "--waypoints", str(points), "--speed", "0.3",
                   "--reverse", "--path", "alpha=0.2", "--output", str(out)])  # fmt: skip
    assert status == 0 and '"x_ref"' in out.read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--path", "x_S=t"], "too few coordinates: y_S missing"),
        (["--path", "x_S=t", "--path", "y_S=0", "--path", "x_Q=1"], "'x_Q'"),
        (["--path", "x_S=t", "--path", "y_S=0", "--path", "psi=0"], "omnidirectional lead"),
        (["--path", "x_S=0.3*t", "--path", "y_S=0.3*sin(2*t)", "--hitch-limit", "0.3"],
         r"hitch limit: alpha = .* at t = .* s exceeds 0.3 rad"),
        (["--path", "x_S=t", "--path", "y_S=0", "--speed", "1"], "--speed: only with"),
        (["--path", "x_S=t", "--path", "y_S=0", "--dt", "x"], "--dt"),
        ([], "give --path"),
    ],
)  # fmt: skip
def test_bad_input_is_one_line_with_status_2(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x.csv")
    status = main(["follow", "differential-trailer", "--t-end", "5", "-o", out, *args])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert __import__("re").search(message, err), err


def test_a_corner_in_a_waypoint_file_names_the_point(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    points = tmp_path / "corner.csv"
    points.write_text("x,y\n0,0\n1,0\n2,0\n2,1\n2,2\n")
    status = main(["follow", "four-mecanum-trailer", "--waypoints", str(points), "--speed",
                   "0.3", "-o", str(tmp_path / "x.csv")])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 2 and "corner of 90 deg at point 3 (2, 0)" in err
    points.write_text("x,z\n0,0\n")
    assert main(["follow", "four-mecanum-trailer", "--waypoints", str(points), "--speed", "1",
                 "-o", str(tmp_path / "x.csv")]) == 2  # fmt: skip
    assert "line 1" in capsys.readouterr().err


def test_follow_says_what_it_did_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x.csv")
    path = ["--path", "x_S=0.3*t", "--path", "y_S=0.5*sin(0.4*t)"]
    assert main(["follow", "four-mecanum-trailer", *path, "--t-end", "4", "-o", out]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and len(captured.out.strip().splitlines()) == 1
    line = captured.out
    assert line.startswith("follow: exact plan, 401 samples over 4 s; flat: an omnidirectional")
    assert "largest |alpha| 0 rad (limit 1.4 rad)" in line
    assert re.search(r"largest \|phi\d_dot\| [\d.]+ rad/s", line)
    assert "the followed point ends 0 m from its reference" in line
    # closed loop, not flat, a limit given
    back = ["--path", "x_S=-0.2*t", "--path", "y_S=0", "--reverse", "--initial", "y_C=0.2",
            "--feedback", "--hitch-limit", "1", "--t-end", "20"]  # fmt: skip
    assert main(["follow", "differential-trailer", *back, "-o", out]) == 0
    line = capsys.readouterr().out
    assert line.startswith("follow: closed loop (LQR), 2001 samples over 20 s; not flat: hitch")
    assert "(limit 1 rad)" in line
    end = float(re.search(r"ends ([\d.e+-]+) m from its reference", line).group(1))  # type: ignore[union-attr]
    header, values = _read(tmp_path / "x.csv")
    last = dict(zip(header, values[-1], strict=True))
    distance = math.hypot(last["x_S"] - last["x_ref"], last["y_S"] - last["y_ref"])
    assert 0 < end < 0.01 and end == pytest.approx(distance, rel=1e-2)


def test_a_t_end_short_of_the_waypoints_is_noted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    points = tmp_path / "line.csv"
    points.write_text("x,y\n0,0\n1,0\n2,0\n3,0\n")
    args = ["follow", "differential-trailer", "--waypoints", str(points), "--speed", "0.25",
            "-o", str(tmp_path / "x.csv")]  # fmt: skip
    assert main([*args, "--t-end", "4"]) == 0
    err = capsys.readouterr().err
    assert err.strip() == (
        "note: t_end 4 s ends the path before its last waypoint (12 s at 0.25 m/s): the "
        "followed point stops 2 m short of it"
    )
    assert main(args) == 0 and capsys.readouterr().err == ""


def test_hitch_limit_none_switches_the_default_off(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x.csv")
    u_turn = ["--path", "x_S=sin(0.2*t)", "--path", "y_S=0.05*sin(0.4*t)"]  # folds the train
    assert main(["follow", "differential-trailer", *u_turn, "-o", out]) == 2
    assert "exceeds 1.4 rad" in capsys.readouterr().err
    assert (
        main(["follow", "differential-trailer", *u_turn, "--hitch-limit", "none", "-o", out]) == 0
    )
    assert "(no limit)" in capsys.readouterr().out
