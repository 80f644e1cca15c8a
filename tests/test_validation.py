"""Every kind of bad input a new user would try gets one clear MecatrailError (API) or one
line on stderr with exit status 2 (CLI), naming the field, the value and what is allowed."""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from pathlib import Path

import pytest

from mecatrail import cli
from mecatrail.analysis.kinematics import solve
from mecatrail.constraints.derive import derive
from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression
from mecatrail.io import trainfile
from mecatrail.model import parts
from mecatrail.model.geometry import (
    Body,
    Hitch,
    Parameter,
    Train,
    Wheel,
    conventional,
    mecanum,
    omni,
)
from mecatrail.model.presets import Scenario, preset
from mecatrail.simulation.initial import initial_state
from mecatrail.simulation.simulator import simulate

FOUR = preset("four-mecanum-trailer")


def _raises(call: Callable[[], object], *fragments: str) -> str:
    with pytest.raises(MecatrailError) as info:
        call()
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message


# -- API constructors ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "fragments"),
    [
        (lambda: Wheel("w", "mecanun", (0, 0), 0.1, 0.3), ("kind", "did you mean 'mecanum'")),
        (lambda: mecanum("w", (0, 0, 0), 0.1, 0.3), ("position", "(xi, eta)")),
        (lambda: omni("w", (0, 0), "R_C + "), ("cannot parse",)),
        (lambda: Wheel("w", "omni", (0, 0), 0.1, 0.3), ("only allowed for a mecanum wheel",)),
        (lambda: conventional("2w", (0, 0), 0.1), ("'2w' is not a valid name",)),
        (lambda: conventional("w_dot", (0, 0), 0.1), ("reserved for rates",)),
        (lambda: Parameter("R_C", -0.05), ("R_C", "-0.05", "must be positive")),
        (lambda: Parameter("R_C", 0.0), ("must be positive",)),
        (lambda: Parameter("R_C", math.nan), ("not finite",)),
        (lambda: Parameter("R_C", "5cm"), ("'5cm' is not a number",)),  # type: ignore[arg-type]
        (lambda: Parameter("delta", 0.7, "deg"), ("unit 'deg'", "'m', 'rad'")),
        (lambda: Hitch("b_C", "b_S", "1alpha"), ("not a valid name",)),
        (lambda: Hitch("b_C", "1/0", "alpha"), ("b_rear", "division by zero")),
    ],
)
def test_constructors(make: Callable[[], object], fragments: tuple[str, ...]) -> None:
    _raises(make, *fragments)


def _four(values: dict[str, float], **kwargs: str) -> Train:
    return parts.train(parts.four_mecanum(**kwargs), parts.trailers(1), values)


def test_train_geometry() -> None:
    values = dict(FOUR.train.parameter_values)
    _raises(lambda: _four(values | {"R_C": -0.05}), "R_C", "must be positive")
    _raises(lambda: _four(values | {"delta": math.pi / 2}), "roller_angle", "(-90 deg, 90 deg)")
    _raises(lambda: _four(values, half_track="l_CC"), "unknown name 'l_CC'", "did you mean 'l_C'")
    _raises(lambda: _four(values, radius="R_C - 1"), "R_C - 1", "must be positive")
    _raises(lambda: _four(values, radius="sqrt(-R_C)"), "not a real number")
    smaller = {k: v for k, v in values.items() if k != "b_S"}
    _raises(lambda: _four(smaller), "unknown name 'b_S'")
    body = FOUR.train.bodies[0]
    _raises(lambda: Train((body, body), ()), "2 bodies need 1 hitches")
    _raises(lambda: Train(()), "bodies is empty")
    _raises(lambda: Train((Body("C", "psi", ()),)), "wheels is empty")
    _raises(
        lambda: Train(FOUR.train.bodies, FOUR.train.hitches, FOUR.train.parameters * 2),
        "given twice",
    )
    _raises(lambda: FOUR.train.parameter("deltta"), "did you mean 'delta'")
    _raises(lambda: FOUR.train.with_parameters({"b_s": 0.1}), "did you mean 'b_S'")


