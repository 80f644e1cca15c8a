"""Benchmark of the generated C (``mecatrail export TRAIN --c DIR``): nanoseconds per call of
``NAME_wheel_rates``, ``NAME_twist``, ``NAME_qdot`` and ``NAME_odometry_step`` (without and
with a gyro; and ``NAME_odometry_step_hitched`` where the train has hitches), measured in a
C loop compiled with ``cc -std=c99 -O2``, against the same calls from Python in the same
run:

* ``mt.wheel_rates(train, twist)`` and ``mt.twist(train, rates)`` for one twist / one set of
  rates per call (the public functions);
* ``simulate``'s right-hand side, ``NumericKinematics.qdot`` (the generated Python of
  ``G(q) u``), per call;
* one odometry step: ``mt.odometry`` of a log of two samples (one interval) per call, and
  the time per interval of ``mt.odometry`` over a log of 10,000 intervals (its vectorized
  best case).

Each C figure is the best of 5 loops of 2,000,000 calls; the loop's inputs change per call
(so nothing is hoisted) and its outputs feed a volatile sum (so nothing is dropped); the
odometry loop chains the state, as a controller does. The machine's load average is printed
beside: on a shared machine the figures move. Target: at most 200 ns per call.

Run::

    .venv/bin/python benchmarks/bench_export_c.py [SOURCE]   # default four-mecanum-trailer
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np

TARGET_NS = 200.0

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>
#include "@P@.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(void)
{
    const long n = 2000000;
    volatile double sink = 0.0;
    double best[6] = {1e9, 1e9, 1e9, 1e9, 1e9, 1e9};
    int rep, f;
    @P@_params p;
    @P@_default_params(&p);
    for (rep = 0; rep < 5; ++rep) {
        for (f = 0; f < 6; ++f) {
            double q[@P@_N_COORDS] = {0.0}, out[@P@_N_COORDS], u[@P@_N_INPUTS];
            double twist[3], rates[@P@_N_WHEELS], residual[@P@_N_ROWS], dphi[@P@_N_WHEELS];
            double acc = 0.0, t0, hitch[@P@_N_HITCHES + 1] = {0.1};
            long i;
            int k;
            (void)hitch;
            for (k = 0; k < @P@_N_INPUTS; ++k) u[k] = 1.0 + k;
            @P@_wheel_rates(&p, (const double[3]){0.3, 0.1, 0.2}, rates);
            for (k = 0; k < @P@_N_WHEELS; ++k) dphi[k] = 0.01 * rates[k];
            q[@P@_N_COORDS - 1] = 0.0;
            t0 = now();
            for (i = 0; i < n; ++i) {
                const double e = 1e-9 * (double)(i & 1023);
                switch (f) {
                case 0:
                    twist[0] = 0.3 + e; twist[1] = 0.1 - e; twist[2] = 0.2 + e;
                    @P@_wheel_rates(&p, twist, rates);
                    acc += rates[0];
                    break;
                case 1:
                    rates[0] = 4.0 + e;
                    @P@_twist(&p, rates, twist, residual);
                    acc += twist[0];
                    break;
                case 2:
                    q[2] = e; u[0] = 1.0 + e;
                    @P@_qdot(&p, q, u, out);
                    acc += out[0];
                    break;
                case 3:
                    dphi[0] = 0.01 * rates[0] + e;
                    @P@_odometry_step(&p, q, dphi, 0.01, NAN, q);
                    acc += q[0];
                    break;
                case 4:
                    dphi[0] = 0.01 * rates[0] + e;
                    @P@_odometry_step(&p, q, dphi, 0.01, 0.002, q);
                    acc += q[0];
                    break;
                default:
                    dphi[0] = 0.01 * rates[0] + e;
                    @HITCHED@
                    acc += q[0];
                    break;
                }
            }
            t0 = (now() - t0) / n * 1e9;
            if (t0 < best[f]) best[f] = t0;
            sink += acc;
        }
    }
    printf("%.2f %.2f %.2f %.2f %.2f %.2f\n", best[0], best[1], best[2], best[3], best[4],
           best[5]);
    return sink == 12345.678 ? 1 : 0;
}
"""

NAMES = (
    "wheel_rates", "twist", "qdot", "odometry_step (no gyro)", "odometry_step (gyro)",
    "odometry_step_hitched",
)  # fmt: skip


