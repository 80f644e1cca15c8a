"""Benchmark of the cold start of a new train: the three compiled paths, taped, linked and
inlined (:mod:`mecatrail.simulation.compiled.paths`).

For each source (a preset or a train file), three fresh processes with an empty kernel
cache run a batch of 1,000 trajectories: one taped (the shared taped integrator running the
train's five kernel functions as programs of one interpreter: nothing compiled for the
train; the default for a new train), one linked (the shared linked integrator calling the
five functions compiled for the train through pointers), one inlined (the train's own
module, compiled per train). The shared integrators are compiled first, once, in a cache
directory the three processes start from (``precompile()``; its time is printed), so the
figures are those of a new train on a machine that has run mecatrail before. Each phase is
timed in wall and CPU seconds (imports, derivation, reduction plan and code generation,
numba, the batch), and the totals are compared. Then, warm and in this process, the time
per trajectory of the three paths on 2,000 trajectories (1 thread, best of 3). The machine's
load average is printed beside: on a shared machine the wall times mean little, the CPU
times more.

Run::

    .venv/bin/python benchmarks/bench_coldstart.py [SOURCE ...]
"""

from __future__ import annotations

import json
import os
import shutil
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


#: The paths of :class:`mecatrail.simulation.compiled.paths.Compiled`.
PATHS = ("taped", "linked", "inlined")


def _child(source: str, path: str) -> None:
    marks = [(time.perf_counter(), time.process_time())]
    phases = {}

    def lap(name: str) -> None:
        marks.append((time.perf_counter(), time.process_time()))
        phases[name] = [marks[-1][k] - marks[-2][k] for k in (0, 1)]

    from mecatrail.analysis.kinematics import solve
    from mecatrail.simulation.compiled.batch import simulate_batch
    from mecatrail.simulation.compiled.loader import load_kernel
    from mecatrail.simulation.compiled.paths import Compiled, kernel_pointers

    lap("imports")
    scenario = _scenario(source)
    solve(scenario.train, scenario.drives or None)
    lap("derivation")
    kernel = load_kernel(scenario.train, scenario.drives or None)
    lap("reduction + code generation")
    if path == "linked":
        kernel_pointers(kernel)
    lap("numba (small functions)" if path == "linked" else "numba (nothing yet)")
    simulate_batch(scenario, N_COLD, options=Compiled(path=path))
    lap("batch (inlined: compile + run)" if path == "inlined" else "batch")
    print(json.dumps(phases))


def _env(cache: str) -> dict[str, str]:
    """The children's environment: ``cache`` as the cache directory, numba's machine code
    beside the generated modules (not in ``NUMBA_CACHE_DIR``, so a copy carries it)."""
    env = dict(os.environ, MECATRAIL_CACHE_DIR=cache)
    env.pop("NUMBA_CACHE_DIR", None)
    return env


def _shared() -> str:
    """A cache directory with the shared integrators compiled."""
    root = tempfile.mkdtemp(prefix="bench-shared-")
    start = time.perf_counter()
    code = "from mecatrail.simulation.compiled.paths import precompile; precompile()"
    subprocess.run([sys.executable, "-c", code], env=_env(root), check=True)
    print(f"shared integrators compiled in {time.perf_counter() - start:.1f} s (once)")
    return root


def _cold(source: str, path: str, shared: str) -> dict[str, list[float]]:
    cache = tempfile.mkdtemp(prefix="bench-cold-")
    shutil.copytree(shared, cache, dirs_exist_ok=True)  # the integrators, no kernel
    out = subprocess.run(
        [sys.executable, __file__, "--child", source, path],
        env=_env(cache), check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    phases: dict[str, list[float]] = json.loads(out.strip().splitlines()[-1])
    return phases


def _warm(source: str) -> dict[str, float]:
    import numpy as np

    from mecatrail.simulation.compiled.batch import simulate_batch
    from mecatrail.simulation.compiled.paths import Compiled

    scenario = _scenario(source)
    best = {path: np.inf for path in PATHS}
    for path in PATHS:
        simulate_batch(scenario, 10, options=Compiled(path=path, threads=1))
    for _ in range(3):
        for path in PATHS:
            start = time.perf_counter()
            simulate_batch(scenario, N_WARM, options=Compiled(path=path, threads=1))
            best[path] = min(best[path], (time.perf_counter() - start) / N_WARM)
    return best


def main(sources: list[str]) -> None:
    shared = _shared()
    for source in sources:
        print(f"{source}: cold, {N_COLD} trajectories, load {os.getloadavg()[0]:.1f}")
        totals = {}
        for label in PATHS:
            phases = _cold(source, label, shared)
            text = ", ".join(f"{k} {w:.2f}/{c:.2f}" for k, (w, c) in phases.items())
            totals[label] = [sum(v[k] for v in phases.values()) for k in (0, 1)]
            print(f"  {label}: wall/CPU s: {text}; total {totals[label][0]:.2f}/"
                  f"{totals[label][1]:.2f}")  # fmt: skip
        for other in ("linked", "inlined"):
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
