"""Encoder counters read as integers: no tick lost, whatever the width.

Every wheel of the four-Mecanum robot advances 37 ticks per 10 ms for 1 s (4096 ticks per
revolution, R_C = 0.05 m), so the robot drives straight ahead by the closed form
``x_C = R_C * 3700 * 2 pi / 4096``; the counters start near 2**62 (int64), near 2**64
(uint64, overflowing during the log), near 2**63 (int64, overflowing into the negatives),
in CSV (fast and careful readers), Parquet and arrays. Floating-point counts beyond 2**53,
which cannot hold every tick, are refused, not rounded.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation import LogOptions, odometry, read_log
from mecatrail.model.presets import preset

TRAIN = preset("four-mecanum").train
WHEELS = ("phi1", "phi2", "phi3", "phi4")
N, STEP, ROWS = 4096, 37, 101
T = [k * 0.01 for k in range(ROWS)]
X_END = 0.05 * STEP * (ROWS - 1) * 2 * math.pi / N  # closed form: straight ahead
OPTIONS = LogOptions(ticks_per_rev=N, wrap=64)


def _counts(start: int, bits_signed: bool = False) -> list[int]:
    """The counter's values as a 64-bit register shows them."""
    values = [(start + STEP * k) % 2**64 for k in range(ROWS)]
    if bits_signed:
        values = [v - 2**64 if v >= 2**63 else v for v in values]
    return values


def _csv(path: Path, counts: list[int], extra: str = "") -> Path:
    lines = ["t," + ",".join(WHEELS)]
    lines += [f"{T[k]!r},{','.join([str(counts[k])] * 4)}" for k in range(ROWS)]
    if extra:
        lines[5] = lines[5] + extra  # makes the fast reader give up: the careful one reads
    path.write_text("\n".join(lines) + "\n")
    return path


def _x_end(log: object) -> float:
    est = odometry("four-mecanum", log, options=OPTIONS, initial={"psi": 0.0})  # type: ignore[arg-type]
    return float(est["x_C"][-1])


CASES = {
    "int64 near 2**62": (2**62, False),
    "uint64 through 2**64": (2**64 - 40 * STEP, False),
    "int64 through 2**63": (2**63 - 40 * STEP, True),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_64_bit_counter_loses_no_tick_in_csv(case: str, tmp_path: Path) -> None:
    counts = _counts(*CASES[case])
    assert _x_end(_csv(tmp_path / "fast.csv", counts)) == pytest.approx(X_END, abs=1e-12)
    careful = _csv(tmp_path / "careful.csv", counts, extra=" ")  # a trailing blank
    assert _x_end(careful) == pytest.approx(X_END, abs=1e-12)


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_64_bit_counter_loses_no_tick_in_parquet_and_arrays(case: str, tmp_path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    start, signed = CASES[case]
    counts = _counts(start, signed)
    dtype = np.int64 if signed or max(counts) < 2**63 else np.uint64
    arrays = {"t": T, **{w: np.array(counts, dtype=dtype) for w in WHEELS}}
    assert _x_end(arrays) == pytest.approx(X_END, abs=1e-12)
    assert _x_end({"t": T, **{w: counts for w in WHEELS}}) == pytest.approx(
        X_END, abs=1e-12
    )  # Python ints, beyond int64 too
    pq.write_table(pa.table(arrays), tmp_path / "log.parquet")
    assert _x_end(tmp_path / "log.parquet") == pytest.approx(X_END, abs=1e-12)


def test_angles_start_within_one_turn_and_count_every_tick(tmp_path: Path) -> None:
    counts = _counts(2**62 + 1000)
    log = read_log(_csv(tmp_path / "log.csv", counts), TRAIN, OPTIONS)
    scale = 2 * math.pi / N
    assert log["phi1"][0] == pytest.approx(1000 * scale, abs=1e-15)  # 2**62 = 0 mod 4096
    np.testing.assert_allclose(np.diff(log["phi1"]), STEP * scale, atol=1e-12)
    # 16-bit counters as before: the same steps
    small = [c % 2**16 for c in _counts(2**16 - 50 * STEP)]
    log16 = read_log(
        _csv(tmp_path / "small.csv", small), TRAIN, LogOptions(ticks_per_rev=N, wrap=16)
    )
    np.testing.assert_allclose(np.diff(log16["phi2"]), STEP * scale, atol=1e-12)


def test_floating_point_counts_beyond_2_53_are_refused(tmp_path: Path) -> None:
    counts = np.array(_counts(2**62), dtype=float)  # rounded to 1024 ticks: useless
    with pytest.raises(MecatrailError, match=r"above 2\*\*53") as error:
        odometry("four-mecanum", {"t": T, **{w: counts for w in WHEELS}}, options=OPTIONS)
    assert "column 'phi1'" in str(error.value)
    lines = ["t,a,b,c,d"] + [f"{T[k]!r},{','.join([f'{counts[k]:.17g}'] * 4)}" for k in range(5)]
    (tmp_path / "floats.csv").write_text("\n".join(lines) + "\n")
    mapped = LogOptions(columns=dict(zip(WHEELS, "abcd", strict=True)), ticks_per_rev=N, wrap=64)
    with pytest.raises(MecatrailError, match=r"column 'a' \(phi1\): tick count .* above 2\*\*53"):
        read_log(tmp_path / "floats.csv", TRAIN, mapped)


def test_an_overflowing_counter_without_wrap_is_refused(tmp_path: Path) -> None:
    counts = _counts(2**63 - 40 * STEP, True)  # int64 through 2**63: -2**63 after the top
    with pytest.raises(MecatrailError, match="needs --wrap"):
        read_log(_csv(tmp_path / "log.csv", counts), TRAIN, LogOptions(ticks_per_rev=N))
