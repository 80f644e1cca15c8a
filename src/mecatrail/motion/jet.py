r"""Truncated Taylor series ("jets") of functions of time, vectorized over many times.

A jet of order :math:`m` holds the normalized Taylor coefficients
:math:`c_k = f^{(k)}(t)/k!`, :math:`k = 0..m`, of a function at each of ``N`` times, as an
array of shape ``(m + 1, N)``. Arithmetic on jets is exact arithmetic on the truncated series
(Griewank and Walther, *Evaluating Derivatives*, 2nd ed., SIAM 2008, ch. 13):

.. math:: (ab)_k = \sum_{j=0}^{k} a_j b_{k-j},\qquad
          (a/b)_k = \Bigl(a_k - \sum_{j=1}^{k} b_j (a/b)_{k-j}\Bigr)/b_0,

and for :math:`s = \sin u`, :math:`c = \cos u`:
:math:`s_k = \tfrac1k\sum_{j=1}^k j u_j c_{k-j}`, :math:`c_k = -\tfrac1k\sum_{j=1}^k j u_j s_{k-j}`.
The heading of a velocity, :math:`\operatorname{atan2}(y, x)`, is the integral of
:math:`(x\dot y - y\dot x)/(x^2 + y^2)`. So the derivatives of the trailer heading, the hitch
point and the robot centre follow from the reference's derivatives without SymPy per sample
and without finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Jet:
    """Taylor coefficients ``c`` of shape ``(order + 1, N)``."""

    c: np.ndarray

    @classmethod
    def from_derivatives(cls, derivatives: list[np.ndarray]) -> Jet:
        """The jet of ``[f, f', f'', ...]`` (each shape ``(N,)``)."""
        rows = [np.asarray(d, dtype=float) / math.factorial(k) for k, d in enumerate(derivatives)]
        return cls(np.array(np.broadcast_arrays(*rows)))

    @classmethod
    def constant(cls, value: float | np.ndarray, order: int, n: int) -> Jet:
        """A constant (derivatives zero)."""
        c = np.zeros((order + 1, n))
        c[0] = value
        return cls(c)

    @property
    def order(self) -> int:
        """Highest derivative held."""
        return self.c.shape[0] - 1

    def derivative(self, k: int = 0) -> np.ndarray:
        """The ``k``-th derivative at every time."""
        return self.c[k] * math.factorial(k)

    def truncate(self, order: int) -> Jet:
        """The same series to a lower order."""
        return Jet(self.c[: order + 1])

    def d(self) -> Jet:
        """The jet of the time derivative (one order less)."""
        k = np.arange(1, self.order + 1)[:, None]
        return Jet(self.c[1:] * k)

    def integral(self, value: np.ndarray) -> Jet:
        """The jet whose derivative is this one and whose value is ``value``."""
        k = np.arange(1, self.order + 2)[:, None]
        return Jet(np.vstack([np.asarray(value, dtype=float)[None, :], self.c / k]))

    def _pair(self, other: Jet | float) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(other, Jet):
            m = min(self.order, other.order)
            return self.c[: m + 1], other.c[: m + 1]
        b = np.zeros_like(self.c)
        b[0] = other
        return self.c, b

    def __add__(self, other: Jet | float) -> Jet:
        a, b = self._pair(other)
        return Jet(a + b)

    __radd__ = __add__

    def __sub__(self, other: Jet | float) -> Jet:
        a, b = self._pair(other)
        return Jet(a - b)

    def __rsub__(self, other: float) -> Jet:
        return (-self) + other

    def __neg__(self) -> Jet:
        return Jet(-self.c)

    def __mul__(self, other: Jet | float) -> Jet:
        if not isinstance(other, Jet):
            return Jet(self.c * other)
        a, b = self._pair(other)
        out = np.zeros_like(a)
        for k in range(a.shape[0]):
            out[k] = np.einsum("jn,jn->n", a[: k + 1], b[k::-1])
        return Jet(out)

    __rmul__ = __mul__

    def __truediv__(self, other: Jet | float) -> Jet:
        if not isinstance(other, Jet):
            return Jet(self.c / other)
        a, b = self._pair(other)
        out = np.zeros_like(a)
        for k in range(a.shape[0]):
            out[k] = (a[k] - np.einsum("jn,jn->n", b[1 : k + 1], out[k - 1 :: -1][:k])) / b[0]
        return Jet(out)


def sincos(u: Jet) -> tuple[Jet, Jet]:
    """``(sin u, cos u)`` as jets."""
    s = np.zeros_like(u.c)
    c = np.zeros_like(u.c)
    s[0], c[0] = np.sin(u.c[0]), np.cos(u.c[0])
    for k in range(1, u.order + 1):
        j = np.arange(1, k + 1)[:, None]
        s[k] = np.sum(j * u.c[1 : k + 1] * c[k - 1 :: -1][:k], axis=0) / k
        c[k] = -np.sum(j * u.c[1 : k + 1] * s[k - 1 :: -1][:k], axis=0) / k
    return Jet(s), Jet(c)


def atan2(y: Jet, x: Jet, value: np.ndarray | None = None) -> Jet:
    r"""The angle of the vector ``(x, y)``, one order less than its inputs' common order:
    :math:`\theta = \operatorname{atan2}(y, x)`, :math:`\dot\theta = (x\dot y - y\dot x)/(x^2+y^2)`.

    ``value`` replaces :math:`\theta_0` (e.g. unwrapped); the caller keeps ``(x, y)`` away
    from zero (a stop is handled where the heading is needed, not here).
    """
    order = min(x.order, y.order)
    x, y = x.truncate(order), y.truncate(order)
    rate = (x.truncate(order - 1) * y.d() - y.truncate(order - 1) * x.d()) / (
        x.truncate(order - 1) * x.truncate(order - 1)
        + y.truncate(order - 1) * y.truncate(order - 1)
    )
    theta0 = np.arctan2(y.c[0], x.c[0]) if value is None else value
    return rate.integral(theta0)
