"""Messages of odometry's log checks: plain numbers, and the log's column named together
with the train's coordinate it was mapped to (``'fr_ticks' (phi2)``) for every kind of bad
cell or row; a missing time column suggests the mapping. One line, exit status 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.estimation import LogOptions, odometry

HEADER = ["time", "fl_ticks", "fr_ticks", "rl_ticks", "rr_ticks"]
MAP = ["--column", "t=time"] + [
    arg for k, c in enumerate(HEADER[1:], 1) for arg in ("--column", f"phi{k}={c}")
]


def _log(path: Path, edit: tuple[int, int, str] | None = None, header=HEADER) -> Path:  # type: ignore[no-untyped-def]
    rows = [[repr(0.02 * k + 0.01), *(str(10 * k),) * 4] for k in range(20)]
    if edit is not None:
        row, column, value = edit
        rows[row - 1][column] = value
    path.write_text("\n".join([",".join(header), *(",".join(r) for r in rows)]) + "\n")
    return path


def _error(capsys: pytest.CaptureFixture[str], log: Path, *extra: str) -> str:
    argv = ["odometry", "four-mecanum", "--log", str(log), "-o", str(log.with_suffix(".o.csv"))]
    status = main([*argv, "--ticks-per-rev", "4096", *extra])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    return err


CASES = {
    "time goes back": ((11, 0, "0.15"), "row 11 (line 12), column 'time' (t) goes back in time "
                       "(0.15 s after 0.19 s); times must increase"),
    "time repeats": ((11, 0, "0.19"), "column 'time' (t) repeats the time before it "
                     "(0.19 s after 0.19 s)"),
    "NaN": ((5, 3, "nan"), "row 5 (line 6), column 'rl_ticks' (phi3) is NaN"),
    "text": ((7, 2, "12O4"), "row 7 (line 8), column 'fr_ticks' (phi2) is not a number ('12O4')"),
    "empty": ((9, 4, ""), "row 9 (line 10), column 'rr_ticks' (phi4) is empty"),
    "jump": ((6, 1, "20000"), "row 6 (line 7), column 'fl_ticks' (phi1) jumps by"),
    "gap": ((20, 0, "5.0"), "row 20 (line 21), column 'time' (t): a gap of 4.63 s after "
            "t = 0.37 s"),
}  # fmt: skip


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_cell_names_the_column_and_its_coordinate(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    edit, message = CASES[case]
    err = _error(capsys, _log(tmp_path / "log.csv", edit), *MAP)
    assert message in err, err
    assert "np." not in err


def test_numbers_in_messages_are_plain_for_epoch_times_too(tmp_path: Path) -> None:
    t = 1.7e9 + np.array([0.0, 0.25, 0.125])
    log = {"t": t, **{f"phi{k}": np.zeros(3) for k in range(1, 5)}}
    with pytest.raises(MecatrailError) as error:
        odometry("four-mecanum", log)
    assert "(1700000000.125 s after 1700000000.25 s)" in str(error.value)
    with pytest.raises(MecatrailError) as error:
        good = {name: v[:2] for name, v in log.items()}
        odometry("four-mecanum", good, initial={"phi1": np.float64(0.5)})
    assert "phi1: 0.5 disagrees with the log's first value 0.0" in str(error.value)
    with pytest.raises(MecatrailError, match=r"^max_gap: 0.0 must be a positive number"):
        LogOptions(max_gap=np.float64(0.0))


def test_a_missing_time_column_suggests_the_mapping(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    wheels = [a for a in MAP[2:]]
    err = _error(capsys, _log(tmp_path / "log.csv"), *wheels)
    assert "no column 't', times; the log has: time, fl_ticks" in err
    assert err.rstrip().endswith("if 'time' holds the times [s], map it: --column t=time"), err
    stamped = _log(tmp_path / "stamp.csv", header=["stamp_ns", *HEADER[1:]])
    assert "map it: --column t=stamp_ns" in _error(capsys, stamped, *wheels)
    odd = _log(tmp_path / "odd.csv", header=["k", *HEADER[1:]])
    assert "map the log's column to it: --column t=COLUMN" in _error(capsys, odd, *wheels)
    missing = _log(tmp_path / "wheel.csv", header=["t", "a", "b", "c", "d"])
    err = _error(capsys, missing)
    assert "no column 'phi1', a wheel angle of the lead body" in err
    assert "--column phi1=COLUMN" in err
