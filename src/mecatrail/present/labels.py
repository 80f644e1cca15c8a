"""Labels of a top view that cover nothing: each time label (``t = 3.35 s``) goes beside its
body where it overlaps no body outline, no path, no legend and no other label, inside the
axes (so never over a tick label).

The place is chosen when the figure is drawn (:class:`TimeLabels` is an artist), so it is
right for the figure's final layout, whatever ``tight_layout`` or the caller did after the
top view was drawn. Candidates are points on circles of a few radii around the body's
reference point, in 16 directions; the first choice is the fewest things covered, then
inside the axes, then the nearest circle, then the direction nearest the preferred one
(away from the middle of the path).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes._base import _AxesBase
from matplotlib.backend_bases import RendererBase
from matplotlib.figure import Figure, SubFigure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.path import Path
from matplotlib.text import Text

#: Radii of the candidate circles, in units of the body's reach.
RADII = (1.25, 1.7, 2.3, 3.1, 4.2)
DIRECTIONS = 16
PAD = 2.0  # px of free space around a label


class TimeLabels(Artist):
    """Text labels placed at draw time where they cover nothing (module docstring).

    Parameters
    ----------
    anchors
        Each label's body position ``(x, y)`` [m].
    texts
        The labels.
    preferred
        Each label's preferred direction ``(dx, dy)`` from its anchor.
    reach
        How far a body's drawing reaches from its anchor [m]; the radii scale with it.
    """

    def __init__(
        self,
        anchors: Sequence[tuple[float, float]],
        texts: Sequence[str],
        preferred: Sequence[tuple[float, float]],
        reach: float,
    ) -> None:
        super().__init__()
        self.anchors = [(float(x), float(y)) for x, y in anchors]
        self.preferred = [math.atan2(dy, dx) for dx, dy in preferred]
        self.reach = float(reach)
        self.texts = [Text(0.0, 0.0, s, ha="center", va="center", fontsize=8, color="0.3")
                      for s in texts]  # fmt: skip
        self.set_zorder(8)

    def set_figure(self, fig: Figure | SubFigure) -> None:
        super().set_figure(fig)
        for text in self.texts:
            text.set_figure(fig)

    def draw(self, renderer: RendererBase) -> None:
        ax = self.axes
        if not self.get_visible() or ax is None:
            return
        frame = ax.get_window_extent(renderer)
        points, outlines = _obstacles(ax, renderer)
        placed = np.empty((0, 4))
        origin = ax.transData.transform((0.0, 0.0))
        per_metre = float(np.hypot(*(ax.transData.transform((1.0, 0.0)) - origin)))
        angles = 2 * np.pi * np.arange(DIRECTIONS) / DIRECTIONS
        unit = np.column_stack([np.cos(angles), np.sin(angles)])
        rank = np.repeat(np.arange(len(RADII)), DIRECTIONS)
        steps = np.vstack([r * self.reach * per_metre * unit for r in RADII])
        for text, anchor, preferred in zip(self.texts, self.anchors, self.preferred, strict=True):
            text.set_transform(ax.transData)
            text.set_position(anchor)
            extent = text.get_window_extent(renderer)
            half = np.array([extent.width / 2 + PAD, extent.height / 2 + PAD])
            centres = ax.transData.transform(anchor) + steps
            boxes = np.hstack([centres - half, centres + half])  # x0, y0, x1, y1
            covered = _count_inside(points, boxes) + _overlaps(boxes, placed)
            for outline in outlines:  # a box wholly inside a body's outline
                covered += outline.contains_points(centres)
            inside = (
                (boxes[:, 0] >= frame.x0) & (boxes[:, 2] <= frame.x1)
                & (boxes[:, 1] >= frame.y0) & (boxes[:, 3] <= frame.y1)
            )  # fmt: skip
            turn = np.abs(np.remainder(np.tile(angles, len(RADII)) - preferred + np.pi, 2 * np.pi)
                          - np.pi)  # fmt: skip
            best = np.lexsort((turn, rank, ~inside, covered))[0]
            text.set_position(tuple(ax.transData.inverted().transform(centres[best])))
            text.draw(renderer)
            placed = np.vstack([placed, boxes[best]])
        self.stale = False


def _dense(vertices: np.ndarray, closed: bool, spacing: float = 2.0) -> np.ndarray:
    """Points along the polyline (or closed outline) ``vertices`` at most ``spacing`` px
    apart, so that a box that a segment crosses holds one of them."""
    if len(vertices) < 2:
        return vertices
    ends = np.vstack([vertices, vertices[:1]]) if closed else vertices
    a, b = ends[:-1], ends[1:]
    length = np.hypot(*(b - a).T)
    good = np.isfinite(length)
    a, b, length = a[good], b[good], length[good]
    count = np.maximum(np.ceil(length / spacing).astype(int), 1)
    share = np.concatenate([np.arange(n) / n for n in count]) if len(count) else np.empty(0)
    start = np.repeat(a, count, axis=0)
    return np.vstack([start + share[:, None] * (np.repeat(b, count, axis=0) - start), ends[-1:]])


def _obstacles(ax: _AxesBase, renderer: RendererBase) -> tuple[np.ndarray, list[Path]]:
    """What a label must not cover, in display coordinates: points along every outline,
    line and the legend's frame, and the outlines themselves (filled paths)."""
    points: list[np.ndarray] = [np.empty((0, 2))]
    outlines: list[Path] = []
    for patch in ax.patches:
        if isinstance(patch, Patch) and patch.get_visible():
            path = patch.get_transform().transform_path(patch.get_path())
            points.append(_dense(np.asarray(path.vertices), closed=True))
            outlines.append(path)
    for line in ax.lines:
        if isinstance(line, Line2D) and line.get_visible() and np.size(line.get_xdata()):
            path = line.get_transform().transform_path(line.get_path())
            markers = line.get_linestyle() in ("None", "none", "", " ")
            vertices = np.asarray(path.vertices)
            points.append(vertices if markers else _dense(vertices, closed=False))
    legend = ax.get_legend()
    if isinstance(legend, Legend) and legend.get_visible():
        box = legend.get_window_extent(renderer)
        corners = np.array([[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1]])
        points.append(_dense(corners, closed=True))
        outlines.append(Path(corners))
    return np.vstack(points), outlines


def _count_inside(points: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """How many of ``points`` lie inside each box ``(x0, y0, x1, y1)``."""
    x, y = points[:, 0], points[:, 1]
    return np.array([np.count_nonzero((x > b[0]) & (x < b[2]) & (y > b[1]) & (y < b[3]))
                     for b in boxes])  # fmt: skip


def _overlaps(boxes: np.ndarray, placed: np.ndarray) -> np.ndarray:
    """How many of the ``placed`` boxes each of ``boxes`` overlaps."""
    if not len(placed):
        return np.zeros(len(boxes), dtype=int)
    a, b = boxes[:, None, :], placed[None, :, :]
    return np.sum(
        (a[..., 0] < b[..., 2]) & (b[..., 0] < a[..., 2])
        & (a[..., 1] < b[..., 3]) & (b[..., 1] < a[..., 3]), axis=1,
    )  # fmt: skip
