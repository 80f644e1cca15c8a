"""Admissible velocities ``q_dot = G(q) u`` solved from the derived constraints.

The constraint rows and frame relations are linear in the quasi-velocities and the
generalized velocities. Choosing DOF-many of the generalized velocities as independent
inputs ``u``, the rest (and the quasi-velocities) follow by solving that linear system.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache

import sympy as sp

from mecatrail.analysis.chain import Chain, chain_of
from mecatrail.analysis.independent import (
    check_independent,
    default_independent,
    sample,
    velocity_system,
)
from mecatrail.analysis.rank import generic_point, numeric_rank
from mecatrail.analysis.residual import check_solution
from mecatrail.analysis.staged import solve_staged
from mecatrail.constraints.derive import Constraints, derive, derived
from mecatrail.core.cache import DERIVATION, digest_key, load_pickle, store_pickle
from mecatrail.core.errors import unknown_name
from mecatrail.core.symbols import symbol
from mecatrail.core.trig import pythagorean
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_scenario

__all__ = [
    "Kinematics",
    "check_solution",
    "default_independent",
    "generic_point",
    "numeric_rank",
    "solve",
    "solve_uncached",
]

#: Trains of this many carts or more are solved by the recursion along the chain
#: (:mod:`mecatrail.analysis.chain`) where it applies; shorter ones whole, as before, with
#: simplified entries of ``G`` (the recursion's ``G`` equals theirs, ``tests/test_chain.py``).
CHAIN_FROM = 4

_TRIGSIMP_OPS = 24
#: Coefficients of more operations than this are put over a common denominator, not
#: cancelled (see :func:`_tidy`).
_CANCEL_OPS = 150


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
    solved
        Each body-frame velocity as solved, a linear form in ``u`` not yet simplified
        (see :attr:`quasi`).
    chain
        The recursive form (:mod:`mecatrail.analysis.chain`) where ``G`` was composed from
        it (trains of :data:`CHAIN_FROM` carts or more): ``G``'s entries are then the
        unexpanded products of the links, and numbers come from the chain's
        :math:`O(N)` program. ``None`` for a train solved whole.
    """

    constraints: Constraints
    independent: tuple[sp.Symbol, ...]
    G: sp.Matrix
    solved: dict[sp.Symbol, sp.Expr] = field(repr=False)
    chain: Chain | None = field(default=None, repr=False)

    @cached_property
    def quasi(self) -> dict[sp.Symbol, sp.Expr]:
        """Each body-frame velocity as a linear form in ``u`` (``V_xi_C = ...``), each
        coefficient simplified as those of ``G``.

        Computed when first asked for, not by :func:`solve`: nothing on the way to numbers
        (the kernel, a sweep) uses it, and for the three-trailer train its simplification
        is a tenth of the derivation."""
        return {
            v: sum(
                (_tidy(sp.expand(self.solved[v]).coeff(w)) * w for w in self.independent),
                sp.Integer(0),
            )
            for v in self.constraints.quasi
        }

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


def solve(
    source: Source | Constraints,
    independent: Sequence[str] | None = None,
) -> Kinematics:
    """Solve the constraints for ``q_dot = G(q) u`` (memoized per train and choice, in the
    process and on disk; see :func:`solve_uncached`).

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario`, a
        :class:`~mecatrail.Train`, or the train's derived constraints.
    independent
        Names of the independent velocities ``u`` (``["phi1_dot", "phi2_dot",
        "phi3_dot"]``, or ``["x_C_dot", "y_C_dot", "psi_dot"]`` to prescribe the robot's
        path); default: the scenario's (:attr:`Scenario.drives`), else
        :func:`default_independent`.

    Returns
    -------
    Kinematics
        ``G``, the independent and dependent velocities and the constraints.

    Raises
    ------
    MecatrailError
        If a name is unknown, the count differs from the degrees of freedom, or the chosen
        velocities do not determine the others.
    """
    if isinstance(source, Constraints | Train):
        train = source.train if isinstance(source, Constraints) else source
    else:
        scenario = as_scenario(source, "solve")
        train = scenario.train
        if independent is None and scenario.drives:
            independent = scenario.drives
    return _solve_cached(train, None if independent is None else tuple(independent))


