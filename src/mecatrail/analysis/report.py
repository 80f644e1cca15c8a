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
from mecatrail.analysis.chaplygin import CRITERION, chaplygin_test
from mecatrail.analysis.integrals import Integral, find_integrals
from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.analysis.liealgebra import MAX_ORDER, Closure, closure, warn_uncertain
from mecatrail.analysis.rank import generic_points, generic_rank
from mecatrail.analysis.singular import singularities
from mecatrail.core.cache import DERIVATION, digest_key, load_pickle, store_pickle
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_scenario

__all__ = ["Analysis", "Integral", "analyze", "find_integrals"]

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
    limits = {"max_order": cap, "max_choices": chaplygin.MAX_CHOICES}
    content = kin.train.fingerprint([str(u) for u in kin.independent]) | limits
    key = digest_key(content, DERIVATION, "analysis")
    stored = load_pickle("analysis", key)
    if isinstance(stored, tuple) and len(stored) == 2 and isinstance(stored[0], Analysis):
        result, found = stored
        if result.train == kin.train:
            if not found.certain:
                warn_uncertain(found)
            return result
    result, found = _analyze(kin, cap)
    store_pickle("analysis", key, (result, found))
    return result


def _analyze(kin: Kinematics, cap: int) -> tuple[Analysis, Closure]:
    """The analysis of ``kin`` and its closure (see :func:`analyze`)."""
    train = kin.train
    constraints = kin.constraints
    n = len(constraints.coordinates)
    points = generic_points(constraints, _SEEDS)
    a_rank = generic_rank(constraints.expanded_pfaffian, points)
    values = {symbol(p.name): p.value for p in train.parameters}
    g_numeric = kin.G.subs(values)
    fields = [g_numeric[:, j] for j in range(g_numeric.cols)]
    found = closure(fields, sp.Matrix(constraints.coordinates), points, max_order=cap)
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
        singularities=tuple(singularities(kin).messages()),
        rank_certain=found.certain,
        chaplygin_criterion=verdict.criterion,
    )
    return result, found
