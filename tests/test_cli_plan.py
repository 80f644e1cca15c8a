"""``mecatrail plan``: a table ``follow`` can read, one line of report, nothing from OMPL;
every bad input exit 2 with one line."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from mecatrail.cli import main

MAP = """format = 1
[walls]
polygon = [[0, 0], [3, 0], [3, 1.2], [1.2, 1.2], [1.2, 3], [0, 3]]
"""
ARGS = ["--start", "0.6,2.5,-pi/2", "--goal", "2.2,0.6,0", "--time-limit", "20"]


@pytest.fixture
def hall(tmp_path: Path) -> Path:
    path = tmp_path / "L.toml"
    path.write_text(MAP)
    return path


def test_a_plan_prints_one_line_and_nothing_from_ompl(hall: Path, tmp_path: Path) -> None:
    out = tmp_path / "plan.csv"
    env = dict(os.environ)
    done = subprocess.run(
        [sys.executable, "-m", "mecatrail.cli", "plan", "four-mecanum-trailer", "--map",
         str(hall), *ARGS, "--output", str(out)],
        capture_output=True, text=True, env=env, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no reference-leak report of the bindings
    lines = done.stdout.splitlines()
    assert len(lines) == 1 and lines[0].startswith("plan: plan, ")
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "t" and header[-2:] == ["x_ref", "y_ref"]


@pytest.mark.parametrize(
    ("change", "message"),
    [({"--start": "0.6,2.5"}, "--start: '0.6,2.5' is not X,Y,HEADING"),
     ({"--goal": "7,0.6,0"}, "goal: (7, 0.6) is outside the map"),
     ({"--goal": "-0.5,0.6,0"}, "goal: (-0.5, 0.6) is outside the map"),  # not an option
     ({"--start": "-.5,0.6,0"}, "start: (-0.5, 0.6) is outside the map"),
     ({"--goal": "2.9,0.6,0"}, "goal: body C collides with walls"),
     ({"--time-limit": "0"}, "time_limit: 0 must be a number > 0"),
     ({"--clearance": "x"}, "--clearance"),
     ({"--seed": "one"}, "--seed: 'one' is not an integer")],
)  # fmt: skip
def test_bad_input_exits_2_with_one_line(
    hall: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], change: dict, message: str
) -> None:
    options = dict(zip(ARGS[0::2], ARGS[1::2], strict=True)) | change
    argv = ["plan", "four-mecanum-trailer", "--map", str(hall), "--output",
            str(tmp_path / "p.csv")] + [x for kv in options.items() for x in kv]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_a_missing_map_and_no_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "four-mecanum-trailer", "--map", str(tmp_path / "none.yaml"), *ARGS,
                 "-o", str(tmp_path / "p.csv")]) == 2  # fmt: skip
    assert "--map: " in capsys.readouterr().err
    assert main(["plan", "four-mecanum-trailer", "--map", "x.toml", *ARGS]) == 2
    assert "give --output" in capsys.readouterr().err


def test_the_line_counts_crab_turns_apart_from_rigid_pivots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the closed bay of test_plan_crab (1.4 m by 1.3 m): the half-turn is one crab turn, no
    # rigid pivot (the rigid one does not fit), and the line says so
    bay = tmp_path / "bay.toml"
    bay.write_text("format = 1\n[walls]\npolygon = [[0, 0], [1.4, 0], [1.4, 1.3], [0, 1.3]]\n")
    argv = ["plan", "four-mecanum-trailer", "--map", str(bay), "--start", "0.7,0.65,0",
            "--goal", "0.7,0.65,pi", "--clearance", "0.05", "--wheel-limit", "12",
            "--seed", "1", "--time-limit", "20", "--output", str(tmp_path / "p.csv")]  # fmt: skip
    assert main(argv) == 0
    line = capsys.readouterr().out
    assert "0 edges, 0 pivots, 1 crab turns, 0 direction switches" in line


def test_following_a_plan_with_a_crab_turn_prints_no_empty_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # a plan table read back carries no flatness sentence: the line leaves the field out
    # (it printed "s; ; largest"); the run ends on its reference and keeps off the walls
    bay = tmp_path / "bay.toml"
    bay.write_text("format = 1\n[walls]\npolygon = [[0, 0], [1.4, 0], [1.4, 1.3], [0, 1.3]]\n")
    table = tmp_path / "p.csv"
    assert main(["plan", "four-mecanum-trailer", "--map", str(bay), "--start", "0.7,0.65,0",
                 "--goal", "0.7,0.65,pi", "--clearance", "0.05", "--wheel-limit", "12",
                 "--seed", "1", "--output", str(table)]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["follow", "four-mecanum-trailer", "--plan", str(table), "--map", str(bay),
                 "--clearance", "0.05", "--wheel-limit", "12", "--feedback",
                 "--output", str(tmp_path / "run.csv")]) == 0  # fmt: skip
    line = capsys.readouterr().out.strip()
    # where the lead turns in place the linearization is not stabilizable: those gains are
    # held, and the line says how many (the search stages share the time left, so the plan,
    # and with it that count, may differ on a loaded machine)
    head = r"follow: closed loop \(LQR(, \d+ of \d+ Riccati solves failed \(gain held\))?\), "
    assert re.match(head, line) and "; ;" not in line and ", ," not in line
    assert "s; largest |alpha|" in line
