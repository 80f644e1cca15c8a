r"""The vertices of a search as a path in time: every edge driven from rest to rest.

Edge :math:`k` (a steering curve :math:`P_k(s)`, :mod:`mecatrail.planning.steer`) is driven
over :math:`[T_k, T_k + D_k]` with :math:`s = 3\tau^2 - 2\tau^3`, :math:`\tau = (t -
T_k)/D_k`: the followed point starts and stops at rest, its acceleration along the curve's
tangent there (so its heading at the stop is the tangent's, :mod:`mecatrail.motion.reference`),
and the plan may reverse at every vertex. :math:`x_S(t)` is a polynomial of degree
:math:`3(2m + 1)` on each edge, its derivatives exact (jets, :mod:`mecatrail.motion.jet`).
The duration :math:`D_k = 1.5\max(\max_s|P_k'|/v,\ \max_{s,j}|\theta_j'|/\omega)` keeps the
followed point's speed below :math:`v` and every body's turning rate below :math:`\omega`
(:math:`\dot s \le 1.5/D_k`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecatrail.motion.jet import Jet
from mecatrail.motion.path import Derivatives, Path
from mecatrail.planning.steer import Edge

#: Default top speed of the followed point [m/s] and turning rate of any body [rad/s].
SPEED = 0.3
TURN_RATE = 0.8


def _composed(coefficients: np.ndarray) -> np.ndarray:
    """Monomial coefficients in :math:`\\tau` of :math:`P(3\\tau^2 - 2\\tau^3)`, per axis."""
    law = np.array([0.0, 0.0, 3.0, -2.0])
    out = []
    for axis in range(coefficients.shape[1]):
        total = np.zeros(1)
        power = np.ones(1)
        for c in coefficients[:, axis]:
            total = np.polynomial.polynomial.polyadd(total, c * power)
            power = np.polynomial.polynomial.polymul(power, law)
        out.append(total)
    size = max(p.size for p in out)  # numpy trims trailing zeros: an axis held constant
    return np.array([np.pad(p, (0, size - p.size)) for p in out])


@dataclass(frozen=True, eq=False)
class Timed:
    """The edges with their start times ``starts`` and durations ``durations`` [s]."""

    edges: tuple[Edge, ...]
    starts: np.ndarray
    durations: np.ndarray

    @property
    def t_end(self) -> float:
        """The plan's duration [s]."""
        return float(self.starts[-1] + self.durations[-1])

    @property
    def reverse(self) -> bool:
        """Whether the first edge is driven in reverse."""
        return self.edges[0].sign < 0

    def path(self, names: tuple[str, str]) -> Path:
        """The followed point's :class:`~mecatrail.motion.path.Path` (``names``: its
        coordinates)."""
        polys = [_composed(e.coefficients) for e in self.edges]
        starts, durations = self.starts, self.durations

        def axis(i: int) -> Derivatives:
            def jets(t: np.ndarray, order: int) -> Jet:
                t = np.asarray(t, dtype=float)
                k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(polys) - 1)
                tau = np.clip((t - starts[k]) / durations[k], 0.0, 1.0)
                rows = [np.zeros_like(t) for _ in range(order + 1)]
                for j in np.unique(k):
                    here = k == j
                    p = polys[j][i]
                    for r in range(order + 1):
                        rows[r][here] = np.polynomial.polynomial.polyval(tau[here], p)
                        rows[r][here] /= durations[j] ** r
                        p = np.polynomial.polynomial.polyder(p) if p.size > 1 else np.zeros(1)
                return Jet.from_derivatives(rows)

            return jets

        text = f"{len(self.edges)} planned edges"
        return Path(names, (axis(0), axis(1)), self.t_end, text)


def timed(edges: list[Edge], rates: list[float], speed: float, turn_rate: float) -> Timed:
    """Durations for ``edges`` (``rates[k]``: the largest :math:`|\\theta_j'|` of any body
    along edge ``k``, per unit of its parameter)."""
    durations = []
    for e, rate in zip(edges, rates, strict=True):
        s = np.linspace(0.0, 1.0, 65)
        fast = float(np.hypot(*e.derivatives(s, 1)[1].T).max())
        durations.append(1.5 * max(fast / speed, float(rate) / turn_rate, 1e-3))
    d = np.array(durations)
    return Timed(tuple(edges), np.concatenate([[0.0], np.cumsum(d)[:-1]]), d)
