"""The counts of a train composed along its chain of hitches (``docs/analysis.md``, "Long
trains"): the equations add trailer by trailer (the Pfaffian is block lower triangular), the
closure rank adds the increment of each hitch's local two-body train, computed once per kind
of hitch; and the whole-train counts they are checked against on short trains."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from mecatrail.analysis.chain.local import kind as _kind
from mecatrail.analysis.chain.local import local as _local
from mecatrail.analysis.chain.local import single as _single
from mecatrail.analysis.kinematics import Kinematics, solve, solve_uncached
from mecatrail.analysis.liealgebra import Closure, closure
from mecatrail.analysis.rank import evaluate_at, generic_points, generic_rank, max_rank
from mecatrail.constraints.derive import Constraints
from mecatrail.core.cache import DERIVATION, digest_key, remembered
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train

__all__ = ["COMPOSED_REASON", "Counts", "composed_counts", "whole_counts"]

_SEEDS = (11, 12, 13)

COMPOSED_REASON = (
    "composed along the chain: an upper bound, equal to the whole-train count for N <= 3 "
    "in the tested families (composed=False computes it whole)"
)
"""Why a closure rank composed over two or more carts is not certain (``docs/analysis.md``,
"Long trains": the composition is proved an upper bound, its equality only tested)."""


@dataclass(frozen=True)
class Counts:
    """Equations and closure rank of a train, and whether the closure rank is certain.

    Attributes
    ----------
    equations
        Generic rank of the Pfaffian :math:`A(q)`.
    closure
        The closure's rank, whether it is certain and the jet order used.
    """

    equations: int
    closure: Closure


def whole_counts(kin: Kinematics, cap: int) -> Counts:
    """The counts of the whole train at once: the rank of its Pfaffian and the Lie closure of
    all the columns of its ``G`` (the check of :func:`composed_counts` on short trains)."""
    constraints = kin.constraints
    points = generic_points(constraints, _SEEDS)
    a_rank = generic_rank(constraints.expanded_pfaffian, points)
    values = {symbol(p.name): p.value for p in kin.train.parameters}
    g_numeric = kin.G.xreplace(values)
    fields = [g_numeric[:, j] for j in range(g_numeric.cols)]
    found = closure(fields, sp.Matrix(constraints.coordinates), points, max_order=cap)
    return Counts(a_rank, found)


def composed_counts(kin: Kinematics | Constraints, cap: int) -> Counts:
    """The counts composed along the chain (``docs/analysis.md``, "Long trains"): the lead
    body's own, plus per hitch the rank of its trailer's own Pfaffian rows (the Pfaffian is
    block lower triangular) and the closure increment of its local two-body train (body
    ``k - 1`` as the lead, the hitch, trailer ``k``), computed once per kind of hitch.

    Only the constraints of the whole train are needed (its trailers' rows); the local
    trains are solved. Falls back to :func:`whole_counts` (which solves the whole train) when a
    trailer's rows constrain the bodies in front
    (:math:`\\operatorname{rank}[B_k\\ D_k] > \\operatorname{rank} D_k`)."""
    constraints = kin if isinstance(kin, Constraints) else kin.constraints
    train = constraints.train
    if len(train.bodies) == 1:
        return whole_counts(solve(train) if isinstance(kin, Constraints) else kin, cap)
    lead = _single(train, 0)
    if len(train.bodies) > 2 and not _moves_freely(lead, cap):
        # the local trains drive each cart by any twist its wheels admit; behind a lead that
        # cannot reach every pose of the plane that is not what the carts do
        return whole_counts(solve(train) if isinstance(kin, Constraints) else kin, cap)
    base = _local_counts(lead, cap)
    equations, rank, certain = base.equations, base.closure.rank, base.closure.certain
    order, reason = base.closure.order, base.closure.reason
    for k in range(1, len(train.bodies)):
        own = _own_rank(constraints, k)
        if own is None:
            return whole_counts(solve(train) if isinstance(kin, Constraints) else kin, cap)
        increment = _increment(train, k, cap)
        equations += own
        rank += increment.rank
        certain = certain and increment.certain
        order = max(order, increment.order)
        reason = reason or increment.reason
    if len(train.bodies) > 2:  # two carts or more: the composition is an upper bound only
        reason = "; ".join(r for r in (reason, COMPOSED_REASON) if r)
        bound = "upper" if certain else "neither"
        return Counts(equations, Closure(rank, False, order, reason, bound))
    return Counts(equations, Closure(rank, certain, order, reason))


def _moves_freely(lead: Train, cap: int) -> bool:
    r"""Whether the lead body alone reaches every pose of the plane: the closure of its
    fields projected on :math:`(x, y, \psi)` (they depend on :math:`\psi` only) has rank 3.
    The composition's increments assume it (``docs/analysis.md``, "Long trains"): a cart
    behind a lead that cannot is not driven by every twist its wheels admit."""
    key = digest_key({"kind": _kind(lead), "cap": cap}, DERIVATION, "lead-moves")
    if key in _FREE:
        return _FREE[key]
    kin = _solved(lead)
    body = lead.bodies[0]
    names = (*body.position, body.heading)
    rows = [kin.coordinates.index(symbol(n)) for n in names]
    values = {symbol(p.name): p.value for p in lead.parameters}
    g = kin.G.extract(rows, list(range(kin.G.cols))).xreplace(values)
    fields = [g[:, j] for j in range(g.cols)]
    found = closure(
        fields,
        sp.Matrix([symbol(n) for n in names]),
        generic_points(kin.constraints, _SEEDS),
        max_order=cap,
    )
    _FREE[key] = result = found.certain and found.rank == 3
    return result


_FREE: dict[str, bool] = {}


def _own_rank(constraints: Constraints, k: int) -> int | None:
    """Rank of trailer ``k``'s Pfaffian rows in its own rates, ``None`` if their rank in all
    rates is larger (then the trailer constrains the bodies in front)."""
    train = constraints.train
    owned = [i for i, name in enumerate(train.coordinates) if train.owner(name) == k]
    rows = [i for i, row in enumerate(constraints.rows) if row.body == k]
    matrix = _pfaffian_rows(constraints, rows)
    samples = evaluate_at(matrix, generic_points(constraints, _SEEDS))
    own = max_rank(samples, columns=owned)
    return own if max_rank(samples) == own else None


def _pfaffian_rows(constraints: Constraints, rows: list[int]) -> sp.Matrix:
    """Rows of the expanded Pfaffian (the quasi-velocities replaced by eq. 1), only these."""
    return constraints.expanded_pfaffian.extract(rows, list(range(len(constraints.rates))))


_MEMO: dict[str, Counts] = {}


@lru_cache(maxsize=16)
def _solved(local: Train) -> Kinematics:
    """``solve_uncached(local, recursive=True)``, once per local train in the process: the
    lead alone is asked for twice (whether it moves freely, and its own counts)."""
    return solve_uncached(local, recursive=True)


def _increment(train: Train, k: int, cap: int) -> Closure:
    """What hitch ``k`` and its trailer add to the closure rank: the closure rank of the local
    two-body train (body ``k - 1`` as its lead, the hitch, trailer ``k``) minus that of body
    ``k - 1`` alone."""
    local = _local(train, k)
    pair = _local_counts(local, cap).closure
    alone = _local_counts(_single(local, 0), cap).closure
    reason = pair.reason or alone.reason
    return Closure(pair.rank - alone.rank, pair.certain and alone.certain, pair.order, reason)


def _local_counts(local: Train, cap: int) -> Counts:
    """:func:`whole_counts` of a small local train, once per kind (the train up to names,
    with its values): memoized in the process and on disk. ``G`` is composed from the
    chain's links where it can be (no simplification: the closure needs numbers only)."""
    key = digest_key({"kind": _kind(local), "cap": cap}, DERIVATION, "local-counts")
    return remembered("local-counts", key, _MEMO, Counts, lambda: whole_counts(_solved(local), cap))
