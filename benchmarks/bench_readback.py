"""Benchmark of the one reader of trajectory tables (``mecatrail.io.readback.read_table``).

A 200 s run at 1 kHz (200,001 samples) of ``four-mecanum-trailer`` (12 coordinates, 12
rates), written as CSV (``Trajectory.to_csv``, 74 MiB), JSON (``to_json``) and Parquet
(pyarrow). Each read is measured beside a baseline in the same run, which only parses the
file into arrays and checks nothing, and the ratio is reported (warm, best of 3):

* CSV: ``pyarrow.csv.read_csv`` into float64 columns, and ``numpy.loadtxt``;
* JSON: ``json.loads`` and one ``numpy.asarray`` per column;
* Parquet: ``pyarrow.parquet.read_table`` and ``to_numpy`` per column.

``read_table`` adds what the baselines skip: the header and every cell checked, each row's
line, the train's columns, finiteness, increasing times, and a frozen ``Trajectory``.

Run::

    .venv/bin/python benchmarks/bench_readback.py
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from mecatrail.bench.timing import best
from mecatrail.io.readback import read_table
from mecatrail.simulation.simulator import simulate

TRAIN = "four-mecanum-trailer"


def main() -> None:
    traj = simulate(TRAIN, t_end=200.0, dt=0.001)
    folder = Path(tempfile.mkdtemp(prefix="bench-readback-"))
    csv, js, parquet = folder / "run.csv", folder / "run.json", folder / "run.parquet"
    traj.to_csv(csv)
    traj.to_json(js)
    pq.write_table(pa.table({n: traj[n] for n in traj.columns}), parquet)
    names = list(traj.columns)
    floats = pacsv.ConvertOptions(column_types=dict.fromkeys(names, pa.float64()))

    def arrow_csv() -> object:
        return [c.to_numpy() for c in pacsv.read_csv(csv, convert_options=floats).columns]

    def json_plain() -> object:
        return {k: np.asarray(v) for k, v in json.loads(js.read_text())["columns"].items()}

    def parquet_plain() -> object:
        return [c.to_numpy() for c in pq.read_table(parquet).columns]

    cases = [
        ("CSV", csv, "pyarrow.csv.read_csv", arrow_csv),
        ("CSV", csv, "numpy.loadtxt", lambda: np.loadtxt(csv, delimiter=",", skiprows=1)),
        ("JSON", js, "json.loads + asarray", json_plain),
        ("Parquet", parquet, "pyarrow.parquet.read_table", parquet_plain),
    ]
    print(f"{traj.t.size} samples, {len(names)} columns; CSV {csv.stat().st_size >> 20} MiB")
    print(f"{'format':8} {'read_table':>11} {'baseline':>10} {'ratio':>6}  baseline")
    for fmt, path, label, baseline in cases:
        table = read_table(path, TRAIN)
        assert np.array_equal(table.trajectory.table(), traj.table())
        ours = best(lambda path=path: read_table(path, TRAIN), 3)
        theirs = best(baseline, 3)
        print(f"{fmt:8} {ours:10.3f}s {theirs:9.3f}s {ours / theirs:6.2f}  {label}")


if __name__ == "__main__":
    main()
