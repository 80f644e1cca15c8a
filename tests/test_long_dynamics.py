"""How long a train's dynamics may be (issue 23, item 4; ``docs/dynamics.md``, "How long a
train may be"), refused clearly beyond, never a derivation that does not end.

The symbolic whole-train equations (``derive_dynamics``, ``mecatrail equations --dynamics``)
are derived for at most ``MAX_CARTS`` (3) carts; the numeric verbs (``simulate_dynamics``,
``inverse_dynamics``, ``mecatrail dynamics``, ``mecatrail torques``) use the per-link form
beyond and work up to ``MAX_DYNAMIC_CARTS`` (10) carts (``tests/test_chain_dynamics.py``).
Beyond each limit a ``MecatrailError`` names the train's length and the limit (the CLI: exit
status 2, one line on stderr), before any symbolic work."""

from __future__ import annotations

from pathlib import Path

import pytest

from long_trains import tug
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.core.limits import MAX_DYNAMIC_CARTS
from mecatrail.dynamics.equations import MAX_CARTS, check_length, derive_dynamics
from mecatrail.io.writer import write
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.inverse import inverse_dynamics
from mecatrail.simulation.simulator import simulate

LONG = MAX_CARTS + 2
TOO_LONG = MAX_DYNAMIC_CARTS + 1


def test_the_limits_are_small_whole_numbers_and_hold_at_them() -> None:
    assert (MAX_CARTS, MAX_DYNAMIC_CARTS) == (3, 10)
    check_length(tug(MAX_CARTS))  # at the limit: not refused
    with pytest.raises(MecatrailError, match=rf"has {MAX_CARTS + 1} carts"):
        check_length(tug(MAX_CARTS + 1))


def test_the_symbolic_equations_of_a_long_train_are_refused() -> None:
    with pytest.raises(
        MecatrailError, match=rf"has {LONG} carts; .* at most {MAX_CARTS} carts"
    ) as caught:
        derive_dynamics(tug(LONG))
    assert (caught.value.field, caught.value.value) == ("train", LONG)
    assert f"up to {MAX_DYNAMIC_CARTS}" in str(caught.value)


def test_every_numeric_dynamic_verb_refuses_a_train_beyond_the_limit() -> None:
    message = rf"has {TOO_LONG} carts; .* at most {MAX_DYNAMIC_CARTS} carts"
    train = tug(TOO_LONG)
    with pytest.raises(MecatrailError, match=message):
        simulate_dynamics(train, {"tau1": 0.05}, t_end=0.1)
    run = simulate(tug(1), {"phi1_dot": 1.0, "phi2_dot": 1.0, "phi3_dot": 1.0}, t_end=0.2, dt=0.1)
    with pytest.raises(MecatrailError, match=message):
        inverse_dynamics(train, run)


def test_the_cli_refuses_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tug(TOO_LONG), tmp_path / "long.toml")
    status = main(["dynamics", str(tmp_path / "long.toml"), "--t-end", "0.1",
                   "-o", str(tmp_path / "out.csv")])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and f"at most {MAX_DYNAMIC_CARTS} carts" in err
    write(tug(LONG), tmp_path / "tug.toml")
    status = main(["equations", str(tmp_path / "tug.toml"), "--dynamics"])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and f"at most {MAX_CARTS} carts" in err
