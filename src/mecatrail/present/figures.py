"""The paper's Figs. 4-10, reproduced by simulating its two examples (Section 4).

* Figs. 4-7: the two-wheel Mecanum robot and trailer (preset ``two-mecanum-trailer``,
  :math:`\\psi = \\pi/4`, :math:`\\dot\\varphi_1 = \\omega = 10` rad/s, :math:`\\dot\\varphi_2 = 0`,
  :math:`\\alpha(0) = \\pi/2`).
* Figs. 8-10: the four-wheel Mecanum robot and trailer (preset ``four-mecanum-trailer``,
  wheel rates 5, 10, 15 rad/s, :math:`\\psi(0) = \\pi/4`, :math:`\\alpha(0) = \\pi/2`).

Each example also gets a top view of the robot's and the trailer's paths.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.present.plotting import extent, plot_top_view, plot_trajectory, style
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory


@dataclass(frozen=True)
class Figure:
    """One of the paper's figures: what it plots and its caption.

    Attributes
    ----------
    name
        File stem (``"fig04-alpha"``).
    preset
        The preset simulated.
    quantities
        Names plotted against time; empty for a top view.
    caption
        The paper's caption (or ours for a top view).
    """

    name: str
    preset: str
    quantities: tuple[str, ...]
    caption: str


TWO = "two-mecanum-trailer"
FOUR = "four-mecanum-trailer"

FIGURES: tuple[Figure, ...] = (
    Figure("fig04-alpha", TWO, ("alpha",), r"Fig. 4. The angle $\alpha$ vs. time $t$"),
    Figure(
        "fig05-trailer-velocity",
        TWO,
        ("x_S_dot", "y_S_dot"),
        r"Fig. 5. The velocities $\dot{x}_S$, $\dot{y}_S$ of the trailer's body vs. time $t$",
    ),
    Figure(
        "fig06-trailer-position",
        TWO,
        ("x_S", "y_S"),
        r"Fig. 6. The coordinates $x_S$, $y_S$ of the trailer's body vs. time $t$",
    ),
    Figure(
        "fig07-trailer-wheel-rates",
        TWO,
        ("theta1_dot", "theta2_dot"),
        r"Fig. 7. The angular velocities $\dot{\theta}_1$, $\dot{\theta}_2$ vs. time $t$",
    ),
    Figure(
        "fig08-angles",
        FOUR,
        ("psi", "alpha"),
        r"Fig. 8. The angles $\psi$ and $\alpha$ vs. time $t$",
    ),
    Figure(
        "fig09-positions",
        FOUR,
        ("x_C", "y_C", "x_S", "y_S"),
        r"Fig. 9. The coordinates $x_C$, $y_C$ of the robot and $x_S$, $y_S$ of the trailer"
        r" vs. $t$",
    ),
    Figure(
        "fig10-trailer-wheel-rates",
        FOUR,
        ("theta1_dot", "theta2_dot"),
        r"Fig. 10. The angular velocities $\dot{\theta}_1$, $\dot{\theta}_2$ vs. time $t$",
    ),
    Figure(
        "top-two-mecanum-trailer",
        TWO,
        (),
        "Top view: two-wheel Mecanum robot and trailer (Figs. 4-7)",
    ),
    Figure(
        "top-four-mecanum-trailer",
        FOUR,
        (),
        "Top view: four-wheel Mecanum robot and trailer (Figs. 8-10)",
    ),
)
"""Every figure :func:`write_figures` writes, in order."""


def draw(figure: Figure, trajectory: Trajectory) -> object:
    """The Matplotlib figure of ``figure`` from ``trajectory``."""
    import matplotlib.pyplot as plt

    with style():
        if figure.quantities:
            fig, ax = plt.subplots()
            plot_trajectory(trajectory, list(figure.quantities), ax)
        else:
            width, height = extent(trajectory)
            ratio = min(height / width, 1.1)
            fig, ax = plt.subplots(figsize=(6.0, 6.0 * ratio + 0.9))
            plot_top_view(trajectory, ax)
        ax.set_title(figure.caption, loc="left")
        fig.tight_layout()
    return fig


def write_figures(
    out: str | Path = "figures",
    *,
    formats: Sequence[str] = ("png", "pdf"),
    dpi: int = 200,
    dt: float = 0.01,
    names: Sequence[str] | None = None,
) -> list[Path]:
    """Simulate the paper's examples and write :data:`FIGURES` to ``out``.

    Parameters
    ----------
    out
        Directory, created if missing.
    formats
        File types, each a Matplotlib format (``png``, ``pdf``, ``svg``).
    dpi
        Resolution of raster formats.
    dt
        Sampling interval of the plotted curves [s].
    names
        Only these figures (stems of :data:`FIGURES`); default all.

    Returns
    -------
    list of Path
        The files written.
    """
    import matplotlib.pyplot as plt

    known = [f.name for f in FIGURES]
    chosen = list(FIGURES) if names is None else [f for f in FIGURES if f.name in names]
    for name in names or ():
        if name not in known:
            raise unknown_name("figure", name, known)
    for fmt in formats:
        if fmt not in ("png", "pdf", "svg", "eps", "jpg"):
            raise MecatrailError(f"figure format: {fmt!r} is not one of png, pdf, svg, eps, jpg")
    directory = Path(out)
    directory.mkdir(parents=True, exist_ok=True)
    trajectories: dict[str, Trajectory] = {}
    written: list[Path] = []
    for figure in chosen:
        if figure.preset not in trajectories:
            trajectories[figure.preset] = simulate(figure.preset, dt=dt)
        fig = draw(figure, trajectories[figure.preset])
        for fmt in formats:
            path = directory / f"{figure.name}.{fmt}"
            fig.savefig(path, dpi=dpi)  # type: ignore[attr-defined]
            written.append(path)
        plt.close(fig)  # type: ignore[arg-type]
    return written
