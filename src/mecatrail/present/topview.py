"""The top view of a train: each body as seen from above -- its outline, its wheels (a
Mecanum wheel with a stripe along its roller axis) and the two rods of each hitch meeting at
the joint Q (eq. 23: Q lies ``b_front`` behind the front body's reference point and
``b_rear`` ahead of the trailer's). :class:`TrainDrawing` is shared with
:mod:`mecatrail.present.animation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from mecatrail.core.symbols import DOT
from mecatrail.model.geometry import Train, WheelKind
from mecatrail.present.labels import TimeLabels
from mecatrail.present.style import body_color
from mecatrail.simulation.trajectory import Trajectory

if TYPE_CHECKING:
    from mecatrail.world.maps import WorldMap


@dataclass(frozen=True)
class _Shape:
    """Outlines of one body in its own frame (xi forward, eta left) [m]."""

    hull: np.ndarray
    wheels: tuple[np.ndarray, ...]
    stripes: tuple[np.ndarray, ...]


def _rectangle(cx: float, cy: float, half_l: float, half_w: float, angle: float) -> np.ndarray:
    corners = np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w], [half_l, -half_w]])
    c, s = math.cos(angle), math.sin(angle)
    return corners @ np.array([[c, s], [-s, c]]) + [cx, cy]


def shapes(train: Train) -> tuple[_Shape, ...]:
    """Each body's outline (its own, else the one derived from its wheels:
    :meth:`~mecatrail.model.geometry.Train.outline`), wheels and roller stripes in its frame,
    from the geometry."""
    values = train.parameter_symbols

    def num(expr: sp.Expr) -> float:
        return float(expr.subs(values))

    result: list[_Shape] = []
    for body in train.bodies:
        wheels, stripes = [], []
        for wheel in body.wheels:
            xi, eta = num(wheel.position[0]), num(wheel.position[1])
            radius, heading = num(wheel.radius), num(wheel.heading)
            wheels.append(_rectangle(xi, eta, radius, 0.35 * radius, heading))
            if wheel.kind is WheelKind.MECANUM:
                angle = heading + num(wheel.roller_angle) + math.pi / 2
                d = 0.3 * radius * np.array([math.cos(angle), math.sin(angle)])
                along = np.array([math.cos(heading), math.sin(heading)])
                centre = np.array([xi, eta])
                stripes += [
                    np.array([centre - d, centre + d]) + f * radius * along
                    for f in (-0.55, 0.0, 0.55)
                ]
        hull = np.asarray(train.outline(len(result)).points, dtype=np.float64)
        result.append(_Shape(hull, tuple(wheels), tuple(stripes)))
    return tuple(result)


def _world(points: np.ndarray, x: float, y: float, heading: float) -> np.ndarray:
    c, s = math.cos(heading), math.sin(heading)
    return points @ np.array([[c, s], [-s, c]]) + [x, y]


class TrainDrawing:
    """The artists of a train seen from above, moved by :meth:`update`.

    Parameters
    ----------
    ax
        The axes to draw on.
    trajectory
        The motion; :meth:`update` takes a sample index.
    alpha
        Opacity of the drawing.
    """

    def __init__(self, ax: Axes, trajectory: Trajectory, alpha: float = 1.0) -> None:
        self.trajectory = trajectory
        self.train = trajectory.train
        self.shapes = shapes(self.train)
        self.headings = trajectory.headings
        hitch_values = self.train.parameter_symbols
        self.hitch_lengths = [
            (float(h.b_front.subs(hitch_values)), float(h.b_rear.subs(hitch_values)))
            for h in self.train.hitches
        ]
        self.hulls: list[Polygon] = []
        self.wheels: list[list[Polygon]] = []
        self.stripes: list[list[Line2D]] = []
        self.rods: list[Line2D] = []
        self.centres: list[Line2D] = []
        for k, shape in enumerate(self.shapes):
            color = body_color(k)
            hull = Polygon(
                shape.hull,
                closed=True,
                facecolor=color,
                edgecolor=color,
                alpha=0.25 * alpha,
                lw=1.2,
                zorder=3,
            )
            edge = Polygon(
                shape.hull, closed=True, fill=False, edgecolor=color, alpha=alpha, lw=1.2, zorder=4
            )
            ax.add_patch(hull)
            ax.add_patch(edge)
            self.hulls += [hull, edge]
            wheels = [
                Polygon(
                    w, closed=True, facecolor="0.2", edgecolor="0.1", alpha=alpha, lw=0.6, zorder=5
                )
                for w in shape.wheels
            ]
            for wheel in wheels:
                ax.add_patch(wheel)
            self.wheels.append(wheels)
            self.stripes.append(
                [
                    ax.plot(*s.T, color="0.85", lw=0.8, alpha=alpha, zorder=6)[0]
                    for s in shape.stripes
                ]
            )
            self.centres.append(ax.plot([], [], "o", ms=3, color=color, alpha=alpha, zorder=7)[0])
        for _ in self.train.hitches:
            self.rods.append(
                ax.plot(
                    [], [], "-o", color="0.25", lw=1.4, ms=2.5, alpha=alpha, markevery=[1], zorder=6
                )[0]
            )

    def pose(self, k: int, index: int) -> tuple[float, float, float]:
        """Position and heading of body ``k`` at sample ``index``."""
        body = self.train.bodies[k]
        x, y = (float(self.trajectory[n][index]) for n in body.position)
        return x, y, float(self.headings[body.heading][index])

    def update(self, index: int) -> list[Artist]:
        """Move every artist to sample ``index``; returns the artists."""
        poses = [self.pose(k, index) for k in range(len(self.shapes))]
        for k, (shape, (x, y, h)) in enumerate(zip(self.shapes, poses, strict=True)):
            for patch in self.hulls[2 * k : 2 * k + 2]:
                patch.set_xy(_world(shape.hull, x, y, h))
            for patch, outline in zip(self.wheels[k], shape.wheels, strict=True):
                patch.set_xy(_world(outline, x, y, h))
            for line, segment in zip(self.stripes[k], shape.stripes, strict=True):
                line.set_data(*_world(segment, x, y, h).T)
            self.centres[k].set_data([x], [y])
        for j, ((b_front, _), rod) in enumerate(zip(self.hitch_lengths, self.rods, strict=True)):
            xf, yf, hf = poses[j]
            xr, yr, _ = poses[j + 1]
            qx, qy = xf - b_front * math.cos(hf), yf - b_front * math.sin(hf)
            rod.set_data([xf, qx, xr], [yf, qy, yr])
        return [
            *self.hulls,
            *(p for group in self.wheels for p in group),
            *(line for group in self.stripes for line in group),
            *self.rods,
            *self.centres,
        ]


def body_names(train: Train) -> list[str]:
    """Legend names: ``robot (C)`` for the lead body, ``trailer (S)`` for the others."""
    return [
        f"robot ({body.name})" if k == 0 else f"trailer ({body.name})"
        for k, body in enumerate(train.bodies)
    ]


def reach(train: Train) -> float:
    """How far any drawn part of a body reaches from its reference point [m]."""
    return max(float(np.hypot(*shape.hull.T).max()) for shape in shapes(train))


Reference = tuple[np.ndarray, np.ndarray]
"""A reference path ``(x, y)`` [m]."""


def _box(
    trajectory: Trajectory, min_ratio: float, reference: Reference | None = None
) -> tuple[float, float, float, float]:
    margin = 1.7 * reach(trajectory.train) + 0.05
    extra = [] if reference is None else [np.asarray(reference[0]), np.asarray(reference[1])]
    xs = np.concatenate([trajectory[b.position[0]] for b in trajectory.train.bodies] + extra[:1])
    ys = np.concatenate([trajectory[b.position[1]] for b in trajectory.train.bodies] + extra[1:])
    x0, x1 = xs.min() - margin, xs.max() + margin
    y0, y1 = ys.min() - margin, ys.max() + margin
    grow = max(min_ratio * (x1 - x0) - (y1 - y0), 0.0) / 2
    return float(x0), float(x1), float(y0 - grow), float(y1 + grow)


def set_limits(
    ax: Axes, trajectory: Trajectory, min_ratio: float = 0.4, reference: Reference | None = None
) -> None:
    """Equal-aspect limits that hold every body's path, outline and time labels (and the
    ``reference`` path), at least ``min_ratio`` as high as wide."""
    x0, x1, y0, y1 = _box(trajectory, min_ratio, reference)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")


def extent(
    trajectory: Trajectory, min_ratio: float = 0.4, reference: Reference | None = None
) -> tuple[float, float]:
    """Width and height [m] of the region :func:`set_limits` shows."""
    x0, x1, y0, y1 = _box(trajectory, min_ratio, reference)
    return x1 - x0, y1 - y0


def _time_labels(trajectory: Trajectory, indices: np.ndarray, distance: float) -> TimeLabels:
    """The time label of each sample in ``indices`` beside the lead body, preferably on the
    side of its path away from the path's middle (placed at draw time: :mod:`.labels`)."""
    body = trajectory.train.bodies[0]
    x, y = (trajectory[n] for n in body.position)
    anchors, texts, preferred = [], [], []
    for index in (int(i) for i in indices):
        vx, vy = (trajectory[n + DOT][index] for n in body.position)
        speed = math.hypot(vx, vy)
        if speed == 0:
            nx, ny = 0.0, 1.0
        else:
            nx, ny = -vy / speed, vx / speed
            if (x[index] - x.mean()) * nx + (y[index] - y.mean()) * ny < -1e-9:
                nx, ny = -nx, -ny
        anchors.append((float(x[index]), float(y[index])))
        texts.append(f"$t$ = {trajectory.t[index]:g} s")
        preferred.append((nx, ny))
    return TimeLabels(anchors, texts, preferred, distance / 1.25)