def c_figures(source: str) -> list[float]:
    """ns per call of the five C calls, from the compiled timing harness."""
    from mecatrail.export.c import write_c

    with tempfile.TemporaryDirectory() as tmp:
        header, code = write_c(source, tmp)
        prefix = header.stem
        harness = Path(tmp) / "bench.c"
        hitched = (
            "@P@_odometry_step_hitched(&p, q, dphi, 0.01, NAN, hitch, q);"
            if "_odometry_step_hitched(" in header.read_text()
            else "(void)0;"
        )
        harness.write_text(HARNESS.replace("@HITCHED@", hitched).replace("@P@", prefix))
        exe = Path(tmp) / "bench"
        subprocess.run(
            ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-o", str(exe),
             str(code), str(harness), "-lm"],
            check=True,
        )  # fmt: skip
        out = subprocess.run([str(exe)], check=False, capture_output=True, text=True).stdout
    return [float(x) for x in out.split()]


def python_figures(source: str) -> dict[str, float]:
    """ns per call of the same calls from Python (best of 5)."""
    import mecatrail as mt
    from mecatrail.analysis.kinematics import solve
    from mecatrail.model.source import as_scenario
    from mecatrail.numeric.evaluate import compiled

    scenario = as_scenario(source)
    train = scenario.train
    twist = np.array([0.3, 0.1, 0.2])
    rates = mt.wheel_rates(train, twist)
    numeric = compiled(solve(scenario))
    q = np.zeros(len(numeric.coordinates))
    u = np.arange(1.0, 1.0 + len(numeric.independent))
    p = np.array([x.value for x in train.parameters])
    wheels = [w.name for w in train.bodies[0].wheels]
    two = {"t": np.array([0.0, 0.01]), **{w: np.array([0.0, 0.01 * r]) for w, r in
                                           zip(wheels, rates, strict=True)}}  # fmt: skip
    n_long = 10_000
    t = np.arange(n_long + 1) * 0.01
    long = {"t": t, **{w: r * t for w, r in zip(wheels, rates, strict=True)}}
    mt.odometry(train, two)  # warm: the odometry module generated and loaded

    def per_call(stmt: object, number: int) -> float:
        return min(timeit.repeat(stmt, number=number, repeat=5)) / number * 1e9  # type: ignore[arg-type]

    return {
        "wheel_rates": per_call(lambda: mt.wheel_rates(train, twist), 2000),
        "twist": per_call(lambda: mt.twist(train, rates), 1000),
        "qdot": per_call(lambda: numeric.qdot(q, u, p), 5000),
        "odometry, one interval per call": per_call(lambda: mt.odometry(train, two), 20),
        "odometry per interval of a 10,000-interval log": per_call(
            lambda: mt.odometry(train, long), 1
        ) / n_long,
    }


def main() -> None:
    from mecatrail.model.source import as_scenario

    source = sys.argv[1] if len(sys.argv) > 1 else "four-mecanum-trailer"
    print(f"train {source}; load average {os.getloadavg()[0]:.2f} (2 cores shared)")
    c = dict(zip(NAMES, c_figures(source), strict=True))
    py = python_figures(source)
    print(f"{'call':<28}{'C -O2 [ns]':>12}{'Python [ns]':>14}{'ratio':>10}")
    pairs = [
        ("wheel_rates", "wheel_rates"), ("twist", "twist"), ("qdot", "qdot"),
        ("odometry_step (no gyro)", "odometry, one interval per call"),
        ("odometry_step (no gyro)", "odometry per interval of a 10,000-interval log"),
    ]  # fmt: skip
    for name, other in pairs:
        print(f"{name:<28}{c[name]:>12.1f}{py[other]:>14.0f}{py[other] / c[name]:>10.0f}x"
              f"   (Python: {other})")  # fmt: skip
    print(f"{'odometry_step (gyro)':<28}{c['odometry_step (gyro)']:>12.1f}")
    if as_scenario(source).train.hitches:
        print(f"{'odometry_step_hitched':<28}{c['odometry_step_hitched']:>12.1f}"
              "   (hitch angles measured, no Runge-Kutta step)")  # fmt: skip
    worst = max(c["wheel_rates"], c["odometry_step (no gyro)"], c["odometry_step (gyro)"])
    verdict = "met" if worst <= TARGET_NS else "NOT met"
    print(f"target <= {TARGET_NS:.0f} ns for wheel_rates and odometry_step: {verdict}")


if __name__ == "__main__":
    main()
