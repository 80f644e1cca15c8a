"""Benchmark of the cold start of a new train (issue 14, part 4): generic against inlined.

For each source (a preset or a train file), two fresh processes with an empty
``MECATRAIL_CACHE_DIR`` run a batch of 1,000 trajectories: one on the generic integrator
(compiled once per installation, the train's five small functions through pointers), one
on the train's inlined module (compiled per train: the old path, the baseline). Each phase
is timed in wall and CPU seconds (imports, derivation, reduction plan and code generation,
numba, the batch), and the ratio of the totals is reported. Then, warm and in this
process, the time per trajectory of both paths on 2,000 trajectories (1 thread, best of 3)
and its ratio. The machine's load average is printed beside: on a shared machine the wall
times mean little, the CPU times more.

Run::

    .venv/bin/python benchmarks/bench_coldstart.py [SOURCE ...]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

N_COLD = 1000
N_WARM = 2000


def _scenario(source: str):  # type: ignore[no-untyped-def]
    from mecatrail.io.trainfile import read
    from mecatrail.model.source import as_scenario

    return read(source) if source.endswith(".toml") else as_scenario(source, "bench")


def _child(source: str, inline: bool) -> None:
    marks = [(time.perf_counter(), time.process_time())]
    phases = {}

    def lap(name: str) -> None:
        marks.append((time.perf_counter(), time.process_time()))
        phases[name] = [marks[-1][k] - marks[-2][k] for k in (0, 1)]

    from mecatrail.analysis.kinematics import solve
    from mecatrail.simulation.batch import simulate_batch
    from mecatrail.simulation.kernel import kernel_pointers, load_kernel

    lap("imports")
    scenario = _scenario(source)
    solve(scenario.train, scenario.drives or None)
    lap("derivation")
    kernel = load_kernel(scenario.train, scenario.drives or None)
    lap("reduction + code generation")
    if not inline:
        kernel_pointers(kernel)
    lap("numba (small functions)" if not inline else "numba (nothing yet)")
    simulate_batch(scenario, N_COLD, inline=inline)
    lap("batch (inlined: compile + run)" if inline else "batch")
    print(json.dumps(phases))


def _cold(source: str, inline: bool) -> dict[str, list[float]]:
    env = dict(os.environ, MECATRAIL_CACHE_DIR=tempfile.mkdtemp(prefix="bench-cold-"))
    env.pop("MECATRAIL_INLINE", None)
    out = subprocess.run(
        [sys.executable, __file__, "--child", source, "1" if inline else "0"],
        env=env, check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    phases: dict[str, list[float]] = json.loads(out.strip().splitlines()[-1])
    return phases


def _warm(source: str) -> tuple[float, float]:
    import numpy as np

    from mecatrail.simulation.batch import simulate_batch

    scenario = _scenario(source)
    best = {False: np.inf, True: np.inf}
    for inline in best:
        simulate_batch(scenario, 10, inline=inline, threads=1)
    for _ in range(3):
        for inline in best:
            start = time.perf_counter()
            simulate_batch(scenario, N_WARM, inline=inline, threads=1)
            best[inline] = min(best[inline], (time.perf_counter() - start) / N_WARM)
    return best[False], best[True]


def main(sources: list[str]) -> None:
    for source in sources:
        print(f"{source}: cold, {N_COLD} trajectories, load {os.getloadavg()[0]:.1f}")
        totals = {}
        for inline in (False, True):
            phases = _cold(source, inline)
            label = "inlined (baseline)" if inline else "generic"
            text = ", ".join(f"{k} {w:.2f}/{c:.2f}" for k, (w, c) in phases.items())
            totals[inline] = [sum(v[k] for v in phases.values()) for k in (0, 1)]
            print(f"  {label}: wall/CPU s: {text}; total {totals[inline][0]:.2f}/"
                  f"{totals[inline][1]:.2f}")  # fmt: skip
        print(f"  cold ratio inlined/generic: wall {totals[True][0] / totals[False][0]:.2f}, "
              f"CPU {totals[True][1] / totals[False][1]:.2f}")  # fmt: skip
        generic, inlined = _warm(source)
        print(f"  warm per trajectory: generic {generic * 1e6:.1f} us, inlined "
              f"{inlined * 1e6:.1f} us, ratio {generic / inlined:.2f} "
              f"(load {os.getloadavg()[0]:.1f})")  # fmt: skip


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        _child(sys.argv[2], sys.argv[3] == "1")
    else:
        main(sys.argv[1:] or ["four-mecanum-trailer", "examples/omni-cart.toml"])
