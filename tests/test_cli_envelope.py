"""``mecatrail envelope``: the figures of a run from its table, on a map, as text, JSON and a
figure; and every bad input (a malformed map of each kind, a missing table, wrong suffixes)
gives exit status 2 and one line on stderr, no traceback."""

from __future__ import annotations

import json
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from PIL import Image

from mecatrail.cli import main
from mecatrail.io.readback import read_table
from mecatrail.world.envelope import envelope
from mecatrail.world.maps import read_map

MAP = """format = 1
[[obstacles]]
name = "rack A"
polygon = [[1.5, -1.0], [3.0, -1.0], [3.0, -0.4], [1.5, -0.4]]
[walls]
polygon = [[-3.0, -3.0], [6.0, -3.0], [6.0, 6.0], [-3.0, 6.0]]
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("envelope")
    table = folder / "run.csv"
    assert main(["simulate", "four-mecanum-trailer", "--t-end", "3", "--dt", "0.05",
                 "--output", str(table)]) == 0  # fmt: skip
    (folder / "hall.toml").write_text(MAP)
    return table


def test_envelope_prints_and_writes_what_the_api_gives(
    run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    hall = run.parent / "hall.toml"
    out, plot = tmp_path / "r.json", tmp_path / "swept.png"
    assert main(["envelope", str(run), "--map", str(hall), "--output", str(out),
                 "--plot", str(plot)]) == 0  # fmt: skip
    text = capsys.readouterr().out
    expected = envelope(read_table(run).trajectory, read_map(hall))
    data = json.loads(out.read_text())
    assert data["area"] == pytest.approx(expected.area, rel=1e-12)
    assert data["clearance"] == pytest.approx(expected.clearance, rel=1e-12)
    assert data["obstacle"] == "rack A" and data["body"] in ("C", "S")
    assert data["off_tracking"]["C"] == 0.0
    assert f"corridor: {expected.corridor:.6g} m" in text
    assert "rack A" in text
    with Image.open(plot) as image:
        pixels = np.asarray(image.convert("L"))
    assert pixels.shape[0] > 200 and pixels.std() > 10  # something was drawn


def _bad_maps(folder: Path) -> dict[str, Path]:
    Image.fromarray(np.full((4, 4), 254, dtype=np.uint8)).save(folder / "ok.pgm")
    (folder / "nores.yaml").write_text("image: ok.pgm\n")
    (folder / "noimage.yaml").write_text("image: gone.png\nresolution: 0.05\n")
    (folder / "open.toml").write_text("format = 1\n[[obstacles]]\npolygon = [[0, 0], [1, 0]]\n")
    (folder / "cross.toml").write_text(
        "format = 1\n[[obstacles]]\npolygon = [[0, 0], [1, 1], [1, 0], [0, 1]]\n"
    )
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1)])
    doc.saveas(folder / "open.dxf")
    return {
        "yaml without resolution": folder / "nores.yaml",
        "image that does not exist": folder / "noimage.yaml",
        "unclosed polygon": folder / "open.toml",
        "self-intersecting polygon": folder / "cross.toml",
        "dxf without closed polylines": folder / "open.dxf",
    }


CASES = [
    ("yaml without resolution", [], "resolution: missing required key"),
    ("image that does not exist", [], "does not exist"),
    ("unclosed polygon", [], "closed polygon"),
    ("self-intersecting polygon", [], "Self-intersection"),
    ("dxf without closed polylines", [], "no closed polyline"),
    ("dxf without closed polylines", ["--layers", "RACKS"], "no layer 'RACKS'"),
    (None, ["--output", "r.csv"], "must end in .json"),
    (None, ["--plot", "f.gif"], "must end in .png"),
    (None, ["--layers", "A"], "give --map"),
    ("missing table", [], "missing.csv"),
    ("missing map", [], "no such file"),
]


@pytest.mark.parametrize(("kind", "extra", "words"), CASES, ids=[f"{c[0]} {c[1]}" for c in CASES])
def test_bad_input_exit_2_one_line(
    run: Path, tmp_path: Path, kind: str | None, extra: list[str], words: str,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    maps = _bad_maps(tmp_path)
    table = str(run)
    argv = ["envelope", table, *extra]
    if kind == "missing table":
        argv = ["envelope", str(tmp_path / "missing.csv")]
    elif kind == "missing map":
        argv = ["envelope", table, "--map", str(tmp_path / "nowhere.toml")]
    elif kind is not None:
        argv = ["envelope", table, "--map", str(maps[kind]), *extra]
    capsys.readouterr()
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], captured.err
    assert "Traceback" not in captured.err
