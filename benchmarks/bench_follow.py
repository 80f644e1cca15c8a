"""Benchmark: an exact plan of 10 s at 1 kHz for four-mecanum-trailer.

Baseline: the same plan done the usual SymPy way -- the flat-output chain
``chi = atan2(y_S', x_S')``, ``Q = S + b_S e(chi)``, ``C = Q + b_C e(psi)``, the body twist
and the wheel rates (mecatrail's own derived wheel rows) built as SymPy expressions in ``t``,
``sympy.lambdify`` once, then evaluated per sample. mecatrail: ``follow`` warm (its second
call in the process: the derivation is cached, the plan is NumPy on jets). Both give the
same wheel rates (checked to 1e-9). Prints ``baseline_s``, ``mecatrail_s`` and the ratio.

    .venv/bin/python benchmarks/bench_follow.py
"""

from __future__ import annotations

import time

import numpy as np
import sympy as sp

from mecatrail.analysis.body import body_rows
from mecatrail.core.symbols import symbol
from mecatrail.model.presets import preset
from mecatrail.motion.follow import follow

PATH = {"x_S": "0.3*t", "y_S": "0.5*sin(0.4*t)", "psi": "0.2*sin(0.5*t)"}
T_END, DT = 10.0, 0.001


def baseline() -> tuple[float, np.ndarray]:
    train = preset("four-mecanum-trailer").train
    values = {symbol(p.name): p.value for p in train.parameters}
    t = sp.Symbol("t")
    x, y, psi = (sp.sympify(PATH[n], locals={"t": t}) for n in ("x_S", "y_S", "psi"))
    chi = sp.atan2(sp.diff(y, t), sp.diff(x, t))
    b_s, b_c = values[symbol("b_S")], values[symbol("b_C")]
    cx = x + b_s * sp.cos(chi) + b_c * sp.cos(psi)
    cy = y + b_s * sp.sin(chi) + b_c * sp.sin(psi)
    vx, vy = sp.diff(cx, t), sp.diff(cy, t)
    twist = [vx * sp.cos(psi) + vy * sp.sin(psi), -vx * sp.sin(psi) + vy * sp.cos(psi),
             sp.diff(psi, t)]  # fmt: skip
    rows = body_rows(train, 0)
    a = rows.A.subs(values)
    c = [float(sp.sympify(k).subs(values)) for k in rows.c]
    rates = [-(a[i, 0] * twist[0] + a[i, 1] * twist[1] + a[i, 2] * twist[2]) / c[i]
             for i in range(len(c))]  # fmt: skip
    start = time.perf_counter()
    function = sp.lambdify(t, rates, modules="math")
    times = np.arange(0.0, T_END + DT / 2, DT)
    out = np.array([function(float(s)) for s in times])
    return time.perf_counter() - start, out


def mecatrail() -> tuple[float, np.ndarray]:
    follow("four-mecanum-trailer", PATH, t_end=T_END, dt=DT)  # warm up: derivation cached
    best = np.inf
    for _ in range(5):
        start = time.perf_counter()
        plan = follow("four-mecanum-trailer", PATH, t_end=T_END, dt=DT)
        best = min(best, time.perf_counter() - start)
    return best, np.column_stack([plan[f"phi{i}_dot"] for i in range(1, 5)])


if __name__ == "__main__":
    slow, reference = baseline()
    fast, rates = mecatrail()
    assert rates.shape == reference.shape
    assert np.abs(rates - reference).max() <= 1e-9, np.abs(rates - reference).max()
    print(f"samples={rates.shape[0]} baseline_s={slow:.3f} mecatrail_s={fast:.3f} "
          f"ratio={slow / fast:.1f}")  # fmt: skip
