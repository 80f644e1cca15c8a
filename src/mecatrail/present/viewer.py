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

import base64
import dataclasses
import html
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.geometry import WheelKind
from mecatrail.present.plotting import COLORS, body_names, shapes, unit
from mecatrail.simulation.trajectory import Trajectory

#: Colours of the time plots' curves, in order.
PALETTE = ("#1f4e9c", "#d1495b", "#2a9d8f", "#e9a03b", "#6a4c93", "#3a86ff", "#8d6e63")

#: Units of extra columns other commands write (dynamics: energy, power, torques).
EXTRA_UNITS = {"T": "J", "P": "W"}

#: Playback speeds offered, in seconds of motion per second.
SPEEDS = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 10.0)


def _asset(name: str) -> str:
    return resources.files("mecatrail.present").joinpath("viewer_assets", name).read_text("utf-8")


def _points(array: np.ndarray) -> list[list[float]]:
    return [[round(float(x), 12), round(float(y), 12)] for x, y in np.asarray(array)]


def _bodies(trajectory: Trajectory) -> tuple[list[dict[str, object]], float]:
    """Each body's outline in its frame, from the geometry; how far any part reaches [m]."""
    train = trajectory.train
    values = {symbol(p.name): p.value for p in train.parameters}
    result: list[dict[str, object]] = []
    reach = 0.0
    for k, (body, shape, label) in enumerate(
        zip(train.bodies, shapes(train), body_names(train), strict=True)
    ):
        stripes = [_points(s) for s in shape.stripes]
        for wheel in body.wheels:  # omni rollers: across the wheel (roller angle 0)
            if wheel.kind is WheelKind.OMNI:
                xi, eta, radius, heading = (
                    float(e.subs(values)) for e in (*wheel.position, wheel.radius, wheel.heading)
                )
                across = heading + math.pi / 2
                centre = np.array([xi, eta])
                d = 0.3 * radius * np.array([math.cos(across), math.sin(across)])
                along = np.array([math.cos(heading), math.sin(heading)])
                stripes += [
                    _points(np.array([centre - d, centre + d]) + f * radius * along)
                    for f in (-0.55, 0.0, 0.55)
                ]
        reach = max(reach, float(np.hypot(*shape.hull.T).max()))
        result.append(
            {
                "name": body.name,
                "label": label,
                "x": body.position[0],
                "y": body.position[1],
                "angle": body.heading if k == 0 else train.hitches[k - 1].angle,
                "heading": body.heading,
                "color": COLORS[k % len(COLORS)],
                "hull": _points(shape.hull),
                "wheels": [_points(w) for w in shape.wheels],
                "stripes": stripes,
            }
        )
    return result, reach


def _finite(name: str, t: np.ndarray, values: np.ndarray) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        raise MecatrailError(
            f"viewer: column {name!r} is {values[k]} at t = {t[k]:g} s (row {k + 1}); "
            "every value must be a finite number",
            field=name,
            value=float(values[k]),
            allowed="finite numbers",
        )


def thin(
    trajectory: Trajectory,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None,
    every: int,
) -> tuple[Trajectory, dict[str, np.ndarray]]:
    """Every ``every``-th sample of ``trajectory`` and of ``extras``, the last one always
    kept (a smaller page for a long run)."""
    n = trajectory.t.size
    rows = np.unique(np.r_[np.arange(0, n, max(int(every), 1)), n - 1]) if n else np.arange(0)
    thinned = dataclasses.replace(
        trajectory, t=trajectory.t[rows], q=trajectory.q[rows], qdot=trajectory.qdot[rows]
    )
    return thinned, {name: np.asarray(v)[rows] for name, v in (extras or {}).items()}


def _default_plots(trajectory: Trajectory) -> list[str]:
    train = trajectory.train
    angles = [h.angle for h in train.hitches] or [train.bodies[0].heading]
    return [*angles, *(w.name + DOT for w in train.bodies[0].wheels)]


