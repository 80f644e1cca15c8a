r"""Holonomic constraints in closed form: the hitch closures and the wheel relations.

Each hitch closure (eq. 23) fixes a trailer's position. The wheel rows of a body are linear
with constant coefficients in its body-frame velocity :math:`V` and its rates, so every left
null vector :math:`\lambda` of their :math:`V`-columns gives a relation
:math:`\lambda^T(\text{rows}) = c^T \dot q = 0` with constant :math:`c`, hence the
integral :math:`c^T q = \text{const}` (eq. 12 for the four-wheel robot).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol


@dataclass(frozen=True)
class Integral:
    """A holonomic constraint in closed form, ``expr = constant``.

    Attributes
    ----------
    expr
        A function of the coordinates that is constant along every admissible motion.
    solved_for
        The coordinate it is written to give, for reports.
    solution
        ``solved_for`` as a function of the others, with the constant ``c<k>``.
    origin
        Where it comes from: ``"hitch"`` or ``"wheels"``.
    note
        For a trailer's heading from its wheels, the heading as the hitch gives it
        (``"chi = alpha + psi"``); else empty.
    """

    expr: sp.Expr
    solved_for: sp.Symbol
    solution: sp.Expr
    origin: str
    note: str = ""

    def __str__(self) -> str:
        text = f"{self.solved_for} = {sp.sstr(self.solution)}"
        return f"{text}  ({self.note})" if self.note else text


def find_integrals(kin: Kinematics) -> list[Integral]:
    """The holonomic constraints of the train in closed form.

    1. Each hitch closure (eq. 23) gives the trailer's position.
    2. The wheel rows of a body are linear with constant coefficients in its body-frame
       velocity :math:`V` and the rates. Every left null vector :math:`\\lambda` of their
       :math:`V`-columns gives :math:`\\lambda^T(\\text{rows}) = c^T\\dot q = 0` with
       constant ``c``, hence the integral :math:`c^T q = \\text{const}` (e.g. eq. 12). The
       relations of one body are brought to reduced row echelon form with the body's
       heading first and its wheels last to first, so each is solved for its own coordinate:
       the heading (``psi``, or a trailer's ``chi``), then the last wheels (``phi4``) --
       but the coordinates whose rates are independent velocities come last, so no
       integral is solved for an input (on a six-wheel robot with ``phi5_dot`` independent
       the relation is solved for a dependent wheel, not for ``phi5``).
    """
    constraints = kin.constraints
    q = constraints.coordinates
    train = kin.train
    result: list[Integral] = []
    constants = iter(sp.numbered_symbols("c", start=1))

    for target, expr in constraints.hitched_positions.items():
        result.append(Integral(target - expr, target, expr + next(constants), "hitch"))

    rate_of = dict(zip(constraints.rates, q, strict=True))
    for k, body in enumerate(train.bodies):
        quasi = list(constraints.quasi[2 * k : 2 * k + 2])
        rows = [row for row in constraints.rows if row.kind == "wheel" and row.body == k]
        # write the rows in the body's own heading rate omega (eq. 24 solved for the rate
        # of the last angle that enters the heading)
        heading_rate = _heading_rate(kin, k)
        own = symbol(train.own_angle(k) + DOT)
        omega = symbol(f"{body.heading}{DOT}")
        exprs = [sp.expand(row.expr.xreplace({own: omega - (heading_rate - own)})) for row in rows]
        wheel_rates = [symbol(w.name + DOT) for w in body.wheels]
        inputs = set(kin.independent) | ({omega} if own in kin.independent else set())
        preferred = [omega, *reversed(wheel_rates)]
        columns = [c for c in preferred if c not in inputs] + [c for c in preferred if c in inputs]
        matrix = sp.Matrix([[e.coeff(v) for v in quasi + columns] for e in exprs])
        if matrix.free_symbols & set(q):  # pragma: no cover - wheel rows are constant by law
            raise MecatrailError("analysis: wheel rows depend on the configuration")
        heading_expr = constraints.headings[k]
        for pivot, coefficients in _relations(matrix, len(quasi)):
            if columns[pivot] in inputs:  # pragma: no cover - would make the inputs dependent
                raise MecatrailError(
                    f"analysis: a wheel relation of body {body.name} involves only independent "
                    "velocities"
                )
            target_rate = columns[pivot]
            others = [
                -coefficients[j] * _angle(columns[j], rate_of, heading_expr, omega)
                for j in range(len(columns))
                if j != pivot and coefficients[j] != 0
            ]
            solution = sp.collect(sp.Add(*others), [rate_of[c] for c in wheel_rates])
            note = ""
            if target_rate == omega:
                solved_for = symbol(body.heading)
                expr = heading_expr - solution
                if k > 0:
                    note = f"{body.heading} = {sp.sstr(heading_expr)}"
            else:
                solved_for = rate_of[target_rate]
                expr = solved_for - solution
            result.append(
                Integral(sp.expand(expr), solved_for, solution + next(constants), "wheels", note)
            )
    return result


def _relations(matrix: sp.Matrix, n_quasi: int) -> list[tuple[int, list[sp.Expr]]]:
    """The constant-coefficient relations of one body's wheel rows ``matrix`` (columns: its
    ``n_quasi`` body-frame velocities, then its rates): the left null vectors of the velocity
    columns applied to the rate columns, in reduced row echelon form, as ``(pivot column,
    coefficients)`` per relation. Computed once per kind of body: the parameters are renamed
    to placeholders in their order of appearance (every cart of ``parts.trailers`` has the
    same rows up to its own ``R_S<k>``, ``l_S<k>``), the result renamed back."""
    names = sorted(matrix.free_symbols, key=sp.default_sort_key)
    forward = {s: sp.Symbol(f"_p{i}", **s.assumptions0) for i, s in enumerate(names)}
    backward = {v: k for k, v in forward.items()}
    canonical = _relations_of(sp.ImmutableMatrix(matrix.xreplace(forward)), n_quasi)
    return [(pivot, [c.xreplace(backward) for c in row]) for pivot, row in canonical]


@lru_cache(maxsize=256)
def _relations_of(matrix: sp.ImmutableMatrix, n_quasi: int) -> tuple[tuple[int, tuple], ...]:
    simplify = _memoized_simplify()
    v_block, r_block = matrix[:, :n_quasi], matrix[:, n_quasi:]
    forms = [(null.T * r_block) for null in v_block.T.nullspace()]
    forms = [f.applyfunc(simplify) for f in forms]
    forms = [f for f in forms if not f.is_zero_matrix]
    if not forms:
        return ()
    reduced, pivots = sp.Matrix.vstack(*forms).rref(simplify=simplify)
    return tuple(
        (pivot, tuple(simplify(c) for c in reduced[row, :])) for row, pivot in enumerate(pivots)
    )


def _memoized_simplify() -> Callable[[sp.Expr], sp.Expr]:
    """``sp.simplify``, memoized for one call of :func:`find_integrals`: the row reduction
    simplifies the entries it was given simplified, and the coefficients it returns, again
    and again. A plain function, so that ``rref`` takes it as its ``simplify``."""
    memo: dict[sp.Expr, sp.Expr] = {}

    def simplify(expr: sp.Expr) -> sp.Expr:
        if expr not in memo:
            memo[expr] = sp.simplify(expr)
        return memo[expr]

    return simplify


def _heading_rate(kin: Kinematics, k: int) -> sp.Expr:
    """The rate of body ``k``'s heading in generalized velocities (eq. 24)."""
    heading = kin.constraints.headings[k]
    return sp.expand(
        sum(
            (sp.diff(heading, q) * r for q, r in zip(kin.coordinates, kin.rates, strict=True)),
            sp.Integer(0),
        )
    )


def _angle(
    column: sp.Symbol, rate_of: dict[sp.Symbol, sp.Symbol], heading: sp.Expr, omega: sp.Symbol
) -> sp.Expr:
    return heading if column == omega else rate_of[column]
