"""Sound decisions in the analysis layer (issue 8): each check, and that it can fail.

* the generic rank: several points, scaled columns, the largest rank;
* ``A(q) G(q) = 0`` after every solve, at a fresh point;
* the Chaplygin verdict is yes / no / undetermined, dependence is decided soundly;
* a low jet cap warns and sets ``rank_certain`` false;
* integrals are never solved for an input coordinate (six wheels, ``phi5_dot`` independent);
* a layout whose wheel rates do not fix the motion is refused with the free motion, the
  rank of the wheel rows and a set that works.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import warnings

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis import chaplygin, kinematics
from mecatrail.analysis.chaplygin import chaplygin_test, depends_on
from mecatrail.analysis.integrals import find_integrals
from mecatrail.analysis.kinematics import check_solution, solve, solve_uncached
from mecatrail.analysis.liealgebra import RankUncertainWarning
from mecatrail.analysis.rank import generic_rank, numeric_rank
from mecatrail.analysis.report import analyze
from mecatrail.analysis.residual import value_and_size
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model import parts
from mecatrail.model.geometry import Body, Train, conventional, mecanum, omni
from mecatrail.model.presets import preset

CORNERS = [("rho", "l_C"), ("rho", "-l_C"), ("-rho", "l_C"), ("-rho", "-l_C")]
VALUES = {"R_C": 0.05, "rho": 0.15, "l_C": 0.15}


# --- the rank helper ---------------------------------------------------------------------


def test_rank_scales_columns_so_small_units_count() -> None:
    # a column in tiny units (1e-12) is still independent; unscaled, its singular value is
    # below 1e-9 of the largest and the old helper said rank 1
    matrix = np.array([[1e-12, 0.0], [0.0, 1.0]])
    assert numeric_rank(matrix) == 2
    assert np.sum(np.linalg.svd(matrix, compute_uv=False) > 1e-9) == 1  # what scaling fixes


def test_rank_is_the_largest_over_several_points() -> None:
    q = symbol("q")
    matrix = sp.Matrix([[sp.sin(q), 0], [0, 1]])
    assert generic_rank(matrix, [{q: 0.0}]) == 1  # one point on the lower-rank set
    assert generic_rank(matrix, [{q: 0.0}, {q: 0.7}]) == 2


def test_rank_refuses_non_finite_entries() -> None:
    with pytest.raises(MecatrailError, match="non-finite"):
        numeric_rank(np.array([[np.nan, 1.0]]))


# --- A G = 0 after every solve -----------------------------------------------------------


def test_a_correct_G_passes_the_check_and_a_perturbed_G_fails_it() -> None:
    kin = solve(preset("differential-trailer").train)
    check_solution(kin)
    check_solution(kin, seed=5)
    wrong = kin.G.copy()
    wrong[0, 0] = wrong[0, 0] * (1 + sp.Rational(1, 10**6))
    with pytest.raises(MecatrailError, match="violates the constraints") as err:
        check_solution(dataclasses.replace(kin, G=wrong))
    assert err.value.field == "G" and err.value.value > 1e-9


def test_solve_raises_when_the_solver_returns_a_wrong_solution(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    real = kinematics.solve_staged

    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        solution = real(*args, **kwargs)
        target = symbol("psi_dot")
        solution[target] = 2 * solution[target]
        return solution

    monkeypatch.setattr(kinematics, "solve_staged", broken)
    with pytest.raises(MecatrailError, match="violates the constraints"):
        solve_uncached(preset("differential").train)


# --- the Chaplygin verdict ---------------------------------------------------------------


@pytest.fixture(scope="module")
def trailer() -> tuple[kinematics.Kinematics, list]:
    kin = solve(preset("differential-trailer").train)
    return kin, find_integrals(kin)


def test_chaplygin_search_limit_gives_undetermined(trailer) -> None:  # type: ignore[no-untyped-def]
    kin, integrals = trailer
    full = chaplygin_test(kin, integrals, len(integrals))
    assert full.value is False and full.text == "no"
    limited = chaplygin_test(kin, integrals, len(integrals), max_choices=1)
    assert limited.value is None and limited.text == "undetermined"
    assert "stopped after 1 of" in limited.reason


def test_chaplygin_with_fewer_integrals_than_holonomic_is_undetermined(trailer) -> None:  # type: ignore[no-untyped-def]
    kin, integrals = trailer
    verdict = chaplygin_test(kin, integrals[:-1], len(integrals))
    assert verdict.value is None
    assert f"only {len(integrals) - 1} of the {len(integrals)} holonomic" in verdict.reason


def test_a_positive_answer_stands_with_fewer_integrals() -> None:
    kin = solve(preset("four-mecanum").train)
    integrals = find_integrals(kin)
    assert chaplygin_test(kin, integrals, 2).value is True
    assert "criterion" not in chaplygin_test(kin, integrals, 2).reason


def test_dependence_is_decided_soundly() -> None:
    x, y = symbol("x"), symbol("y")
    assert not depends_on(sp.sin(x) ** 2 + sp.cos(x) ** 2 + y, x)  # cancels
    assert not depends_on(y**2, x)
    # a real but small dependence; the old test (two values, 1e-12 absolute) missed it
    assert depends_on(1e-13 * x + y, x)
    # dependence that vanishes at some values of the others is still found
    assert depends_on((y - sp.Rational(3, 4)) * sp.sin(x), x)


def test_cli_text_says_undetermined_and_json_has_null(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(chaplygin, "MAX_CHOICES", 0)
    assert main(["analyze", "differential"]) == 0
    out = capsys.readouterr().out
    assert "chaplygin:       undetermined (the search stopped after 0 of 1" in out
    assert main(["analyze", "differential", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["chaplygin"] is None and data["chaplygin_reason"].startswith("undetermined")
    assert data["rank_certain"] is True and "Neimark" in data["chaplygin_criterion"]


# --- the jet cap ---------------------------------------------------------------------------


def test_a_low_jet_cap_warns_and_marks_the_rank_uncertain(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.warns(RankUncertainWarning, match="lower bound"):
        low = analyze("differential", max_order=1)
    assert low.rank_certain is False and low.to_dict()["rank_certain"] is False
    with warnings.catch_warnings():
        warnings.simplefilter("error", RankUncertainWarning)
        full = analyze("differential")
    assert full.rank_certain is True and full.closure_rank == 4


# --- integrals not solved for an input -----------------------------------------------------


def _six_wheels() -> Train:
    """Six Mecanum wheels in three axles (rational sizes: the solve stays fast)."""
    spots = [(x, y) for x in ("1/5", "0", "-1/5") for y in ("3/20", "-3/20")]
    hands = ["-pi/4", "pi/4", "pi/4", "-pi/4", "-pi/4", "pi/4"]
    wheels = tuple(
        mecanum(f"phi{i}", spot, "1/20", hand)
        for i, (spot, hand) in enumerate(zip(spots, hands, strict=True), 1)
    )
    return Train((Body("C", "psi", wheels),), (), (), "six-mecanum")


def test_six_wheel_integrals_are_solved_for_dependent_coordinates() -> None:
    kin = solve(_six_wheels(), ["phi1_dot", "phi2_dot", "phi5_dot"])
    integrals = find_integrals(kin)
    inputs = {symbol("phi1"), symbol("phi2"), symbol("phi5")}
    assert len(integrals) == 4
    assert not {i.solved_for for i in integrals} & inputs  # was: phi5 = ...
    q = sp.Matrix(kin.coordinates)
    for integral in integrals:
        gradient = sp.Matrix([integral.expr]).jacobian(q)
        assert (gradient * kin.G).applyfunc(sp.simplify).is_zero_matrix


# --- layouts whose wheel rates do not fix the motion ---------------------------------------


def test_same_hand_four_wheels_name_the_slide_and_suggest_a_set() -> None:
    body = Body(
        "C", "psi", tuple(mecanum(f"phi{i}", c, "R_C", "delta") for i, c in enumerate(CORNERS, 1))
    )
    train = parts.train(body, [], VALUES | {"delta": 0.6}, "same-hand")
    with pytest.raises(MecatrailError) as err:
        solve(train, ["phi1_dot", "phi2_dot", "phi3_dot"])
    message = str(err.value)
    assert "body C can still slide along (xi, eta) = (0.565, -0.825)" in message
    assert "rows have rank 2, not 3" in message
    assert message.endswith("choose another set, e.g. phi1_dot,phi2_dot,x_C_dot")
    assert err.value.field == "independent"
    solve(train, ["phi1_dot", "phi2_dot", "x_C_dot"])  # the suggestion works


def test_radial_omni_wheels_leave_the_turn_free() -> None:
    headings = ["pi/4", "-pi/4", "3*pi/4", "-3*pi/4"]
    wheels = tuple(
        omni(f"phi{i}", c, "R_C", h)
        for i, (c, h) in enumerate(zip(CORNERS, headings, strict=True), 1)
    )
    train = parts.train(Body("C", "psi", wheels), [], VALUES, "radial-omni")
    with pytest.raises(MecatrailError, match=r"turn about its point \(xi, eta\) = \(0, 0\)"):
        solve(train, ["phi1_dot", "phi2_dot", "phi3_dot"])


def test_two_conventional_wheels_at_one_point_leave_the_turn_free() -> None:
    wheels = (conventional("phi1", (0, 0), "R_C"), conventional("phi2", (0, 0), "R_C"))
    train = parts.train(Body("C", "psi", wheels), [], {"R_C": 0.05}, "one-point")
    with pytest.raises(MecatrailError, match=r"turn about its point .*choose another set, e\.g"):
        solve(train, ["phi1_dot", "phi2_dot"])


def test_cli_analyze_takes_any_independent_set(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(["analyze", "four-mecanum", "--json", "--independent", "x_C_dot,y_C_dot,psi_dot"]) == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["independent"] == ["x_C_dot", "y_C_dot", "psi_dot"]
    assert (data["equations"], data["dof"], data["holonomic"]) == (4, 3, 2)
    assert main(["analyze", "four-mecanum", "--independent", "phi1_dot,phi2_dot"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "3 degrees of freedom" in err[0]


# --- same-hand rollers at exactly 45 degrees, body velocities independent (issue 20.8) ----


@pytest.mark.parametrize("symbolic", [False, True], ids=["float-pi/4", "exact-pi/4"])
def test_same_hand_rollers_at_45_degrees_with_body_velocities_give_a_right_G(
    symbolic: bool,
) -> None:
    # four +delta rollers at (+-a, +-a): at delta = pi/4 in floats, a*sin(delta) -
    # a*cos(delta) is rounding noise (1e-17), and the old check compared it with terms of
    # the same noise and refused a right G ("A G has relative size 0.172")
    a, big_r = 0.15, 0.05
    spots = [("a", "a"), ("a", "-a"), ("-a", "a"), ("-a", "-a")]
    hand = "pi/4" if symbolic else "delta"
    wheels = tuple(mecanum(f"phi{i}", c, "R", hand) for i, c in enumerate(spots, 1))
    values = {"R": big_r, "a": a} | ({} if symbolic else {"delta": math.pi / 4})
    train = parts.train(Body("C", "psi", wheels), [], values, "same-hand-45")
    kin = solve_uncached(train, ["x_C_dot", "y_C_dot", "psi_dot"])
    # the rolling law written by hand (not derived by the code): wheel i at (xi, eta),
    # V_K . e(psi + delta) = R phi_dot cos(delta), in world rates
    delta = sp.pi / 4 if symbolic else sp.Float(math.pi / 4, 60)  # the float, exactly
    psi = symbol("psi")
    rows = []
    for i, (xi, eta) in enumerate([(a, a), (a, -a), (-a, a), (-a, -a)]):
        phi = [0] * 4
        phi[i] = -big_r * sp.cos(delta)
        xi_, eta_ = sp.Float(xi, 60), sp.Float(eta, 60)
        lever = xi_ * sp.sin(delta) - eta_ * sp.cos(delta)
        rows.append([sp.cos(psi + delta), sp.sin(psi + delta), lever, *phi])
    hand_a = sp.Matrix(rows)
    names = ["x_C", "y_C", "psi", "phi1", "phi2", "phi3", "phi4"]
    assert [str(q) for q in kin.coordinates] == names
    point = {s: sp.Float(v, 60) for s, v in {symbol("R"): big_r, symbol("a"): a}.items()}
    point[symbol("delta")] = delta
    for value in (0.3, -2.1):
        point[psi] = sp.Float(value, 60)
        g = kin.G.subs(point).evalf(60)
        residual = (hand_a.subs(psi, point[psi]) * g).evalf(60)
        assert max(abs(float(x)) for x in residual) < 1e-40
        # and the closed form phi_i_dot = (lever_i psi_dot) / (R cos delta) for u = psi_dot
        # (two wheels turn the same way at 45 degrees: lever 0 for wheels 1 and 4)
        turn = [float(g[3 + i, 2]) for i in range(4)]
        assert turn == pytest.approx([0, 2 * a / big_r, -2 * a / big_r, 0], abs=1e-12)
    check_solution(kin)
    wrong = kin.G.copy()
    wrong[4, 2] = 2 * wrong[4, 2]  # phi2_dot's share of psi_dot doubled: still refused
    with pytest.raises(MecatrailError, match="violates the constraints"):
        check_solution(dataclasses.replace(kin, G=wrong))


def test_term_size_bounds_the_rounding_of_a_cancelling_entry() -> None:
    a, d = symbol("a"), symbol("delta")
    point = {a: 0.15, d: math.pi / 4}
    value, size = value_and_size(a * sp.sin(d) - a * sp.cos(d), point)
    assert abs(value) < 1e-16  # rounding noise: sin and cos of the float pi/4 differ
    assert size == pytest.approx(2 * 0.15 * math.sqrt(0.5), rel=1e-15)
    value, size = value_and_size(-a * (1 - sp.tan(d)) / symbol("R"), point | {symbol("R"): 0.05})
    assert size == pytest.approx(0.15 * 2 / 0.05, rel=1e-15)
    assert math.isnan(value_and_size((a - sp.Rational(3, 20)) ** -1, point)[0])  # 1/0


# --- chosen velocities tied to each other (issue 20, item 15) ------------------------------


def test_a_cart_that_cannot_move_sideways_is_named_and_follow_suggested() -> None:
    with pytest.raises(MecatrailError) as err:
        solve("four-mecanum-trailer", ["x_S_dot", "y_S_dot", "psi_dot"])
    message = str(err.value)
    assert "they are tied to each other: body S cannot move sideways" in message
    assert "x_S_dot and y_S_dot always give a velocity along its heading (chi = alpha + psi)" in (
        message
    )
    assert "use mecatrail follow (e.g. --path x_S=... --path y_S=..." in message
    # the suggestion still works
    suggestion = message.split("choose another set, e.g. ")[1].split(";")[0].split(",")
    solve("four-mecanum-trailer", suggestion)


def test_a_relation_among_chosen_wheel_rates_is_written_out_and_holds() -> None:
    body = Body(
        "C", "psi", tuple(mecanum(f"phi{i}", c, "R_C", "delta") for i, c in enumerate(CORNERS, 1))
    )
    train = parts.train(body, [], VALUES | {"delta": 0.6}, "same-hand")
    with pytest.raises(MecatrailError) as err:
        solve(train, ["phi1_dot", "phi2_dot", "phi3_dot"])
    found = re.search(
        r"every admissible motion has phi1_dot - ([0-9.]+)\*phi2_dot - ([0-9.]+)\*phi3_dot = 0",
        str(err.value),
    )
    assert found is not None, str(err.value)
    # the same relation from the rolling law written by hand: R cos(d) phi_i_dot = V_xi cos d
    # + V_eta sin d + Omega (xi_i sin d - eta_i cos d), rows 1-3 of that map have a left null
    # vector (1, -a, -b)
    d, rho, l_c = 0.6, VALUES["rho"], VALUES["l_C"]
    rows = np.array(
        [[math.cos(d), math.sin(d), xi * math.sin(d) - eta * math.cos(d)]
         for xi, eta in [(rho, l_c), (rho, -l_c), (-rho, l_c)]]
    )  # fmt: skip
    w = np.array([1.0, -float(found.group(1)), -float(found.group(2))])
    assert np.abs(w @ rows).max() < 2e-3  # three digits printed
