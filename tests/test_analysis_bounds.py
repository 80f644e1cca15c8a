"""Every bounded symbolic step, pushed past its bound: an "undetermined" answer or the plain
form, with the reason, never a traceback (issue 23, item 2)."""

from __future__ import annotations

import sympy as sp

from mecatrail.analysis import chaplygin, factors, liealgebra
from mecatrail.analysis.integrals import find_integrals
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.rank import generic_points
from mecatrail.analysis.singular import _singularities
from mecatrail.model.presets import preset
from mecatrail.present import printing


def _kin():
    return solve(preset("four-mecanum-trailer").train)


def test_chaplygin_size_bound_gives_undetermined(monkeypatch) -> None:
    kin = _kin()
    assert chaplygin.chaplygin_test(kin, find_integrals(kin), 3).value is False
    monkeypatch.setattr(chaplygin, "MAX_OPS", 0)
    verdict = chaplygin.chaplygin_test(kin, find_integrals(kin), 3)
    assert verdict.value is None
    assert "over the limit of 0" in verdict.reason and verdict.reason.startswith("undetermined")


def test_chaplygin_time_bound_gives_undetermined(monkeypatch) -> None:
    kin = _kin()
    monkeypatch.setattr(chaplygin, "BUDGET", -1.0)
    verdict = chaplygin.chaplygin_test(kin, find_integrals(kin), 3)
    assert verdict.value is None
    assert "budget ran out" in verdict.reason


def test_chaplygin_number_python_cannot_print_is_undetermined(monkeypatch) -> None:
    kin = _kin()

    def refuse(expr, variable):
        raise ValueError("Exceeds the limit (4300 digits) for integer string conversion")

    monkeypatch.setattr(chaplygin, "depends_on", refuse)
    verdict = chaplygin.chaplygin_test(kin, find_integrals(kin), 3)
    assert verdict.value is None
    assert "could not be evaluated (ValueError)" in verdict.reason


def test_singular_factor_search_size_bound_is_reported(monkeypatch) -> None:
    kin = solve(preset("differential-trailer").train, ["x_C_dot", "psi_dot"])
    assert "cos(psi)" in [f.text for f in factors.factors(kin)]
    monkeypatch.setattr(factors, "FACTOR_OPS", 0)
    factors.search.cache_clear()
    try:
        found = _singularities(kin)
    finally:
        factors.search.cache_clear()
    assert not found.configuration
    assert any("over 0 operations" in line for line in found.messages())
    lines = found.messages()
    assert any(line.startswith("singular configurations not searched in") for line in lines)


def test_singular_factor_search_time_bound_is_reported(monkeypatch) -> None:
    kin = solve(preset("differential-trailer").train, ["x_C_dot", "psi_dot"])
    monkeypatch.setattr(factors, "FACTOR_BUDGET", -1.0)
    factors.search.cache_clear()
    try:
        found, skipped = factors.search(kin)
    finally:
        factors.search.cache_clear()
    assert not found and "budget" in skipped[0]


def test_closure_jet_size_bound_gives_a_lower_bound(monkeypatch) -> None:
    kin = _kin()
    values = {sp.Symbol(p.name): p.value for p in kin.train.parameters}
    g = kin.G.subs(values)
    fields = [g[:, j] for j in range(g.cols)]
    points = generic_points(kin.constraints, (11, 12, 13))
    q = sp.Matrix(kin.coordinates)
    assert liealgebra.closure(fields, q, points).certain
    monkeypatch.setattr(liealgebra, "MAX_JET_SIZE", 1)
    found = liealgebra.closure(fields, q, points)
    assert not found.certain and "over the limit of 1" in found.reason


def test_printing_a_number_python_cannot_print(monkeypatch) -> None:
    # an integer of 5000 digits in a coefficient: printed in full, not a ValueError
    kin = solve(preset("four-mecanum").train)
    big = sp.Integer(10) ** 5000 + 1
    values = {"rho": big}
    monkeypatch.setattr(printing, "SIMPLIFY_OPS", 0)  # and the plain form, with its reason
    result = printing._printed(kin, values)
    digits = "1" + "0" * 4999 + "1"  # str(big) itself is over Python's limit
    assert any(digits in line for line in result.text)
    assert "over 0 operations" in result.note()
