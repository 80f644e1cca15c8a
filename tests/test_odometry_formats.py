"""A log is read by the one table reader: the same log as CSV, JSON and Parquet gives the
same replay (counters above 2**53 kept exact in each), and a blank line does not shift the
lines that messages name."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation import LogOptions, read_log
from mecatrail.formats.writer import write_table
from mecatrail.model.presets import preset

TRAIN = preset("four-mecanum").train
N, STEP, ROWS = 4096, 37, 60
OPTIONS = LogOptions(ticks_per_rev=N, wrap=64)


def _log() -> dict[str, np.ndarray]:
    start = 2**62 + 5  # 2**62 + 5 + 37 k: no double holds these
    counts = start + STEP * np.arange(ROWS, dtype=np.int64)
    return {"t": 0.01 * np.arange(ROWS), **{f"phi{k}": counts + k for k in range(1, 5)}}


@pytest.mark.parametrize("suffix", [".json", ".parquet"])
def test_the_same_log_as_csv_json_and_parquet_replays_alike(tmp_path: Path, suffix: str) -> None:
    log = _log()
    csv = read_log(write_table(tmp_path / "log.csv", log), TRAIN, OPTIONS)
    other = read_log(write_table(tmp_path / f"log{suffix}", log), TRAIN, OPTIONS)
    assert csv.t.tolist() == other.t.tolist()
    for name in csv.values:
        assert csv[name].tolist() == other[name].tolist(), name
    # every tick counted: the closed form, which counters read as doubles would miss
    scale = 2 * math.pi / N
    expected = ((2**62 + 6) % N) * scale + STEP * scale * np.arange(ROWS)
    np.testing.assert_allclose(csv["phi1"], expected, rtol=0, atol=1e-12)


def test_a_blank_line_does_not_shift_the_line_a_message_names(tmp_path: Path) -> None:
    rows = [f"{0.01 * k!r},{k},{k},{k},{k}" for k in range(10)]
    rows[6] = "0.01,6,6,6,6"  # row 7 goes back in time
    path = tmp_path / "log.csv"
    path.write_text("\n".join(["t,phi1,phi2,phi3,phi4", *rows[:2], "", *rows[2:]]) + "\n")
    with pytest.raises(MecatrailError, match=r"row 7 \(line 9\), column 't' goes back in time"):
        read_log(path, TRAIN, LogOptions(max_wheel_rate=1e6))
    rows[6] = "0.06,6,6,x,6"
    path.write_text("\n".join(["t,phi1,phi2,phi3,phi4", *rows[:2], "", *rows[2:]]) + "\n")
    with pytest.raises(MecatrailError, match=r"row 7 \(line 9\), column 'phi3' is not a num") as e:
        read_log(path, TRAIN, LogOptions(max_wheel_rate=1e6))
    assert e.value.line == 9
