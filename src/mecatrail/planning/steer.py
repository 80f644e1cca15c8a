r"""The steering function of the search: a polynomial curve of the followed point between two
poses, with the curvature (and its derivatives) zero at both ends.

Between the poses :math:`a = (x_a, y_a, \chi_a)` and :math:`b` the followed point runs along
the Hermite polynomial :math:`P(s)`, :math:`s \in [0, 1]`, of degree :math:`2m + 1` with

.. math::
    P(0) = a,\quad P(1) = b,\quad P'(0) = \sigma L\,e(\chi_a),\quad P'(1) = \sigma L\,e(\chi_b),
    \quad P^{(k)}(0) = P^{(k)}(1) = 0\ (2 \le k \le m),

:math:`e(\chi) = (\cos\chi, \sin\chi)`, :math:`L = |b - a|` the chord, :math:`\sigma = +1`
forwards and :math:`-1` in reverse (the trailer leads). The curvature
:math:`\kappa = P'\times P''/|P'|^3` and its first :math:`m - 2` derivatives vanish at both
ends, so every hitch of an on-axle chain stands straight there (its angle is a function of
the curvature and its derivatives) and edges join at rest without a jump in any coordinate:
a plan stops at every vertex of the search, and may switch direction there.
The direction of an edge (``direction="both"``) is
:math:`\sigma = \operatorname{sign}\,(b - a)\cdot(e(\chi_a) + e(\chi_b))`: the edge from
:math:`b` to :math:`a` is the same curve driven the other way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

#: Directions a plan may drive.
DIRECTIONS = ("both", "forward", "reverse")


@lru_cache(maxsize=8)
def _basis(m: int) -> np.ndarray:
    """``(2m + 2, 2m + 2)``: monomial coefficients from the end conditions
    ``[P(0), P'(0), ..., P^(m)(0), P(1), ..., P^(m)(1)]``."""
    n = 2 * m + 2
    rows = np.zeros((n, n))
    for k in range(m + 1):
        for j in range(k, n):  # d^k/ds^k s^j = j!/(j-k)! s^(j-k)
            factor = math.factorial(j) / math.factorial(j - k)
            if j == k:
                rows[k, j] = factor
            rows[m + 1 + k, j] = factor
    return np.linalg.inv(rows)


@dataclass(frozen=True, eq=False)
class Edge:
    """The curve between two poses: monomial coefficients ``(degree + 1, 2)`` in ``s``, its
    direction ``sign`` (+1 forwards, -1 in reverse) and its end poses ``a``, ``b``."""

    coefficients: np.ndarray
    sign: float
    a: tuple[float, float, float]
    b: tuple[float, float, float]

    def derivatives(self, s: np.ndarray, order: int) -> list[np.ndarray]:
        """``[P, P', ..., P^(order)]`` at the parameters ``s``, each ``(N, 2)``."""
        powers = _powers(np.asarray(s, dtype=float), self.coefficients.shape[0])
        return [powers @ (d @ self.coefficients) for d in _differentiation(
            self.coefficients.shape[0], order)]  # fmt: skip

    def length(self) -> float:
        r""":math:`\int_0^1 |P'(s)|\,ds` (16-point Gauss-Legendre)."""
        x, w = _gauss()
        velocity = self.derivatives(x, 1)[1]
        return float(np.sum(w * np.hypot(velocity[:, 0], velocity[:, 1])))


@lru_cache(maxsize=4)
def _gauss() -> tuple[np.ndarray, np.ndarray]:
    """16 Gauss-Legendre nodes and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(16)
    return 0.5 * (x + 1.0), 0.5 * w


def _powers(s: np.ndarray, n: int) -> np.ndarray:
    """``(N, n)``: ``s**j``, ``j = 0..n-1``."""
    return np.asarray(s[:, None] ** np.arange(n)[None, :])


@lru_cache(maxsize=32)
def _differentiation(n: int, order: int) -> tuple[np.ndarray, ...]:
    """``D^k`` ``(n, n)`` for ``k = 0..order``: monomial coefficients of the ``k``-th
    derivative from those of the polynomial."""
    d = np.zeros((n, n))
    for j in range(1, n):
        d[j - 1, j] = j
    out = [np.eye(n)]
    for _ in range(order):
        out.append(d @ out[-1])
    return tuple(out)


def sign_of(a: tuple[float, ...], b: tuple[float, ...], direction: str) -> float:
    """The direction of the edge from ``a`` to ``b`` (see the module doc)."""
    if direction == "forward":
        return 1.0
    if direction == "reverse":
        return -1.0
    along = (b[0] - a[0]) * (math.cos(a[2]) + math.cos(b[2])) + (b[1] - a[1]) * (
        math.sin(a[2]) + math.sin(b[2])
    )
    return 1.0 if along >= 0 else -1.0


def edge(a: tuple[float, ...], b: tuple[float, ...], sign: float, m: int) -> Edge:
    """The curve from ``a`` to ``b`` (poses ``(x, y, chi)``), driven with ``sign``, its
    derivatives of orders 2..``m`` zero at both ends."""
    chord = math.hypot(b[0] - a[0], b[1] - a[1])
    conditions = np.zeros((2 * m + 2, 2))
    conditions[0] = a[0], a[1]
    conditions[1] = sign * chord * math.cos(a[2]), sign * chord * math.sin(a[2])
    conditions[m + 1] = b[0], b[1]
    conditions[m + 2] = sign * chord * math.cos(b[2]), sign * chord * math.sin(b[2])
    coefficients = _basis(m) @ conditions
    pose_a = (float(a[0]), float(a[1]), float(a[2]))
    pose_b = (float(b[0]), float(b[1]), float(b[2]))
    return Edge(coefficients, sign, pose_a, pose_b)
