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
  ``docs/analysis.md`` "Long trains"); :func:`whole_counts` takes the whole train at once.
  With two or more carts behind the lead the composed closure rank is proved an upper bound
  only, so ``rank_certain`` is false then too (``rank_bound`` ``"upper"``, the reason
  :data:`COMPOSED_REASON`);
* the **integrals** are found in closed form (:mod:`mecatrail.analysis.integrals`);
* the **Chaplygin test** (:mod:`mecatrail.analysis.chaplygin`) answers yes, no or
  undetermined, with the reason.

The JSON keys of :meth:`Analysis.to_dict` are documented in ``docs/analysis.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from mecatrail.analysis import chaplygin
from mecatrail.analysis.chain.counts import COMPOSED_REASON, Counts, composed_counts, whole_counts
from mecatrail.analysis.chain.factors import singularities_of
from mecatrail.analysis.chaplygin import CRITERION, chaplygin_test
from mecatrail.analysis.integrals import Integral, find_integrals
from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.analysis.liealgebra import MAX_ORDER, Closure, warn_uncertain
from mecatrail.core.cache import DERIVATION, digest_key, load_pickle, store_pickle
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_scenario

__all__ = [
    "COMPOSED_REASON",
    "Analysis",
    "Counts",
    "Integral",
    "analyze",
    "composed_counts",
    "find_integrals",
    "whole_counts",
]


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
        False if the closure rank is not certain: only a lower bound (the jets ran out of
        order, so ``holonomic`` may be too high and ``nonholonomic`` too low) or only an
        upper bound (composed over two or more carts, so ``holonomic`` may be too low); see
        ``rank_bound``.
    chaplygin_criterion
        The criterion the Chaplygin test applies, in words.
    rank_reason
        Why the closure rank is not certain (a bound of the bracket search,
        :data:`COMPOSED_REASON`), when ``rank_certain`` is false; else empty.
    rank_bound
        When ``rank_certain`` is false, what the closure rank is: ``"lower"``, ``"upper"``
        or ``"neither"`` (:attr:`~mecatrail.analysis.liealgebra.Closure.bound`); else
        empty.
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
    rank_bound: str = ""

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
            "rank_bound": self.rank_bound,
            "rank_reason": self.rank_reason,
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
        Once, if the closure rank is not certain (then ``rank_certain`` is false): a lower
        bound, or an upper bound composed over two or more carts.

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
        "max_work": chaplygin.MAX_WORK,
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
    result, found, clocked = _analyze(kin, cap, composed)
    if not clocked:  # a verdict the wall-clock guard decided depends on the machine
        store_pickle("analysis", key, (result, found))
    return result


def _analyze(kin: Kinematics, cap: int, composed: bool = True) -> tuple[Analysis, Closure, bool]:
    """The analysis of ``kin``, its closure, and whether a wall-clock guard decided part of
    it (then it is not cached; see :func:`analyze`)."""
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
    found_singular = singularities_of(kin)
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
        singularities=tuple(found_singular.messages()),
        rank_certain=found.certain,
        rank_reason=found.reason,
        rank_bound="" if found.certain else found.bound,
        chaplygin_criterion=verdict.criterion,
    )
    return result, found, verdict.clocked or found_singular.clocked
