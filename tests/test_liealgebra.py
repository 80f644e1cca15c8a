"""Lie brackets on jets agree with symbolic brackets; jets agree with SymPy derivatives."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.jets import JetAlgebra, evaluate
from mecatrail.analysis.kinematics import generic_point, solve
from mecatrail.analysis.liealgebra import bracket, closure_rank, jet_bracket
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.presets import preset


def test_jet_coefficients_are_taylor_coefficients() -> None:
    x, y = symbol("x"), symbol("y")
    expr = (
        sp.sin(x + 2 * y) / (3 + sp.cos(x))
        + sp.sqrt(2 + x * y)
        + sp.tan(x - y) * sp.exp(y)
        + sp.log(4 + x)
        + (x - 3) ** -3
    )
    algebra = JetAlgebra(2, 4)
    point = {x: 0.3, y: -0.7}
    jet = evaluate([expr], [x, y], point, algebra)[0]
    for alpha, coefficient in zip(algebra.indices, jet, strict=True):
        derivative = sp.diff(expr, x, alpha[0], y, alpha[1]) if sum(alpha) else expr
        expected = float(derivative.subs(point)) / (sp.factorial(alpha[0]) * sp.factorial(alpha[1]))
        assert abs(coefficient - expected) < 1e-10 * max(1.0, abs(expected))


def test_depth_two_brackets_agree_with_symbolic_brackets() -> None:
    train = preset("differential-trailer").train
    kin = solve(train)
    values = {symbol(p.name): p.value for p in train.parameters}
    q = sp.Matrix(kin.coordinates)
    g = kin.G.subs(values)
    f1, f2 = sp.Matrix(g[:, 0]), sp.Matrix(g[:, 1])
    symbolic = bracket(f1, bracket(f1, f2, q), q)
    point = generic_point(kin.constraints, 5)
    expected = np.array(symbolic.subs(point).evalf(), dtype=float).ravel()
    used = sorted((f1.free_symbols | f2.free_symbols) & set(kin.coordinates), key=str)
    algebra = JetAlgebra(len(used), 3)
    j1, j2 = (evaluate(list(f), used, point, algebra) for f in (f1, f2))
    slots = [list(kin.coordinates).index(v) for v in used]
    value = jet_bracket(algebra, slots, j1, jet_bracket(algebra, slots, j1, j2))[:, 0]
    assert np.allclose(value, expected, atol=1e-10)


def test_closure_of_a_commuting_pair_is_the_pair() -> None:
    x, y, z = (symbol(n) for n in "xyz")
    fields = [sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0])]
    assert closure_rank(fields, sp.Matrix([x, y, z]), [{x: 0.1, y: 0.2, z: 0.3}]) == 2


def test_closure_of_the_unicycle_is_everything() -> None:
    x, y, th = (symbol(n) for n in ("x", "y", "th"))
    fields = [sp.Matrix([sp.cos(th), sp.sin(th), 0]), sp.Matrix([0, 0, 1])]
    assert closure_rank(fields, sp.Matrix([x, y, th]), [{x: 0.1, y: 0.2, th: 0.3}]) == 3


def test_jets_refuse_points_without_a_taylor_series() -> None:
    x = symbol("x")
    algebra = JetAlgebra(1, 3)
    for expr in (sp.sqrt(x), 1 / x, sp.log(x)):
        with pytest.raises(MecatrailError):
            evaluate([expr], [x], {x: -2.0 if expr != 1 / x else 0.0}, algebra)
