"""Train files: round trips, the example files, located errors, ``mecatrail preset``."""

from __future__ import annotations

import importlib.util
import tomllib
from dataclasses import replace
from pathlib import Path

import pytest
import tomli_w

from mecatrail.core.errors import MecatrailError
from mecatrail.io import trainfile
from mecatrail.model.keylines import key_lines
from mecatrail.model.presets import PRESETS, preset

EXAMPLES = Path(__file__).parent.parent / "examples"


def _builder():
    spec = importlib.util.spec_from_file_location("examples_build", EXAMPLES / "build.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_round_trip_gives_the_same_scenario(name: str) -> None:
    scenario = preset(name)
    back = trainfile.loads(trainfile.dumps(scenario))
    assert back == scenario
    assert back.train == scenario.train
    assert back.train.coordinates == scenario.train.coordinates


@pytest.mark.parametrize("name", list(PRESETS))
def test_example_file_of_each_preset_is_what_the_tool_writes(name: str) -> None:
    path = EXAMPLES / f"{name}.toml"
    assert path.read_text() == trainfile.dumps(preset(name))
    assert trainfile.read(path) == preset(name)


def test_examples_not_in_the_paper_are_current() -> None:
    build = _builder()
    assert len(build.BUILT) == 5  # the count docs/trainfile.md and the README give
    for name, make in build.BUILT.items():
        scenario = make()
        assert (EXAMPLES / f"{name}.toml").read_text() == build.text(name, scenario)
        assert trainfile.read(EXAMPLES / f"{name}.toml") == scenario
    assert {p.stem for p in EXAMPLES.glob("*.toml")} == set(PRESETS) | set(build.BUILT)


def test_the_tug_example_has_masses_that_fit_its_geometry() -> None:
    """``examples/warehouse-tug.toml`` carries every mass the dynamics need, and they fit the
    geometry in the same file: a body's yaw inertia about its centre is at least that of a
    uniform plate spanning its wheel footprint, J / m >= ((2 rho)^2 + (2 l_C)^2) / 12 for the
    tug and >= (2 l_S)^2 / 12 for a cart (a body is no smaller than its wheels' span), and a
    wheel's spin inertia is at most that of a ring of the body's whole mass, J_w <= m R^2."""
    from mecatrail.model import inertia

    scenario = trainfile.read(EXAMPLES / "warehouse-tug.toml")
    masses = dict(scenario.masses)
    assert set(inertia.required(scenario.train)) <= set(masses)
    values = scenario.train.parameter_values
    footprint = ((2 * values["rho"]) ** 2 + (2 * values["l_C"]) ** 2) / 12
    assert masses["J_C"] / masses["m_C"] >= footprint
    assert masses["J_wC"] <= masses["m_C"] * values["R_C"] ** 2 / 4  # four wheels share m_C
    for k in (1, 2):
        m, j, jw = masses[f"m_S{k}"], masses[f"J_S{k}"], masses[f"J_wS{k}"]
        assert j / m >= (2 * values[f"l_S{k}"]) ** 2 / 12
        assert jw <= m * values[f"R_S{k}"] ** 2 / 2


def test_every_example_file_is_valid_toml_with_the_documented_top_level() -> None:
    files = sorted(EXAMPLES.glob("*.toml"))
    assert len(files) >= len(PRESETS) + 1
    for path in files:
        document = tomllib.loads(path.read_text())
        assert document["format"] == 1
        assert set(document) <= {
            "format", "name", "description", "parameters", "bodies", "motion", "masses",
        }  # fmt: skip


def test_write_and_read(tmp_path: Path) -> None:
    path = tmp_path / "t.toml"
    trainfile.write(preset("differential-trailer"), path)
    assert trainfile.read(path) == preset("differential-trailer")


def test_minimal_file_without_motion() -> None:
    text = """
[parameters.R_C]
value = 0.05
unit = "m"
[parameters.l_C]
value = 0.1
unit = "m"
[[bodies]]
name = "C"
heading = "psi"
wheels = [
  { name = "phi1", kind = "conventional", position = [0, "l_C"], radius = "R_C" },
  { name = "phi2", kind = "conventional", position = [0, "-l_C"], radius = "R_C" },
]
"""
    scenario = trainfile.loads(text)
    assert scenario.train.coordinates == ("x_C", "y_C", "psi", "phi1", "phi2")
    assert scenario.independent == () and scenario.t_end == 10.0
    # the same bodies, but for the outline the preset gives its robot
    assert scenario.train.bodies == tuple(
        replace(b, outline=None) for b in preset("differential").train.bodies
    )


def _text(name: str = "four-mecanum-trailer") -> str:
    return trainfile.dumps(preset(name))


def _error(text: str) -> str:
    with pytest.raises(MecatrailError) as info:
        trainfile.loads(text, source="bad.toml")
    message = str(info.value)
    assert "\n" not in message
    return message


def _line_of(text: str, needle: str, occurrence: int = 1) -> int:
    count = 0
    for number, line in enumerate(text.splitlines(), 1):
        if needle in line:
            count += 1
            if count == occurrence:
                return number
    raise AssertionError(needle)


def test_syntax_error_reports_line_and_column() -> None:
    text = _text().replace("[motion]", "[motion")
    message = _error(text)
    assert f"line {_line_of(text, '[motion')}" in message and "bad.toml" in message


@pytest.mark.parametrize(
    ("old", "new", "needle", "occurrence", "expected"),
    [
        ('kind = "mecanum"', 'kind = "mecanun"', "mecanun", 1, "did you mean 'mecanum'"),
        ('radius = "R_C"', 'radus = "R_C"', "radus", 1, "did you mean 'radius'"),
        ("phi2_dot = 10.0", "phi2_dt = 10.0", "phi2_dt", 1, "did you mean 'phi2_dot'"),
        ("value = 0.12", "value = -0.12", "-0.12", 1, "must be positive"),
        ('"-rho", "l_C"]', '"-rho", "l_CC"]', "l_CC", 1, "did you mean 'l_C'"),
        ('radius = "R_S"', 'radius = "-R_S"', "-R_S", 1, "must be positive"),
        ('b_rear = "b_S"', 'b_rear = "b_S - 1"', "b_S - 1", 1, "must be positive"),
        ('roller_angle = "delta"', 'roller_angle = "2*delta"', "2*delta", 1, "(-90 deg, 90 deg)"),
        ("alpha = 1.57", "chi = 1.57", "chi = 1.57", 1, "trailer heading"),
        ('"phi3_dot"]', '"phi3_dt"]', "phi3_dt", 1, "did you mean 'phi3_dot'"),
        ('"rho", "l_C"]', '"rho", "l_C", 0]', '"rho", "l_C", 0]', 1, "[xi, eta]"),
        ('radius = "R_C"', 'radius = "__import__(1)"', "__import__", 1, "unknown name"),
        ("t_end = 10.0", "t_end = -1.0", "t_end", 1, "must be positive"),
        ("psi = 0.78", "psi = nan #", "psi = nan", 1, "not finite"),
        ('unit = "rad"', 'unit = "deg"', 'unit = "deg"', 1, "unit 'deg'"),
        ('name = "phi1"', "name = 1", "name = 1", 1, "expected a string"),
        # names used twice and an empty wheel list are located too (not by their message)
        ('name = "phi2"', 'name = "phi1"', 'name = "phi1"', 2, "'phi1' is used twice"),
        ('name = "theta1"', 'name = "phi3"', 'name = "phi3"', 2, "'phi3' is used twice"),
        ('angle = "alpha"', 'angle = "psi"', 'angle = "psi"', 1, "'psi' is used twice"),
    ],
)
def test_errors_name_line_and_field(
    old: str, new: str, needle: str, occurrence: int, expected: str
) -> None:
    text = _text()
    assert old in text
    bad = text.replace(old, new, 1)
    message = _error(bad)
    assert expected in message
    assert f"line {_line_of(bad, needle, occurrence)}:" in message


def test_errors_carry_their_field_and_line() -> None:
    text = _text().replace('name = "phi2"', 'name = "phi1"', 1)
    with pytest.raises(MecatrailError) as info:
        trainfile.loads(text, source="bad.toml")
    assert info.value.field == "bodies[0].wheels[1].name" and info.value.value == "phi1"
    # an empty wheel list of the trailer: the line of its wheels (here the [[bodies]] table
    # that holds them, as the trailer's wheels are all removed)
    document = trainfile.document(preset("four-mecanum-trailer"))
    document["bodies"][1]["wheels"] = []
    empty = tomli_w.dumps(document)
    message = _error(empty)
    assert "wheels is empty" in message and "line " in message


def test_unknown_top_level_key_and_missing_bodies() -> None:
    assert "did you mean 'format'" in _error(_text().replace("format = 1", "formt = 1"))
    assert "missing required key 'bodies'" in _error('name = "x"\n')
    assert "unsupported format" in _error(_text().replace("format = 1", "format = 2"))


def test_hitch_rules() -> None:
    text = _text()
    lead_hitch = text.replace(
        'heading = "psi"\n', 'heading = "psi"\nhitch = { b_front = 1, b_rear = 1, angle = "a" }\n'
    )
    assert "lead body" in _error(lead_hitch)
    no_hitch = text.replace('b_front = "b_C"\nb_rear = "b_S"\nangle = "alpha"\n', "").replace(
        "[bodies.hitch]\n", ""
    )
    assert "missing required key 'hitch'" in _error(no_hitch)


def test_non_mecanum_wheel_with_rollers_and_mecanum_without() -> None:
    text = _text()
    message = _error(text.replace('radius = "R_S"\n', 'radius = "R_S"\nroller_angle = "0.3"\n'))
    assert "only allowed for a mecanum wheel" in message
    assert "missing required key 'roller_angle'" in _error(
        text.replace('roller_angle = "-delta"\n', "", 1)
    )


def test_read_missing_file(tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="does not exist"):
        trainfile.read(tmp_path / "nope.toml")


def test_writer_refuses_what_it_cannot_read_back() -> None:
    import sympy as sp

    from mecatrail.core.symbols import symbol
    from mecatrail.model.geometry import Body, Parameter, Train, conventional

    odd = conventional("w", (0, sp.sec(symbol("l"))), 0.1)
    train = Train(
        (Body("C", "psi", (odd, conventional("v", (0, "-l"), 0.1))),),
        (),
        (Parameter("l", 0.2),),
    )
    with pytest.raises(MecatrailError, match="cannot be written"):
        trainfile.dumps(preset("differential").__class__(train))


def test_key_lines_follow_arrays_of_tables() -> None:
    lines = key_lines(_text())
    assert ("bodies", 1, "wheels", 0, "radius") in lines
    assert ("motion", "inputs", "phi1_dot") in lines


def test_cli_preset_writes_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from mecatrail.cli import main

    out = tmp_path / "x.toml"
    assert main(["preset", "two-mecanum-trailer", "--output", str(out)]) == 0
    assert trainfile.read(out) == preset("two-mecanum-trailer")
    assert main(["preset", "two-mecanum"]) == 0
    assert capsys.readouterr().out == trainfile.dumps(preset("two-mecanum"))
    assert main(["preset", "--list"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing for name in PRESETS)