def test_presets_and_scenarios() -> None:
    _raises(lambda: preset("four-mecanum-traler"), "did you mean 'four-mecanum-trailer'")
    train = FOUR.train
    _raises(lambda: Scenario(train, ("phi1_dt",)), "did you mean 'phi1_dot'")
    _raises(lambda: Scenario(train, ("phi1_dot", "phi1_dot")), "repeat")
    _raises(
        lambda: Scenario(train, ("phi1_dot",), (("phi2_dot", 1.0),)),
        "unknown name 'phi2_dot'",
    )
    _raises(lambda: Scenario(train, initial=(("chi", 1.0),)), "trailer heading", "alpha")
    _raises(lambda: Scenario(train, initial=(("psii", 1.0),)), "did you mean 'psi'")
    _raises(lambda: Scenario(train, initial=(("psi", math.inf),)), "not finite")
    _raises(lambda: Scenario(train, inputs=(("phi1_dot", "fast"),)), "not a number")
    _raises(lambda: Scenario(train, t_end=0.0), "t_end", "positive")
    _raises(lambda: Scenario("four-mecanum"), "is not a Train")  # type: ignore[arg-type]


def test_independent_velocities_and_initial_states() -> None:
    train = preset("differential").train
    _raises(lambda: solve(train, ["phi1_dot"]), "1 names", "2 degrees of freedom")
    _raises(lambda: solve(train, ["phi1_dot", "ph2_dot"]), "did you mean 'phi2_dot'")
    _raises(lambda: solve(train, ["x_C_dot", "y_C_dot"]), "do not determine the motion")
    constraints = derive(FOUR.train)
    _raises(lambda: initial_state(constraints, {"x_S": 5.0}), "breaks the hitch closure")
    _raises(lambda: initial_state(constraints, {"alfa": 1.0}), "did you mean 'alpha'")


def test_simulate_arguments() -> None:
    _raises(lambda: simulate("four-mecanum", {"phi1_dt": 1.0}), "phi1_dt")
    _raises(
        lambda: simulate("four-mecanum", prescribe={"x_c": "t", "y_C": 0, "psi": 0}),
        "did you mean 'x_C'",
    )
    _raises(
        lambda: simulate("differential", prescribe={"x_C": "t", "y_C": "0"}),
        "do not determine the motion",
    )
    _raises(lambda: simulate("differential", t_end=-1.0), "t_end")
    _raises(lambda: simulate("differential", parameters={"l_C": 0.0}), "must be positive")


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("sine(t)", ("function", "did you mean 'sin'")),
        ("0.2*tt", ("unknown name 'tt'", "did you mean 't'")),
        ("2*t +", ("cannot parse",)),
        ("t.real", ("not allowed",)),
        ("1/0", ("division by zero",)),
        ("t**t", ("exponent",)),
        ("atan2(t)", ("takes 2 argument(s)",)),
    ],
)
def test_expressions(text: str, fragments: tuple[str, ...]) -> None:
    _raises(lambda: parse_expression(text, ["t"], "--prescribe x_C"), "--prescribe x_C", *fragments)


# -- the command line ------------------------------------------------------------------


