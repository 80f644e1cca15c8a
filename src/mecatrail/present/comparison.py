"""Figures of a validation: the ideal model against the contact model along one motion
(:class:`~mecatrail.validation.compare.Comparison`).

Two figures per comparison, named after the train and the motion: the paths of every body's
reference point in both runs from above (``<train>-<motion>-path.png``), and the lead body's
heading and each hitch angle in both runs with every compared deviation against time
(``<train>-<motion>-time.png``). They are Matplotlib figures made without pyplot (nothing
is registered with a GUI backend, so none needs closing).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from mecatrail.validation.compare import Comparison


def figures(comparison: Comparison) -> dict[str, Figure]:
    """The two figures of ``comparison`` by file name (see the module docstring)."""
    from matplotlib.figure import Figure

    train = comparison.ideal.train
    stem = f"{train.name or 'train'}-{comparison.motion.name}"
    ideal, contact = comparison.ideal, comparison.contact
    paths = Figure(figsize=(5, 5))
    ax = paths.subplots()
    for body in train.bodies:
        x, y = body.position
        ax.plot(ideal[x], ideal[y], "-", label=f"{body.name} ideal")
        ax.plot(contact[x], contact[y], "--", label=f"{body.name} contact")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.set_title(f"{stem}: paths", fontsize=9)
    angles = [train.bodies[0].heading, *(h.angle for h in train.hitches)]
    times = Figure(figsize=(6, 2.2 * (len(angles) + 1)))
    axes = times.subplots(len(angles) + 1, 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, angles, strict=False):
        ax.plot(ideal.t, ideal[name], "-", label=f"{name} ideal")
        ax.plot(contact.t, contact[name], "--", label=f"{name} contact")
        ax.set_ylabel(f"{name} [rad]")
        ax.legend(fontsize=8)
    last = axes[-1]
    for quantity, err in comparison.errors.items():
        last.plot(contact.t, err, label=quantity)
    last.set_ylabel("deviation [m, rad]")
    last.set_xlabel("t [s]")
    last.legend(fontsize=8)
    return {f"{stem}-path.png": paths, f"{stem}-time.png": times}


def save(drawn: dict[str, Figure], directory: str | Path, dpi: int = 110) -> list[Path]:
    """Write each figure of ``drawn`` (file name -> figure) into ``directory`` (created if
    missing) at ``dpi``; the paths written, in order."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fig in drawn.items():
        fig.savefig(out / name, dpi=dpi, bbox_inches="tight")
        written.append(out / name)
    return written
