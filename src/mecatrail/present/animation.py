"""A top-view animation of a trajectory: bodies, wheels and hitch rods moving, each body's
path traced behind it. GIF through Pillow; MP4 through ffmpeg where it is installed."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.artist import Artist
from matplotlib.figure import Figure

from mecatrail.core.errors import MecatrailError
from mecatrail.present.plotting import COLORS, TrainDrawing, body_names, extent, set_limits, style
from mecatrail.simulation.trajectory import Trajectory

if TYPE_CHECKING:
    from mecatrail.world.maps import WorldMap

_FORMATS = (".gif", ".mp4")


def frame_indices(trajectory: Trajectory, fps: int, speed: float, max_frames: int) -> np.ndarray:
    """Sample indices of the frames: one every ``speed / fps`` seconds of motion, at most
    ``max_frames`` (evenly spread), always including the first and the last sample."""
    t = trajectory.t
    duration = float(t[-1] - t[0])
    count = max(2, min(max_frames, math.floor(duration * fps / speed) + 1))
    targets = np.linspace(t[0], t[-1], count)
    indices = np.searchsorted(t, targets).clip(0, t.size - 1)
    return np.unique(indices)


def animate(
    trajectory: Trajectory,
    output: str | Path,
    *,
    fps: int = 20,
    speed: float = 1.0,
    max_frames: int = 400,
    dpi: int = 100,
    width: float = 6.0,
    reference: tuple[np.ndarray, np.ndarray] | None = None,
    map: WorldMap | None = None,
) -> Path:
    """Write a top-view animation of ``trajectory`` to ``output`` (``.gif`` or ``.mp4``).

    Parameters
    ----------
    trajectory
        The motion to show.
    output
        File name; the suffix chooses the writer (Pillow for GIF, ffmpeg for MP4).
    fps
        Frames per second of the file.
    speed
        Seconds of motion per second of animation.
    max_frames
        Upper bound on the number of frames (they are spread evenly when the bound bites).
    dpi, width
        Resolution and width [inches] of the frames.
    reference
        The reference path ``(x, y)`` [m] of a ``follow`` run, drawn dashed, or ``None``.
    map
        Obstacles and walls to draw beneath the train (:func:`mecatrail.world.read_map`).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    MecatrailError
        For another suffix, or MP4 without ffmpeg.
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation as mpl_animation

    path = Path(output)
    suffix = path.suffix.lower()
    if suffix not in _FORMATS:
        raise MecatrailError(
            f"animation output: {str(path)!r} must end in .gif or .mp4 (got {suffix or 'none'!r})"
        )
    if not (fps > 0 and speed > 0 and max_frames >= 2):
        raise MecatrailError("animation: fps and speed must be positive, max_frames at least 2")
    if suffix == ".mp4":
        if not mpl_animation.writers.is_available("ffmpeg"):
            raise MecatrailError(
                "animation output: writing .mp4 needs ffmpeg, which is not installed; "
                "write a .gif instead"
            )
        writer: mpl_animation.AbstractMovieWriter = mpl_animation.FFMpegWriter(fps=fps)
    else:
        writer = mpl_animation.PillowWriter(fps=fps)

    indices = frame_indices(trajectory, fps, speed, max_frames)
    with style():
        fig, update = animation_figure(trajectory, width, reference, map)
        movie = mpl_animation.FuncAnimation(
            fig, update, frames=[int(i) for i in indices], blit=False
        )
        path.parent.mkdir(parents=True, exist_ok=True)
        movie.save(str(path), writer=writer, dpi=dpi)
        plt.close(fig)
    return path


def animation_figure(
    trajectory: Trajectory,
    width: float = 6.0,
    reference: tuple[np.ndarray, np.ndarray] | None = None,
    map: WorldMap | None = None,
) -> tuple[Figure, Callable[[int], list[Artist]]]:
    """The figure of :func:`animate` and the function that moves it to a sample index.

    The legend and the clock sit outside the axes (the legend to the right, the clock in
    the title line), so that neither covers a path."""
    import matplotlib.pyplot as plt

    train = trajectory.train
    w, h = extent(trajectory, reference=reference)
    fig, ax = plt.subplots(figsize=(width + 2.2, width * min(h / w, 1.2) + 0.7))
    traces = []
    if map is not None:
        from mecatrail.present.mapview import draw_map

        draw_map(ax, map)
    if reference is not None:
        ax.plot(*reference, "k--", lw=1.0, label="reference", zorder=1)
    for k, (body, name) in enumerate(zip(train.bodies, body_names(train), strict=True)):
        x, y = trajectory[body.position[0]], trajectory[body.position[1]]
        ax.plot(x, y, color=COLORS[k % len(COLORS)], lw=0.8, alpha=0.15, zorder=1)
        traces.append(
            ax.plot([], [], color=COLORS[k % len(COLORS)], lw=1.4, label=f"path of {name}")[0]
        )
    drawing = TrainDrawing(ax, trajectory)
    set_limits(ax, trajectory, reference=reference)
    ax.set_xlabel("$X$ [m]")
    ax.set_ylabel("$Y$ [m]")
    ax.set_title(train.name or "train", loc="left")
    clock = ax.set_title("", loc="right", fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.tight_layout()

    def update(index: int) -> list[Artist]:
        for body, trace in zip(train.bodies, traces, strict=True):
            x, y = trajectory[body.position[0]], trajectory[body.position[1]]
            trace.set_data(x[: index + 1], y[: index + 1])
        clock.set_text(f"$t$ = {trajectory.t[index]:.2f} s")
        return [*drawing.update(index), *traces, clock]

    return fig, update
