r"""The benchmark's baseline: the usual SymPy + ``lambdify`` workflow for
:math:`\dot q = G(q)\,u`, without mecatrail's fast path.

mecatrail's derived ``G`` (the same equations), turned into a NumPy function of
``(q, p, u)`` by :func:`sympy.lambdify`, as a researcher would before calling
:func:`scipy.integrate.solve_ivp`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from mecatrail.analysis.kinematics import solve
from mecatrail.model.geometry import Train

#: ``f(t, q, p, u) -> q_dot``, the right-hand side ``solve_ivp`` calls.
Rhs = Callable[[float, np.ndarray, np.ndarray, np.ndarray], object]


def lambdified(
    train: Train, independent: Sequence[str] | None
) -> tuple[Rhs, tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """``(f, coordinates, parameters, independent)``: ``f(t, q, p, u) = G(q; p) u`` by
    ``lambdify``, and the names in the order of ``q``, ``p`` and ``u``."""
    kin = solve(train, independent or None)
    p = kin.constraints.parameter_symbols
    f = sp.lambdify((kin.coordinates, p, kin.independent), list(kin.G * sp.Matrix(kin.independent)))

    def rhs(t: float, q: np.ndarray, pv: np.ndarray, uv: np.ndarray) -> object:
        return f(q, pv, uv)

    names = (tuple(str(s) for s in kin.coordinates), tuple(str(s) for s in p))
    return rhs, *names, tuple(str(s) for s in kin.independent)


def values(names: Sequence[str], given: Mapping[str, float]) -> np.ndarray:
    """``given`` in the order ``names`` (0 where missing)."""
    return np.array([float(given.get(n, 0.0)) for n in names])
