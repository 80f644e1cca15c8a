"""Sweeps that survive interruption and move to a Dask cluster.

* the same sweep gives the same table, row for row, in process (any chunk size), as a CSV
  file, as a Parquet dataset, on a ``LocalCluster`` of two workers on 127.0.0.1 and through
  a scheduler address;
* a sweep killed by SIGTERM (exit status 143) leaves its finished chunks readable and says
  how many rows are done; ``--resume`` ends with the table of an uninterrupted run;
* resuming another sweep, Dask with a CSV output, an unreachable scheduler: refused.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.io.dataset import read_sweep, write_sweep
from mecatrail.simulation.sweep import plan, run_chunks

RANGES = {"b_S": (0.08, 0.16), "alpha": (1.0, 2.0)}
SOURCE = "four-mecanum-trailer"


def _plan(samples: int = 600, seed: int = 5):  # type: ignore[no-untyped-def]
    return plan(SOURCE, samples, RANGES, seed=seed, t_end=2.0)


def _in_process(samples: int = 600, chunk: int = 600) -> dict[str, np.ndarray]:
    parts = list(run_chunks(_plan(samples), chunk=chunk))
    return {k: np.concatenate([p.columns[k] for p in parts]) for k in parts[0].columns}


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert list(a) == list(b)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_rows_do_not_depend_on_the_chunks(tmp_path: Path) -> None:
    whole = _in_process(chunk=600)
    _same(whole, _in_process(chunk=170))
    # the draws of row i depend on the seed and i only: a longer sweep starts the same
    longer = _in_process(samples=900, chunk=450)
    _same(whole, {k: v[:600] for k, v in longer.items()})
    # and another seed draws other values
    other = next(iter(run_chunks(_plan(seed=6), chunk=600))).columns
    assert not np.array_equal(other["b_S"], whole["b_S"])
    write_sweep(_plan(), tmp_path / "s.csv", chunk=250)
    write_sweep(_plan(), tmp_path / "s.parquet", chunk=250)
    _same(whole, read_sweep(tmp_path / "s.csv"))
    _same(whole, read_sweep(tmp_path / "s.parquet"))


def test_the_chunks_are_handed_to_the_writer_in_order() -> None:
    """In process, every chunk goes to the writer once, in order, from the row given on."""
    from mecatrail.simulation.cluster import bounds_from, count, run_and_write

    whole = _in_process()
    written: list[object] = []
    bounds = bounds_from(_plan(), 250, start=100)
    assert bounds == [(100, 250), (250, 500), (500, 600)]
    ran = list(run_and_write(_plan(), bounds, written.append))
    assert [r.start for r in ran] == [100, 250, 500] and sum(r.rows for r in ran) == 500
    columns = {k: np.concatenate([p.columns[k] for p in written]) for k in whole}  # type: ignore[attr-defined]
    _same({k: v[100:] for k, v in whole.items()}, columns)
    assert count(ran[0], 0, None) == (0, None)


@pytest.mark.slow
def test_dask_local_cluster_and_scheduler_address_give_the_same_table(tmp_path: Path) -> None:
    from distributed import LocalCluster

    whole = _in_process()
    written = write_sweep(_plan(), tmp_path / "local.parquet", chunk=150, dask="local")
    assert written.rows == 600 and written.failed == 0
    _same(whole, read_sweep(tmp_path / "local.parquet"))
    assert len(list((tmp_path / "local.parquet").glob("part-*.parquet"))) == 4
    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        write_sweep(_plan(), tmp_path / "remote.parquet", chunk=200, dask=cluster.scheduler_address)
    _same(whole, read_sweep(tmp_path / "remote.parquet"))


#: The interrupted sweep: many small chunks, so that much work is left when the first is on
#: disk (checked, not assumed: :func:`_freeze_after_first_chunk`).
SAMPLES, CHUNK = 4000, 10


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "mecatrail.cli", "sweep", SOURCE, "--samples", str(SAMPLES),
            "--vary", "b_S=0.08:0.16", "--vary", "alpha=1:2", "--t-end", "2", "--chunk",
            str(CHUNK), *args]  # fmt: skip


def _rows_on_disk(path: Path) -> int:
    try:
        if path.suffix == ".json":
            return int(json.loads(path.read_text())["rows"])
        return len(list(path.glob("part-*.parquet"))) * CHUNK if path.is_dir() else 0
    except (OSError, ValueError, KeyError):
        return 0


def _freeze_after_first_chunk(path: Path, process: subprocess.Popen[str]) -> int:
    """Wait for the first chunk on disk, then stop the process (SIGSTOP, waited for: it is
    frozen when this returns); the rows on disk, which cannot change until SIGCONT."""
    while _rows_on_disk(path) < CHUNK:
        if process.poll() is not None:
            raise AssertionError(f"the sweep ended before a chunk was seen: {process.stderr}")
        time.sleep(0.01)
    process.send_signal(signal.SIGSTOP)
    _, status = os.waitpid(process.pid, os.WUNTRACED)
    assert os.WIFSTOPPED(status), status
    return _rows_on_disk(path)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["out.csv", "out.parquet"])
def test_sigterm_keeps_finished_chunks_and_resume_completes(tmp_path: Path, name: str) -> None:
    """Deterministic: the sweep is frozen (SIGSTOP) once a chunk is on disk, the rows left
    are checked to be more than the chunks it can have in flight (two: one integrating, one
    being written), and only then does it get SIGTERM and SIGCONT; it cannot finish first."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    reference = tmp_path / ("ref" + Path(name).suffix)
    subprocess.run(_cli("--output", str(reference)), check=True, env=env, capture_output=True)
    out = tmp_path / name
    progress = out.with_name(out.name + ".partial.json") if out.suffix == ".csv" else out
    process = subprocess.Popen(
        _cli("--output", str(out)), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    frozen = _freeze_after_first_chunk(progress, process)
    assert SAMPLES - frozen > 4 * CHUNK, f"only {SAMPLES - frozen} rows left when frozen"
    process.send_signal(signal.SIGTERM)
    process.send_signal(signal.SIGCONT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM, err  # 143, not SIGINT's 130
    line = err.strip().splitlines()[-1]
    assert "interrupted after" in line and "--resume" in line
    done = int(line.split("interrupted after ")[1].split(" of")[0].replace(",", ""))
    assert frozen <= done <= frozen + 2 * CHUNK < SAMPLES
    # what is on disk is readable and is the reference's first rows
    if out.suffix == ".csv":
        partial = read_sweep(out.with_name(out.name + ".partial"))
        assert len(partial["sample"]) >= done
    else:
        partial = read_sweep(out)
        assert len(partial["sample"]) == done
    ref = read_sweep(reference)
    n = len(partial["sample"])
    _same({k: v[:n] for k, v in ref.items()}, partial)
    resumed = subprocess.run(_cli("--output", str(out), "--resume"), env=env,
                             capture_output=True, text=True)  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed:" in resumed.stderr
    _same(ref, read_sweep(out))
    if out.suffix == ".csv":
        assert out.read_text() == reference.read_text()


def test_refusals(tmp_path: Path) -> None:
    write_sweep(_plan(), tmp_path / "s.parquet", chunk=300)
    with pytest.raises(MecatrailError, match="holds another sweep"):
        write_sweep(_plan(seed=9), tmp_path / "s.parquet", chunk=300, resume=True)
    with pytest.raises(MecatrailError, match=r"DIR\.parquet"):
        write_sweep(_plan(), tmp_path / "s.csv", chunk=300, dask="local")
    (tmp_path / "mine.parquet").mkdir()
    (tmp_path / "mine.parquet" / "notes.txt").write_text("keep")
    with pytest.raises(MecatrailError, match="not a sweep's"):
        write_sweep(_plan(), tmp_path / "mine.parquet", chunk=300)
    assert (tmp_path / "mine.parquet" / "notes.txt").read_text() == "keep"


def test_unreachable_scheduler(tmp_path: Path) -> None:
    from mecatrail.simulation.cluster import run_and_write

    written: list[object] = []
    chunks = run_and_write(
        _plan(), [(0, 10)], written.append, dask="tcp://127.0.0.1:9", timeout=1.0
    )
    with pytest.raises(MecatrailError, match="cannot reach the scheduler"):
        list(chunks)
    assert written == []
