"""Analysis of a train's constraints: counts, holonomic integrals, the Chaplygin test.

Everything is computed from the derived constraints by general methods:

* **equations** is the generic rank of the Pfaffian matrix :math:`A(q)`, **dof** = n - rank
  (every rank from :mod:`mecatrail.analysis.rank`: several random points, columns scaled,
  the largest rank taken);
* **holonomic** is :math:`n - \\operatorname{rank}\\bar\\Delta`, the number of coordinates
  minus the generic rank of the Lie-bracket closure of the admissible-velocity distribution
  (:mod:`mecatrail.analysis.liealgebra`); **nonholonomic** = equations - holonomic. If the
  jets run out of order, ``rank_certain`` is false and a
  :class:`~mecatrail.analysis.liealgebra.RankUncertainWarning` is issued;
* both counts are composed along the chain of hitches (:func:`composed_counts`,
  ``docs/analysis.md`` "Long trains"); :func:`whole_counts` takes the whole train at once;
* the **integrals** are found in closed form (:mod:`mecatrail.analysis.integrals`);
* the **Chaplygin test** (:mod:`mecatrail.analysis.chaplygin`) answers yes, no or
  undetermined, with the reason.

The JSON keys of :meth:`Analysis.to_dict` are documented in ``docs/analysis.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import sympy as sp

from mecatrail.analysis import chaplygin
from mecatrail.analysis.chain.factors import singularities_of
from mecatrail.analysis.chain.local import kind as _kind
from mecatrail.analysis.chain.local import local as _local
from mecatrail.analysis.chain.local import single as _single
from mecatrail.analysis.chaplygin import CRITERION, chaplygin_test
from mecatrail.analysis.integrals import Integral, find_integrals
from mecatrail.analysis.kinematics import Kinematics, solve, solve_uncached
from mecatrail.analysis.liealgebra import MAX_ORDER, Closure, closure, warn_uncertain
from mecatrail.analysis.rank import evaluate_at, generic_points, generic_rank, max_rank
from mecatrail.constraints.derive import Constraints
from mecatrail.core.cache import DERIVATION, digest_key, load_pickle, store_pickle
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_scenario

__all__ = ["Analysis", "Counts", "Integral", "analyze", "composed_counts", "find_integrals"]

_SEEDS = (11, 12, 13)


@dataclass(frozen=True)
class Analysis:
    """What the analysis of a train finds. See the module docstring for the methods.

    Attributes
    ----------
    train
        The train analysed.
    coordinates
        Names of the generalized coordinates.
    independent
        Names of the independent velocities used for ``G`` and the Chaplygin test.
    equations
        Number of independent constraint equations.
    dof
        Degrees of freedom.
    closure_rank
        Generic rank of the Lie-bracket closure of the admissible velocities.
    holonomic, nonholonomic
        How many of the equations are integrable and how many are not.
    integrals
        The holonomic constraints found in closed form.
    chaplygin
        Whether the system is a Chaplygin system in the paper's sense: ``True``, ``False``
        or ``None`` (undetermined).
    chaplygin_reason
        Why it is, is not, or could not be decided.
    singularities
        Where the admissible velocities are undefined: parameter values for which ``G`` is
        undefined everywhere, wheel layouts that lose rank, and singular configurations
        (:mod:`mecatrail.analysis.singular`); empty when there are none.
    rank_certain
        False if the closure rank is only a lower bound (the jets ran out of order), so
        ``holonomic`` may be too high and ``nonholonomic`` too low.
    chaplygin_criterion
        The criterion the Chaplygin test applies, in words.
    rank_reason
        Why the closure rank is only a lower bound (a bound of the bracket search), when
        ``rank_certain`` is false; else empty.
    """

    train: Train = field(repr=False)
    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    equations: int
    dof: int
    closure_rank: int
    holonomic: int
    nonholonomic: int
    integrals: tuple[Integral, ...]
    chaplygin: bool | None
    chaplygin_reason: str
    singularities: tuple[str, ...] = ()
    rank_certain: bool = True
    chaplygin_criterion: str = CRITERION
    rank_reason: str = ""

    @property
    def chaplygin_text(self) -> str:
        """``yes``, ``no`` or ``undetermined``."""
        return {True: "yes", False: "no", None: "undetermined"}[self.chaplygin]

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready summary (keys documented in ``docs/analysis.md``)."""
        return {
            "train": self.train.name,
            "coordinates": list(self.coordinates),
            "independent": list(self.independent),
            "equations": self.equations,
            "dof": self.dof,
            "closure_rank": self.closure_rank,
            "rank_certain": self.rank_certain,
            "holonomic": self.holonomic,
            "nonholonomic": self.nonholonomic,
            "integrals": [str(i) for i in self.integrals],
            "integrals_found": len(self.integrals),
            "chaplygin": self.chaplygin,
            "chaplygin_reason": self.chaplygin_reason,
            "chaplygin_criterion": self.chaplygin_criterion,
            "singularities": list(self.singularities),
        }


