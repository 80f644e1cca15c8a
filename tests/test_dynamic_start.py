"""Initial rates of a dynamics run that the constraints refuse: the message names the
relation they break, by how much, and a consistent value (issue 20, item 15)."""

from __future__ import annotations

import re

import pytest

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.dynamic.forward import simulate_dynamics

RATES = {"phi1_dot": 2.0, "phi2_dot": 0.0, "phi3_dot": 0.0, "phi4_dot": 0.0}


def test_inconsistent_wheel_rates_name_the_broken_relation_and_a_consistent_value() -> None:
    with pytest.raises(MecatrailError) as err:
        simulate_dynamics("four-mecanum", {"tau1": 0.5}, initial=RATES, t_end=0.1)
    message = str(err.value)
    # the textbook relation of four Mecanum wheels in the paper's pattern (eq. 12):
    # phi4_dot = phi1_dot + phi2_dot - phi3_dot, here 2, not the 0 given
    assert "at the initial state phi4_dot = phi1_dot + phi2_dot - phi3_dot" in message
    assert "which the other rates make 2, but phi4_dot = 0 was given (off by 2)" in message
    assert "give phi4_dot = 2" in message and "imply" not in message
    assert err.value.field == "phi4_dot" and err.value.value == 0.0
    assert float(err.value.allowed) == pytest.approx(2.0)  # type: ignore[arg-type]
    # the value suggested is consistent: the run starts
    run = simulate_dynamics("four-mecanum", {"tau1": 0.5}, initial=RATES | {"phi4_dot": 2.0},
                            t_end=0.1, dt=0.05)  # fmt: skip
    assert run["phi4_dot"][0] == pytest.approx(2.0, abs=1e-12)


def test_a_trailer_rate_names_its_relation_and_the_cli_says_it_in_one_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["dynamics", "four-mecanum-trailer", "--torque", "tau1=0.5", "--t-end", "0.1",
            "--initial", "x_S_dot=1", "--initial", "phi1_dot=0", "--initial", "phi2_dot=0",
            "--initial", "phi3_dot=0", "--output", "never.csv"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    pattern = (
        r"initial velocity (\w+): .* at the initial state \1 = (.+), which the other rates "
        r"make ([-0-9.e]+), but \1 = ([-0-9.e]+) was given"
    )
    found = re.search(pattern, err[0])
    assert found is not None, err[0]
    # with every wheel still, the trailer cannot move: the rate is 0, 1 was given
    assert found.group(1) == "x_S_dot" and float(found.group(3)) == 0.0
    assert float(found.group(4)) == 1.0 and "(off by 1)" in err[0]
