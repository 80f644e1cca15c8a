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

from collections.abc import Mapping, Sequence

import numpy as np
import sympy as sp

from mecatrail.kinematics import numeric_rank


def bracket(f: sp.Matrix, g: sp.Matrix, q: sp.Matrix) -> sp.Matrix:
    r"""The Lie bracket.

    .. math:: [f, g] = \frac{\partial g}{\partial q} f - \frac{\partial f}{\partial q} g
    """
    return g.jacobian(q) * f - f.jacobian(q) * g


def closure_rank(
    fields: list[sp.Matrix],
    q: sp.Matrix,
    points: Sequence[Mapping[sp.Symbol, float]],
    max_depth: int | None = None,
) -> int:
    """Generic rank of the involutive closure of ``fields``.

    Brackets are formed breadth first, ``[g_i, v]`` for each field ``g_i`` and each vector
    ``v`` added at the previous depth; a new vector is kept only if it raises the rank at the
    sample ``points`` (the rank of a distribution is the largest over generic points). The
    search stops when a depth adds nothing or the rank reaches ``len(q)``.
    """
    n = len(q)

    exact_points = [{s: sp.Float(v, 30) for s, v in point.items()} for point in points]

    def values(vector: sp.Matrix) -> np.ndarray:
        return np.concatenate(
            [
                np.array([float(e.xreplace(point)) for e in vector], dtype=float)
                for point in exact_points
            ]
        )

    basis: list[sp.Matrix] = []
    samples: list[np.ndarray] = []

    def rank_with(candidate: np.ndarray) -> int:
        stacked = np.array([*samples, candidate])
        per_point = stacked.reshape(len(stacked), len(points), n)
        return max(numeric_rank(per_point[:, k, :]) for k in range(len(points)))

    def current_rank() -> int:
        if not samples:
            return 0
        per_point = np.array(samples).reshape(len(samples), len(points), n)
        return max(numeric_rank(per_point[:, k, :]) for k in range(len(points)))

    frontier: list[sp.Matrix] = []
    for field_ in fields:
        sample = values(field_)
        if rank_with(sample) > current_rank():
            basis.append(field_)
            samples.append(sample)
            frontier.append(field_)
    depth = 1
    while frontier and current_rank() < n and (max_depth is None or depth < max_depth):
        new: list[sp.Matrix] = []
        for g in fields:
            for v in frontier:
                candidate = bracket(g, v, q)
                if candidate.is_zero_matrix:
                    continue
                sample = values(candidate)
                if rank_with(sample) > current_rank():
                    basis.append(candidate)
                    samples.append(sample)
                    new.append(candidate)
                    if current_rank() == n:
                        return n
        frontier = new
        depth += 1
    return current_rank()
