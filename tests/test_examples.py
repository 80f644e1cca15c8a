"""Every example train file analyses and simulates from the CLI, and its motion keeps every
original wheel and hitch constraint (residuals below 1e-8)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from constraint_check import residuals
from mecatrail.cli import main
from mecatrail.io.trainfile import read
from mecatrail.simulation.simulator import simulate

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.toml"))


def test_there_are_examples_beyond_the_paper() -> None:
    names = {path.stem for path in EXAMPLES}
    assert {"four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer"} <= names
    assert names - {"four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer",
                    "four-mecanum", "two-mecanum", "differential"}  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_analyses_and_simulates(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["analyze", str(path), "--json"]) == 0
    analysis = json.loads(capsys.readouterr().out)
    assert analysis["dof"] == len(analysis["coordinates"]) - analysis["equations"]
    assert analysis["integrals_found"] == analysis["holonomic"]
    assert main(["simulate", str(path), "--t-end", "1", "--dt", "0.5"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("t,") and len(lines) == 4
    trajectory = simulate(read(path), t_end=2.0, dt=0.1)
    rates, closure = residuals(trajectory)
    assert rates < 1e-8 and closure < 1e-8
