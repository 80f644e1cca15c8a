"""The derived equations against the paper's printed ones, eqs. (10)-(13), (15)-(21), (25)-(38).

Every comparison is symbolic (the difference simplifies to 0) at delta = pi/4. Where the
print is wrong (eqs. 20 and 33, see docs/errata.md) the tests show it: the printed form
differs from the derivation, violates the original wheel and hitch constraints, and the
corrected form equals the derivation.
"""

from __future__ import annotations

import sympy as sp

import paper
from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.constraints.derive import derive
from mecatrail.core.symbols import symbol
from mecatrail.model import parts
from mecatrail.model.geometry import Train
from mecatrail.model.presets import preset

DELTA = {symbol("delta"): sp.pi / 4}


def is_zero(expr: sp.Expr) -> bool:
    """Whether ``expr`` simplifies to zero (trig identities expanded first)."""
    expr = sp.expand(sp.expand_trig(sp.sympify(expr).subs(DELTA)))
    return bool(sp.simplify(expr) == 0)


def derived(kin: Kinematics, name: sp.Symbol) -> sp.Expr:
    """A rate or a body-frame velocity of ``kin`` in its independent velocities."""
    if name in kin.quasi:
        return kin.quasi[name]
    return kin.velocity(str(name))


def assert_matches(kin: Kinematics, printed: dict[sp.Symbol, sp.Expr]) -> None:
    for name, rhs in printed.items():
        assert is_zero(derived(kin, name) - rhs), f"{name}: derived and printed differ"


def wheel_rows(train: Train) -> list[sp.Expr]:
    return [row.expr for row in derive(train).rows if row.label.startswith("wheel")]


# --- single robots -------------------------------------------------------------------------
def test_eq10_four_wheel_rolling_conditions() -> None:
    rows = wheel_rows(preset("four-mecanum").train)
    # eq. (9) carries cos(delta) on the rate; the print divides each row by it
    for row, printed in zip(rows, paper.EQ10, strict=True):
        assert is_zero(row / sp.cos(sp.pi / 4) - printed)


def test_eqs11_to_13_four_wheel_robot() -> None:
    kin = solve(preset("four-mecanum").train)
    assert_matches(kin, paper.EQ11 | paper.EQ12 | paper.EQ13)


def _lone_trailer() -> Train:
    body = parts.axle("S", "chi", wheels=("theta1", "theta2"), half_track="l_S", radius="R_S")
    return Train((body,), (), parts.parameters({"R_S": 0.03, "l_S": 0.1}), "trailer")


def test_eq15_trailer_wheel_conditions() -> None:
    rows = wheel_rows(_lone_trailer())
    # conventional wheels: rolling and no lateral slip per wheel; the two lateral rows agree
    rolling = [rows[0], rows[2]]
    for row, printed in zip(rolling, paper.EQ15[:2], strict=True):
        assert is_zero(row - printed)
    assert is_zero(rows[1] - paper.EQ15[2]) and is_zero(rows[3] - paper.EQ15[2])


def test_eq17_trailer_alone() -> None:
    kin = solve(_lone_trailer(), ["theta1_dot", "theta2_dot"])
    assert_matches(kin, paper.EQ17)


def test_eq18_differential_drive() -> None:
    assert_matches(solve(preset("differential").train), paper.EQ18)


def test_eq19_two_wheel_rolling_conditions() -> None:
    rows = wheel_rows(preset("two-mecanum").train)
    for row, printed in zip(rows, paper.EQ19, strict=True):
        assert is_zero(row / sp.cos(sp.pi / 4) - printed)


def test_eq20_misprint_sign_of_l_C_psi_dot() -> None:
    kin = solve(preset("two-mecanum").train)
    v_xi, v_eta = paper.V_xi, paper.V_eta
    assert is_zero(derived(kin, v_xi) - paper.EQ20[v_xi])
    # as printed, V_eta = R_C/2 (phi2_dot - phi1_dot) + l_C psi_dot: wrong
    assert not is_zero(derived(kin, v_eta) - paper.EQ20[v_eta])
    corrected = paper.R_C / 2 * (paper.p2 - paper.p1) - paper.l_C * paper.psi_d
    assert is_zero(derived(kin, v_eta) - corrected)
    # the proof: substitute into the printed wheel conditions (19)
    printed = {v_xi: paper.EQ20[v_xi], v_eta: paper.EQ20[v_eta]}
    right = {v_xi: paper.EQ20[v_xi], v_eta: corrected}
    assert all(is_zero(row.subs(right)) for row in paper.EQ19)
    assert not all(is_zero(row.subs(printed)) for row in paper.EQ19)


