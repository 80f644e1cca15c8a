"""The terms of the sweep cost model of ``docs/performance.md`` (issue 14), measured.

::

    python benchmarks/sweep_cost.py [--rows 20000] [--dask]

Prints, for the Figs. 8-10 sweep (``four-mecanum-trailer``, ``b_S`` and ``alpha`` drawn):

* ``per_core_us``: integration per trajectory on one thread (``run_chunk(threads=1)``);
* ``all_cores_us``: wall time per trajectory on every core (the default);
* ``chunk_ms``: what a chunk costs beyond its trajectories (drawing, checks, the thread
  pool, the table): chunks of one row at a tiny end time;
* ``csv_arrow_us``, ``csv_python_us``, ``parquet_us``: writing one row (formatting and the
  write, to memory or a file), per engine;
* with ``--dask``: ``dask_start_s`` (a ``LocalCluster`` of two workers and their first task,
  which loads the kernel) and ``dask_chunk_ms`` (wall time per task of tasks that integrate
  almost nothing, two workers, writing a Parquet part each).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

RANGES = {"b_S": (0.08, 0.16), "alpha": (1.0, 2.0)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=20_000)
    parser.add_argument("--dask", action="store_true")
    args = parser.parse_args()

    from mecatrail.bench.timing import best
    from mecatrail.formats.csvwriter import csv_bytes
    from mecatrail.io.dataset import write_part, write_sweep
    from mecatrail.simulation.sweep import plan, run_chunk

    n = args.rows
    full = plan("four-mecanum-trailer", n, RANGES)
    run_chunk(full, 0, 10)  # load the kernel
    one = best(lambda: run_chunk(full, 0, n, threads=1), 2)
    every = best(lambda: run_chunk(full, 0, n), 2)
    tiny = plan("four-mecanum-trailer", 10_000, RANGES, t_end=1e-6)
    chunks = 200
    per_chunk = best(lambda: [run_chunk(tiny, k, k + 1) for k in range(chunks)], 3) / chunks
    part = run_chunk(full, 0, n)
    arrow = best(lambda: csv_bytes(part.columns, engine="arrow"), 3)
    python = best(lambda: csv_bytes(part.columns, engine="python"), 3)
    with tempfile.TemporaryDirectory() as tmp:
        parquet = best(lambda: write_part(Path(tmp), part), 3)
    print(f"cores={os.cpu_count()} rows={n} load={os.getloadavg()[0]:.1f}")
    print(f"per_core_us={one / n * 1e6:.1f} all_cores_us={every / n * 1e6:.1f} "
          f"chunk_ms={per_chunk * 1e3:.2f}")  # fmt: skip
    print(f"csv_arrow_us={arrow / n * 1e6:.2f} csv_python_us={python / n * 1e6:.2f} "
          f"parquet_us={parquet / n * 1e6:.2f} "
          f"csv_bytes_per_row={len(csv_bytes(part.columns)) / n:.0f}")  # fmt: skip
    if args.dask:
        from distributed import Client, LocalCluster

        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            cluster = LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                   dashboard_address=None)  # fmt: skip
            client = Client(cluster)
            # the workers' first tasks load the kernel
            client.gather([client.submit(run_chunk, tiny, k, k + 1, threads=1, pure=False)
                           for k in range(4)])  # fmt: skip
            started = time.perf_counter() - start
            tasks = 200
            t0 = time.perf_counter()
            write_sweep(
                tiny, Path(tmp) / "d.parquet", chunk=10_000 // tasks, dask=cluster.scheduler_address
            )
            dask_chunk = (time.perf_counter() - t0) / tasks
            client.close()
            cluster.close()
        print(f"dask_start_s={started:.2f} dask_chunk_ms={dask_chunk * 1e3:.2f} "
              f"(2 workers, {tasks} tasks, wall per task)")  # fmt: skip


if __name__ == "__main__":
    main()