def spec(
    trajectory: Trajectory,
    *,
    columns: Sequence[str] | None = None,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None = None,
    reference: tuple[Sequence[float], Sequence[float]] | None = None,
    hitch_limit: float | None = None,
    title: str | None = None,
) -> dict[str, object]:
    """The data the page reads (see :func:`render`), as a JSON-ready dictionary."""
    t = trajectory.t
    if t.size == 0:
        raise MecatrailError("viewer: the trajectory has no samples", field="t", value=0)
    extras = dict(extras or {})
    table = [t, *trajectory.q.T, *trajectory.qdot.T]
    names = list(trajectory.columns)
    for name, values in extras.items():
        if name in names:
            raise MecatrailError(
                f"viewer: extra column {name!r} is already a column of the train", field=name
            )
        array = np.asarray(values, dtype=float)
        if array.shape != t.shape:
            raise MecatrailError(
                f"viewer: extra column {name!r} has {array.size} values for {t.size} samples",
                field=name,
                value=array.size,
                allowed=f"{t.size} values",
            )
        names.append(name)
        table.append(array)
    for name, values in zip(names, table, strict=True):
        _finite(name, t, values)
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise MecatrailError(
            f"viewer: times must increase; t = {t[k]:g} s at row {k + 1} follows {t[k - 1]:g} s",
            field="t",
            value=float(t[k]),
            allowed="strictly increasing times",
        )
    plots = list(_default_plots(trajectory) if columns is None else columns)
    for name in plots:
        if name not in names[1:]:
            raise unknown_name("--columns", name, names[1:])
    if hitch_limit is not None and not (math.isfinite(hitch_limit) and hitch_limit > 0):
        raise MecatrailError(
            f"viewer: hitch limit {hitch_limit!r} rad must be a positive number",
            field="hitch_limit",
            value=hitch_limit,
            allowed="a positive angle [rad]",
        )
    ref = None
    if reference is not None:
        rx, ry = (np.asarray(a, dtype=float) for a in reference)
        if rx.shape != ry.shape or rx.ndim != 1 or rx.size < 2:
            raise MecatrailError(
                f"viewer: reference path needs x and y of equal length >= 2 "
                f"(got {rx.size} and {ry.size})",
                field="reference",
            )
        _finite("reference x", np.arange(rx.size, dtype=float), rx)
        _finite("reference y", np.arange(ry.size, dtype=float), ry)
        ref = {"x": rx.tolist(), "y": ry.tolist()}
    bodies, reach = _bodies(trajectory)
    train = trajectory.train
    units = {n: unit(trajectory, n) for n in (*trajectory.coordinates, *trajectory.rates)}
    units |= {b["heading"]: "rad" for b in bodies[1:]}  # type: ignore[misc]
    units |= {n: EXTRA_UNITS.get(n, "N m" if n.startswith("tau") else "") for n in extras}
    data = np.ascontiguousarray(np.vstack(table), dtype="<f8")
    numbers = {symbol(p.name): p.value for p in train.parameters}
    return {
        "title": title or train.name or "train",
        "samples": int(t.size),
        "columns": names,
        "coordinates": list(trajectory.coordinates),
        "rates": list(trajectory.rates),
        "extras": list(extras),
        "units": units,
        "plots": plots,
        "data": base64.b64encode(data.tobytes()).decode("ascii"),
        "bodies": bodies,
        "reach": reach,
        "hitches": [
            {
                "angle": h.angle,
                "b_front": float(h.b_front.subs(numbers)),
                "b_rear": float(h.b_rear.subs(numbers)),
            }
            for h in train.hitches
        ],
        "hitchAngles": [h.angle for h in train.hitches],
        "hitchLimit": hitch_limit,
        "reference": ref,
        "palette": list(PALETTE),
    }


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="mecatrail">
<link rel="icon" href="data:,">
<title>{title} - mecatrail viewer</title>
<style>
{css}
</style>
</head>
<body>
<div id="mecatrail" class="mt-root" data-t="">
  <div class="mt-header"><h1>{title}</h1><span class="mt-note">{note}</span></div>
  <div class="mt-view">
    <div class="mt-tools">
      <button type="button" class="mt-zoom-in" title="zoom in (+)">+</button>
      <button type="button" class="mt-zoom-out" title="zoom out (-)">&minus;</button>
      <button type="button" class="mt-fit" title="show everything (0)">fit</button>
      <button type="button" class="mt-follow" title="keep the lead body centred">follow</button>
    </div>
  </div>
  <div class="mt-side">
    <table class="mt-readout"><thead><tr><th>plot</th><th>name</th><th>value</th>
    <th>unit</th></tr></thead><tbody></tbody></table>
  </div>
  <div class="mt-controls">
    <button type="button" class="mt-play">&#9654; play</button>
    <input type="range" class="mt-slider" aria-label="time">
    <span class="mt-clock"></span>
    <label>speed <select class="mt-speed">{speeds}</select></label>
    <label><input type="checkbox" class="mt-loop"> loop</label>
  </div>
  <div class="mt-plots"></div>
  <div class="mt-keys">space: play/pause &middot; &larr;/&rarr;: previous/next sample
  (shift: 1 s) &middot; &uarr;/&darr;: speed &middot; Home/End &middot; +/&minus;/0: zoom, fit
  &middot; drag: pan &middot; wheel: zoom &middot; click a plot: seek</div>
</div>
<script type="application/json" id="mecatrail-data">{data}</script>
<script>
{js}
</script>
</body>
</html>
"""


def render(
    trajectory: Trajectory,
    *,
    columns: Sequence[str] | None = None,
    extras: Mapping[str, Sequence[float] | np.ndarray] | None = None,
    reference: tuple[Sequence[float], Sequence[float]] | None = None,
    hitch_limit: float | None = None,
    title: str | None = None,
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
    )
    t = trajectory.t
    note = f"{len(trajectory.train.bodies)} bodies, {t.size} samples, t = {t[0]:g} to {t[-1]:g} s"
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False)
    payload = payload.replace("<", "\\u003c")  # no "</script>" can end the block early
    speeds = "".join(
        f'<option value="{s:g}"{" selected" if s == 1.0 else ""}>{s:g}&times;</option>'
        for s in SPEEDS
    )
    return _PAGE.format(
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
    """The viewer of ``trajectory`` as a :class:`Page`; ``options`` are those of
    :func:`render`."""
    return Page(render(trajectory, **options), height)  # type: ignore[arg-type]
