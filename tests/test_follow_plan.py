"""``follow --plan``: a plan table tracked from an offset in closed loop, the executed run
checked against the map by its swept area (issue 22, item 5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.io.readback import read_table
from mecatrail.planning.plan import plan

MAP = """format = 1
[walls]
polygon = [[0, 0], [3.2, 0], [3.2, 1.2], [0, 1.2]]
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("followplan")
    hall = root / "hall.toml"
    hall.write_text(MAP)
    table = root / "plan.csv"
    planned = plan("four-mecanum-trailer", hall, (0.4, 0.6, 0.0), (2.3, 0.7, 0.0),
                   time_limit=20.0, dt=0.05)  # fmt: skip
    planned.to_csv(table)
    return hall, table


def test_a_plan_tracked_from_an_offset_keeps_to_the_map(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    hall, table = files
    out = tmp_path / "run.csv"
    argv = ["follow", "four-mecanum-trailer", "--plan", str(table), "--feedback", "--initial",
            "y_C=0.64", "--map", str(hall), "--clearance", "0.05", "-o", str(out)]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    line = capsys.readouterr().out
    assert "closed loop" in line and "smallest clearance on the map" in line
    run = read_table(out, "four-mecanum-trailer").trajectory
    planned = read_table(table, "four-mecanum-trailer").trajectory
    assert run["y_C"][0] == pytest.approx(0.64)  # it did start off the plan
    end = np.hypot(run["x_S"][-1] - planned["x_S"][-1], run["y_S"][-1] - planned["y_S"][-1])
    assert end < 0.01


def test_a_run_that_comes_too_close_is_refused(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    hall, table = files
    argv = ["follow", "four-mecanum-trailer", "--plan", str(table), "--feedback", "--map",
            str(hall), "--clearance", "0.45", "-o", str(tmp_path / "r.csv")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "map: the executed run's body" in err and "walls" in err
