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
from matplotlib.transforms import Bbox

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
        shapes = _obstacles(ax, renderer)
        placed: list[Bbox] = []
        origin = ax.transData.transform((0.0, 0.0))
        per_metre = float(np.hypot(*(ax.transData.transform((1.0, 0.0)) - origin)))
        for text, anchor, preferred in zip(self.texts, self.anchors, self.preferred, strict=True):
            text.set_transform(ax.transData)
            text.set_position(anchor)
            extent = text.get_window_extent(renderer)
            half = np.array([extent.width / 2 + PAD, extent.height / 2 + PAD])
            centre = ax.transData.transform(anchor)
            best: tuple[tuple[float, ...], np.ndarray] | None = None
            for rank, radius in enumerate(RADII):
                for k in range(DIRECTIONS):
                    angle = 2 * math.pi * k / DIRECTIONS
                    point = centre + radius * self.reach * per_metre * np.array(
                        [math.cos(angle), math.sin(angle)]
                    )
                    box = Bbox([point - half, point + half])
                    inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and (
                        frame.y0 <= box.y0 and box.y1 <= frame.y1
                    )
                    covered = sum(_hits(shape, box) for shape in shapes)
                    covered += sum(box.overlaps(other) for other in placed)
                    turn = abs(math.remainder(angle - preferred, 2 * math.pi))
                    key = (float(covered), float(not inside), float(rank), turn)
                    if best is None or key < best[0]:
                        best = (key, point)
            assert best is not None
            point = best[1]
            text.set_position(tuple(ax.transData.inverted().transform(point)))
            text.draw(renderer)
            placed.append(Bbox([point - half, point + half]))
        self.stale = False


def _obstacles(ax: _AxesBase, renderer: RendererBase) -> list[tuple[str, object]]:
    """What a label must not cover, in display coordinates: each outline (a filled path),
    each line (its path, or its points for markers only), the legend (a box)."""
    shapes: list[tuple[str, object]] = []
    for patch in ax.patches:
        if isinstance(patch, Patch) and patch.get_visible():
            path = patch.get_transform().transform_path(patch.get_path())
            shapes.append(("filled", path))
    for line in ax.lines:
        if isinstance(line, Line2D) and line.get_visible() and np.size(line.get_xdata()):
            path = line.get_transform().transform_path(line.get_path())
            kind = "points" if line.get_linestyle() in ("None", "none", "", " ") else "line"
            shapes.append((kind, path))
    legend = ax.get_legend()
    if isinstance(legend, Legend) and legend.get_visible():
        shapes.append(("box", legend.get_window_extent(renderer)))
    return shapes


def _hits(shape: tuple[str, object], box: Bbox) -> bool:
    kind, what = shape
    if kind == "box":
        assert isinstance(what, Bbox)
        return bool(box.overlaps(what))
    assert isinstance(what, Path)
    vertices = np.asarray(what.vertices)
    if vertices.size and box.count_contains(vertices) > 0:
        return True
    if kind == "points":
        return False
    return bool(what.intersects_bbox(box, filled=kind == "filled"))
