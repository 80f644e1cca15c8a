"""Truncated multivariate Taylor series ("jets") of SymPy expressions, evaluated numerically.

A jet of order ``D`` in variables ``s_1..s_m`` at a point ``s0`` holds the coefficients
:math:`c_\\alpha = \\partial^\\alpha f(s_0)/\\alpha!` for :math:`|\\alpha| \\le D`. Sums,
products and smooth functions of jets are jets again, so an expression tree is evaluated on
jets exactly as on numbers (forward-mode automatic differentiation to order ``D``). This lets
:mod:`mecatrail.analysis.liealgebra` form iterated Lie brackets without symbolic expression swell.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from mecatrail.core.errors import MecatrailError


class JetAlgebra:
    """Arithmetic on jets of order ``order`` in ``m`` variables."""

    def __init__(self, m: int, order: int) -> None:
        self.m = m
        self.order = order
        self.indices: list[tuple[int, ...]] = [
            alpha for degree in range(order + 1) for alpha in _compositions(degree, m)
        ]
        self.position = {alpha: k for k, alpha in enumerate(self.indices)}
        self.size = len(self.indices)
        self.degree = np.array([sum(a) for a in self.indices])
        i, j, k = [], [], []
        for a, alpha in enumerate(self.indices):
            for b, beta in enumerate(self.indices):
                if self.degree[a] + self.degree[b] <= order:
                    i.append(a)
                    j.append(b)
                    k.append(self.position[tuple(x + y for x, y in zip(alpha, beta, strict=True))])
        self._i, self._j, self._k = np.array(i), np.array(j), np.array(k)
        # d/ds_v maps coefficient of alpha to alpha - e_v with factor alpha_v
        self._derivative: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for v in range(m):
            src, dst, factor = [], [], []
            for a, alpha in enumerate(self.indices):
                if alpha[v] > 0:
                    lower = tuple(x - (1 if w == v else 0) for w, x in enumerate(alpha))
                    src.append(a)
                    dst.append(self.position[lower])
                    factor.append(alpha[v])
            self._derivative.append((np.array(src), np.array(dst), np.array(factor, float)))

    def constant(self, value: float) -> np.ndarray:
        jet = np.zeros(self.size)
        jet[0] = value
        return jet

    def variable(self, v: int, value: float) -> np.ndarray:
        jet = self.constant(value)
        if self.order >= 1:
            jet[self.position[tuple(1 if w == v else 0 for w in range(self.m))]] = 1.0
        return jet

    def mul(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Product, truncated at the order (``b`` may be a stack of jets, shape (..., N)):
        :math:`(ab)_\\gamma = \\sum_{\\alpha + \\beta = \\gamma} a_\\alpha b_\\beta`.

        The pair products are summed into their ``gamma`` by ``np.bincount``, in the same
        order as ``np.add.at`` would (bit for bit the same sums), several times faster."""
        products = a[..., self._i] * b[..., self._j]
        shape = products.shape[:-1]
        rows = math.prod(shape)
        index = (self._k + self.size * np.arange(rows)[:, None]).ravel()
        out = np.bincount(index, weights=products.ravel(), minlength=rows * self.size)
        return out.reshape(*shape, self.size)

    def derivative(self, jet: np.ndarray, v: int) -> np.ndarray:
        """Partial derivative by variable ``v`` (the result is exact to one order less)."""
        src, dst, factor = self._derivative[v]
        out = np.zeros_like(jet)
        out[..., dst] = jet[..., src] * factor
        return out

    def compose(self, jet: np.ndarray, taylor: Sequence[float]) -> np.ndarray:
        """``f(jet)`` from the Taylor coefficients ``f^(k)(x0)/k!`` of ``f`` at ``x0 = jet[0]``."""
        h = jet.copy()
        h[0] = 0.0
        result = self.constant(taylor[self.order] if len(taylor) > self.order else 0.0)
        for k in range(min(self.order, len(taylor) - 1), -1, -1):
            result = self.mul(result, h)
            result[0] += taylor[k]
        return result


