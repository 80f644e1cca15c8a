"""Mistakes a user makes at the command line: exit status 2 and one line on stderr, never a
traceback, never a hang, never NaN rows."""

from __future__ import annotations

import pytest

from mecatrail.cli import main

CASES = [
    # G undefined everywhere for these values: l_C cos(delta) + rho sin(delta) = 0
    (["simulate", "four-mecanum-trailer", "--param", "delta=-pi/4", "--t-end", "1"], "= 0"),
    (["simulate", "four-mecanum-trailer", "--method", "Foo"], "invalid choice"),
    (["simulate", "four-mecanum-trailer", "--t-end", "1", "--output", "/nonexist/x.csv"],
     "No such file"),
    (["simulate", "four-mecanum-trailer", "--input", "phi1_dot=sqrt(-1)"], "not real"),
    (["simulate", "four-mecanum-trailer", "--t-end", "2", "--input", "phi1_dot=sqrt(1-t)"],
     "stopped at t = 1.0"),
    (["sweep", "four-mecanum", "--samples", "2", "--vary", "delta=1.6:2", "--t-end", "0.1"],
     "(-90 deg, 90 deg)"),
    (["sweep", "four-mecanum-trailer", "--samples", "2", "--vary", "b_S=0.1:0.2",
      "--output", "/nonexist/a.csv"], "No such file"),
    (["equations", "four-mecanum", "--subs", "delta=pi/2"], "(-90 deg, 90 deg)"),
    (["equations", "four-mecanum", "--subs", "rho=-l_C"], "must be positive"),
    (["equations", "four-mecanum", "--independent", "phi1_dot"], "degrees of freedom"),
    (["analyze", "/tmp"], "is not a file"),
]  # fmt: skip


@pytest.mark.parametrize(("argv", "message"), CASES, ids=[" ".join(c[0][:3]) for c in CASES])
def test_one_line_and_status_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        raise SystemExit(main(argv))
    assert exit_info.value.code == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], captured.err
    assert "Traceback" not in captured.err and "nan" not in captured.out.lower()
