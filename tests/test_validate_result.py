"""``mt.validate`` returns a :class:`~mecatrail.validation.report.Validation`: a sequence of
comparisons (as the list it replaced) with ``.table()``, ``.to_json()`` and ``.plot()``.

* the JSON is the text ``mecatrail validate --output`` writes for the same run, and reads
  back to each comparison's ``to_dict``;
* the figures draw the runs' own numbers: each line of the path figure is a body's path in
  one of the two runs, the last panel of the time figure holds every deviation series;
  written into a folder they are PNG files of those names, as ``--plot`` writes them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mecatrail as mt
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError

NAME, MOTION, T_END, ROLLERS = "four-mecanum-trailer", "forward", 0.1, 4


@pytest.fixture(scope="module")
def result() -> mt.Validation:
    return mt.validate(NAME, MOTION, mt.PhysicsOptions(rollers=ROLLERS), t_end=T_END)


def test_it_is_the_sequence_of_comparisons(result: mt.Validation) -> None:
    assert len(result) == 1 and list(result) == [result[0]]
    assert result.comparison(MOTION) is result[0]
    assert result[0].motion.name == MOTION and result[0].contact.t[-1] == pytest.approx(T_END)
    assert result.table() == result[0].table()
    with pytest.raises(MecatrailError, match="no motion 'sideways' was run") as info:
        result.comparison("sideways")
    assert info.value.allowed == MOTION


def test_the_json_is_the_clis_report(
    result: mt.Validation, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = result.to_json(tmp_path / "api.json")
    assert (tmp_path / "api.json").read_text(encoding="utf-8") == text
    data = json.loads(text)
    assert data == json.loads(json.dumps({"comparisons": [result[0].to_dict()]}))
    assert data["comparisons"][0]["motion"]["name"] == MOTION
    argv = ["validate", NAME, "--motion", MOTION, "--rollers", str(ROLLERS), "--t-end",
            str(T_END), "--output", str(tmp_path / "cli.json")]  # fmt: skip
    assert main(argv) == 0
    assert (tmp_path / "cli.json").read_text(encoding="utf-8") == text
    assert result.table() in capsys.readouterr().out


def test_the_figures_draw_the_runs(result: mt.Validation, tmp_path: Path) -> None:
    comparison = result[0]
    drawn = result.plot()
    stem = f"{NAME}-{MOTION}"
    assert list(drawn) == [f"{stem}-path.png", f"{stem}-time.png"]
    lines = drawn[f"{stem}-path.png"].axes[0].get_lines()
    train = comparison.ideal.train
    assert len(lines) == 2 * len(train.bodies)
    for k, body in enumerate(train.bodies):
        x, y = body.position
        for line, run in zip(lines[2 * k : 2 * k + 2], (comparison.ideal, comparison.contact),
                             strict=True):  # fmt: skip
            np.testing.assert_array_equal(line.get_xdata(), run[x])
            np.testing.assert_array_equal(line.get_ydata(), run[y])
    panels = drawn[f"{stem}-time.png"].axes
    assert len(panels) == 1 + 1 + len(train.hitches)  # heading, hitch angles, deviations
    deviations = panels[-1].get_lines()
    assert [line.get_label() for line in deviations] == list(comparison.errors)
    for line, series in zip(deviations, comparison.errors.values(), strict=True):
        np.testing.assert_array_equal(line.get_ydata(), series)
    written = result.plot(tmp_path / "figs")
    assert list(written) == list(drawn)
    for name in written:
        assert (tmp_path / "figs" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_clis_plot_writes_the_same_files(tmp_path: Path) -> None:
    argv = ["validate", NAME, "--motion", MOTION, "--rollers", str(ROLLERS), "--t-end",
            str(T_END), "--plot", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f"{NAME}-{MOTION}-path.png",
        f"{NAME}-{MOTION}-time.png",
    ]
