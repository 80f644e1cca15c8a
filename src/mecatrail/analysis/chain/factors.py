r"""Singular factors of a train's :math:`G` from its chain: the denominators of the links.

The composed :math:`G` is a product of the links' matrices (:mod:`.links`), so every
denominator of :math:`G` divides a product of the links' denominators, and a link's
denominator is the determinant of the block it was solved from: where it vanishes that
body's rates are undefined. The factors are therefore those of the links' entries, each
making the rates of its body and of every body behind it undefined (every rate of the train
for the lead's). Each link is factored once, :math:`O(N)` in all, never the composed
entries (whose common denominator grows with the chain).

:func:`singularities_of`, :func:`check_parameters_of` and :func:`closest_of` are
:mod:`mecatrail.analysis.singular`'s :func:`singularities`, :func:`check_parameters` and
:func:`closest` for any kinematics, through the chain where ``G`` was composed from one.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import sympy as sp

from mecatrail.analysis.chain.links import Chain
from mecatrail.analysis.factors import Factor, denominator_factors, parameter_value, scale
from mecatrail.analysis.kinematics import Kinematics
from mecatrail.analysis.layout import layout_issues
from mecatrail.analysis.singular import (
    Singularities,
    check_parameters,
    closest,
    refuse_vanishing,
    singularities,
)
from mecatrail.core.symbols import rate, symbol
from mecatrail.model.geometry import Train


def _body_rates(chain: Chain, k: int) -> list[str]:
    """The rates of bodies ``k`` and behind, in coordinate order."""
    train = chain.train
    names: set[str] = set()
    for j, body in enumerate(train.bodies):
        if j < k:
            continue
        own = [*body.position, *(w.name for w in body.wheels)]
        own.append(body.heading if j == 0 else train.own_angle(j))
        names |= {str(rate(n)) for n in own}
    return [str(r) for r in chain.constraints.rates if str(r) in names]


@lru_cache(maxsize=64)
def chain_factors(chain: Chain) -> tuple[Factor, ...]:
    """The factors of the links' denominators, as :func:`~mecatrail.analysis.factors.
    factors` gives those of :math:`G` (configuration factors first)."""
    train = chain.train
    coordinates = chain.constraints.coordinates
    found: dict[sp.Expr, list[str]] = {}
    for link in chain.links:
        rows = _body_rates(chain, link.body)
        for entry in link.matrix:
            for factor in denominator_factors(entry):
                listed = found.setdefault(factor, [])
                listed += [r for r in rows if r not in listed]
    positive = {symbol(p.name) for p in train.parameters if p.unit == "m"}
    result = []
    for factor, rows in found.items():
        if factor in positive:
            continue
        depends = tuple(str(q) for q in coordinates if q in factor.free_symbols)
        value = None if depends else parameter_value(factor, train)
        result.append(Factor(factor, depends, tuple(rows), value))
    return tuple(
        sorted(result, key=lambda f: (len(f.coordinates) == 0, sp.default_sort_key(f.expr)))
    )


@lru_cache(maxsize=64)
def _chain_singularities(chain: Chain) -> Singularities:
    found = chain_factors(chain)
    return Singularities(
        configuration=tuple(f for f in found if f.coordinates),
        parameter=tuple(f for f in found if not f.coordinates),
        layout=layout_issues(chain.train),
    )


def singularities_of(kinematics: Kinematics) -> Singularities:
    """:func:`~mecatrail.analysis.singular.singularities`, from the links for a chain."""
    if kinematics.chain is None:
        return singularities(kinematics)
    return _chain_singularities(kinematics.chain)


def check_parameters_of(kinematics: Kinematics, train: Train) -> None:
    """:func:`~mecatrail.analysis.singular.check_parameters`, from the links for a chain.

    Raises
    ------
    MecatrailError
        Naming the factor that vanishes at ``train``'s values and the rows it affects.
    """
    if kinematics.chain is None:
        check_parameters(kinematics, train)
        return
    refuse_vanishing(_chain_singularities(kinematics.chain).parameter, train)


def closest_of(
    kinematics: Kinematics, q: Sequence[float] | np.ndarray
) -> tuple[str, float] | None:
    """:func:`~mecatrail.analysis.singular.closest` (``q`` in coordinate order), from the
    links for a chain."""
    if kinematics.chain is None:
        return closest(kinematics, q)
    factors = _chain_singularities(kinematics.chain).configuration
    if not factors:
        return None
    values = {s: float(v) for s, v in zip(kinematics.coordinates, q, strict=True)}
    values |= {symbol(p.name): p.value for p in kinematics.train.parameters}
    sizes = [
        abs(float(f.expr.xreplace(values))) / max(float(scale(f.expr).xreplace(values)), 1e-300)
        for f in factors
    ]
    k = int(np.argmin(sizes))
    return str(factors[k]), float(sizes[k])
