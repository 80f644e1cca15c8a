"""Admissible velocities ``q_dot = G(q) u`` solved from the derived constraints.

The constraint rows and frame relations are linear in the quasi-velocities and the
generalized velocities. Choosing DOF-many of the generalized velocities as independent
inputs ``u``, the rest (and the quasi-velocities) follow by solving that linear system.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
import sympy as sp

from mecatrail.constraints.derive import Constraints, derive
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.geometry import Train
from mecatrail.model.scenario import Scenario
from mecatrail.model.source import as_scenario, as_train

_RANK_TOL = 1e-9
_TRIGSIMP_OPS = 24


def generic_point(constraints: Constraints, seed: int = 1) -> dict[sp.Symbol, float]:
    """A generic configuration: random coordinates in (-pi, pi), the train's parameter values."""
    rng = np.random.default_rng(seed)
    point: dict[sp.Symbol, float] = {
        q: float(rng.uniform(-np.pi, np.pi)) for q in constraints.coordinates
    }
    point.update({symbol(p.name): p.value for p in constraints.train.parameters})
    return point


def numeric_rank(matrix: np.ndarray) -> int:
    """Rank of a float matrix, with singular values below ``1e-9`` of the largest as zero."""
    if matrix.size == 0:
        return 0
    singular = np.linalg.svd(matrix, compute_uv=False)
    if singular[0] == 0:
        return 0
    return int(np.sum(singular > _RANK_TOL * singular[0]))


def _system(constraints: Constraints) -> tuple[sp.Matrix, tuple[sp.Symbol, ...], list[str]]:
    """All rows (frame relations first) as a matrix over ``quasi + rates``."""
    variables = constraints.quasi + constraints.rates
    exprs = list(constraints.frame) + [row.expr for row in constraints.rows]
    labels = ["frame relation (eq. 2)"] * len(constraints.frame) + [
        row.label for row in constraints.rows
    ]
    matrix = sp.Matrix([[sp.expand(e).coeff(v) for v in variables] for e in exprs])
    return matrix, variables, labels


@dataclass(frozen=True, eq=False)
class Kinematics:
    r"""Admissible velocities of a train, :math:`\dot q = G(q)\,u`.

    Attributes
    ----------
    constraints
        The derived constraint system.
    independent
        The independent velocities ``u``, as rate symbols.
    G
        The ``n x m`` matrix with :math:`\dot q_i = \sum_j G_{ij}(q)\,u_j`.
    quasi
        Each body-frame velocity as a linear form in ``u`` (``V_xi_C = ...``).
    """

    constraints: Constraints
    independent: tuple[sp.Symbol, ...]
    G: sp.Matrix
    quasi: dict[sp.Symbol, sp.Expr]

    @property
    def train(self) -> Train:
        """The train."""
        return self.constraints.train

    @property
    def coordinates(self) -> tuple[sp.Symbol, ...]:
        """Generalized coordinates ``q``."""
        return self.constraints.coordinates

    @property
    def rates(self) -> tuple[sp.Symbol, ...]:
        """Generalized velocities ``q_dot``."""
        return self.constraints.rates

    @property
    def dependent(self) -> tuple[sp.Symbol, ...]:
        """The generalized velocities that are not independent, in coordinate order."""
        return tuple(r for r in self.rates if r not in self.independent)

    @cached_property
    def equations(self) -> tuple[sp.Eq, ...]:
        """The kinematic equations, one per dependent velocity: ``q_dot_i = G_i(q) u``."""
        u = sp.Matrix(self.independent)
        result = []
        for i, r in enumerate(self.rates):
            if r in self.independent:
                continue
            rhs = sp.expand((self.G[i, :] * u)[0])
            result.append(sp.Eq(r, sp.collect(rhs, self.independent)))
        return tuple(result)

    def velocity(self, name: str) -> sp.Expr:
        """The rate ``name`` (``"alpha_dot"``) as a linear form in the independent velocities."""
        names = [str(r) for r in self.rates]
        if name not in names:
            raise unknown_name("velocity", name, names)
        i = names.index(name)
        return sp.expand((self.G[i, :] * sp.Matrix(self.independent))[0])


def default_independent(constraints: Constraints) -> tuple[str, ...]:
    """The paper's choice of independent velocities, generalized.

    Greedily, in this order, each rate is taken if the others can still be solved for:
    the lead body's wheel rates, its heading rate, its position rates, then each trailer's
    wheel rates, hitch angle rate and position rates. For the paper's systems this gives
    ``phi1_dot, phi2_dot, phi3_dot`` (four wheels), ``phi1_dot, phi2_dot, psi_dot`` (two
    Mecanum wheels) and ``phi1_dot, phi2_dot`` (differential drive).
    """
    train = constraints.train
    order: list[str] = []
    for k, body in enumerate(train.bodies):
        order += [w.name for w in body.wheels]
        order.append(body.heading if k == 0 else train.hitches[k - 1].angle)
        order += list(body.position)
    matrix, variables, _ = _numeric_system(constraints)
    full = numeric_rank(matrix)
    chosen: list[int] = []
    names = [str(v) for v in variables]
    for name in order:
        j = names.index(name + DOT)
        rest = [i for i in range(len(variables)) if i not in chosen and i != j]
        if numeric_rank(matrix[:, rest]) == full:
            chosen.append(j)
        if len(chosen) == len(variables) - full:
            break
    return tuple(names[j] for j in sorted(chosen, key=lambda j: order.index(names[j][:-4])))


