"""Benchmark of the cold start of a new train (issue 14, part 4): taped, compiled, inlined.

For each source (a preset or a train file), three fresh processes with an empty
``MECATRAIL_CACHE_DIR`` run a batch of 1,000 trajectories: one taped (the generic
integrator, compiled once per installation, running the train's five kernel functions as
programs of one interpreter: nothing compiled for the train; the default for a new train),
one on the same integrator with the five functions compiled for the train and called
through pointers (the default before the tape), one on the train's inlined module
(compiled per train). Each phase is timed in wall and CPU seconds (imports, derivation,
reduction plan and code generation, numba, the batch), and the totals are compared. Then,
warm and in this process, the time per trajectory of the three paths on 2,000 trajectories
(1 thread, best of 3). The machine's load average is printed beside: on a shared machine
the wall times mean little, the CPU times more.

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


#: The paths: (label, ``inline``, ``taped``) of
#: :func:`mecatrail.simulation.compiled.batch.simulate_batch`.
PATHS = (("taped", False, True), ("compiled", False, False), ("inlined", True, False))


def _child(source: str, path: str) -> None:
    marks = [(time.perf_counter(), time.process_time())]
    phases = {}

    def lap(name: str) -> None:
        marks.append((time.perf_counter(), time.process_time()))
        phases[name] = [marks[-1][k] - marks[-2][k] for k in (0, 1)]

    from mecatrail.analysis.kinematics import solve
    from mecatrail.simulation.compiled.batch import simulate_batch
    from mecatrail.simulation.compiled.loader import kernel_pointers, load_kernel

    _, inline, taped = next(p for p in PATHS if p[0] == path)
    lap("imports")
    scenario = _scenario(source)
    solve(scenario.train, scenario.drives or None)
    lap("derivation")
    kernel = load_kernel(scenario.train, scenario.drives or None)
    lap("reduction + code generation")
    if path == "compiled":
        kernel_pointers(kernel)
    lap("numba (small functions)" if path == "compiled" else "numba (nothing yet)")
    simulate_batch(scenario, N_COLD, inline=inline, taped=taped)
    lap("batch (inlined: compile + run)" if inline else "batch")
    print(json.dumps(phases))


def _cold(source: str, path: str) -> dict[str, list[float]]:
    env = dict(os.environ, MECATRAIL_CACHE_DIR=tempfile.mkdtemp(prefix="bench-cold-"))
    env.pop("MECATRAIL_INLINE", None)
    out = subprocess.run(
        [sys.executable, __file__, "--child", source, path],
        env=env, check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    phases: dict[str, list[float]] = json.loads(out.strip().splitlines()[-1])
    return phases


def _warm(source: str) -> dict[str, float]:
    import numpy as np

    from mecatrail.simulation.compiled.batch import simulate_batch

    scenario = _scenario(source)
    best = {label: np.inf for label, _, _ in PATHS}
    for _, inline, taped in PATHS:
        simulate_batch(scenario, 10, inline=inline, taped=taped, threads=1)
    for _ in range(3):
        for label, inline, taped in PATHS:
            start = time.perf_counter()
            simulate_batch(scenario, N_WARM, inline=inline, taped=taped, threads=1)
            best[label] = min(best[label], (time.perf_counter() - start) / N_WARM)
    return best


def main(sources: list[str]) -> None:
    for source in sources:
        print(f"{source}: cold, {N_COLD} trajectories, load {os.getloadavg()[0]:.1f}")
        totals = {}
        for label, _, _ in PATHS:
            phases = _cold(source, label)
            text = ", ".join(f"{k} {w:.2f}/{c:.2f}" for k, (w, c) in phases.items())
            totals[label] = [sum(v[k] for v in phases.values()) for k in (0, 1)]
            print(f"  {label}: wall/CPU s: {text}; total {totals[label][0]:.2f}/"
                  f"{totals[label][1]:.2f}")  # fmt: skip
        for other in ("compiled", "inlined"):
            print(f"  cold ratio {other}/taped: wall {totals[other][0] / totals['taped'][0]:.2f},"
                  f" CPU {totals[other][1] / totals['taped'][1]:.2f}")  # fmt: skip
        warm = _warm(source)
        text = ", ".join(f"{label} {t * 1e6:.1f} us" for label, t in warm.items())
        print(f"  warm per trajectory (1 thread): {text} (load {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        _child(sys.argv[2], sys.argv[3])
    else:
        main(sys.argv[1:] or ["four-mecanum-trailer", "examples/omni-cart.toml"])