def _compositions(degree: int, m: int) -> list[tuple[int, ...]]:
    """All multi-indices of ``m`` entries summing to ``degree``."""
    result = []
    for cuts in itertools.combinations(range(degree + m - 1), m - 1):
        bounds = (-1, *cuts, degree + m - 1)
        result.append(tuple(bounds[i + 1] - bounds[i] - 1 for i in range(m)))
    return result


def _taylor(name: str, x0: float, order: int, exponent: float = 1.0) -> list[float]:
    """Taylor coefficients of an elementary function at ``x0`` up to ``order``."""
    if name == "sin":
        cycle = [math.sin(x0), math.cos(x0), -math.sin(x0), -math.cos(x0)]
        return [cycle[k % 4] / math.factorial(k) for k in range(order + 1)]
    if name == "cos":
        cycle = [math.cos(x0), -math.sin(x0), -math.cos(x0), math.sin(x0)]
        return [cycle[k % 4] / math.factorial(k) for k in range(order + 1)]
    if name == "exp":
        return [math.exp(x0) / math.factorial(k) for k in range(order + 1)]
    if name == "log":
        if not x0 > 0:
            raise MecatrailError(f"jets: log at {x0!r} is not defined")
        return [math.log(x0)] + [(-1) ** (k - 1) / (k * x0**k) for k in range(1, order + 1)]
    if name == "pow":
        if (x0 < 0 and not float(exponent).is_integer()) or (x0 == 0 and exponent < order):
            raise MecatrailError(f"jets: {x0!r} ** {exponent!r} has no Taylor series there")
        coefficients, binomial = [], 1.0
        for k in range(order + 1):
            coefficients.append(binomial * x0 ** (exponent - k))
            binomial *= (exponent - k) / (k + 1)
        return coefficients
    raise MecatrailError(f"jets: function {name!r} is not supported")


def evaluate(
    exprs: Sequence[sp.Expr],
    variables: Sequence[sp.Symbol],
    point: Mapping[sp.Symbol, float],
    algebra: JetAlgebra,
) -> np.ndarray:
    """Jets of ``exprs`` in ``variables`` at ``point`` (other symbols: their point values)."""
    index = {v: k for k, v in enumerate(variables)}
    memo: dict[sp.Basic, np.ndarray] = {}
    functions: dict[type, str] = {sp.sin: "sin", sp.cos: "cos", sp.exp: "exp", sp.log: "log"}

    def jet(e: sp.Basic) -> np.ndarray:
        if e in memo:
            return memo[e]
        if e.is_Number or e.is_NumberSymbol:
            value = algebra.constant(float(e))
        elif isinstance(e, sp.Symbol):
            if e in index:
                value = algebra.variable(index[e], float(point[e]))
            elif e in point:
                value = algebra.constant(float(point[e]))
            else:
                raise MecatrailError(f"jets: no value for {e}")
        elif isinstance(e, sp.Add):
            value = sum((jet(a) for a in e.args), algebra.constant(0.0))
        elif isinstance(e, sp.Mul):
            value = algebra.constant(1.0)
            for a in e.args:
                value = algebra.mul(value, jet(a))
        elif isinstance(e, sp.Pow) and e.exp.is_Number:
            base = jet(e.base)
            if e.exp.is_Integer and e.exp > 0:
                value = algebra.constant(1.0)
                for _ in range(int(e.exp)):
                    value = algebra.mul(value, base)
            else:
                taylor = _taylor("pow", base[0], algebra.order, float(e.exp))
                value = algebra.compose(base, taylor)
        elif type(e) in functions:
            inner = jet(e.args[0])
            value = algebra.compose(inner, _taylor(functions[type(e)], inner[0], algebra.order))
        elif isinstance(e, sp.tan):
            value = jet(sp.sin(e.args[0]) / sp.cos(e.args[0]))
        else:
            raise MecatrailError(f"jets: cannot expand {e}")
        memo[e] = value
        return value

    return np.array([jet(sp.sympify(e)) for e in exprs])


JetField = Callable[[np.ndarray], np.ndarray]
