"""The paper's figures, the top view and the animation produce their files."""

from __future__ import annotations

import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest
from PIL import Image

from mecatrail.core.errors import MecatrailError
from mecatrail.present.animation import animate, frame_indices
from mecatrail.present.figures import FIGURES, write_figures
from mecatrail.present.plotting import label, unit
from mecatrail.simulation.simulator import simulate


@pytest.fixture(scope="module")
def short():  # type: ignore[no-untyped-def]
    return simulate("four-mecanum-trailer", t_end=2.0, dt=0.1)


def test_paper_figures_are_written(tmp_path: Path) -> None:
    written = write_figures(tmp_path / "figs", formats=("png",), dpi=30, dt=0.1)
    assert [p.stem for p in written] == [f.name for f in FIGURES]
    assert {f.name[:5] for f in FIGURES} >= {f"fig{n:02d}" for n in range(4, 11)} | {"top-t"}
    for path in written:
        with Image.open(path) as image:
            assert image.format == "PNG" and min(image.size) > 50


def test_pdf_is_written(tmp_path: Path) -> None:
    (path,) = write_figures(tmp_path, formats=("pdf",), dt=0.5, names=["fig04-alpha"])
    assert path.read_bytes().startswith(b"%PDF")


def test_unknown_figure_and_format_are_refused(tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="did you mean 'fig04-alpha'"):
        write_figures(tmp_path, names=["fig4-alpha"])
    with pytest.raises(MecatrailError, match="format"):
        write_figures(tmp_path, formats=("docx",))


def test_labels_and_units(short) -> None:  # type: ignore[no-untyped-def]
    assert label("theta1_dot") == r"$\dot{\theta}_{1}$"
    assert label("x_S") == "$x_{S}$"
    assert label("psi") == r"$\psi$"
    assert label("phi2") == r"$\varphi_{2}$"
    assert [unit(short, n) for n in ("x_C", "x_S_dot", "alpha", "phi1_dot")] == [
        "m",
        "m/s",
        "rad",
        "rad/s",
    ]


def test_trajectory_plot(short) -> None:  # type: ignore[no-untyped-def]
    ax = short.plot(["theta1_dot", "theta2_dot"])
    assert ax.get_xlabel() == "$t$ [s]"
    assert ax.get_ylabel().endswith("[rad/s]")
    assert len(ax.get_lines()) == 2
    plt.close(ax.figure)


def test_animation_gif(tmp_path: Path, short) -> None:  # type: ignore[no-untyped-def]
    path = animate(short, tmp_path / "train.gif", fps=4, max_frames=5, dpi=30)
    with Image.open(path) as image:
        assert image.format == "GIF"
        assert image.n_frames == len(frame_indices(short, 4, 1.0, 5)) == 5


def test_frame_indices(short) -> None:  # type: ignore[no-untyped-def]
    indices = frame_indices(short, fps=10, speed=1.0, max_frames=400)
    assert indices[0] == 0 and indices[-1] == short.t.size - 1
    assert len(frame_indices(short, fps=10, speed=1.0, max_frames=3)) == 3


def test_animation_formats(tmp_path: Path, short) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(MecatrailError, match=r"\.gif or \.mp4"):
        animate(short, tmp_path / "train.avi")
    if shutil.which("ffmpeg") is None:
        with pytest.raises(MecatrailError, match="ffmpeg"):
            animate(short, tmp_path / "train.mp4")
    else:  # pragma: no cover - depends on the machine
        path = animate(short, tmp_path / "train.mp4", fps=4, max_frames=4, dpi=30)
        assert path.stat().st_size > 0
