"""Wall time, CPU time and peak memory of ``mecatrail sweep``, against the 0.1 code.

Runs each command as a fresh process (warm: the caches are filled by a first run that is
not counted), alternating the commands so that a change of the machine's load hits them
alike, and reports per command the best and the median wall time, the CPU time (user +
system, summed over threads) and the peak resident memory (``ru_maxrss`` from ``wait4``).

::

    python benchmarks/bench_sweep.py --v01 /tmp/v01 --repeat 5
    python benchmarks/bench_sweep.py --before /tmp/before/src --repeat 5
    python benchmarks/bench_sweep.py --samples 10000000 --repeat 1 --no-warm --only csv,parquet

``--before SRC``: the ``src`` directory of another commit (``git archive``), run by this
interpreter through ``PYTHONPATH``: the same kernel, to measure one change alone.
``--v01 DIR``: a checkout of commit d6fa3e3 with its own ``DIR/.venv`` (see
``docs/performance.md``); it runs the same command with its own cache directory.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

VARY = ["--vary", "b_S=0.08:0.16", "--vary", "alpha=1:2"]


def _run(command: list[str], env: dict[str, str]) -> tuple[float, float, int]:
    """``(wall s, cpu s, max rss KiB)`` of one run of ``command``."""
    start = time.perf_counter()
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise SystemExit(f"failed ({process.returncode}): {' '.join(command)}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--v01", type=Path, help="checkout of the 0.1 code with its .venv")
    parser.add_argument("--before", type=Path, help="src/ of another commit, run alike")
    parser.add_argument("--only", default="csv,parquet", help="of csv, parquet, dask, stdout")
    parser.add_argument("--no-warm", action="store_true", help="skip the uncounted first runs")
    parser.add_argument("--chunk", type=int, help="--chunk ROWS of the current code")
    args = parser.parse_args()
    out = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    here = [sys.executable, "-m", "mecatrail.cli", "sweep", "four-mecanum-trailer"]
    base = ["--samples", str(args.samples), *VARY]
    if args.chunk:
        base += ["--chunk", str(args.chunk)]
    env = dict(os.environ)
    commands: dict[str, tuple[list[str], dict[str, str]]] = {}
    kinds = args.only.split(",")
    if "csv" in kinds:
        commands["csv"] = ([*here, *base, "--output", str(out / "s.csv")], env)
    if "parquet" in kinds:
        commands["parquet"] = ([*here, *base, "--output", str(out / "s.parquet")], env)
    if "stdout" in kinds:
        commands["stdout"] = ([*here, *base], env)
    if "dask" in kinds:
        commands["dask"] = (
            [*here, *base, "--output", str(out / "d.parquet"), "--dask", "local"],
            env,
        )
    if args.before is not None:
        before_env = {**env, "PYTHONPATH": str(args.before)}
        for name in [k for k in commands if k in ("csv", "parquet")]:
            command = [a.replace(str(out), str(out / "before")) for a in commands[name][0]]
            commands[f"before {name}"] = (command, before_env)
        (out / "before").mkdir()
    if args.v01 is not None:
        # the 0.1 code keeps its own cache, beside this one's (never a relative path)
        cache = env.get("MECATRAIL_CACHE_DIR") or str(Path.home() / ".cache" / "mecatrail")
        old_env = {**env, "MECATRAIL_CACHE_DIR": cache + "-v01"}
        old = [str(args.v01 / ".venv/bin/mecatrail"), "sweep", "four-mecanum-trailer"]
        commands["0.1 csv"] = ([*old, "--samples", str(args.samples), *VARY, "--output",
                                str(out / "v01.csv")], old_env)  # fmt: skip
    if not args.no_warm:
        for command, command_env in commands.values():
            _run(command, command_env)
    results: dict[str, list[tuple[float, float, int]]] = {name: [] for name in commands}
    for _ in range(args.repeat):
        for name, (command, command_env) in commands.items():
            results[name].append(_run(command, command_env))
    load = os.getloadavg()
    print(f"samples={args.samples:,} repeat={args.repeat} cores={os.cpu_count()} "
          f"load average after={load[0]:.1f} {load[1]:.1f}")  # fmt: skip
    print(f"{'command':<16} {'best wall':>10} {'median':>8} {'cpu':>7} {'max rss':>9}")
    for name, runs in results.items():
        walls = [r[0] for r in runs]
        cpu, rss = min(r[1] for r in runs), max(r[2] for r in runs) / 1024
        print(f"{name:<16} {min(walls):>9.2f}s {statistics.median(walls):>7.2f}s "
              f"{cpu:>6.2f}s {rss:>6.0f} MiB")  # fmt: skip
    if "0.1 csv" in results and "csv" in results:
        for name in ("csv", "parquet"):
            if name in results:
                ratio = min(r[0] for r in results["0.1 csv"]) / min(r[0] for r in results[name])
                print(f"0.1 csv / {name}: {ratio:.2f}x (best wall)")
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
