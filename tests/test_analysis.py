"""The analysis against the paper's statements, and checked against itself two ways.

* Counts (Sec. 3): 12/9/3, 10/7/3, 10/8/2; the single four-wheel robot has two holonomic
  and two non-holonomic constraints (Sec. 2.2); none of the trains is a Chaplygin system
  (Sec. 3) while the single four-wheel robot is (Sec. 1, ref. 23).
* The holonomic count from the Lie-bracket closure equals the number of closed-form
  integrals found from the constraint structure, and every integral annihilates ``G``.
* A train that is none of the presets goes through the same code.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.kinematics import generic_point, solve
from mecatrail.analysis.report import analyze
from mecatrail.cli import main
from mecatrail.model import parts
from mecatrail.model.presets import PRESETS, preset

PAPER = {
    # name: (coordinates, equations, dof)
    "four-mecanum-trailer": (12, 9, 3),
    "two-mecanum-trailer": (10, 7, 3),
    "differential-trailer": (10, 8, 2),
    "four-mecanum": (7, 4, 3),
    "two-mecanum": (5, 2, 3),
    "differential": (5, 3, 2),
}


@pytest.fixture(scope="module")
def analyses() -> dict[str, object]:
    return {name: analyze(preset(name).train, preset(name).independent) for name in PRESETS}


@pytest.mark.parametrize("name", list(PAPER))
def test_counts_match_the_paper(name: str, analyses: dict) -> None:
    a = analyses[name]
    assert (len(a.coordinates), a.equations, a.dof) == PAPER[name]


def test_single_robots_holonomic_split(analyses: dict) -> None:
    # Sec. 2.2: two non-holonomic (13) and two holonomic (12)
    assert (analyses["four-mecanum"].holonomic, analyses["four-mecanum"].nonholonomic) == (2, 2)
    # Sec. 2.3, eq. (18): the first two non-holonomic, the last holonomic
    assert (analyses["differential"].holonomic, analyses["differential"].nonholonomic) == (1, 2)
    # Sec. 2.4: two non-holonomic constraints
    assert (analyses["two-mecanum"].holonomic, analyses["two-mecanum"].nonholonomic) == (0, 2)


def test_trains_holonomic_split(analyses: dict) -> None:
    got = {n: (analyses[n].holonomic, analyses[n].nonholonomic) for n in PAPER if "trailer" in n}
    assert got == {
        "four-mecanum-trailer": (5, 4),
        "two-mecanum-trailer": (3, 4),
        "differential-trailer": (4, 4),
    }


def test_chaplygin_statements(analyses: dict) -> None:
    assert analyses["four-mecanum"].chaplygin is True
    for name in ("four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer"):
        a = analyses[name]
        assert a.chaplygin is False
        # the paper's reason: alpha_dot depends on alpha
        assert a.chaplygin_reason.startswith("alpha_dot") and a.chaplygin_reason.endswith("alpha")


def test_four_wheel_integrals_are_eq12(analyses: dict) -> None:
    text = [str(i) for i in analyses["four-mecanum"].integrals]
    assert text[1] == "phi4 = c2 + phi1 + phi2 - phi3"
    integral = analyses["four-mecanum"].integrals[0]
    s = {n: sp.Symbol(n, real=True) for n in ("R_C", "rho", "l_C", "phi2", "phi3", "delta")}
    paper = s["R_C"] / (2 * (s["rho"] + s["l_C"])) * (s["phi2"] - s["phi3"])
    c1 = sp.Symbol("c1")
    assert sp.simplify((integral.solution - c1).subs(s["delta"], sp.pi / 4) - paper) == 0


@pytest.mark.parametrize("name", list(PAPER))
def test_integrals_annihilate_G_and_match_the_closure_count(name: str, analyses: dict) -> None:
    a = analyses[name]
    kin = solve(preset(name).train, preset(name).independent)
    assert len(a.integrals) == a.holonomic
    q = sp.Matrix(kin.coordinates)
    for integral in a.integrals:
        gradient = sp.Matrix([integral.expr]).jacobian(q)
        product = gradient * kin.G
        for seed in (1, 2):
            point = generic_point(kin.constraints, seed)
            value = np.array(product.subs(point).evalf(), dtype=float)
            assert np.abs(value).max() < 1e-12, str(integral)


def _custom_train():
    """Three trailers behind a four-wheel robot with 30-degree rollers (not in the paper)."""
    values = {"R_C": 0.06, "rho": 0.2, "l_C": 0.18, "delta": np.pi / 6, "b_C": 0.3}
    for k in (1, 2, 3):
        values |= {f"l_S{k}": 0.1 + 0.01 * k, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    values |= {"b_T2": 0.12, "b_T3": 0.1}
    return parts.train(parts.four_mecanum(), parts.trailers(3), values, "tug-three-carts")


@pytest.mark.slow
def test_a_train_that_is_no_preset() -> None:
    train = _custom_train()
    a = analyze(train)
    # 7 robot coordinates + 5 per trailer; 4 + 5 equations per trailer (2 hitch, 3 wheel)
    assert len(a.coordinates) == 22
    assert (a.equations, a.dof) == (19, 3)
    # hitches 2 each, psi and phi4, and each trailer's heading from its wheels
    assert a.holonomic == len(a.integrals) == 2 * 3 + 2 + 3
    assert a.nonholonomic == 19 - 11
    # the elimination choices outnumber the search limit and none checked works: the old
    # code answered "no" here, which it had not shown (issue 8)
    assert a.chaplygin is None
    # (the work bound, chaplygin.MAX_WORK, stops it: a count, the same on any machine)
    assert a.chaplygin_reason.startswith("undetermined: the search stopped after")


def test_cli_analyze_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["analyze", "four-mecanum-trailer", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["coordinates"][:3] == ["x_C", "y_C", "psi"]
    assert (data["equations"], data["dof"]) == (9, 3)
    assert (data["holonomic"], data["nonholonomic"], data["chaplygin"]) == (5, 4, False)
    assert len(data["integrals"]) == 5 and all(isinstance(i, str) for i in data["integrals"])


def test_cli_analyze_text_and_unknown_preset(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["analyze", "differential"]) == 0
    out = capsys.readouterr().out
    assert "dof:             2" in out and "psi = " in out
    assert main(["analyze", "four-mecanum-trailr"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did you mean 'four-mecanum-trailer'" in err[0]


def test_cli_equations_text_and_latex(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["equations", "differential-trailer"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split(" = ")[0] for line in lines] == [
        "x_C_dot", "y_C_dot", "psi_dot", "x_S_dot", "y_S_dot", "alpha_dot", "theta1_dot",
        "theta2_dot",
    ]  # fmt: skip
    assert main(["equations", "four-mecanum", "--latex", "--subs", "delta=pi/4"]) == 0
    latex = capsys.readouterr().out
    assert latex.startswith("\\begin{align}") and "\\dot{\\varphi}_{4} &=" in latex
    assert "\\delta" not in latex
    assert main(["equations", "four-mecanum", "--subs", "delt=1"]) == 2
    assert "did you mean 'delta'" in capsys.readouterr().err


def test_every_parameter_of_the_presets_and_parts_has_a_description() -> None:
    trains = [preset(name).train for name in PRESETS] + [_custom_train()]
    for train in trains:
        for parameter in train.parameters:
            assert parameter.description, f"{train.name}: {parameter.name} has no description"
            assert parameter.unit in ("m", "rad")


def test_the_package_exports_the_main_verbs() -> None:
    import mecatrail as mt

    for name in mt.__all__:
        assert getattr(mt, name) is not None, name
    assert mt.solve(mt.preset("differential").train).G.shape == (5, 2)
