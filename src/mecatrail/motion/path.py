r"""Reference paths for the followed point: expressions in ``t`` or waypoints, as jets.

A :class:`Path` gives, at any times, the jets (:mod:`mecatrail.motion.jet`) of the followed
point's coordinates :math:`x(t), y(t)` and, optionally, of one more coordinate (``psi`` or
the first hitch angle) up to a requested order.

* Expressions (``"0.3*t"``, ``"0.5*sin(0.4*t)"``) are differentiated by SymPy once, each
  derivative compiled by :func:`sympy.lambdify` to vectorized NumPy.
* Waypoints are interpolated by a quintic B-spline (:func:`scipy.interpolate.make_interp_spline`)
  through the points, parametrized by chord length, then re-sampled and re-fitted in arc
  length :math:`\ell`, so that :math:`x(t) = X(Vt)` runs at the speed :math:`V` (to about
  1e-6 relative). The derivatives are the spline's own, so the plan is exact *for that
  spline*. A corner sharper than :data:`MAX_TURN` between successive segments is refused:
  a spline through it would swing wide and turn the trailer on the spot.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path as FilePath

import numpy as np
import sympy as sp
from scipy.interpolate import make_interp_spline

from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression
from mecatrail.core.symbols import symbol
from mecatrail.motion.jet import Jet

#: Largest turn between successive waypoint segments [rad] (45 deg).
MAX_TURN = math.pi / 4

_T = symbol("t")
Derivatives = Callable[[np.ndarray, int], Jet]


@dataclass(frozen=True, eq=False)
class Path:
    """A reference: the followed point's coordinates (and optionally one more) in time.

    Attributes
    ----------
    names
        The coordinates given, ``(x name, y name)`` and optionally a third.
    functions
        One function per name: ``f(t, order) -> Jet``.
    t_end
        The natural duration [s] (waypoints: the length over the speed), or ``None``.
    text
        How it was given, for reports.
    """

    names: tuple[str, ...]
    functions: tuple[Derivatives, ...]
    t_end: float | None = None
    text: str = ""

    def jets(self, t: np.ndarray, order: int) -> dict[str, Jet]:
        """Jets of every coordinate at the times ``t``."""
        times = np.asarray(t, dtype=float)
        return {n: f(times, order) for n, f in zip(self.names, self.functions, strict=True)}


@lru_cache(maxsize=512)
def _derivative(expr: sp.Expr, k: int) -> Callable[[np.ndarray], np.ndarray]:
    """The ``k``-th time derivative of ``expr``, compiled to NumPy once per process."""
    return sp.lambdify(_T, sp.diff(expr, _T, k) if k else expr, modules="numpy")


def _expression(text: object, field: str) -> Derivatives:
    expr = parse_expression(text, ["t"], field) if not isinstance(text, sp.Basic) else text
    unknown = sorted(str(s) for s in sp.sympify(expr).free_symbols if s != _T)
    if unknown:
        raise MecatrailError(
            f"{field}: {expr} uses {unknown[0]!r}; only t is allowed",
            field=field,
            value=str(expr),
            allowed="an expression in t",
        )

    def jets(t: np.ndarray, order: int) -> Jet:
        cache = [_derivative(sp.sympify(expr), k) for k in range(order + 1)]
        with np.errstate(all="ignore"):
            values = [np.broadcast_to(np.asarray(f(t), dtype=float), t.shape) for f in cache]
        for k, v in enumerate(values[: order + 1]):
            if not np.all(np.isfinite(v)):
                bad = float(t[np.argmin(np.isfinite(v))])
                raise MecatrailError(
                    f"{field}: {expr} (derivative {k}) is not finite at t = {bad:.6g} s",
                    field=field,
                    value=bad,
                    allowed="an expression smooth on [0, t_end]",
                )
        return Jet.from_derivatives(values[: order + 1])

    return jets


def expression_path(items: Mapping[str, object]) -> Path:
    """A path from ``{name: expression in t}`` (strings, numbers or SymPy expressions)."""
    names = tuple(items)
    functions = tuple(_expression(items[n], f"path {n}") for n in names)
    text = ", ".join(f"{n}={items[n]}" for n in names)
    return Path(names, functions, None, text)


def read_waypoints(path: str | FilePath) -> np.ndarray:
    """Waypoints ``(n, 2)`` from a CSV file with columns ``x`` and ``y`` [m]."""
    file = FilePath(path)
    if not file.is_file():
        raise MecatrailError(f"waypoints: {str(path)!r} is not a file", field="waypoints")
    with file.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        raise MecatrailError(f"waypoints: {file} is empty", field="waypoints")
    header = [h.strip() for h in rows[0]]
    if "x" not in header or "y" not in header:
        raise MecatrailError(
            f"waypoints: {file}: line 1: header {header} must have columns x and y",
            field="waypoints",
            value=header,
            allowed="columns x, y",
        )
    ix, iy = header.index("x"), header.index("y")
    points = []
    for line, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        try:
            x, y = float(row[ix]), float(row[iy])
        except (ValueError, IndexError):
            raise MecatrailError(
                f"waypoints: {file}: line {line}: {row} has no numbers x, y",
                field="waypoints",
                value=row,
                allowed="numbers",
            ) from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise MecatrailError(f"waypoints: {file}: line {line}: {row} is not finite")
        points.append((x, y))
    return np.array(points, dtype=float).reshape(-1, 2)


def waypoint_path(points: np.ndarray, speed: float, names: tuple[str, str]) -> Path:
    """A path through ``points`` ``(n, 2)`` at constant ``speed`` [m/s] (see module doc)."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise MecatrailError(
            f"waypoints: {len(pts)} points; a path needs at least 2 (x, y)",
            field="waypoints",
            value=len(pts),
            allowed=">= 2 points",
        )
    if not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
        raise MecatrailError(
            f"speed: {speed!r} m/s must be positive", field="speed", value=speed, allowed="> 0"
        )
    steps = np.diff(pts, axis=0)
    chord = np.hypot(*steps.T)
    if np.any(chord <= 1e-9):
        k = int(np.argmax(chord <= 1e-9))
        raise MecatrailError(
            f"waypoints: points {k + 1} and {k + 2} coincide at {pts[k].tolist()}",
            field="waypoints",
            value=pts[k].tolist(),
            allowed="distinct successive points",
        )
    heading = np.arctan2(steps[:, 1], steps[:, 0])
    turn = np.abs((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
    if np.any(turn > MAX_TURN):
        k = int(np.argmax(turn > MAX_TURN)) + 1
        raise MecatrailError(
            f"waypoints: corner of {math.degrees(turn[k - 1]):.0f} deg at point {k + 1} "
            f"({pts[k, 0]:g}, {pts[k, 1]:g}); a spline cannot follow it smoothly: round it "
            f"with more points (at most {math.degrees(MAX_TURN):.0f} deg per point)",
            field="waypoints",
            value=float(turn[k - 1]),
            allowed=f"turns <= {MAX_TURN:.4g} rad",
        )
    u = np.concatenate([[0.0], np.cumsum(chord)])
    degree = min(5, len(pts) - 1)
    first = make_interp_spline(u, pts, k=degree)
    fine = np.linspace(0.0, u[-1], max(2001, 200 * len(pts)))
    velocity = first.derivative()(fine)
    speed_u = np.hypot(*velocity.T)
    length = np.concatenate([[0.0], np.cumsum(0.5 * (speed_u[1:] + speed_u[:-1]) * np.diff(fine))])
    spline = make_interp_spline(length, first(fine), k=degree)
    total = float(length[-1])
    derivatives = [spline.derivative(k) if k else spline for k in range(degree + 1)]

    def axis(i: int) -> Derivatives:
        def jets(t: np.ndarray, order: int) -> Jet:
            s = np.clip(speed * t, 0.0, total)
            rows = [
                (derivatives[k](s)[:, i] * speed**k) if k <= degree else np.zeros_like(t)
                for k in range(order + 1)
            ]
            for k in range(1, order + 1):  # past the end the point stands
                rows[k] = np.where(speed * t > total, 0.0, rows[k])
            return Jet.from_derivatives(rows)

        return jets

    return Path(names, (axis(0), axis(1)), total / speed, f"{len(pts)} waypoints at {speed:g} m/s")
