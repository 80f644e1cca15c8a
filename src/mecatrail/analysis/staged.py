"""Solving the velocity system for the dependent velocities, body by body where it can.

The kept rows of the velocity system (see :mod:`.independent`) are linear in the unknowns;
this module solves them for every unknown as a linear form in the independent velocities.
Solving body by body (block lower triangular rows) keeps the expressions small.
"""

from __future__ import annotations

import sympy as sp

from mecatrail.constraints.derive import Constraints
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol


def _solve_by_body(
    constraints: Constraints,
    matrix: sp.Matrix,
    variables: tuple[sp.Symbol, ...],
    rows: list[int],
    unknown_idx: list[int],
    u: list[sp.Symbol],
) -> dict[sp.Symbol, sp.Expr] | None:
    """Solve body by body, front to back: the lead body's wheel rows for its unknowns, then
    for each trailer its hitch rows and wheel rows for its own unknowns, the bodies in front
    already known. The rows are block lower triangular in this order, so each block is a
    small square system. Returns ``None`` when the blocks are not square (then the caller
    solves all rows at once)."""
    train = constraints.train
    n_frame = len(constraints.frame)
    unknown = {variables[i] for i in unknown_idx}
    solution: dict[sp.Symbol, sp.Expr] = {}
    owner = [-1] * n_frame + [row.body for row in constraints.rows]
    for k, body in enumerate(train.bodies):
        angle = train.own_angle(k)
        block = [i for i in rows if owner[i] == k]
        names = [*constraints.quasi[2 * k : 2 * k + 2]] + [
            symbol(n + DOT) for n in (angle, *(w.name for w in body.wheels))
        ]
        block_unknowns = [v for v in names if v in unknown]
        if len(block) != len(block_unknowns):
            return None
        columns = [variables.index(v) for v in block_unknowns]
        a = matrix.extract(block, columns)
        rest = []
        for i in block:
            others = sum(
                (matrix[i, j] * variables[j] for j in range(len(variables)) if j not in columns),
                sp.Integer(0),
            )
            rest.append(-sp.expand(others.xreplace(solution)))
        if a.det() == 0:
            return None
        x = a.LUsolve(sp.Matrix(rest))
        for v, expr in zip(block_unknowns, x, strict=True):
            expanded = sp.expand(expr)
            solution[v] = sum((sp.cancel(expanded.coeff(w)) * w for w in u), sp.Integer(0))
    if set(solution) != unknown:
        return None
    return solution


def solve_staged(
    constraints: Constraints,
    matrix: sp.Matrix,
    variables: tuple[sp.Symbol, ...],
    keep: list[int],
    independent: tuple[str, ...],
) -> dict[sp.Symbol, sp.Expr]:
    """Solve the kept rows for every variable not in ``independent``.

    When no position rate is independent, the wheel and hitch rows are solved first (their
    coefficients hold only parameters and hitch angles) and the frame relations (eq. 2) give
    the position rates afterwards, as in the paper. Otherwise all rows are solved together.
    """
    names = [str(v) for v in variables]
    u = [symbol(n) for n in independent]
    positions = {name + DOT for body in constraints.train.bodies for name in body.position}
    n_frame = len(constraints.frame)
    staged = not (set(independent) & positions)
    first = [i for i in keep if i >= n_frame] if staged else keep
    unknown_idx = [
        i
        for i, n in enumerate(names)
        if n not in independent and (not staged or n not in positions)
    ]
    solution = (
        _solve_by_body(constraints, matrix, variables, first, unknown_idx, u) if staged else None
    )
    if solution is None:
        unknowns = [variables[i] for i in unknown_idx]
        a = matrix.extract(first, unknown_idx)
        b = -matrix.extract(first, [names.index(n) for n in independent]) * sp.Matrix(u)
        equations = [sp.Eq((a[i, :] * sp.Matrix(unknowns))[0], b[i]) for i in range(a.rows)]
        found = sp.solve(equations, unknowns, dict=True, simplify=False, rational=False)
        if len(found) != 1:
            raise MecatrailError("constraints: the velocity system has no unique solution")
        solution = {k: sp.expand(v) for k, v in found[0].items()}
    if staged:
        for expr in constraints.frame:
            target = next(r for r in constraints.rates if sp.expand(expr).coeff(r) == 1)
            solution[target] = sp.expand((target - expr).subs(solution))
    return solution
