"""``mecatrail bench-derivation``: bad input gets one line and exit status 2; a failing
command is reported, not timed."""

from __future__ import annotations

from pathlib import Path

import pytest

from mecatrail.bench.derivation import timed
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError


def test_a_baseline_without_the_package_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench-derivation", "four-mecanum", "--baseline", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--baseline" in err[0] and "no mecatrail package" in err[0]


def test_a_failing_command_is_an_error_not_a_time(tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="no-such-train"):
        timed(["analyze", "no-such-train", "--json"], tmp_path, 60.0)


def test_a_command_is_timed(tmp_path: Path) -> None:
    seconds = timed(["preset", "four-mecanum"], tmp_path, 60.0)
    assert seconds is not None and seconds > 0
