r"""An interactive viewer of a trajectory: one self-contained HTML page.

The page shows the train from above, drawn from its geometry (each body's outline, its
wheels with their roller direction, the hitch rods and joint Q, the paths travelled and
still to come), with pan and zoom, a time slider with play/pause and speed, keyboard
control, time plots of chosen columns with a cursor, and a readout of every coordinate and
rate. For path-following runs it also draws the reference path and the hitch limit.

Everything is inline: the samples (float64, base64), the JavaScript and the style sheet of
:mod:`mecatrail.present.viewer_assets`. The page fetches nothing, so it opens from disk,
offline, and can be sent as one file. Between samples the page interpolates the
coordinates by cubic Hermite polynomials with their rates, and rates and extra columns
linearly: for :math:`t_i \le t \le t_{i+1}`, :math:`h = t_{i+1} - t_i`,
:math:`s = (t - t_i)/h`,

.. math::

    q(t) = (2s^3 - 3s^2 + 1)\,q_i + (s^3 - 2s^2 + s)\,h\,\dot q_i
         + (-2s^3 + 3s^2)\,q_{i+1} + (s^3 - s^2)\,h\,\dot q_{i+1},

and a trailer's heading is :math:`\chi = \psi + \sum_k \alpha_k` (eq. 24). For tests the
page exposes ``window.mecatrail.seek(t)``, ``window.mecatrail.state()`` and the attribute
``data-t`` of its root element ``#mecatrail``.
"""

from __future__ import annotations

import html
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from string import Template
from typing import TYPE_CHECKING

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.present.scene import spec, thin
from mecatrail.simulation.trajectory import Trajectory

if TYPE_CHECKING:
    from mecatrail.world.maps import WorldMap

__all__ = ["NOTEBOOK_SAMPLES", "SPEEDS", "Page", "embed", "iframe", "render", "spec", "thin",
           "view", "write_page"]  # fmt: skip

#: Playback speeds offered, in seconds of motion per second.
SPEEDS = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 10.0)


def _asset(name: str) -> str:
    return resources.files("mecatrail.present").joinpath("viewer_assets", name).read_text("utf-8")


def render(
    trajectory: Trajectory,
    *,
    columns: Sequence[str] | None = None,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None = None,
    reference: tuple[Sequence[float], Sequence[float]] | None = None,
    hitch_limit: float | None = None,
    title: str | None = None,
    map: WorldMap | None = None,
) -> str:
    """The viewer of ``trajectory`` as one self-contained HTML page.

    Parameters
    ----------
    trajectory
        The motion to show.
    columns
        Names to plot against time (coordinates, rates or extras); default: the hitch
        angles (the heading without a trailer) and the lead body's wheel rates.
    extras
        More columns by name, one value per sample (``T``, ``P``, ``tau1``, ...): shown in
        the readout and plottable.
    reference
        ``(x, y)`` of a reference path [m], drawn dashed (a ``follow`` run's path).
    hitch_limit
        The hitch-angle limit [rad]: a wedge at each joint, lines in the plots, and the
        readout marks a hitch angle beyond it.
    title
        The page's title (default: the train's name).
    map
        Obstacles (filled grey) and walls (a dark line) to draw beneath the train
        (:func:`mecatrail.world.read_map`).

    Returns
    -------
    str
        The page.

    Raises
    ------
    MecatrailError
        For an empty trajectory, a value that is not finite, times that do not increase,
        an unknown column, extras of the wrong length, a limit that is not positive.

    Examples
    --------
    >>> from mecatrail.simulation.simulator import simulate
    >>> text = render(simulate("four-mecanum", t_end=1.0, dt=0.5))
    >>> text.startswith("<!DOCTYPE html>"), "http" in text.split("<script>")[1]
    (True, False)
    """
    data = spec(
        trajectory,
        columns=columns,
        extras=extras,
        reference=reference,
        hitch_limit=hitch_limit,
        title=title,
        map=map,
    )
    t = trajectory.t
    note = f"{len(trajectory.train.bodies)} bodies, {t.size} samples, t = {t[0]:g} to {t[-1]:g} s"
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False)
    payload = payload.replace("<", "\\u003c")  # no "</script>" can end the block early
    speeds = "".join(
        f'<option value="{s:g}"{" selected" if s == 1.0 else ""}>{s:g}&times;</option>'
        for s in SPEEDS
    )
    return Template(_asset("page.html")).substitute(
        title=html.escape(str(data["title"])),
        note=html.escape(note),
        css=_asset("viewer.css"),
        speeds=speeds,
        data=payload,
        js=_asset("viewer.js"),
    )


