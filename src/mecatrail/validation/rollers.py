r"""The barrel shape of a Mecanum (or omni) wheel's rollers, and its rolling radius.

A roller's axis lies in the plane tangent to the hub circle at the distance :math:`r_0` from
the hub axis, at the roller angle :math:`\delta` to the wheel plane. Its surface is the
surface of revolution about that axis which touches the cylinder of radius :math:`R` about
the hub axis along a curve, so that the wheel rolls on radius :math:`R` wherever along the
roller it touches the ground. In the hub frame (:math:`x` towards the roller's centre,
:math:`y` the wheel's tangent, :math:`z` the hub axis) the roller axis is
:math:`p(s) = (r_0,\ s\cos\delta,\ s\sin\delta)`. The normal of a surface of revolution meets
its axis and the cylinder's normal is horizontal through the hub axis, so the normal at the
contact point :math:`P(s)` is the line from :math:`(0, 0, s\sin\delta)` through
:math:`p(s)`:

.. math::
    d(s) = \sqrt{r_0^2 + s^2\cos^2\delta},\qquad
    P(s) = \Bigl(\tfrac{R\,r_0}{d},\ \tfrac{R\,s\cos\delta}{d},\ s\sin\delta\Bigr),

    \sigma(s) = (P - p(0))\cdot\gamma = \tfrac{R\,s\cos^2\delta}{d} + s\sin^2\delta,\qquad
    r(s) = \lvert P - p(0) - \sigma\gamma\rvert,

with :math:`\gamma = (0, \cos\delta, \sin\delta)`: the roller's radius :math:`r` at the
axial station :math:`\sigma`. The contact point lies at the wheel phase
:math:`\arctan(s\cos\delta / r_0)`, so a roller spanning :math:`|s| \le s_{max}` with
:math:`s_{max} = r_0\tan(\pi/N)/\cos\delta` (times a small overlap) covers its share
:math:`2\pi/N` of the turn. The roller is meshed (MuJoCo collides a mesh by its convex hull,
and the barrel is convex); :func:`rolling_radius` measures the result from the compiled
model's geoms.
"""

from __future__ import annotations

import math

import numpy as np


def half_span(r0: float, roller_angle: float, count: int, overlap: float) -> float:
    r"""Axial parameter :math:`s_{max} = (1 + \text{overlap})\, r_0 \tan(\pi/N)/\cos\delta`."""
    return (1.0 + overlap) * r0 * math.tan(math.pi / count) / math.cos(roller_angle)


def profile(
    radius: float, r0: float, roller_angle: float, s_max: float, stations: int
) -> tuple[np.ndarray, np.ndarray]:
    r"""Axial stations :math:`\sigma` and roller radii :math:`r(\sigma)` of the barrel.

    Parameters
    ----------
    radius
        Rolling radius :math:`R` of the wheel [m].
    r0
        Distance of the roller's axis from the hub axis at its centre [m], below ``radius``.
    roller_angle
        :math:`\delta` [rad]; the shape depends on :math:`|\delta|` only.
    s_max
        Half span of the axial parameter :math:`s` [m].
    stations
        Number of stations along the roller.

    Examples
    --------
    >>> sigma, r = profile(0.05, 0.035, math.pi / 4, 0.01, 3)
    >>> round(float(r[1]), 6), bool(r[0] < r[1])
    (0.015, True)
    """
    c, sn = math.cos(roller_angle), math.sin(roller_angle)
    s = np.linspace(-s_max, s_max, stations)
    d = np.sqrt(r0**2 + (s * c) ** 2)
    point = np.stack([radius * r0 / d, radius * s * c / d, s * sn], axis=1)
    gamma = np.array([0.0, c, sn])
    rel = point - np.array([r0, 0.0, 0.0])
    sigma = rel @ gamma
    radial = rel - sigma[:, None] * gamma
    return sigma, np.linalg.norm(radial, axis=1)


def mesh_vertices(sigma: np.ndarray, r: np.ndarray, around: int) -> np.ndarray:
    r"""Vertices of the barrel, roller axis along local :math:`z`: the rings
    :math:`(r_i\cos\omega_j, r_i\sin\omega_j, \sigma_i)`, shape ``(stations * around, 3)``."""
    omega = np.linspace(0.0, 2.0 * math.pi, around, endpoint=False)
    ring = np.stack([np.cos(omega), np.sin(omega)], axis=1)
    rows = [
        np.column_stack([ri * ring, np.full(around, si)]) for si, ri in zip(sigma, r, strict=True)
    ]
    return np.concatenate(rows)


