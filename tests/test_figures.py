"""The paper's figures, the top view and the animation: their files, and what they show
(pixels of the drawn curves, bodies, paths and reference; labels and legends that cover
nothing)."""

from __future__ import annotations

import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from matplotlib.transforms import Bbox
from PIL import Image

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.io.readback import Table, read_table
from mecatrail.present.animation import animate, animation_figure, frame_indices
from mecatrail.present.figures import FIGURES, draw, write_figures
from mecatrail.present.figures import Figure as Figure_
from mecatrail.present.plotting import body_color, label, style, unit
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory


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


# --- what the figures show: pixels, not file formats ------------------------------------------


def _image(fig: Figure) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)  # type: ignore[attr-defined]


def _pixels(ax: Axes, x: np.ndarray, y: np.ndarray, height: int) -> np.ndarray:
    """Image (row, column) of data points (x, y) of ``ax``."""
    xy = ax.transData.transform(np.column_stack([x, y]))
    return np.column_stack([height - xy[:, 1], xy[:, 0]]).round().astype(int)


def _found(
    image: np.ndarray, at: np.ndarray, colour: np.ndarray, near: int = 2, within: int = 45
) -> float:
    """The fraction of the points ``at`` with a pixel of ``colour`` (``within`` in the sum
    of the three channels' differences) within ``near`` pixels."""
    hits = 0
    for r, c in at:
        patch = image[max(r - near, 0) : r + near + 1, max(c - near, 0) : c + near + 1]
        hits += bool((np.abs(patch - colour).sum(axis=2) < within).any())
    return hits / len(at)


def _rgb(colour: str) -> np.ndarray:
    return (np.array(to_rgb(colour)) * 255).round()


def test_a_time_plot_draws_its_curve_where_the_values_are() -> None:
    """Fig. 4 (alpha of the two-wheel train): the curve's colour is at the pixel of each
    sample (t, alpha(t)); at (t, -alpha(t)) it is not (a wrong figure fails)."""
    traj = simulate("two-mecanum-trailer", dt=0.1)
    (figure,) = (f for f in FIGURES if f.name == "fig04-alpha")
    fig = draw(figure, traj)
    ax = fig.axes[0]
    image = _image(fig)
    colour = _rgb(ax.get_lines()[0].get_color())
    on = _pixels(ax, traj.t, traj["alpha"], image.shape[0])
    assert _found(image, on, colour) > 0.97
    mirrored = _pixels(ax, traj.t, -traj["alpha"], image.shape[0])
    assert _found(image, mirrored, colour) < 0.2
    plt.close(fig)


def _top(traj: Trajectory, reference: tuple[np.ndarray, np.ndarray] | None = None) -> Figure:
    return draw(Figure_("top-x", "", (), "top"), traj, reference)


def test_the_top_view_draws_each_body_and_path_where_they_are() -> None:
    """Top view of Figs. 8-10's run: each body's centre dot (its colour) at its position at
    each of the four snapshots, each path's colour along its samples; not where the train
    is not (the same points mirrored in y about the run's middle)."""
    traj = simulate("four-mecanum-trailer", dt=0.05)
    fig = _top(traj)
    ax = fig.axes[0]
    image = _image(fig)
    snapshots = np.unique(np.linspace(0, traj.t.size - 1, 4).round().astype(int))
    for k, body in enumerate(traj.train.bodies):
        x, y = traj[body.position[0]], traj[body.position[1]]
        colour = _rgb(body_color(k))
        dots = _pixels(ax, x[snapshots], y[snapshots], image.shape[0])
        assert _found(image, dots, colour, near=1) == 1.0, body.name
        assert _found(image, _pixels(ax, x, y, image.shape[0]), colour) > 0.8, body.name
        away = _pixels(ax, x, 2 * y.mean() - y + 0.6, image.shape[0])
        assert _found(image, away, colour) < 0.1, body.name
    plt.close(fig)


def _follow_table(tmp_path: Path) -> Table:
    """An open-loop follow run 0.3 m beside its path (the robot starts off it): the
    reference is drawn where no body's path is."""
    out = tmp_path / "run.csv"
    args = ["follow", "differential-trailer", "--path", "x_S=0.2*t", "--path", "y_S=0",
            "--initial", "y_C=0.3", "--t-end", "6", "--dt", "0.05", "-o", str(out)]  # fmt: skip
    assert main(args) == 0
    return read_table(out)


