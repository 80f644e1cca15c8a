"""The figure of a swept path: the area the run sweeps over the map, the train at a few
instants, and where it comes closest to an obstacle (:func:`mecatrail.world.envelope`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matplotlib.axes import Axes

from mecatrail.present.topview import plot_top_view
from mecatrail.simulation.trajectory import Trajectory

if TYPE_CHECKING:
    from mecatrail.world.envelope import Envelope
    from mecatrail.world.maps import WorldMap

__all__ = ["SWEPT", "plot_envelope"]

#: The colour of the swept area.
SWEPT = "#3a86ff"


def plot_envelope(
    trajectory: Trajectory,
    envelope: Envelope,
    map: WorldMap | None = None,
    ax: Axes | None = None,
    snapshots: int = 4,
) -> Axes:
    """The swept area of ``envelope`` (filled) under the top view of ``trajectory`` with
    ``snapshots`` instants, over the ``map``'s obstacles and walls, with the point of the
    smallest clearance marked and its figures in the title; the view holds the swept area
    and, with a map, the obstacles within 15 % of its size (at least 0.5 m) around it.

    Parameters
    ----------
    trajectory
        The run the envelope was computed from.
    envelope
        Its swept path (:func:`mecatrail.world.envelope.envelope`).
    map
        The map to draw beneath, or ``None``.
    ax
        The axes to draw on (default: a new figure's).
    snapshots
        How many instants of the train to draw.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    import matplotlib.pyplot as plt

    from mecatrail.present.mapview import draw_region

    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 6.0))
    draw_region(ax, envelope.swept, SWEPT, label="swept area")
    plot_top_view(trajectory, ax, snapshots=snapshots, map=map)
    x0, y0, x1, y1 = envelope.swept.bounds
    size = max(x1 - x0, y1 - y0)
    margin = 0.05 * size if map is None else max(0.15 * size, 0.5)  # the obstacles nearby
    (a, b), (c, d) = ax.get_xlim(), ax.get_ylim()
    ax.set_xlim(min(a, x0 - margin), max(b, x1 + margin))
    ax.set_ylim(min(c, y0 - margin), max(d, y1 + margin))
    title = f"swept area {envelope.area:.3g} m², corridor {envelope.corridor:.3g} m"
    if envelope.clearance is not None and envelope.where is not None:
        t, (px, py) = envelope.where
        hit = envelope.clearance == 0.0
        ax.plot([px], [py], "x", color="#d1495b", ms=9, mew=2.2, zorder=9,
                label="collision" if hit else "closest obstacle point")  # fmt: skip
        title += (
            f"\n{'collision' if hit else f'clearance {envelope.clearance:.3g} m'}: "
            f"{envelope.body} and {envelope.obstacle} at t = {t:.3g} s"
        )
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0.0)
    return ax
