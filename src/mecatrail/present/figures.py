"""The paper's Figs. 4-10, reproduced by simulating its two examples (Section 4).

* Figs. 4-7: the two-wheel Mecanum robot and trailer (preset ``two-mecanum-trailer``,
  :math:`\\psi = \\pi/4`, :math:`\\dot\\varphi_1 = \\omega = 10` rad/s, :math:`\\dot\\varphi_2 = 0`,
  :math:`\\alpha(0) = \\pi/2`).
* Figs. 8-10: the four-wheel Mecanum robot and trailer (preset ``four-mecanum-trailer``,
  wheel rates 5, 10, 15 rad/s, :math:`\\psi(0) = \\pi/4`, :math:`\\alpha(0) = \\pi/2`).

Each example also gets a top view of the robot's and the trailer's paths. Beyond the paper,
``top-reverse-parking`` shows a planned manoeuvre (:func:`mecatrail.planning.plan.plan`):
the four-wheel Mecanum robot backs its trailer into the middle bay of a small warehouse
(``present/maps/warehouse.toml``, drawn), the planned path, the train at several times,
and the lead's heading.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError, MecatrailWarning, unknown_name
from mecatrail.present.plotting import extent, plot_top_view, plot_trajectory, style, unit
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
    Figure(
        "top-reverse-parking",
        FOUR,
        ("psi",),
        "Reverse parking: a planned manoeuvre into a warehouse bay",
    ),
)
"""Every figure :func:`write_figures` writes, in order."""


#: The warehouse of the parking figure, and the followed point's start and goal in it.
WAREHOUSE = Path(__file__).parent / "maps" / "warehouse.toml"
PARKING_START = (0.6, 1.1, 0.0)
PARKING_GOAL = (2.7, 2.35, -np.pi / 2)
PARKING_HITCH_LIMIT = 1.0
"""Hitch-angle limit of the parking figure [rad]."""


def planning_installed() -> bool:
    """Whether the ``planning`` extra (OMPL, Shapely) is installed."""
    import importlib.util

    return all(importlib.util.find_spec(m) is not None for m in ("ompl", "shapely"))


def parking(dt: float = 0.01) -> Trajectory:
    """The planned manoeuvre of ``top-reverse-parking`` (seed 1, sampled every ``dt``, at
    least 0.02 s). It plans with OMPL and Shapely (the ``planning`` extra)."""
    if not planning_installed():
        raise MecatrailError(
            "figure top-reverse-parking: it plans with OMPL and Shapely, which are not "
            "installed; pip install 'mecatrail[planning]'",
            field="names", value="top-reverse-parking", allowed="the figures of the paper",
        )  # fmt: skip
    from mecatrail.planning.plan import plan

    return plan(FOUR, WAREHOUSE, PARKING_START, PARKING_GOAL, hitch_limit=PARKING_HITCH_LIMIT,
                time_limit=30.0, seed=1, dt=max(dt, 0.02))  # fmt: skip


def draw_map(ax: object, path: Path = WAREHOUSE) -> None:
    """The map at ``path`` on ``ax``: obstacles filled grey, walls a black line."""
    from mecatrail.world.maps import read_map

    world = read_map(path)
    for k, obstacle in enumerate(world.obstacles):
        ax.fill(*obstacle.exterior.xy, color="0.82", zorder=0,  # type: ignore[attr-defined]
                label="racks" if k == 0 else None)  # fmt: skip
    if world.walls is not None:
        ax.plot(*world.walls.exterior.xy, color="k", lw=1.2, zorder=0)  # type: ignore[attr-defined]
    x0, y0, x1, y1 = world.bounds
    ax.set_xlim(x0 - 0.1, x1 + 0.1)  # type: ignore[attr-defined]
    ax.set_ylim(y0 - 0.1, y1 + 0.1)  # type: ignore[attr-defined]
    ax.set_aspect("equal")  # type: ignore[attr-defined]


def _draw_parking(trajectory: Trajectory) -> tuple[object, object]:
    import matplotlib.pyplot as plt

    fig, (top, heading) = plt.subplots(
        2, 1, figsize=(7.0, 6.4), gridspec_kw={"height_ratios": [1.6, 1.0]}
    )
    reference = trajectory.reference
    assert reference is not None  # a plan
    plot_top_view(trajectory, top, snapshots=6, reference=(reference[:, 0], reference[:, 1]))
    draw_map(top)
    plot_trajectory(trajectory, ["psi"], heading)
    switches = trajectory.info.get("switches", 0)
    heading.text(0.01, 0.9, f"{switches} direction switch(es), smallest clearance "
                 f"{trajectory.info.get('clearance', float('nan')):.3g} m",
                 transform=heading.transAxes)  # fmt: skip
    return fig, top


def draw(
    figure: Figure,
    trajectory: Trajectory,
    reference: tuple[np.ndarray, np.ndarray] | None = None,
) -> object:
    """The Matplotlib figure of ``figure`` from ``trajectory``; a top view draws the
    ``reference`` path ``(x, y)`` [m] too (a follow table's)."""
    import matplotlib.pyplot as plt

    with style():
        if figure.name == "top-reverse-parking":
            fig, ax = _draw_parking(trajectory)
        elif figure.quantities:
            groups: dict[str, list[str]] = {}  # one axes per unit: never m and rad on one
            for name in figure.quantities:
                key = unit(trajectory, name) if name in trajectory.columns else "rad"
                groups.setdefault(key, []).append(name)
            fig, axes = plt.subplots(
                len(groups), 1, sharex=True, squeeze=False,
                figsize=(6.4, 4.8 if len(groups) == 1 else 2.6 * len(groups) + 0.6),
            )  # fmt: skip
            for row, names in zip(axes[:, 0], groups.values(), strict=True):
                plot_trajectory(trajectory, names, row)
            for row in axes[:-1, 0]:
                row.set_xlabel("")
            ax = axes[0, 0]
        else:
            width, height = extent(trajectory, reference=reference)
            ratio = min(height / width, 1.1)
            fig, ax = plt.subplots(figsize=(6.0, 6.0 * ratio + 0.9))
            plot_top_view(trajectory, ax, reference=reference)
        ax.set_title(figure.caption, loc="left")  # type: ignore[attr-defined]
        fig.tight_layout()  # type: ignore[attr-defined]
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
    if names is None and not planning_installed():  # the paper's figures need no planner
        note = "figure top-reverse-parking skipped: it plans with OMPL; pip install "
        warnings.warn(note + "'mecatrail[planning]' to draw it", MecatrailWarning, stacklevel=2)
        chosen = [f for f in chosen if f.name != "top-reverse-parking"]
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
        key = figure.name if figure.name == "top-reverse-parking" else figure.preset
        if key not in trajectories:
            trajectories[key] = parking(dt) if key == figure.name else simulate(key, dt=dt)
        fig = draw(figure, trajectories[key])
        for fmt in formats:
            path = directory / f"{figure.name}.{fmt}"
            fig.savefig(path, dpi=dpi)  # type: ignore[attr-defined]
            written.append(path)
        plt.close(fig)  # type: ignore[arg-type]
    return written
