"""The odometry example: a log of the Figs. 8-10 train, replayed by ``exact`` and ``euler``.

Writes ``examples/odometry-log.csv`` (wheel angles and the hitch angle of a 20 s drive with
time-varying wheel rates, sampled at 10 Hz as a slow controller would log them) and the
figure ``docs/figures/odometry-exact-euler.png`` comparing both replays with the motion
itself (simulated at 1 kHz). Run from the repository: ``.venv/bin/python
examples/odometry_example.py``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from mecatrail.estimation import odometry
from mecatrail.simulation.simulator import simulate

ROOT = Path(__file__).resolve().parent.parent
RATES = {"phi1_dot": "6 + 4*sin(0.5*t)", "phi2_dot": "10*cos(0.3*t)", "phi3_dot": "12 - 0.5*t"}
COLUMNS = ("t", "phi1", "phi2", "phi3", "phi4", "alpha")


def main() -> None:
    truth = simulate("four-mecanum-trailer", RATES, t_end=20.0, dt=0.001)
    log = {n: np.asarray(truth[n])[::100] for n in COLUMNS}  # 10 Hz
    lines = [",".join(COLUMNS)]
    lines += [",".join(repr(float(log[n][k])) for n in COLUMNS) for k in range(log["t"].size)]
    (ROOT / "examples" / "odometry-log.csv").write_text("\n".join(lines) + "\n")
    path = ROOT / "examples" / "odometry-log.csv"
    exact = odometry("four-mecanum-trailer", path)
    euler = odometry("four-mecanum-trailer", path, method="euler")
    fig, (top, err) = plt.subplots(1, 2, figsize=(11, 4.6))
    top.plot(truth["x_C"], truth["y_C"], "k-", lw=2.5, alpha=0.35, label="motion (1 kHz)")
    top.plot(truth["x_S"], truth["y_S"], "k--", lw=2.5, alpha=0.35, label="trailer (1 kHz)")
    for est, style, name in ((exact, "C0", "exact"), (euler, "C3", "euler")):
        top.plot(est["x_C"], est["y_C"], style, lw=1, label=f"{name}: robot C")
        top.plot(est["x_S"], est["y_S"], style, ls="--", lw=1, label=f"{name}: trailer S")
        fine = truth.t[::100]
        e = np.hypot(est["x_C"] - truth["x_C"][::100], est["y_C"] - truth["y_C"][::100])
        err.semilogy(fine[1:], e[1:], style, label=f"{name}: |C - C_true|")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=7)
    top.set_title("10 Hz log of the Figs. 8-10 train, replayed", loc="left", fontsize=10)
    err.set_xlabel("t [s]")
    err.set_ylabel("position error of C [m]")
    err.legend(fontsize=8)
    err.set_title("exact: 2nd order in the interval; euler: 1st", loc="left", fontsize=10)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "figures" / "odometry-exact-euler.png", dpi=130)
    for est, name in ((exact, "exact"), (euler, "euler")):
        e = np.hypot(est["x_C"] - truth["x_C"][::100], est["y_C"] - truth["y_C"][::100])
        print(f"{name}: largest error of C over 20 s at 10 Hz: {e.max():.3g} m")


if __name__ == "__main__":
    main()
