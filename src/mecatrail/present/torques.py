"""Plots of the dynamics: wheel torques (and the power) against time.

:func:`torque_figure` draws the torques the paper's Figs. 8-10 motion takes (preset
``four-mecanum-trailer``: wheel rates 5, 10, 15 rad/s, :math:`\\psi(0) = \\pi/4`,
:math:`\\alpha(0) = \\pi/2`), by inverse dynamics
(:func:`~mecatrail.simulation.dynamic.inverse.inverse_dynamics`) with the preset's masses.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from mecatrail.core import names
from mecatrail.present.plotting import style
from mecatrail.simulation.dynamic.forward import DynamicTrajectory

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes


def plot_torques(trajectory: DynamicTrajectory, ax: Axes | None = None) -> Axes:
    """Every torque column (``tau1`` ...) of ``trajectory`` against time [N m]."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.0, 3.2))
    for name in trajectory.columns:
        if name.startswith("tau"):
            ax.plot(trajectory.t, trajectory[name], label=names.label(name))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque [N m]")
    ax.legend(ncol=4)
    return ax


def torque_figure(path: str | Path, t_end: float = 10.0, dt: float = 0.005) -> Path:
    """The torques of the Figs. 8-10 motion, with the power ``P`` below; written to ``path``."""
    import matplotlib.pyplot as plt

    from mecatrail.simulation.dynamic.inverse import inverse_dynamics
    from mecatrail.simulation.simulator import simulate

    motion = simulate("four-mecanum-trailer", t_end=t_end, dt=dt)
    result = inverse_dynamics("four-mecanum-trailer", motion)
    with style():
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.0, 4.6), sharex=True)
        plot_torques(result, top)
        top.set_xlabel("")
        top.set_title("wheel torques of the Figs. 8-10 motion (least norm)")
        bottom.plot(result.t, result["P"], color="#444444")
        bottom.set_xlabel("t [s]")
        bottom.set_ylabel("P [W]")
        path = Path(path)
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return path