def test_eq21_two_wheel_robot() -> None:
    assert_matches(solve(preset("two-mecanum").train), paper.EQ21)


# --- trains ----------------------------------------------------------------------------------
def test_eqs25_to_29_four_wheel_robot_with_trailer() -> None:
    assert_matches(solve(preset("four-mecanum-trailer").train), paper.EQ25_29)


def test_eqs30_to_32_two_wheel_robot_with_trailer() -> None:
    kin = solve(preset("two-mecanum-trailer").train)
    printed = {k: v for k, v in paper.EQ30_33.items() if k not in (paper.t1, paper.t2)}
    assert_matches(kin, printed)


def test_eq33_misprint_l_C_for_l_S() -> None:
    kin = solve(preset("two-mecanum-trailer").train)
    for rate, sign in ((paper.t1, 1), (paper.t2, -1)):
        printed = paper.EQ30_33[rate]
        assert not is_zero(derived(kin, rate) - printed)
        # the print has (l_C/b_S) cos(alpha) where the derivation has (l_S/b_S) cos(alpha)
        fix = sign * (paper.l_C + paper.b_C) / paper.R_S * (paper.l_S - paper.l_C) / paper.b_S
        corrected = printed + fix * sp.cos(paper.alpha) * paper.psi_d
        assert is_zero(derived(kin, rate) - corrected)


def test_eq33_as_printed_violates_the_trailer_rolling_condition() -> None:
    """Substitute the printed and the corrected theta_dot into eq. (15): only the
    corrected one rolls without slip."""
    kin = solve(preset("two-mecanum-trailer").train)
    constraints = kin.constraints
    rows = [r.expr for r in constraints.rows if r.label.startswith("wheel theta")]
    rates = {r: kin.velocity(str(r)) for r in constraints.rates if r not in kin.independent}
    quasi = dict(kin.quasi)
    good = {**rates, **quasi}
    bad = {**good, paper.t1: paper.EQ30_33[paper.t1], paper.t2: paper.EQ30_33[paper.t2]}
    assert all(is_zero(row.subs(good)) for row in rows)
    assert not all(is_zero(row.subs(bad)) for row in rows)


def test_eqs34_to_38_differential_drive_with_trailer() -> None:
    assert_matches(solve(preset("differential-trailer").train), paper.EQ34_38)


def test_eq40_special_motion_of_the_two_wheel_train() -> None:
    """Eq. (40): psi = pi/4 held, phi2_dot = 0, phi1_dot = omega."""
    kin = solve(preset("two-mecanum-trailer").train)
    omega = sp.Symbol("omega", positive=True)
    motion = {paper.p1: omega, paper.p2: 0, paper.psi_d: 0, paper.psi: sp.pi / 4}
    a, rc, bs, ls, rs = paper.alpha, paper.R_C, paper.b_S, paper.l_S, paper.R_S
    s2 = sp.sqrt(2)
    c, s = sp.cos(a + sp.pi / 4), sp.sin(a + sp.pi / 4)
    expected = {
        "alpha_dot": -rc * omega / (bs * s2) * sp.sin(a + sp.pi / 4),
        "x_S_dot": rc * omega / (2 * s2) * (1 - sp.sin(2 * a)),
        "y_S_dot": rc * omega / (2 * s2) * sp.cos(2 * a),
        "theta1_dot": rc * omega / (rs * s2) * (c + ls / bs * s),
        "theta2_dot": rc * omega / (rs * s2) * (c - ls / bs * s),
    }
    for name, rhs in expected.items():
        assert is_zero(kin.velocity(name).subs(motion) - rhs), name
