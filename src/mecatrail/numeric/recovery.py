r"""The recovered coordinates as numbers, for the reduced integration with any inputs.

With inputs that vary in time (:func:`~mecatrail.analysis.reduction.reduce_kinematics`
with ``constant_inputs=False``) only the coordinates the integrals leave free are
integrated, ``y = q_I``; each recovered coordinate follows from its integral,

.. math::

    q_r = \rho_r(q) + k_r, \qquad k_r = q_r(0) - \rho_r(q(0)),

evaluated in the order of the reduction (a recovery may use one before it). This module
prints the :math:`\rho_r` through :mod:`mecatrail.numeric.printer` into plain Python.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.analysis.reduction import reduce_kinematics
from mecatrail.numeric.printer import compile_expressions


@dataclass(frozen=True, eq=False)
class NumericRecovery:
    """The integrated coordinates and the recoveries of the others.

    Attributes
    ----------
    integrated
        Indices in ``q`` of the integrated coordinates (in the order of ``y``).
    recovered
        ``(index in q, rho(q, p))`` in evaluation order.
    """

    integrated: tuple[int, ...]
    recovered: tuple[tuple[int, Callable[..., np.ndarray]], ...]

    def constants(self, q0: np.ndarray, p: np.ndarray) -> np.ndarray:
        """:math:`k_r = q_r(0) - \\rho_r(q(0))`."""
        return np.array([q0[i] - rho(q0, p)[0] for i, rho in self.recovered])

    def full(self, y: np.ndarray, k: np.ndarray, p: np.ndarray, n: int) -> np.ndarray:
        """The full state from the integrated part ``y`` and the constants ``k``."""
        q = np.zeros(n)
        q[list(self.integrated)] = y
        for (i, rho), constant in zip(self.recovered, k, strict=True):
            q[i] = rho(q, p)[0] + constant
        return q

    def state(self, q0: np.ndarray, p: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        """``y -> q``: :meth:`full` with the constants of the initial state ``q0``."""
        k = self.constants(q0, p)
        n = q0.size
        return lambda y: self.full(y, k, p, n)


_CACHE: dict[int, tuple[Kinematics, NumericRecovery]] = {}


def compile_recovery(kinematics: Kinematics) -> NumericRecovery:
    """The reduction of ``kinematics`` for any inputs, with its recoveries compiled
    (memoized per ``kinematics`` object)."""
    hit = _CACHE.get(id(kinematics))
    if hit is not None and hit[0] is kinematics:
        return hit[1]
    plan = reduce_kinematics(kinematics, constant_inputs=False)
    q = kinematics.coordinates
    arrays = {"q": q, "p": kinematics.constraints.parameter_symbols}
    recovered = tuple(
        (q.index(r.coordinate), compile_expressions([r.expr], arrays, f"recovery {r.coordinate}"))
        for r in plan.recovered
    )
    result = NumericRecovery(tuple(q.index(s) for s in plan.integrated), recovered)
    _CACHE[id(kinematics)] = (kinematics, result)
    return result