def rolling_radius(points: np.ndarray, axis: np.ndarray, phases: int = 720) -> np.ndarray:
    r"""Rolling radius of a wheel at each phase from the points of its geoms.

    The wheel resting on the ground at phase :math:`\theta` stands on the point farthest from
    the hub axis in the direction :math:`n(\theta)` perpendicular to the axis, so its rolling
    radius is the support function

    .. math:: R(\theta) = \max_k\, (p_k - c)\cdot n(\theta)

    Parameters
    ----------
    points
        Vertices of every roller of the wheel, relative to the hub centre, shape ``(n, 3)``.
    axis
        Unit vector of the hub axis.
    phases
        Number of phases over a full turn.
    """
    result: np.ndarray = np.max(points @ phase_directions(axis, phases).T, axis=0)
    return result


def phase_directions(axis: np.ndarray, phases: int = 720) -> np.ndarray:
    r"""Unit directions :math:`n(\theta)` perpendicular to ``axis`` at ``phases`` phases over a
    turn, shape ``(phases, 3)``."""
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    theta = np.linspace(0.0, 2.0 * math.pi, phases, endpoint=False)
    result: np.ndarray = np.outer(np.cos(theta), e1) + np.outer(np.sin(theta), e2)
    return result


def ellipsoid_support(
    directions: np.ndarray, centre: np.ndarray, axis: np.ndarray, radius: float, half: float
) -> np.ndarray:
    r"""Support function of an ellipsoid of revolution (centre :math:`c`, unit axis
    :math:`\gamma`, semi-axes :math:`b` across and :math:`a` along):

    .. math:: h(n) = c\cdot n + \sqrt{b^2\,|n|^2 + (a^2 - b^2)\,(\gamma\cdot n)^2}

    for unit directions ``directions`` ``(m, 3)``; exact, no facets (MuJoCo collides an
    ellipsoid with the floor by the same support function)."""
    along = directions @ axis
    result: np.ndarray = directions @ centre + np.sqrt(
        radius**2 * np.sum(directions**2, axis=1) + (half**2 - radius**2) * along**2
    )
    return result


def ellipsoid_half_length(
    radius: float, r0: float, roller_angle: float, count: int, phases: int = 1440
) -> float:
    r"""Semi-axis :math:`a` along the roller of ellipsoidal rollers (semi-axis
    :math:`b = R - r_0` across) that makes the wheel's rolling radius as even as possible:

    .. math:: a = \arg\min_a \max_\theta \bigl|R(\theta; a) - R\bigr|,\qquad
              R(\theta; a) = \max_k h_k(n(\theta)),

    searched from the ellipse that osculates the barrel at the roller's centre
    (:math:`a_0 = \sqrt{\rho\,b}`, :math:`\rho` the barrel's meridian radius of curvature
    there) to :math:`1.3\,a_0`. An ellipsoid cannot be cut off, so it overlaps its
    neighbours; the support function of all of them is what rolls."""
    from scipy.optimize import minimize_scalar

    b = radius - r0
    sigma, r = profile(radius, r0, roller_angle, 1e-3 * radius, 21)
    rho = -1.0 / (2.0 * float(np.polyfit(sigma, r, 2)[0]))
    a0 = math.sqrt(rho * b)
    c, s = math.cos(roller_angle), math.sin(roller_angle)
    theta = np.linspace(0.0, 2.0 * math.pi, phases, endpoint=False)
    # hub axis y, wheel plane x-z; roller k is the bottom one turned by 2 pi k / N about y
    directions = np.stack([np.sin(theta), np.zeros_like(theta), -np.cos(theta)], axis=1)
    turns = [2.0 * math.pi * k / count for k in range(count)]
    centres = [np.array([-r0 * math.sin(t), 0.0, -r0 * math.cos(t)]) for t in turns]
    axes = [np.array([c * math.cos(t), s, -c * math.sin(t)]) for t in turns]

    def worst(a: float) -> float:
        rolling = np.max(
            [ellipsoid_support(directions, p, g, b, a) for p, g in zip(centres, axes, strict=True)],
            axis=0,
        )
        return float(np.max(np.abs(rolling - radius)))

    best = minimize_scalar(worst, bounds=(a0, 1.3 * a0), method="bounded",
                           options={"xatol": 1e-6 * radius})  # fmt: skip
    return float(best.x)
