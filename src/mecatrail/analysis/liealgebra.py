"""Lie brackets of vector fields and the rank of the closure of a distribution.

The admissible velocities span the distribution :math:`\\Delta = \\operatorname{span}\\{g_1,
\\dots, g_m\\}` (the columns of ``G``). By Frobenius (and Chow-Rashevskii for the
reachable set), the number of independent integrals of the constraints is
:math:`n - \\operatorname{rank}\\bar\\Delta` where :math:`\\bar\\Delta` is the smallest
involutive distribution containing :math:`\\Delta`: it is spanned by the fields and their
iterated brackets

.. math:: [f, g] = \\frac{\\partial g}{\\partial q} f - \\frac{\\partial f}{\\partial q} g.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from mecatrail.analysis.jets import JetAlgebra, evaluate
from mecatrail.analysis.rank import max_rank
from mecatrail.core.errors import MecatrailWarning

MAX_ORDER = 24
"""The highest jet order :func:`closure` raises the order to before it gives up."""

MAX_JET_SIZE = 60_000
"""The most coefficients a jet may have (``comb(variables + order, order)``): a higher order
in as many variables is not tried, and the rank found so far is a lower bound (the work of
one product grows with the square of this)."""


BOUND_TEXT = {"lower": "a lower bound", "upper": "an upper bound", "neither": "uncertain"}
"""How the text, the CLI and :class:`RankUncertainWarning` name :attr:`Closure.bound`."""


class RankUncertainWarning(MecatrailWarning):
    """The closure's rank is not certain: a lower bound only (the jets ran out of order
    before the bracket search ended, so deeper brackets might still raise it), or an upper
    bound only (composed along a chain of two or more carts, ``docs/analysis.md``), or
    neither (both at once); the message says which, and why (:attr:`Closure.bound`)."""


@dataclass(frozen=True)
class Closure:
    """The rank of the involutive closure and whether it is certain.

    Attributes
    ----------
    rank
        The generic rank found.
    certain
        False if the search stopped because the jet order ran out (at ``order``), so the
        rank is only a lower bound.
    order
        The jet order of the last search.
    reason
        Why the search stopped short, when ``certain`` is false.
    bound
        What ``rank`` is when ``certain`` is false: ``"lower"`` (the search stopped
        short), ``"upper"`` (a rank composed along a chain, proved an upper bound only,
        :func:`mecatrail.analysis.report.composed_counts`) or ``"neither"`` (both).
    """

    rank: int
    certain: bool
    order: int
    reason: str = ""
    bound: str = "lower"


def bracket(f: sp.Matrix, g: sp.Matrix, q: sp.Matrix) -> sp.Matrix:
    r"""The Lie bracket.

    .. math:: [f, g] = \frac{\partial g}{\partial q} f - \frac{\partial f}{\partial q} g
    """
    return g.jacobian(q) * f - f.jacobian(q) * g


def jet_bracket(
    algebra: JetAlgebra, slots: Sequence[int], f: np.ndarray, g: np.ndarray
) -> np.ndarray:
    r"""The Lie bracket of two fields given as jets, shape ``(n, N)``.

    .. math:: [f, g]_i = \sum_v f_v\,\partial_v g_i - g_v\,\partial_v f_i

    where ``v`` runs over the jet variables and ``slots[v]`` is the component of the
    coordinate that variable stands for; the other coordinates do not enter the fields.
    """
    total = np.zeros_like(f)
    for v, slot in enumerate(slots):
        total += algebra.mul(f[slot], algebra.derivative(g, v))
        total -= algebra.mul(g[slot], algebra.derivative(f, v))
    return total


def closure_rank(
    fields: list[sp.Matrix],
    q: sp.Matrix,
    points: Sequence[Mapping[sp.Symbol, float]],
    max_depth: int | None = None,
    order: int = 6,
    max_order: int = MAX_ORDER,
) -> int:
    """Generic rank of the involutive closure of ``fields`` (see :func:`closure`), with a
    :class:`RankUncertainWarning` if it is only a lower bound."""
    found = closure(fields, q, points, max_depth, order, max_order)
    if not found.certain:
        warn_uncertain(found)
    return found.rank


def warn_uncertain(found: Closure) -> None:
    """Issue the :class:`RankUncertainWarning` for an uncertain closure rank."""
    why = found.reason or (
        f"the jets ran out of order at {found.order} before the bracket search ended "
        "(raise max_order)"
    )
    warnings.warn(
        f"closure rank {found.rank} is {BOUND_TEXT[found.bound]}: {why}",
        RankUncertainWarning,
        stacklevel=3,
    )


def closure(
    fields: list[sp.Matrix],
    q: sp.Matrix,
    points: Sequence[Mapping[sp.Symbol, float]],
    max_depth: int | None = None,
    order: int = 6,
    max_order: int = MAX_ORDER,
) -> Closure:
    """Generic rank of the involutive closure of ``fields``, and whether it is certain.

    Brackets are formed breadth first, ``[g_i, v]`` for each field ``g_i`` and each vector
    ``v`` added at the previous depth; a new vector is kept only if it raises the rank at the
    sample ``points`` (the rank of a distribution is the largest over generic points). The
    search stops when a depth adds nothing or the rank reaches ``len(q)``.

    The brackets are computed on jets (:mod:`.jets`): truncated Taylor series of the
    fields at each point, so the iterated derivatives cost no symbolic expression swell. A
    bracket of depth ``d`` needs order ``d - 1``; if the search runs out of order before it
    ends, it starts again with twice the order, up to ``max_order``; if it runs out there,
    the rank is a lower bound and ``certain`` is false. The ranks are those of
    :mod:`.rank` (columns scaled, the largest over the points).
    """
    n = len(q)
    coordinates = list(q)
    used = sorted(set().union(*(f.free_symbols for f in fields)) & set(coordinates), key=str)
    order = min(order, max_order)
    rank = 0
    while True:
        size = math.comb(max(len(used), 1) + order, order)
        if size > MAX_JET_SIZE:
            return Closure(
                rank,
                False,
                order,
                f"jets of order {order} in {len(used)} variables would have {size} "
                f"coefficients, over the limit of {MAX_JET_SIZE}",
            )
        rank, exhausted = _closure_rank_jets(fields, coordinates, used, points, max_depth, order)
        if not exhausted or rank == n:
            return Closure(rank, True, order)
        if order >= max_order:
            return Closure(rank, False, order)
        order = min(2 * order, max_order)


def _closure_rank_jets(
    fields: list[sp.Matrix],
    coordinates: list[sp.Symbol],
    used: list[sp.Symbol],
    points: Sequence[Mapping[sp.Symbol, float]],
    max_depth: int | None,
    order: int,
) -> tuple[int, bool]:
    n = len(coordinates)
    algebra = JetAlgebra(max(len(used), 1), order)
    slots = [coordinates.index(v) for v in used]
    variables = used or [sp.Dummy()]
    # jets[k][point] has shape (n, N); valid order per vector
    base = [[evaluate(list(f), variables, point, algebra) for point in points] for f in fields]

    def bracket_jets(f: list[np.ndarray], g: list[np.ndarray]) -> list[np.ndarray]:
        return [jet_bracket(algebra, slots, fp, gp) for fp, gp in zip(f, g, strict=True)]

    samples: list[list[np.ndarray]] = []

    def rank(candidate: list[np.ndarray] | None = None) -> int:
        vectors = [*samples, candidate] if candidate is not None else samples
        if not vectors:
            return 0
        return max_rank([np.array([v[k][:, 0] for v in vectors]) for k in range(len(points))])

    frontier: list[tuple[list[np.ndarray], int]] = []
    for jets_ in base:
        if rank(jets_) > rank():
            samples.append(jets_)
            frontier.append((jets_, order))
    depth = 1
    exhausted = False
    while frontier and rank() < n and (max_depth is None or depth < max_depth):
        new: list[tuple[list[np.ndarray], int]] = []
        for g in base:
            for v, valid in frontier:
                if valid < 1:
                    exhausted = True
                    continue
                candidate = bracket_jets(g, v)
                if rank(candidate) > rank():
                    samples.append(candidate)
                    new.append((candidate, valid - 1))
                    if rank() == n:
                        return n, False
        frontier = new
        depth += 1
    return rank(), exhausted