def _html_path(output: str | Path) -> Path:
    path = Path(output)
    if path.suffix.lower() not in (".html", ".htm"):
        raise MecatrailError(
            f"viewer output: {str(path)!r} must end in .html",
            field="output",
            value=str(path),
            allowed="a file name ending in .html",
        )
    return path


def write_page(
    trajectory: Trajectory,
    output: str | Path,
    *,
    columns: Sequence[str] | None = None,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None = None,
    reference: tuple[Sequence[float], Sequence[float]] | None = None,
    hitch_limit: float | None = None,
    title: str | None = None,
    map: WorldMap | None = None,
) -> Path:
    """Write the page of :func:`render` to ``output`` (``.html``); returns the path."""
    path = _html_path(output)
    text = render(
        trajectory,
        columns=columns,
        extras=extras,
        reference=reference,
        hitch_limit=hitch_limit,
        title=title,
        map=map,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def iframe(page: str, height: int = 900) -> str:
    """A page inside an ``<iframe srcdoc>``, for notebooks: each page keeps its own
    scripts and names, so several viewers can share a notebook."""
    return (
        f'<iframe srcdoc="{html.escape(page, quote=True)}" '
        f'style="width: 100%; height: {int(height)}px; border: 1px solid #ddd;" '
        'sandbox="allow-scripts" title="mecatrail viewer"></iframe>'
    )


#: At most this many samples go into a notebook's viewer (about 0.5 MB per 1,000 samples
#: of a three-trailer train); a longer run is thinned evenly (:func:`thin`).
NOTEBOOK_SAMPLES = 20_000


def embed(
    trajectory: Trajectory, *, height: int = 900, max_samples: int | None = None, **options: object
) -> str:
    """The viewer of ``trajectory`` in an ``<iframe srcdoc>`` (:func:`iframe`), with at
    most ``max_samples`` samples (default: all); ``options`` are those of :func:`render`."""
    if max_samples is not None and trajectory.t.size > max_samples:
        every = -(-trajectory.t.size // max(max_samples - 1, 1))
        extras = options.pop("extras", None)
        trajectory, options["extras"] = thin(trajectory, extras, every)  # type: ignore[arg-type]
    return iframe(render(trajectory, **options), height)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Page:
    """A rendered viewer: shows itself inline in Jupyter, saves itself as a file.

    Attributes
    ----------
    html
        The self-contained page (:func:`render`).
    height
        Height of the notebook's frame [px].
    """

    html: str
    height: int = 900

    def _repr_html_(self) -> str:
        return iframe(self.html, self.height)

    def save(self, output: str | Path) -> Path:
        """Write the page to ``output`` (``.html``); returns the path."""
        path = _html_path(output)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.html, encoding="utf-8")
        return path


def view(trajectory: Trajectory, *, height: int = 900, **options: object) -> Page:
    """The viewer of ``trajectory`` as a :class:`Page` (shown inline in Jupyter;
    ``.save(path)`` writes the HTML file).

    Parameters
    ----------
    trajectory
        The motion to show.
    height
        Height of the inline frame in a notebook [px].
    **options
        Those of :func:`render` (``columns``, ``extras``, ``reference``, ``hitch_limit``,
        ``title``, ``map``).

    Returns
    -------
    Page
        The self-contained page.
    """
    return Page(render(trajectory, **options), height)  # type: ignore[arg-type]
