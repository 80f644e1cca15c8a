"""Solving the velocity system for the dependent velocities, body by body where it can.

The kept rows of the velocity system (see :mod:`.independent`) are linear in the unknowns;
this module solves them for every unknown as a linear form in the independent velocities.
Solving body by body (block lower triangular rows) keeps the expressions small.
"""

from __future__ import annotations

import sympy as sp
from sympy.polys.matrices import DomainMatrix

from mecatrail.constraints.derive import Constraints
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol


def solve_linear(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix | None:
    r"""The exact solution :math:`X = A^{-1} B` of a square system, or ``None`` if :math:`A`
    is singular.

    The entries are taken as rational functions over the rationals with the symbols, the
    trigonometric functions and the irrational numbers (``sqrt(3)``) as generators, and
    the system is solved by elimination in that field
    (:class:`sympy.polys.matrices.DomainMatrix`). Each entry of the result comes out
    cancelled, as one numerator over one denominator; no expression swell from nested
    fractions, no ``simplify``. (``Matrix.LUsolve`` followed by ``cancel`` took minutes for
    a three-wheel robot whose wheels sit at 120 degrees.)
    """
    # the functions (sin(delta), cos(7*pi/6 + 1/50)) and irrational numbers (sqrt(3), pi)
    # as independent generators of a polynomial ring; SymPy would otherwise fall back to its
    # slow domain of expressions. Exact as an identity in the generators; the relations
    # between them (sqrt(3)**2 = 3) apply when they are put back.
    generators = {f: sp.Dummy(f"g{k}") for k, f in enumerate(_generators(a, b))}
    back = {d: f for f, d in generators.items()}
    a, b = a.xreplace(generators), b.xreplace(generators)
    rows = [[a[i, j] for j in range(a.cols)] for i in range(a.rows)]
    rhs = [[b[i, j] for j in range(b.cols)] for i in range(b.rows)]
    lhs_dm = DomainMatrix.from_list_sympy(a.rows, a.cols, rows)
    rhs_dm = DomainMatrix.from_list_sympy(b.rows, b.cols, rhs)
    lhs_dm, rhs_dm = lhs_dm.unify(rhs_dm)
    lhs_dm, rhs_dm = lhs_dm.to_field(), rhs_dm.to_field()
    if lhs_dm.rank() < a.rows:
        return None
    if back and sp.expand(lhs_dm.det().as_expr().xreplace(back)) == 0:
        return None  # singular only once the relations between the numbers apply
    return lhs_dm.lu_solve(rhs_dm).to_Matrix().xreplace(back)


def _generators(*matrices: sp.Matrix) -> list[sp.Expr]:
    """The function applications and irrational numbers in ``matrices`` (powers with a
    non-integer exponent of a number, constants such as pi), sorted."""
    found: set[sp.Expr] = set()
    for matrix in matrices:
        for atom in matrix.atoms(sp.Function, sp.NumberSymbol, sp.Pow):
            if isinstance(atom, sp.Pow) and not (atom.is_number and not atom.exp.is_Integer):
                continue
            found.add(atom)
    return sorted(found, key=str)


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
    linear: dict[sp.Symbol, list[sp.Expr]] = {}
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
        # the right-hand side in the velocities already known (independent or solved in
        # front): the block is solved in them, then composed with their solutions
        known = [
            variables[j]
            for j in range(len(variables))
            if j not in columns
            and any(matrix[i, j] != 0 for i in block)
            and (variables[j] in linear or variables[j] in u)
        ]
        for i in block:
            if any(
                matrix[i, j] != 0 and j not in columns and variables[j] not in known
                for j in range(len(variables))
            ):
                return None  # a velocity neither independent nor solved: solve all at once
        b = sp.Matrix([[-matrix[i, variables.index(w)] for w in known] for i in block])
        x = solve_linear(a, b)
        if x is None:
            return None
        for r, v in enumerate(block_unknowns):
            linear[v] = [
                sum(
                    (
                        x[r, j] * (linear[w][m] if w in linear else int(w == u[m]))
                        for j, w in enumerate(known)
                    ),
                    sp.Integer(0),
                )
                for m in range(len(u))
            ]
            solution[v] = sum((c * w for c, w in zip(linear[v], u, strict=True)), sp.Integer(0))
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
    The position rates of the frame relations are left as substituted, not expanded: the
    caller (:func:`~mecatrail.analysis.kinematics.solve_uncached`) expands every solution
    before taking its coefficients, and expanding twice only costs time.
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
            # the solved velocities hold no unknowns, so one simultaneous replacement
            # (xreplace) is the sequential one of subs, without its sorting and rebuilding
            solution[target] = (target - expr).xreplace(solution)
    return solution
