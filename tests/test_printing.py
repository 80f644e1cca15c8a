"""Printed equations (issue 20, item 10): cached on disk, simplification bounded.

The printed forms are checked against ``G`` itself (two forms, one simplified, that must
agree at random points), never against an earlier output of the printer.
"""

from __future__ import annotations

import itertools
import time

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.kinematics import solve
from mecatrail.cli import main
from mecatrail.core.symbols import symbol
from mecatrail.model.presets import preset
from mecatrail.present import printing


@pytest.fixture
def cache(monkeypatch: pytest.MonkeyPatch, tmp_path):  # type: ignore[no-untyped-def]
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _agrees_with_G(kin, equations, values=None) -> None:  # type: ignore[no-untyped-def]
    """Each printed right-hand side equals row i of G u at random points."""
    rng = np.random.default_rng(7)
    substitution = {symbol(k): v for k, v in (values or {}).items()}
    u = sp.Matrix(kin.independent)
    for eq in equations:
        i = list(kin.rates).index(eq.lhs)
        difference = eq.rhs - (kin.G[i, :] * u)[0].subs(substitution)
        for _ in range(3):
            point = {s: float(rng.uniform(0.2, 1.3)) for s in difference.free_symbols}
            assert abs(float(difference.subs(point))) < 1e-12


def _never(coefficient: sp.Expr) -> sp.Expr:
    raise AssertionError("simplified again instead of loading the cache")


def test_a_second_call_loads_the_printed_forms_from_the_cache(
    cache, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:  # type: ignore[no-untyped-def]
    assert main(["equations", "differential", "--subs", "l_C=1/4"]) == 0
    first = capsys.readouterr().out
    assert (cache / "equations").is_dir()
    monkeypatch.setattr(printing, "_readable", _never)
    assert main(["equations", "differential", "--subs", "l_C=1/4"]) == 0
    assert capsys.readouterr().out == first
    assert main(["equations", "differential", "--subs", "l_C=1/4", "--latex"]) == 0
    assert capsys.readouterr().out.startswith("\\begin{align}")
    kin = solve(preset("differential").train)
    equations = printing.printed(kin, {"l_C": sp.Rational(1, 4)}).equations
    assert [f"{eq.lhs} = {eq.rhs}" for eq in equations] == first.splitlines()
    _agrees_with_G(kin, equations, {"l_C": 0.25})


def test_other_substitutions_are_printed_afresh(
    cache, capsys: pytest.CaptureFixture[str]
) -> None:  # type: ignore[no-untyped-def]
    assert main(["equations", "differential", "--subs", "l_C=1/2"]) == 0
    half = capsys.readouterr().out
    assert main(["equations", "differential", "--subs", "l_C=1/4"]) == 0
    quarter = capsys.readouterr().out
    # psi_dot = R_C (phi2_dot - phi1_dot) / (2 l_C), the differential drive's closed form
    assert "psi_dot = -R_C*phi1_dot + R_C*phi2_dot" in half.splitlines()
    assert "psi_dot = -2*R_C*phi1_dot + 2*R_C*phi2_dot" in quarter.splitlines()


def test_long_coefficients_are_printed_as_derived_with_a_note(
    cache, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(printing, "SIMPLIFY_OPS", 6)
    kin = solve(preset("differential-trailer").train)
    result = printing.printed(kin)
    assert result.unsimplified and "over 6 operations" in result.reason
    assert "theta1_dot (phi1_dot)" in result.unsimplified
    _agrees_with_G(kin, result.equations)
    text = printing.equations_text(kin)
    assert text.splitlines()[-1] == f"# {result.note()}"
    latex = printing.equations_latex(kin)
    assert latex.splitlines()[-1].startswith("% not simplified (over 6 operations): ")


def test_the_work_bound_stops_the_simplification_and_is_kept(
    cache, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    # the differential drive's coefficients hold 17 operations in all: a bound of 10 stops
    # the simplification part way, whatever the clock says, and the result is cached
    monkeypatch.setattr(printing, "SIMPLIFY_WORK", 10)
    kin = solve(preset("differential").train)
    result = printing.printed(kin)
    assert "past the work bound of 10 operations" in result.reason
    assert result.unsimplified and not result.clocked
    _agrees_with_G(kin, result.equations)
    monkeypatch.setattr(printing, "_readable", _never)
    assert printing.printed(kin) == result


def test_what_the_wall_clock_guard_decided_is_not_cached(
    cache, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    # a clock that moves 1000 s per reading (a very loaded machine): the guard (120 s)
    # stops the simplification at the first coefficient; the plain forms it left are printed
    # but not stored, so the next call, on an unloaded machine, simplifies them all
    ticks = itertools.count(0, 1000.0)
    monkeypatch.setattr(printing, "_clock", lambda: float(next(ticks)))
    kin = solve(preset("differential").train)
    slow = printing.printed(kin)
    assert len(slow.unsimplified) >= 2
    _agrees_with_G(kin, slow.equations)
    monkeypatch.setattr(printing, "_clock", time.monotonic)
    again = printing.printed(kin)
    assert again.unsimplified == () and again.reason == ""
    assert slow.clocked and "past the 120 s wall-clock guard" in slow.reason
    assert not again.clocked


def test_a_simplification_that_does_not_end_is_cut(
    cache, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    def forever(coefficient: sp.Expr) -> sp.Expr:
        while True:
            time.sleep(0.01)

    monkeypatch.setattr(printing, "SIMPLIFY_BUDGET", 0.3)
    monkeypatch.setattr(printing, "_readable", forever)
    kin = solve(preset("differential").train)
    result = printing.printed(kin)
    assert "past the 0.3 s wall-clock guard" in result.reason and result.clocked
    _agrees_with_G(kin, result.equations)
    assert not list(cache.glob("equations/*"))  # not stored