def analyze(
    source: Source,
    independent: Sequence[str] | None = None,
    *,
    max_order: int | None = None,
    composed: bool = True,
) -> Analysis:
    """Count, classify and test the constraints of a train: equations, degrees of freedom,
    the rank of the Lie-bracket closure (holonomic = coordinates - closure rank), the
    integrals in closed form, the Chaplygin test and the singularities.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    independent
        The velocities ``G`` is solved for (default: the scenario's, else the train's
        default choice); the counts do not depend on it, the Chaplygin test does.
    max_order
        Cap on the jet order of the Lie closure (default
        :data:`~mecatrail.analysis.liealgebra.MAX_ORDER`).
    composed
        Compose the counts along the chain of hitches (:mod:`mecatrail.analysis.chain`,
        the default); ``False`` computes them on the whole train at once (the check on
        short trains: the cost of the whole-train closure grows quickly with the carts).

    Returns
    -------
    Analysis
        The counts and verdicts (``to_dict()`` for JSON).

    Warns
    -----
    RankUncertainWarning
        If the closure rank is only a lower bound (then ``rank_certain`` is false).

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> a = analyze(preset("four-mecanum").train)
    >>> a.equations, a.dof, a.holonomic, a.nonholonomic, a.chaplygin, a.rank_certain
    (4, 3, 2, 2, True, True)

    The result is cached on disk like the kinematics (:func:`~mecatrail.analysis.
    kinematics.solve`), so a second ``analyze`` of the same train skips the work.
    """
    if not isinstance(source, Train):
        source = as_scenario(source, "analyze")
    kin = solve(source, None if independent is None else tuple(independent))
    cap = MAX_ORDER if max_order is None else max_order
    # the search limits are part of what the answer means
    limits = {
        "max_order": cap,
        "max_choices": chaplygin.MAX_CHOICES,
        "max_ops": chaplygin.MAX_OPS,
        "composed": composed,
    }
    content = kin.train.fingerprint([str(u) for u in kin.independent]) | limits
    key = digest_key(content, DERIVATION, "analysis")
    stored = load_pickle("analysis", key)
    if isinstance(stored, tuple) and len(stored) == 2 and isinstance(stored[0], Analysis):
        result, found = stored
        if result.train == kin.train:
            if not found.certain:
                warn_uncertain(found)
            return result
    result, found = _analyze(kin, cap, composed)
    store_pickle("analysis", key, (result, found))
    return result


def _analyze(kin: Kinematics, cap: int, composed: bool = True) -> tuple[Analysis, Closure]:
    """The analysis of ``kin`` and its closure (see :func:`analyze`)."""
    train = kin.train
    constraints = kin.constraints
    n = len(constraints.coordinates)
    counts = composed_counts(kin, cap) if composed else whole_counts(kin, cap)
    a_rank, found = counts.equations, counts.closure
    if not found.certain:
        warn_uncertain(found)
    holonomic = n - found.rank
    integrals = find_integrals(kin)
    verdict = chaplygin_test(kin, integrals, holonomic)
    result = Analysis(
        train=train,
        coordinates=tuple(str(q) for q in constraints.coordinates),
        independent=tuple(str(u) for u in kin.independent),
        equations=a_rank,
        dof=n - a_rank,
        closure_rank=found.rank,
        holonomic=holonomic,
        nonholonomic=a_rank - holonomic,
        integrals=tuple(integrals),
        chaplygin=verdict.value,
        chaplygin_reason=verdict.reason,
        singularities=tuple(singularities_of(kin).messages()),
        rank_certain=found.certain,
        rank_reason=found.reason,
        chaplygin_criterion=verdict.criterion,
    )
    return result, found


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
    g_numeric = kin.G.subs(values)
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
    return Counts(equations, Closure(rank, certain, order, reason))


def _moves_freely(lead: Train, cap: int) -> bool:
    r"""Whether the lead body alone reaches every pose of the plane: the closure of its
    fields projected on :math:`(x, y, \psi)` (they depend on :math:`\psi` only) has rank 3.
    The composition's increments assume it (``docs/analysis.md``, "Long trains"): a cart
    behind a lead that cannot is not driven by every twist its wheels admit."""
    key = digest_key({"kind": _kind(lead), "cap": cap}, DERIVATION, "lead-moves")
    if key in _FREE:
        return _FREE[key]
    kin = solve_uncached(lead)
    body = lead.bodies[0]
    names = (*body.position, body.heading)
    rows = [kin.coordinates.index(symbol(n)) for n in names]
    values = {symbol(p.name): p.value for p in lead.parameters}
    g = kin.G.extract(rows, list(range(kin.G.cols))).subs(values)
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
    substitution = constraints.quasi_in_rates
    result = []
    for i in rows:
        expr = sp.expand(constraints.rows[i].expr.xreplace(substitution))
        result.append([expr.coeff(r) for r in constraints.rates])
    return sp.Matrix(result)


_MEMO: dict[str, Counts] = {}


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
    if key in _MEMO:
        return _MEMO[key]
    stored = load_pickle("local-counts", key)
    if isinstance(stored, Counts):
        _MEMO[key] = stored
        return stored
    result = whole_counts(solve_uncached(local, recursive=True), cap)
    store_pickle("local-counts", key, result)
    _MEMO[key] = result
    return result
