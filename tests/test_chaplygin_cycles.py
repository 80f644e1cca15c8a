"""Eliminations that contain each other in a cycle (review of issue 23's lazy resolution).

Each integral eliminates one coordinate; when the expression that eliminates ``a`` contains
``b`` and the one that eliminates ``b`` contains ``a``, substituting them into each other
pass by pass never ends. Such a choice is either invalid (the integrals depend on the
eliminated coordinates only through fewer combinations than there are of them: they cannot
be solved for them) or a linear system to solve. Either way a coefficient checked after the
eliminations must not contain an eliminated coordinate, and a failure must not blame one.

Three carts behind ``four_mecanum`` (benchmarks/bench_chain.py's train): the 13th distinct
choice eliminates ``alpha1`` by cart 2's heading integral (``alpha1 + alpha2 + psi + ...``)
and ``alpha2`` by cart 3's (``alpha1 + alpha2 + alpha3 + psi + ...``): singular (both see
``alpha1 + alpha2`` only). 32 of the 720 distinct choices are such cycles, all singular.
"""

from __future__ import annotations

import itertools

import pytest
import sympy as sp

from mecatrail.analysis import chaplygin
from mecatrail.analysis.integrals import find_integrals
from mecatrail.analysis.kinematics import solve
from mecatrail.core.eliminate import Eliminations, Invalid
from mecatrail.core.symbols import symbol
from mecatrail.core.work import Work
from mecatrail.model import parts


def _three_carts():
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": 0.5236, "b_C": 0.2}
    for k in (1, 2, 3):
        values |= {f"l_S{k}": 0.1, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
        if k > 1:
            values[f"b_T{k}"] = 0.12
    return parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(3), values)


def _choices(kin, integrals):  # type: ignore[no-untyped-def]
    """The distinct elimination choices, in the order chaplygin_test lists them."""
    q = kin.coordinates
    independent_q = {q[kin.rates.index(u)] for u in kin.independent}
    parameters = set(kin.constraints.parameter_symbols)
    options = []
    for integral in integrals:
        found = []
        for c in chaplygin._ordered_candidates(kin, integral):
            coefficient = sp.diff(integral.expr, c)
            if c in independent_q or coefficient == 0 or coefficient.free_symbols & set(q):
                continue
            constant = next(iter(integral.solution.free_symbols - set(q) - parameters), 0)
            rest = sp.expand(integral.expr - coefficient * c)
            found.append((c, sp.expand((constant - rest) / coefficient)))
        options.append(found or [(sp.Integer(0), sp.Integer(0))])
    seen: set[frozenset] = set()
    for choice in itertools.product(*options):
        eliminated = {c: e for c, e in choice if c != 0}
        if len(eliminated) < len([c for c, _ in choice if c != 0]):
            continue
        if frozenset(eliminated) in seen:
            continue
        seen.add(frozenset(eliminated))
        yield eliminated, independent_q


def test_a_failure_never_blames_a_coordinate_it_eliminated() -> None:
    kin = solve(_three_carts())
    integrals = find_integrals(kin)
    eliminated, independent_q = next(itertools.islice(_choices(kin, integrals), 12, None))
    alpha1, alpha2 = symbol("alpha1"), symbol("alpha2")
    # the cycle: alpha1's expression holds alpha2 and alpha2's holds alpha1
    assert alpha2 in eliminated[alpha1].free_symbols
    assert alpha1 in eliminated[alpha2].free_symbols
    # the pass-by-pass substitution blamed "theta1_1_dot: ... depends on the dependent
    # coordinates alpha1, alpha3, ...": now the choice is refused as one that cannot be made
    with pytest.raises(Invalid):
        chaplygin._chaplygin_failure(kin, independent_q, eliminated)


def test_the_test_skips_a_singular_cycle_and_still_says_no() -> None:
    # two carts have no cycle; three carts' "undetermined" stops at the choice limit now (the
    # passes of the singular cycles spent 6930 of its 8619 operations before)
    kin = solve(_three_carts())
    verdict = chaplygin.chaplygin_test(kin, find_integrals(kin), None)
    assert verdict.value is None and "256 of 7680" in verdict.reason, verdict.reason


def test_a_solvable_cycle_is_resolved() -> None:
    # a = k1 - 2 b and b = k2 - a (a + 2 b = k1, a + b = k2): a = 2 k2 - k1, b = k1 - k2
    a, b, k1, k2 = sp.symbols("a b k1 k2")
    resolution = Eliminations({a: k1 - 2 * b, b: k2 - a}, Work())
    assert sp.expand(resolution.value(a) - (2 * k2 - k1)) == 0, resolution.value(a)
    assert sp.expand(resolution.value(b) - (k1 - k2)) == 0, resolution.value(b)


def _two_carts():
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": 0.5236, "b_C": 0.2, "b_T2": 0.12}
    for k in (1, 2):
        values |= {f"l_S{k}": 0.1, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    return parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(2), values)


def test_lazy_resolution_gives_each_choice_the_eager_answer() -> None:
    # every one of the 99 distinct choices of two carts: the failure found with the
    # eliminations resolved on demand (one _Work shared, as chaplygin_test does) is the one
    # found with all of them substituted into each other first (a fresh _Work each)
    kin = solve(_two_carts())
    integrals = find_integrals(kin)
    shared = chaplygin._Work()
    n = 0
    for eliminated, independent_q in _choices(kin, integrals):
        eager = dict(eliminated)
        for _ in range(len(eager) + 1):
            eager = {c: sp.expand(e.xreplace(eager)) for c, e in eager.items()}
        assert not any(e.has(*eager) for e in eager.values())  # no cycle in two carts
        lazy = shared.eliminations(eliminated)
        got = chaplygin._chaplygin_failure(kin, independent_q, lazy, shared)
        assert got == chaplygin._chaplygin_failure(kin, independent_q, eager), eliminated
        n += 1
    assert n == 99
