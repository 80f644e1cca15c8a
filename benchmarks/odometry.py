"""Benchmark: replay a 1-hour log at 100 Hz (360,000 rows) for four-mecanum-trailer.

::

    .venv/bin/python benchmarks/odometry.py [--hours H] [--rate HZ] [--repeat N]

The log: wheel angles of smoothly varying rates (closed form) and the hitch angle that
mecatrail's own integration gives for them, written once as CSV (17 significant digits).
Timed, warm (derivation and compilation done once before), best of ``--repeat``, reading the
CSV file included:

* ``mecatrail exact`` -- ``odometry(train, path)`` with the hitch column (eq. 23);
* ``mecatrail euler`` -- the same with ``method="euler"``;
* ``mecatrail integrated`` -- without the hitch column (RK4 on G, compiled);
* ``baseline`` -- what one writes without mecatrail: the ``csv`` module, then a Python loop
  per row with the least-squares map precomputed (``numpy.linalg.pinv``) and the SE(2)
  exponential in ``math`` -- lead body only, no trailer, no checks.

Prints the times, the ratio baseline / mecatrail, and the largest difference between the
baseline's and mecatrail's lead poses (they compute the same thing).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from mecatrail.analysis.body import body_map
from mecatrail.estimation import odometry
from mecatrail.model.presets import preset


def _best(run: Callable[[], object], repeat: int) -> tuple[float, object]:
    best, result = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return best, result


def _write_log(path: Path, hours: float, rate: float) -> None:
    scenario = preset("four-mecanum-trailer")
    t = np.arange(round(hours * 3600 * rate) + 1) / rate
    # rates phi_i_dot = a_i + b_i sin(w_i t + c_i), integrated in closed form
    a, b = np.array([5.0, 10.0, 15.0]), np.array([4.0, 3.0, 5.0])
    w, c = np.array([0.05, 0.11, 0.07]), np.array([0.0, 1.0, 2.0])
    phi = a * t[:, None] + b / w * (np.cos(c) - np.cos(w * t[:, None] + c))
    train = scenario.train
    rates = np.gradient(phi, t, axis=0)
    bmap = body_map(train, 0)
    # the fourth wheel from the first three: the twist of three rates, then its rate
    twist = np.linalg.solve(bmap.A[:3], (-bmap.c[:3] * rates).T).T
    phi4 = np.concatenate([[0.0], np.cumsum(np.diff(t) * bmap.wheel_rates(twist)[1:, 3])])
    log = {"t": t, "phi1": phi[:, 0], "phi2": phi[:, 1], "phi3": phi[:, 2], "phi4": phi4}
    alpha = odometry(scenario, log)["alpha"]
    table = np.column_stack([t, phi, phi4, alpha])
    np.savetxt(path, table, delimiter=",", fmt="%.17g", header="t,phi1,phi2,phi3,phi4,alpha",
               comments="")  # fmt: skip


def _baseline(path: Path, psi0: float) -> np.ndarray:
    bmap = body_map(preset("four-mecanum-trailer").train, 0)
    solve = np.linalg.pinv(bmap.A) @ np.diag(-bmap.c)  # twist = solve @ phi_dot
    m = solve.tolist()
    with open(path, newline="") as f:
        reader = csv.reader(f)
        next(reader)
        rows = [[float(v) for v in row[:5]] for row in reader]
    x = y = 0.0
    th = psi0
    prev = rows[0]
    out = [(x, y, th)]
    for row in rows[1:]:
        d = [row[i] - prev[i] for i in range(1, 5)]
        dx = m[0][0] * d[0] + m[0][1] * d[1] + m[0][2] * d[2] + m[0][3] * d[3]
        dy = m[1][0] * d[0] + m[1][1] * d[1] + m[1][2] * d[2] + m[1][3] * d[3]
        dt_ = m[2][0] * d[0] + m[2][1] * d[1] + m[2][2] * d[2] + m[2][3] * d[3]
        if abs(dt_) > 1e-9:
            s, c = math.sin(dt_) / dt_, (1 - math.cos(dt_)) / dt_
        else:
            s, c = 1.0, dt_ / 2
        lx, ly = s * dx - c * dy, c * dx + s * dy
        x += math.cos(th) * lx - math.sin(th) * ly
        y += math.sin(th) * lx + math.cos(th) * ly
        th += dt_
        out.append((x, y, th))
        prev = row
    return np.array(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    scenario = preset("four-mecanum-trailer")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "log.csv"
        no_hitch = Path(tmp) / "log-no-hitch.csv"
        start = time.perf_counter()
        _write_log(path, args.hours, args.rate)
        lines = path.read_text().splitlines()
        no_hitch.write_text("\n".join(",".join(r.split(",")[:5]) for r in lines) + "\n")
        rows = len(lines) - 1
        print(f"log: {rows} rows, {os.path.getsize(path) / 1e6:.1f} MB "
              f"(written in {time.perf_counter() - start:.1f} s)")  # fmt: skip
        odometry(scenario, path)  # warm: derivation, compilation
        odometry(scenario, no_hitch)
        times = {}
        times["exact"], est = _best(lambda: odometry(scenario, path), args.repeat)
        times["euler"], _ = _best(lambda: odometry(scenario, path, method="euler"), args.repeat)
        times["integrated"], _ = _best(lambda: odometry(scenario, no_hitch), args.repeat)
        psi0 = dict(scenario.initial)["psi"]
        base, poses = _best(lambda: _baseline(path, psi0), 1)
        assert isinstance(poses, np.ndarray)
        diff = max(float(np.abs(poses[:, i] - est[n]).max())  # type: ignore[index]
                   for i, n in enumerate(("x_C", "y_C", "psi")))  # fmt: skip
    for name, value in times.items():
        print(f"mecatrail {name:10s} {value:7.3f} s  ({rows / value / 1e6:.2f} M rows/s)")
    print(f"baseline (Python loop, lead only) {base:7.3f} s")
    print(f"ratio baseline/exact = {base / times['exact']:.1f}x; "
          f"max |lead pose difference| = {diff:.2e}")  # fmt: skip


if __name__ == "__main__":
    main()