def test_figures_and_animate_draw_the_reference_of_a_follow_table(tmp_path: Path) -> None:
    table = _follow_table(tmp_path)
    assert table.reference is not None
    x, y = table.reference
    black = np.zeros(3)
    with style():
        for make in (lambda r: _top(table.trajectory, r),
                     lambda r: animation_figure(table.trajectory, reference=r)[0]):  # fmt: skip
            for reference, expected in ((table.reference, True), (None, False)):
                fig = make(reference)
                ax = fig.axes[0]
                image = _image(fig)
                # thin black dashes: dark (anti-aliased) pixels where the reference is
                found = _found(image, _pixels(ax, x, y, image.shape[0]), black, 1, within=300)
                assert (found > 0.4) if expected else (found < 0.05), found
                plt.close(fig)


def test_the_animation_legend_and_clock_cover_no_path(short) -> None:  # type: ignore[no-untyped-def]
    with style():
        fig, update = animation_figure(short)
        update(short.t.size - 1)
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        ax = fig.axes[0]
        frame = ax.get_window_extent(renderer)
        legend = ax.get_legend()
        assert legend is not None and not legend.get_window_extent(renderer).overlaps(frame)
        clock = [t for t in (ax.title, ax._left_title, ax._right_title) if "s" in t.get_text()]
        assert clock and all(not t.get_window_extent(renderer).overlaps(frame) for t in clock)
        plt.close(fig)


def _covers(box: Bbox, outline: np.ndarray) -> bool:
    """Whether the box and the closed polygon ``outline`` (display coordinates) overlap: a
    vertex inside the other, or two edges crossing (plain geometry, here)."""
    corners = np.array([[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1]])
    if box.count_contains(outline) or MplPath(outline).contains_points(corners).any():
        return True

    def side(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
        return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    for i in range(len(outline)):
        p, q = outline[i], outline[(i + 1) % len(outline)]
        for j in range(4):
            r, s = corners[j], corners[(j + 1) % 4]
            if side(p, q, r) * side(p, q, s) < 0 and side(r, s, p) * side(r, s, q) < 0:
                return True
    return False


@pytest.mark.parametrize("name", ["top-two-mecanum-trailer", "top-four-mecanum-trailer"])
def test_time_labels_cover_no_body_and_stay_inside_the_axes(name: str) -> None:
    (figure,) = (f for f in FIGURES if f.name == name)
    fig = draw(figure, simulate(figure.preset, dt=0.05))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    ax = fig.axes[0]
    frame = ax.get_window_extent(renderer)
    labels = [t for a in ax.get_children() for t in [a, *getattr(a, "texts", [])]
              if isinstance(t, Text) and t.get_text().startswith("$t$ =")]  # fmt: skip
    outlines = [p.get_transform().transform(p.get_xy()) for p in ax.patches
                if isinstance(p, Polygon)]  # fmt: skip
    assert len(labels) == 4 and len(outlines) > 8
    for text in labels:
        box = text.get_window_extent(renderer)
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1, text.get_text()
        assert frame.y0 <= box.y0 and box.y1 <= frame.y1, text.get_text()
        assert not any(_covers(box, outline) for outline in outlines), text.get_text()
    plt.close(fig)


def test_a_coordinates_figure_puts_each_unit_on_its_own_axes(short) -> None:  # type: ignore[no-untyped-def]
    """``figures --trajectory``'s coordinates figure: positions [m] and angles [rad] on two
    axes, each labelled with its unit, never on one."""
    figure = Figure_("coordinates-run", "", ("x_C", "y_C", "psi", "alpha"), "Coordinates")
    fig = draw(figure, short)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert len(labels) == 2 and labels[0].endswith("[m]") and labels[1].endswith("[rad]")
    assert [len(ax.get_lines()) for ax in fig.axes] == [2, 2]
    plt.close(fig)


def test_without_the_planner_the_paper_figures_are_drawn_and_parking_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A base install (no OMPL, no Shapely) draws the paper's figures and skips the planned
    one with a note naming the extra; asked for by name, the planned one is refused so."""
    from mecatrail.core.errors import MecatrailError, MecatrailWarning
    from mecatrail.present import figures

    monkeypatch.setattr(figures, "planning_installed", lambda: False)
    monkeypatch.setattr(figures, "FIGURES", tuple(
        f for f in figures.FIGURES if f.name == "top-reverse-parking"))  # fmt: skip
    with pytest.warns(MecatrailWarning, match=r"skipped.*mecatrail\[planning\]"):
        assert figures.write_figures(tmp_path, formats=("png",)) == []
    with pytest.raises(MecatrailError, match=r"pip install 'mecatrail\[planning\]'"):
        figures.write_figures(tmp_path, formats=("png",), names=["top-reverse-parking"])
