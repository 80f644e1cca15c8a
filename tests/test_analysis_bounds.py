"""Every bounded symbolic step, pushed past its bound: an "undetermined" answer or the plain
form, with the reason, never a traceback (issue 23, item 2)."""

from __future__ import annotations

import types

import pytest
import sympy as sp

from mecatrail.analysis import chaplygin, factors, liealgebra, report, singular
from mecatrail.analysis.integrals import find_integrals
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.rank import generic_points
from mecatrail.analysis.singular import _singularities
from mecatrail.model import parts
from mecatrail.model.presets import preset
from mecatrail.present import printing


def _kin():
    return solve(preset("four-mecanum-trailer").train)


def _slow_clock(step: float) -> types.SimpleNamespace:
    """A stand-in for the ``time`` module whose clock advances ``step`` seconds per reading:
    a machine that is very slow, or very loaded."""
    now = [0.0]

    def perf_counter() -> float:
        now[0] += step
        return now[0]

    return types.SimpleNamespace(perf_counter=perf_counter)


def _two_carts():
    """Two carts behind ``four_mecanum`` with the README's names (benchmarks/bench_chain.py)."""
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": 0.5236, "b_C": 0.2, "b_T2": 0.12}
    for k in (1, 2):
        values |= {f"l_S{k}": 0.1, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    return parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(2), values)


@pytest.mark.slow
def test_chaplygin_verdict_does_not_depend_on_the_clock(monkeypatch) -> None:
    # the bounds count work, not seconds: the same "no" on a machine whose clock runs 0.25 s
    # per reading (the old 3 s budget answered "undetermined" there, and the cache kept it)
    kin = solve(_two_carts())
    integrals = find_integrals(kin)
    real = chaplygin.chaplygin_test(kin, integrals, 8)
    assert real.value is False and real.reason.startswith("alpha1_dot: the coefficient")
    monkeypatch.setattr(chaplygin, "time", _slow_clock(0.25))
    slow = chaplygin.chaplygin_test(kin, integrals, 8)
    assert (slow.value, slow.reason) == (real.value, real.reason)


def test_chaplygin_size_bound_gives_undetermined(monkeypatch) -> None:
    kin = _kin()
    assert chaplygin.chaplygin_test(kin, find_integrals(kin), 3).value is False
    monkeypatch.setattr(chaplygin, "MAX_OPS", 0)
    verdict = chaplygin.chaplygin_test(kin, find_integrals(kin), 3)
    assert verdict.value is None
    assert "over the limit of 0" in verdict.reason and verdict.reason.startswith("undetermined")


def test_chaplygin_work_bound_gives_undetermined(monkeypatch) -> None:
    kin = _kin()
    monkeypatch.setattr(chaplygin, "MAX_WORK", 0)
    verdict = chaplygin.chaplygin_test(kin, find_integrals(kin), 3)
    assert verdict.value is None and not verdict.clocked
    assert "(the work bound of 0 operations examined ran out at" in verdict.reason


def test_chaplygin_clock_guard_is_undetermined_and_not_cached(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(chaplygin, "GUARD", -1.0)
    guarded = report.analyze("four-mecanum-trailer")
    assert guarded.chaplygin is None and "wall-clock guard ran out" in guarded.chaplygin_reason
    monkeypatch.setattr(chaplygin, "GUARD", 600.0)
    # the guarded verdict was not stored: the next analysis decides it
    assert report.analyze("four-mecanum-trailer").chaplygin is False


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
    monkeypatch.setattr(factors, "_SEARCHED", {})
    found = _singularities(kin)
    assert not found.configuration
    assert any("over 0 operations" in line for line in found.messages())
    lines = found.messages()
    assert any(line.startswith("singular configurations not searched in") for line in lines)


def test_singular_factor_search_work_bound_is_reported(monkeypatch) -> None:
    kin = solve(preset("differential-trailer").train, ["x_C_dot", "psi_dot"])
    monkeypatch.setattr(factors, "FACTOR_WORK", 0)
    monkeypatch.setattr(factors, "_SEARCHED", {})
    found, skipped = factors.search(kin)
    assert not found and skipped[0].endswith(": past 0 operations factored")


def test_singular_factors_do_not_depend_on_the_clock(monkeypatch) -> None:
    # the old 20 s budget left entries unsearched on a clock running 2 s per reading
    kin = solve(preset("four-mecanum-trailer").train)
    monkeypatch.setattr(factors, "_SEARCHED", {})
    real = factors.search(kin)
    monkeypatch.setattr(factors, "_SEARCHED", {})
    monkeypatch.setattr(factors, "time", _slow_clock(2.0))
    slow = factors.search(kin)
    assert tuple(slow) == tuple(real) and not real[1] and real[0]


def test_singular_factor_clock_guard_is_reported_and_not_cached(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    kin = solve(preset("differential-trailer").train, ["x_C_dot", "psi_dot"])
    monkeypatch.setattr(factors, "_SEARCHED", {})
    monkeypatch.setattr(singular, "_MEMO", {})
    monkeypatch.setattr(factors, "GUARD", -1.0)
    guarded = singular.singularities(kin)
    assert guarded.clocked and not guarded.configuration
    assert any("past the -1 s wall-clock guard" in line for line in guarded.messages())
    monkeypatch.setattr(factors, "GUARD", 600.0)
    again = singular.singularities(kin)  # neither the process nor the disk kept it
    assert not again.clocked and "cos(psi)" in [f.text for f in again.configuration]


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
