"""The dynamics of a long train are refused clearly, never a derivation that does not end
(issue 23, item 4; ``docs/dynamics.md``, "How long a train may be").

The equations of motion come from the whole-train projection on the composed ``G``; beyond
``MAX_CARTS`` carts every dynamic verb raises a ``MecatrailError`` naming the train's length
and the limit (the CLI: exit status 2, one line on stderr), before any symbolic work."""

from __future__ import annotations

from pathlib import Path

import pytest

from long_trains import tug
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.dynamics.equations import MAX_CARTS, check_length, derive_dynamics
from mecatrail.io.writer import write
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.inverse import inverse_dynamics
from mecatrail.simulation.simulator import simulate

LONG = MAX_CARTS + 2
MESSAGE = rf"has {LONG} carts; .* at most {MAX_CARTS} carts"


def test_the_limit_is_a_small_whole_number_and_holds_at_it() -> None:
    assert MAX_CARTS == 3
    check_length(tug(MAX_CARTS))  # at the limit: not refused
    with pytest.raises(MecatrailError, match=rf"has {MAX_CARTS + 1} carts"):
        check_length(tug(MAX_CARTS + 1))


def test_every_dynamic_verb_refuses_a_long_train() -> None:
    train = tug(LONG)
    with pytest.raises(MecatrailError, match=MESSAGE) as caught:
        derive_dynamics(train)
    assert (caught.value.field, caught.value.value) == ("train", LONG)
    with pytest.raises(MecatrailError, match=MESSAGE):
        simulate_dynamics(train, {"tau1": 0.05}, t_end=0.1)
    run = simulate(train, {"phi1_dot": 1.0, "phi2_dot": 1.0, "phi3_dot": 1.0}, t_end=0.2, dt=0.1)
    with pytest.raises(MecatrailError, match=MESSAGE):
        inverse_dynamics(train, run)


def test_the_cli_refuses_a_long_train_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write(tug(LONG), tmp_path / "tug.toml")
    status = main(["dynamics", str(tmp_path / "tug.toml"), "--t-end", "0.1",
                   "-o", str(tmp_path / "out.csv")])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and f"at most {MAX_CARTS} carts" in err