@pytest.fixture
def run(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> Callable[..., tuple[int, str, str]]:
    """``run(*argv)`` -> (status, stdout, stderr) of :func:`mecatrail.cli.main`, with only the
    subcommand modules that exist registered."""
    present = tuple(c for c in cli.COMMANDS if importlib.util.find_spec(f"mecatrail.cli.{c}"))
    monkeypatch.setattr(cli, "COMMANDS", present)

    def call(*argv: str) -> tuple[int, str, str]:
        try:
            status = cli.main(list(argv))
        except SystemExit as exc:
            status = int(exc.code or 0)
        out, err = capsys.readouterr()
        return status, out, err

    return call


def _one_line_error(result: tuple[int, str, str], *fragments: str) -> None:
    status, _, err = result
    assert status == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err


def _bad_file(tmp_path: Path) -> Path:
    text = trainfile.dumps(preset("four-mecanum")).replace('kind = "mecanum"', 'kind = "mecanm"')
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


def test_cli_preset_errors(run: Callable[..., tuple[int, str, str]], tmp_path: Path) -> None:
    _one_line_error(run("preset", "four-mecanm"), "did you mean 'four-mecanum'")
    _one_line_error(run("preset"), "give a NAME")
    _one_line_error(run("preset", "four-mecanum", "--output", str(tmp_path / "x.txt")), ".toml")
    _one_line_error(run("preset", "--list", "four-mecanum"), "--list takes no NAME")
    _one_line_error(run("preset", "--lst"), "unrecognized arguments")
    _one_line_error(run("prset"), "invalid choice")


@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        (["four-mecanm"], ("did you mean 'four-mecanum'",)),
        (["missing.toml"], ("does not exist",)),
        (["four-mecanum", "--input", "phi1_dt=3"], ("phi1_dt",)),
        (["four-mecanum", "--input", "phi1_dot"], ("is not NAME=VALUE",)),
        (["four-mecanum-trailer", "--initial", "chi=1"], ("trailer heading",)),
        (["four-mecanum", "--initial", "psi=pi/"], ("cannot parse",)),
        (["four-mecanum", "--param", "delta=pi/2"], ("(-90 deg, 90 deg)",)),
        (["four-mecanum", "--param", "rho=-1"], ("must be positive",)),
        (["four-mecanum", "--param", "rh0=1"], ("did you mean 'rho'",)),
        (["four-mecanum", "--t-end", "-1"], ("t_end",)),
        (["four-mecanum", "--t-end", "ten"], ("invalid float value",)),
        (["four-mecanum", "--inptu", "phi1_dot=1"], ("unrecognized arguments",)),
        (
            [
                "four-mecanum",
                "--prescribe",
                "x_C=0.2*t",
                "--prescribe",
                "y_C=0",
                "--prescribe",
                "psi=sine(t)",
            ],
            ("did you mean 'sin'",),
        ),
        (
            [
                "four-mecanum",
                "--prescribe",
                "x_C=__import__('os')",
                "--prescribe",
                "y_C=0",
                "--prescribe",
                "psi=0",
            ],
            ("__import__",),
        ),
        (
            ["differential", "--prescribe", "x_C=t", "--prescribe", "y_C=0"],
            ("do not determine the motion",),
        ),
    ],
)
def test_cli_simulate_errors(
    run: Callable[..., tuple[int, str, str]], argv: list[str], fragments: tuple[str, ...]
) -> None:
    _one_line_error(run("simulate", *argv), *fragments)


def test_cli_malformed_train_file(run: Callable[..., tuple[int, str, str]], tmp_path: Path) -> None:
    path = _bad_file(tmp_path)
    _one_line_error(run("simulate", str(path)), "bad.toml, line", "did you mean 'mecanum'")
    broken = tmp_path / "broken.toml"
    broken.write_text("[[bodies]\nname = 'C'\n")
    _one_line_error(run("simulate", str(broken)), "not valid TOML", "line 1")


def test_cli_simulation_through_a_singularity(run: Callable[..., tuple[int, str, str]]) -> None:
    _one_line_error(
        run(
            "simulate",
            "differential-trailer",
            "--input",
            "x_C_dot=0.1",
            "--input",
            "psi_dot=0.5",
            "--initial",
            "psi=0",
            "--t-end",
            "5",
        ),
        "t = 3.14",
    )


@pytest.mark.parametrize("name", ["analyze", "equations"])
def test_cli_analysis_commands_refuse_bad_sources(
    run: Callable[..., tuple[int, str, str]], tmp_path: Path, name: str
) -> None:
    _one_line_error(run(name, "four-mecanm"), "did you mean 'four-mecanum'")
    _one_line_error(run(name, str(_bad_file(tmp_path))), "bad.toml, line")