def _numeric_system(
    constraints: Constraints,
) -> tuple[np.ndarray, tuple[sp.Symbol, ...], list[str]]:
    matrix, variables, labels = _system(constraints)
    point = generic_point(constraints)
    numeric = np.array(matrix.subs(point).evalf(), dtype=float)
    return numeric, variables, labels


def solve(
    source: Train | Constraints | Scenario | str,
    independent: Sequence[str] | None = None,
) -> Kinematics:
    """Solve the constraints for ``q_dot = G(q) u`` (memoized per train and choice).

    ``source`` is a train, its derived constraints, a scenario or a preset name; a scenario's
    independent velocities (:attr:`Scenario.drives`) are the default. See
    :func:`solve_uncached` for the rest.
    """
    if isinstance(source, Constraints):
        train = source.train
    else:
        scenario = as_scenario(source) if not isinstance(source, Train) else None
        train = as_train(source)
        if independent is None and scenario is not None and scenario.drives:
            independent = scenario.drives
    return _solve_cached(train, None if independent is None else tuple(independent))


@lru_cache(maxsize=64)
def _solve_cached(train: Train, independent: tuple[str, ...] | None) -> Kinematics:
    return solve_uncached(derive(train), independent)


def solve_uncached(
    train_or_constraints: Train | Constraints,
    independent: Sequence[str] | None = None,
) -> Kinematics:
    """Solve the constraints for ``q_dot = G(q) u``.

    Parameters
    ----------
    train_or_constraints
        A train (its constraints are derived) or derived constraints.
    independent
        Names of the independent velocities, e.g. ``["phi1_dot", "phi2_dot", "phi3_dot"]``
        or, to prescribe the robot's path, ``["x_C_dot", "y_C_dot", "psi_dot"]``. Default:
        :func:`default_independent`.

    Raises
    ------
    MecatrailError
        If a name is unknown, the count differs from the degrees of freedom, or the chosen
        velocities do not determine the others.
    """
    constraints = (
        train_or_constraints
        if isinstance(train_or_constraints, Constraints)
        else derive(train_or_constraints)
    )
    rate_names = [str(r) for r in constraints.rates]
    if independent is None:
        independent = default_independent(constraints)
    independent = tuple(independent)
    for name in independent:
        if name not in rate_names:
            raise unknown_name("independent velocity", name, rate_names)
    if len(set(independent)) != len(independent):
        raise MecatrailError(f"independent velocities: {list(independent)} has a repeated name")

    numeric, variables, _ = _numeric_system(constraints)
    full = numeric_rank(numeric)
    dof = len(constraints.rates) - (full - len(constraints.quasi))
    if len(independent) != dof:
        raise MecatrailError(
            f"independent velocities: {list(independent)} has {len(independent)} names, but "
            f"the train has {dof} degrees of freedom; choose {dof} of {rate_names}"
        )
    names = [str(v) for v in variables]
    unknown_idx = [i for i, n in enumerate(names) if n not in independent]
    if numeric_rank(numeric[:, unknown_idx]) < full:
        raise MecatrailError(
            f"independent velocities: {list(independent)} do not determine the motion "
            "(the remaining velocities cannot be solved for at a generic configuration); "
            "choose another set"
        )
    # keep an independent subset of rows (duplicates such as two coaxial wheels' lateral
    # conditions are dropped), greedily in order
    keep: list[int] = []
    for i in range(numeric.shape[0]):
        if numeric_rank(numeric[[*keep, i], :]) == len(keep) + 1:
            keep.append(i)
    matrix, _, _ = _system(constraints)
    u = [symbol(n) for n in independent]
    solution = _solve_staged(constraints, matrix, variables, keep, independent)
    g_rows = []
    for r in constraints.rates:
        expr = r if r in u else solution[r]
        g_rows.append([_tidy(sp.expand(expr).coeff(v)) for v in u])
    quasi = {
        v: sum((_tidy(sp.expand(solution[v]).coeff(w)) * w for w in u), sp.Integer(0))
        for v in constraints.quasi
    }
    return Kinematics(constraints, tuple(u), sp.Matrix(g_rows), quasi)


def _tidy(coefficient: sp.Expr) -> sp.Expr:
    """Cheap simplification of one coefficient of ``G`` (trigonometric simplification only
    for short coefficients, where it is cheap and helps the printed form most)."""
    if coefficient == 0 or coefficient.is_number:
        return coefficient
    cancelled = sp.factor_terms(sp.cancel(coefficient))
    if sp.count_ops(cancelled) > _TRIGSIMP_OPS:
        return cancelled
    return sp.factor_terms(sp.trigsimp(cancelled))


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
        angle = train.hitches[k - 1].angle if k else body.heading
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


def _solve_staged(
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