def plot_top_view(
    trajectory: Trajectory,
    ax: Axes | None = None,
    snapshots: int = 4,
    reference: Reference | None = None,
    map: WorldMap | None = None,
) -> Axes:
    """The paths of every body's reference point in the plane XOY, with the train drawn at
    ``snapshots`` instants (faint to solid from start to end), each with its time where the
    label covers nothing (:class:`~mecatrail.present.labels.TimeLabels`), the ``reference``
    path ``(x, y)`` [m] of a ``follow`` run (black dashes) when given, and the ``map``'s
    obstacles and walls beneath (:func:`mecatrail.present.mapview.draw_map`)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    train = trajectory.train
    if map is not None:
        from mecatrail.present.mapview import draw_map

        draw_map(ax, map)
    if reference is not None:
        ax.plot(*reference, "k--", lw=1.0, label="reference", zorder=1)
    for k, (body, name) in enumerate(zip(train.bodies, body_names(train), strict=True)):
        x, y = trajectory[body.position[0]], trajectory[body.position[1]]
        ax.plot(x, y, color=body_color(k), label=f"path of {name}", zorder=2)
        ax.plot(x[0], y[0], "o", color=body_color(k), ms=4, zorder=2)
    distance = 1.25 * reach(train)
    count = max(snapshots, 1)
    indices = np.unique(np.linspace(0, trajectory.t.size - 1, count).round().astype(int))
    for n, index in enumerate(indices):
        drawing = TrainDrawing(ax, trajectory, alpha=0.35 + 0.65 * (n + 1) / len(indices))
        drawing.update(int(index))
    ax.add_artist(_time_labels(trajectory, indices, distance))
    set_limits(ax, trajectory, reference=reference)
    ax.set_xlabel("$X$ [m]")
    ax.set_ylabel("$Y$ [m]")
    ax.legend(loc="best")
    return ax
