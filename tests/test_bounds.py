"""Bounded work and checked ranges (issue 20, items 11, 15 and 17).

* a horizon no run could finish is refused before anything is derived or integrated, and
  every single run is held to a work bound (``max_steps``) on both backends;
* parameter values outside the documented ranges are refused with the field, the value and
  the range (``R_C = 1e308`` was reported as a wrong count of degrees of freedom);
* names that the expression language reads as its own (``e``, ``pi``, ``sqrt``) are refused.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import mecatrail as mt
from mecatrail.analysis.independent import sample
from mecatrail.constraints.derive import derived
from mecatrail.core.errors import MecatrailError
from mecatrail.io.trainfile import loads
from mecatrail.model.geometry import Body, Parameter, mecanum
from mecatrail.model.presets import preset
from mecatrail.simulation import request

EXAMPLE = (Path(__file__).resolve().parent.parent / "examples" / "four-mecanum.toml").read_text()


def _with(pattern: str, replacement: str) -> str:
    text, count = re.subn(pattern, replacement, EXAMPLE, count=1)
    assert count == 1
    return text


# --- horizons and the work bound ---------------------------------------------------------


def test_an_absurd_horizon_is_refused_before_any_derivation(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def no_solve(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("derived before the horizon was checked")

    monkeypatch.setattr(request, "solve", no_solve)
    for t_end in (1e308, 2e6, 10**400):
        with pytest.raises(MecatrailError, match=r"t_end: .* s") as err:
            mt.simulate("four-mecanum", t_end=t_end)
        assert err.value.field == "t_end" and "1e+06] s" in str(err.value.allowed)
    assert len(str(_error(lambda: mt.simulate("four-mecanum", t_end=10**400)))) < 200


def _error(call) -> MecatrailError:  # type: ignore[no-untyped-def]
    with pytest.raises(MecatrailError) as err:
        call()
    return err.value


def test_a_train_file_with_an_absurd_t_end_is_refused_with_its_line() -> None:
    text = _with(r"t_end = [^\n]+", "t_end = 1e308")
    line = text[: text.index("t_end = 1e308")].count("\n") + 1
    err = _error(lambda: loads(text, source="big.toml"))
    assert f"big.toml, line {line}: motion.t_end" in str(err)
    assert "at most 1e+06 s" in str(err)


def test_the_scipy_path_stops_at_its_work_bound_with_the_time_reached() -> None:
    scenario = preset("four-mecanum")
    err = _error(lambda: mt.simulate(scenario, t_end=1e4, max_steps=300))
    assert err.field == "max_steps" and err.value == 300
    message = str(err)
    assert "used up its work bound, max_steps = 300 (3,600 evaluations" in message
    # the time reached and the state agree: a constant wheel rate advances its angle by
    # u t exactly (phi1_dot is an input of four-mecanum)
    t = float(re.search(r"stopped at t = ([0-9.e+-]+) s", message).group(1))  # type: ignore[union-attr]
    phi1 = float(re.search(r"phi1=([0-9.e+-]+)", message).group(1))  # type: ignore[union-attr]
    u1 = dict(scenario.inputs)["phi1_dot"]
    phi1_0 = dict(scenario.initial).get("phi1", 0.0)
    assert 0 < t < 1e4 and phi1 == pytest.approx(phi1_0 + u1 * t, rel=1e-5)


def test_max_steps_is_checked() -> None:
    for bad in (0, -5, 2.5, True):
        with pytest.raises(MecatrailError, match="whole number >= 1") as err:
            mt.simulate("four-mecanum", t_end=1.0, max_steps=bad)
        assert err.value.field == "max_steps"


# --- parameter ranges ---------------------------------------------------------------------


@pytest.mark.parametrize("value", ["1e308", "1e-320", "2e15", "-3"])
def test_a_length_outside_its_range_is_refused_naming_field_value_and_range(value: str) -> None:
    text = _with(r"(\[parameters\.R_C\]\nvalue = )[^\n]+", rf"\g<1>{value}")
    err = _error(lambda: loads(text, source="r.toml"))
    message = str(err)
    assert "parameters.R_C" in message and "degrees of freedom" not in message
    assert err.field == "parameters.R_C"
    if value != "-3":
        assert "outside the allowed range: a length in [1e-15, 1e+15] m" in message
        assert err.allowed == "a length in [1e-15, 1e+15] m"
        assert err.value == pytest.approx(float(value), rel=1e-3)


def test_a_geometric_quantity_outside_its_range_is_refused() -> None:
    text = _with(r'radius = "R_C"', 'radius = "R_C*1e300"')
    err = _error(lambda: loads(text, source="q.toml"))
    assert "bodies[0].wheels[0].radius" in str(err) and "outside the allowed range" in str(err)


def test_angles_and_plain_values_have_their_ranges() -> None:
    with pytest.raises(MecatrailError, match=r"angle 5000 rad is outside .* \[1e-15, 1000\] rad"):
        Parameter("gamma", 5000.0, "rad")
    with pytest.raises(MecatrailError, match=r"value 1e-300 is outside"):
        Parameter("k", 1e-300, "")
    assert Parameter("gamma", 0.0, "rad").value == 0.0
    assert Parameter("b_C", 1e-13, "m").value == 1e-13  # tiny but in range: near on-axle


@pytest.mark.parametrize("value", [1e-15, 1e15])
def test_the_rank_decisions_hold_at_the_ends_of_the_length_range(value: float) -> None:
    # the range is set where the degrees of freedom still come out right (checked here)
    for name in ("R_C", "b_C"):
        train = preset("four-mecanum-trailer").train.with_parameters({name: value})
        sampled = sample(derived(train))
        assert len(sampled.names) - sampled.rank == 3


# --- names the expression language reads as its own -------------------------------------


@pytest.mark.parametrize("name", ["e", "pi", "sqrt", "sin"])
def test_names_of_the_expression_language_are_refused(name: str) -> None:
    with pytest.raises(MecatrailError, match=f"{name!r} is a constant or function of the"):
        Parameter(name, 0.1)
    with pytest.raises(MecatrailError, match="choose another name"):
        mecanum(name, ("rho", "l_C"), "R_C", "delta")
    with pytest.raises(MecatrailError, match="expression language"):
        Body("C", name, (mecanum("phi1", ("rho", "l_C"), "R_C", "delta"),))


def test_a_train_file_parameter_named_e_is_refused_with_its_line() -> None:
    text = EXAMPLE.replace("[parameters.rho]", "[parameters.e]").replace('"rho"', '"e"')
    text = text.replace('"-rho"', '"-e"')
    line = text[: text.index("[parameters.e]")].count("\n") + 1
    err = _error(lambda: loads(text, source="e.toml"))
    # the line of the table or of its value
    assert re.match(rf"e\.toml, line ({line}|{line + 1}): parameters\.e: parameter name: 'e' is "
                    "a constant", str(err))  # fmt: skip
