"""Plots of quantities against time; labels and units from the name table.

The top view of a train lives in :mod:`mecatrail.present.topview` (re-exported here).
"""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.axes import Axes

from mecatrail.core import names
from mecatrail.core.symbols import DOT
from mecatrail.present.style import COLORS, STYLE, body_color, owner, style
from mecatrail.present.topview import (
    TrainDrawing,
    body_names,
    extent,
    plot_top_view,
    reach,
    set_limits,
    shapes,
)
from mecatrail.simulation.trajectory import Trajectory

__all__ = [
    "COLORS", "STYLE", "TrainDrawing", "body_color", "body_names", "extent", "label", "owner",
    "plot_top_view", "plot_trajectory", "reach", "set_limits", "shapes", "style", "unit",
]  # fmt: skip


def label(name: str) -> str:
    r"""The symbol of ``name`` in mathtext, from the name table: ``"theta1_dot"`` ->
    ``$\dot{\theta}_{1}$``, ``"x_S"`` -> ``$x_{S}$``, ``"psi"`` -> ``$\psi$``."""
    return names.label(name)


def unit(trajectory: Trajectory, name: str) -> str:
    """The SI unit of a coordinate or rate of ``trajectory``: m, m/s, rad, rad/s."""
    base = "m" if trajectory.is_linear(name) else "rad"
    return base + "/s" if name.endswith(DOT) else base


def plot_trajectory(
    trajectory: Trajectory, names: Sequence[str] | None = None, ax: Axes | None = None
) -> Axes:
    """Plot ``names`` (default: the coordinates) against time ``t`` [s] on ``ax``.

    The y label lists the symbols with their unit when all share one.
    """
    import matplotlib.pyplot as plt

    names = list(trajectory.coordinates if names is None else names)
    if ax is None:
        _, ax = plt.subplots()
    owners = [owner(trajectory.train, n) for n in names]
    several = len(set(owners)) > 1
    seen: dict[int, int] = {}
    for k, (name, body) in enumerate(zip(names, owners, strict=True)):
        n = seen[body] = seen.get(body, -1) + 1
        color = body_color(body) if several else body_color(k)
        dashes = _LINESTYLES[n % len(_LINESTYLES)] if several else "-"
        ax.plot(trajectory.t, trajectory[name], label=label(name), color=color, ls=dashes)
    units = {unit(trajectory, n) if n in trajectory.columns else "rad" for n in names}
    symbols = ", ".join(label(n) for n in names)
    ax.set_ylabel(f"{symbols} [{units.pop()}]" if len(units) == 1 else symbols)
    ax.set_xlabel("$t$ [s]")
    ax.set_xlim(trajectory.t[0], trajectory.t[-1])
    if len(names) > 1:
        ax.legend(loc="best")
    return ax


_LINESTYLES = ("-", "--", ":", "-.")
