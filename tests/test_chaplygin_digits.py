"""The Chaplygin test's dependence check on coefficients whose integers have more digits
than Python prints or than a double holds (a 4-cart train's elimination made one of 4,300+
digits: the quick look in double precision raised ``ValueError`` from ``lambdify``, and a
value beyond double range compared as inf against inf, "independent")."""

from __future__ import annotations

import sympy as sp

from mecatrail.analysis.chaplygin import depends_on

X, Y = sp.symbols("x y")
HUGE = sp.Integer(10) ** 5000 + 1  # 5,001 digits


def test_a_huge_integer_coefficient_that_depends_is_found() -> None:
    assert depends_on(HUGE * X * Y / (HUGE + X), Y) is True


def test_a_value_beyond_double_range_that_depends_is_found() -> None:
    assert depends_on(HUGE * X * Y, Y) is True
    assert depends_on(HUGE * X * sp.sin(Y) + X, Y) is True


def test_a_huge_integer_coefficient_that_cancels_is_not_a_dependence() -> None:
    # sin(2y) - 2 sin(y) cos(y) is 0, but not as SymPy writes it or its derivative
    expr = X * (sp.sin(2 * Y) - 2 * sp.sin(Y) * sp.cos(Y)) * HUGE / (HUGE + X) + X
    assert sp.diff(expr, Y) != 0
    assert depends_on(expr, Y) is False
    # (a cancellation among terms of size 1e5000 is beyond a 40-digit evaluation: its
    # residue, 1e4960, is what the test sees; the check's precision is relative to the
    # terms, as its docstring says)


def test_the_check_without_huge_numbers_is_unchanged() -> None:
    assert depends_on(X * Y, Y) is True
    assert depends_on(X * (sp.sin(2 * Y) - 2 * sp.sin(Y) * sp.cos(Y)), Y) is False