@lru_cache(maxsize=64)
def _solve_cached(train: Train, independent: tuple[str, ...] | None) -> Kinematics:
    """Memoized in the process and on disk (:mod:`mecatrail.core.cache`: the key covers the
    train's structure and parameter values, the choice, every source module of the
    derivation and SymPy's, NumPy's and numba's versions), so a second command skips the
    derivation."""
    key = digest_key(train.fingerprint(independent), DERIVATION, "kinematics")
    stored = load_pickle("kinematics", key)
    if isinstance(stored, Kinematics) and stored.train == train:
        return stored
    if isinstance(stored, Kinematics) and replace(stored.train, name=train.name) == train:
        # the same train under another name (the key leaves the name out): nothing derived
        # depends on the name, so the stored solution is this train's
        constraints = replace(stored.constraints, train=train)
        return replace(stored, constraints=constraints)
    kinematics = solve_uncached(derived(train), independent)
    store_pickle("kinematics", key, kinematics)
    return kinematics


def solve_uncached(
    train_or_constraints: Train | Constraints,
    independent: Sequence[str] | None = None,
    *,
    recursive: bool | None = None,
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

    ``recursive``: compose ``G`` along the chain (:mod:`mecatrail.analysis.chain`);
    ``False``: solve the whole train at once; default: the chain for trains of
    :data:`CHAIN_FROM` carts or more where the recursion applies.
    """
    constraints = (
        train_or_constraints
        if isinstance(train_or_constraints, Constraints)
        else derive(train_or_constraints)
    )
    sampled = sample(constraints)
    if independent is None:
        independent = default_independent(constraints, sampled=sampled)
    independent = tuple(independent)
    keep = check_independent(constraints, independent, sampled)
    if recursive is None:
        recursive = len(constraints.train.hitches) >= CHAIN_FROM
    chain = chain_of(constraints, independent) if recursive else None
    if chain is not None:
        return _from_chain(chain)
    matrix, variables, _ = velocity_system(constraints)
    u = [symbol(n) for n in independent]
    solution = solve_staged(constraints, matrix, variables, keep, independent)
    exprs = [r if r in u else solution[r] for r in constraints.rates]

    def row(expr: sp.Expr) -> list[sp.Expr]:
        expanded = sp.expand(expr)
        return [_tidy(expanded.coeff(v)) for v in u]

    g_rows = [row(expr) for expr in exprs]
    solved = {v: solution[v] for v in constraints.quasi}
    kinematics = Kinematics(constraints, tuple(u), sp.Matrix(g_rows), solved)
    check_solution(kinematics)
    return kinematics


def _from_chain(chain: Chain) -> Kinematics:
    """The kinematics composed from ``chain``, checked as the whole-train solution is."""
    columns = chain.rate_columns()
    rates = chain.constraints.rates
    twists = chain.twist_columns()
    u = chain.independent
    solved = {
        v: sum((c * w for c, w in zip(twists[v], u, strict=True)), sp.Integer(0))
        for v in chain.constraints.quasi
    }
    G = sp.Matrix(len(rates), len(u), lambda i, j: columns[i][j])
    kinematics = Kinematics(chain.constraints, u, G, solved, chain)
    check_solution(kinematics)
    return kinematics


def _tidy(coefficient: sp.Expr) -> sp.Expr:
    """Cheap simplification of one coefficient of ``G``: cancelled (a cosine squared in the
    denominator written with sines, :func:`~mecatrail.core.trig.pythagorean`), and
    trigonometric simplification only for short coefficients, where it is cheap and helps
    the printed form most. Long coefficients are only put over a common denominator: every
    step is exact, none is needed for the numbers."""
    if coefficient == 0 or coefficient.is_number:
        return coefficient
    if sp.count_ops(coefficient) > _CANCEL_OPS:
        # a long coefficient (the third trailer of a train): its terms over one common
        # denominator, exact, without the polynomial gcds of cancel (tens of seconds)
        return sp.factor_terms(sp.together(coefficient))
    once = sp.cancel(coefficient)
    numerator, denominator = sp.fraction(once)
    if denominator.has(sp.cos):
        once = sp.cancel(numerator / pythagorean(denominator))
    # else: cancel is canonical, so cancelling its own result again changes nothing
    cancelled = sp.factor_terms(once)
    if sp.count_ops(cancelled) > _TRIGSIMP_OPS:
        return cancelled
    return sp.factor_terms(sp.trigsimp(cancelled))
