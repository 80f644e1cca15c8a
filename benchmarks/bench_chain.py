"""Benchmark of long trains (issue 23): cold and warm times for N = 1..10 carts behind a
four-Mecanum tug, with the fitted growth exponent, and the paper's trains in the same run.

Each train is ``parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(N),
...)`` with the README's names (``b_T<k> = 0.12``, ``l_S<k> = 0.1``, ``R_S<k> = 0.04``,
``b_S<k> = 0.25``), driven by constant wheel rates for 10 s. Per train, two fresh
processes, each with its own cache directory holding only the shared integrators (compiled
once first, as in ``bench_coldstart.py``), so the derivation and the train's kernel are
cold:

* ``analyze``: ``mt.analyze`` cold, then again in the same process (warm);
* ``simulate``: ``mt.simulate`` (SciPy backend, 10 s) cold, then warm; then ``mt.sweep`` of
  ``--samples`` trajectories (10 s each, one parameter drawn) gathered with ``to_arrays()``:
  the first (cold: the train's compiled kernel is generated) and a second one (warm); then
  ``mt.odometry`` of the lead's wheel angles of the 10 s run (sampled at the run's ``dt``,
  no hitch angles: every cart integrated from the lead), the first (cold: the replay's
  module derived and written; since issue 23 its integration taped, nothing compiled for the
  train) and a second one (warm).

A child that fails or runs past ``--timeout`` seconds is reported as such. The growth
exponent ``k`` of ``time ~ N^k`` is the least-squares slope of ``log time`` on ``log N``
over the carts that ran. The machine's load average is printed: on a shared machine the
wall times mean little, the CPU times (also printed) more.

Run::

    .venv/bin/python benchmarks/bench_chain.py [--max-carts 10] [--samples 10000]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

PAPER = ("four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer")
INPUTS = {"phi1_dot": 1.0, "phi2_dot": 1.2, "phi3_dot": 0.8}


def _scenario(source: str):  # type: ignore[no-untyped-def]
    from mecatrail.model import parts
    from mecatrail.model.scenario import Scenario
    from mecatrail.model.source import as_scenario

    if not source.isdigit():
        return as_scenario(source, "bench")
    n = int(source)
    values = {"rho": 0.2, "l_C": 0.15, "R_C": 0.05, "delta": 0.5236, "b_C": 0.2}
    for k in range(1, n + 1):
        tail = "" if n == 1 else str(k)
        values |= {f"l_S{tail}": 0.1, f"R_S{tail}": 0.04, f"b_S{tail}": 0.25}
        if k > 1:
            values[f"b_T{k}"] = 0.12
    train = parts.train(parts.four_mecanum(roller_angle="delta"), parts.trailers(n), values)
    drives = tuple(INPUTS)
    angles = tuple((h.angle, 0.1 * (-1) ** k) for k, h in enumerate(train.hitches))
    return Scenario(train, drives, tuple(INPUTS.items()), angles, 10.0, f"{n} carts")


def _timed(run) -> list[float]:  # type: ignore[no-untyped-def]
    wall, cpu = time.perf_counter(), time.process_time()
    run()
    return [time.perf_counter() - wall, time.process_time() - cpu]


def _child(kind: str, source: str) -> None:
    import mecatrail as mt

    scenario = _scenario(source)
    result: dict[str, object] = {}
    if kind == "analyze":
        result["analyze cold"] = _timed(lambda: mt.analyze(scenario))
        result["analyze warm"] = _timed(lambda: mt.analyze(scenario))
    else:
        result["simulate cold"] = _timed(lambda: mt.simulate(scenario))
        result["simulate warm"] = _timed(lambda: mt.simulate(scenario))
        first = scenario.train.parameters[0]
        ranges = {first.name: (0.9 * first.value, 1.1 * first.value)}
        samples = int(os.environ["BENCH_SAMPLES"])
        result["sweep cold"] = _timed(lambda: mt.sweep(scenario, samples, ranges).to_arrays())
        result["sweep warm"] = _timed(lambda: mt.sweep(scenario, samples, ranges).to_arrays())
        traj = mt.simulate(scenario)
        wheels = [w.name for w in scenario.train.bodies[0].wheels]
        log = {"t": traj.t, **{w: traj[w] for w in wheels}}
        try:
            result["odometry cold"] = _timed(lambda: mt.odometry(scenario, log))
            result["odometry warm"] = _timed(lambda: mt.odometry(scenario, log))
        except mt.MecatrailError as exc:  # e.g. a lead whose wheels do not fix its twist
            result["odometry error"] = str(exc)[:80]
    print(json.dumps(result))


def _env(cache: str, samples: int) -> dict[str, str]:
    env = dict(os.environ, MECATRAIL_CACHE_DIR=cache, BENCH_SAMPLES=str(samples))
    env.pop("NUMBA_CACHE_DIR", None)
    return env


def _shared() -> str:
    root = tempfile.mkdtemp(prefix="bench-chain-shared-")
    start = time.perf_counter()
    code = "from mecatrail.simulation.compiled.paths import precompile; precompile()\n"
    code += "from mecatrail.estimation.taped import precompile; precompile()"
    subprocess.run([sys.executable, "-c", code], env=_env(root, 0), check=True)
    print(f"shared integrators compiled in {time.perf_counter() - start:.1f} s (once)")
    return root


def _run(kind: str, source: str, shared: str, samples: int, timeout: float) -> dict:
    cache = tempfile.mkdtemp(prefix="bench-chain-")
    shutil.copytree(shared, cache, dirs_exist_ok=True)
    try:
        done = subprocess.run(
            [sys.executable, __file__, "--child", kind, source],
            env=_env(cache, samples), capture_output=True, text=True, timeout=timeout,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout:.0f} s"}
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["?"])[-1]
        return {"error": last[:80]}
    return json.loads(done.stdout.strip().splitlines()[-1])


COLUMNS = (
    "analyze cold", "analyze warm", "simulate cold", "simulate warm", "sweep cold", "sweep warm",
    "odometry cold", "odometry warm",
)  # fmt: skip


def _exponent(rows: dict[str, dict], column: str) -> str:
    points = [
        (math.log(int(s)), math.log(r[column][0]))
        for s, r in rows.items()
        if s.isdigit() and column in r
    ]
    if len(points) < 3:
        return "-"
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    slope = sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x, _ in points)
    return f"{slope:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--max-carts", type=int, default=10)
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--carts", type=int, nargs="*", help="these carts only (default 1..max)")
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--analyze-timeout", type=float, default=None)
    parser.add_argument("--shared", help="a cache directory with the integrators compiled")
    args = parser.parse_args()
    shared = args.shared or _shared()
    carts = args.carts or range(1, args.max_carts + 1)
    sources = [str(n) for n in carts] + list(PAPER)
    rows: dict[str, dict] = {}
    for source in sources:
        row: dict = {}
        for kind in ("analyze", "simulate"):
            limit = args.analyze_timeout if kind == "analyze" and args.analyze_timeout else None
            found = _run(kind, source, shared, args.samples, limit or args.timeout)
            if "error" in found:
                row[f"{kind} error"] = found["error"]
            row |= found
        rows[source] = row
        print(f"{source}: {json.dumps(row)} (load {os.getloadavg()[0]:.1f})", flush=True)
    print()
    print(f"wall s (CPU s); sweep of {args.samples}; load {os.getloadavg()[0]:.1f}")
    print("| train | " + " | ".join(COLUMNS) + " |")
    print("|---" * (len(COLUMNS) + 1) + "|")
    for source, row in rows.items():
        name = f"{source} carts" if source.isdigit() else source
        cells = []
        for column in COLUMNS:
            kind = column.split()[0]
            if column in row:
                cells.append(f"{row[column][0]:.2f} ({row[column][1]:.2f})")
            else:
                cells.append(row.get(f"{kind} error", "-"))
        print(f"| {name} | " + " | ".join(cells) + " |")
    print("| exponent k | " + " | ".join(_exponent(rows, c) for c in COLUMNS) + " |")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        _child(sys.argv[2], sys.argv[3])
    else:
        main()
