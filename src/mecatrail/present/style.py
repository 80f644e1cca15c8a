"""The look of every figure mecatrail writes: Matplotlib settings, body colours, and which
body a quantity belongs to (its colour)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, cast

import matplotlib as mpl

from mecatrail.model.geometry import Train

#: Matplotlib settings of every figure mecatrail writes.
STYLE: dict[str, Any] = {
    "figure.figsize": (6.0, 3.6),
    "figure.dpi": 100,
    "font.size": 10,
    "font.family": "serif",
    "mathtext.fontset": "cm",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linestyle": "-",
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "legend.frameon": False,
    "legend.fontsize": 9,
    "lines.linewidth": 1.6,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.05,
}

COLORS = ("#1f4e9c", "#d1495b", "#2a9d8f", "#e9a03b", "#6a4c93")
"""Colours of the lead body, then each trailer."""


@contextmanager
def style() -> Iterator[None]:
    """Apply :data:`STYLE` inside the ``with`` block."""
    with mpl.rc_context(cast(Any, STYLE)):
        yield


def owner(train: Train, name: str) -> int:
    """Index of the body a coordinate or rate belongs to (:meth:`Train.owner`)."""
    return train.owner(name)


def body_color(k: int) -> str:
    """The colour of body ``k``."""
    return COLORS[k % len(COLORS)]
