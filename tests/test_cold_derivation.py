"""The cold start of a new train (issue 14, three-trailer target): faster, same results.

The derivation was made cheaper (frame relations by one ``xreplace``, the singular factors
memoized per denominator, no second ``cancel`` of a cancelled coefficient, the
quasi-velocities simplified only when asked for) and spread over two processes
(:mod:`mecatrail.core.parallel`: G's rows, the hitch rows, the singular factors beside the
kernel generation, half the kernel functions compiled by a child into numba's cache). None
of it may change a result: the constraint rows, ``G``, the quasi-velocities, the singular
factors and the generated kernel source of the example trains must be the ones the code
before the change produced, expression for expression (``srepr``), with and without the
second process. The digests below were made at commit 60cc9fe (before the change) with
SymPy 1.14.0; another SymPy may print other forms, then regenerate them from that commit.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import sympy as sp

from mecatrail.analysis import singular
from mecatrail.analysis.kinematics import Kinematics, solve_uncached
from mecatrail.constraints.derive import derive
from mecatrail.core import parallel
from mecatrail.core.parallel import JOBS_ENV, deal, fork_map, forking, in_background
from mecatrail.io.trainfile import read
from mecatrail.model.source import as_scenario
from mecatrail.numeric.kernel import generate_kernel
from mecatrail.simulation import kernel as kernel_module
from mecatrail.simulation.batch import simulate_batch
from mecatrail.simulation.kernel import kernel_pointers, load_kernel
from mecatrail.simulation.pointers import SIGNATURES, compile_functions, kernel_functions

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: sha256 (first 16 hex digits) of each result at commit 60cc9fe, SymPy 1.14.0.
REFERENCE = {
    "three-trailer.toml": {
        "rows": "40269e767a1e3f7c",
        "G": "59842a21d5b0572d",
        "quasi": "89d746eae7fc4962",
        "singular": "a66ed6965fd7854d",
        "kernel": "d14edc146fb07025",
    },
    "four-mecanum-trailer": {
        "rows": "2805492b867b3275",
        "G": "1f4741e81f26710e",
        "quasi": "d692c436e8e70535",
        "singular": "118d5491e0e2a6a6",
        "kernel": "05f48abbe9f9b1cc",
    },
    "omni-cart.toml": {
        "rows": "80bf50064b1d06b2",
        "G": "67166d24403dac65",
        "quasi": "e4cab72ca26af223",
        "singular": "e3b0c44298fc1c14",
        "kernel": "53f6487694fb0d1c",
    },
    "kiwi-mecanum.toml": {
        "rows": "a088c3e81a8c5389",
        "G": "5ff256de04b7c8b9",
        "quasi": "a4af7eb819210bce",
        "singular": "e3b0c44298fc1c14",
        "kernel": "b93adf50327ecdf6",
    },
}


@pytest.fixture
def two(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fork as the CLI does, even if earlier tests left idle threads behind (Dask's): the
    forked path is what these tests check; :func:`forking` refuses with other threads."""
    monkeypatch.setattr(parallel.threading, "active_count", lambda: 1)
    monkeypatch.setenv(JOBS_ENV, "2")  # whatever the machine's load


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _digests(kin: Kinematics) -> dict[str, str]:
    found = singular._singularities(kin)
    rows = kin.constraints.rows
    return {
        "rows": _digest("\n".join(f"{r.label} {r.body} {r.kind} {sp.srepr(r.expr)}" for r in rows)),
        "G": _digest(sp.srepr(kin.G)),
        "quasi": _digest(
            "\n".join(
                f"{k}: {sp.srepr(v)}"
                for k, v in sorted(kin.quasi.items(), key=lambda kv: str(kv[0]))
            )
        ),
        "singular": _digest(
            "\n".join(
                f"{sp.srepr(f.expr)} {f.coordinates} {f.rates} {f.value}"
                for f in found.configuration + found.parameter
            )
        ),
        "kernel": _digest(generate_kernel(kin).source),
    }


def _kinematics(source: str) -> Kinematics:
    scenario = read(EXAMPLES / source) if source.endswith(".toml") else as_scenario(source, "t")
    return solve_uncached(derive(scenario.train), scenario.drives or None)


@pytest.mark.slow
@pytest.mark.parametrize("source", list(REFERENCE))
def test_derivation_and_kernel_are_those_before_the_change(source: str, two: None) -> None:
    assert _digests(_kinematics(source)) == REFERENCE[source]


@pytest.mark.slow
def test_one_process_gives_the_same_as_two(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(JOBS_ENV, "1")
    assert not forking()
    assert _digests(_kinematics("four-mecanum-trailer")) == REFERENCE["four-mecanum-trailer"]


def test_the_check_is_sharp() -> None:
    kin = _kinematics("omni-cart.toml")
    same = Kinematics(kin.constraints, kin.independent, kin.G.copy(), kin.solved)
    assert _digests(same) == REFERENCE["omni-cart.toml"]
    other = kin.G.copy()
    other[0, 0] = sp.Add(other[0, 0], 0, evaluate=False)  # the same value, another form
    changed = Kinematics(kin.constraints, kin.independent, other, kin.solved)
    assert _digests(changed)["G"] != REFERENCE["omni-cart.toml"]["G"]


def test_quasi_velocities_are_simplified_when_asked_for() -> None:
    kin = _kinematics("omni-cart.toml")
    assert "quasi" not in kin.__dict__  # solve did not simplify them
    first = kin.quasi
    assert "quasi" in kin.__dict__ and kin.quasi is first  # once, then kept
    assert set(first) == set(kin.constraints.quasi)
    back = pickle.loads(pickle.dumps(kin))  # as the disk cache stores it
    assert {str(k): sp.srepr(v) for k, v in back.quasi.items()} == {
        str(k): sp.srepr(v) for k, v in first.items()
    }


# ---- mecatrail.core.parallel


def _pid_of(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def test_fork_map_keeps_order_and_shares_the_work(two: None) -> None:
    assert forking(), "this test needs fork"
    found = fork_map(_pid_of, list(range(7)), cost=lambda x: float(x))
    assert [v for v, _ in found] == [x * x for x in range(7)]
    pids = {pid for _, pid in found}
    assert os.getpid() in pids and len(pids) == 2


def test_fork_map_is_serial_with_another_thread_or_jobs_1(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(JOBS_ENV, "2")
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        assert {pid for _, pid in fork_map(_pid_of, [1, 2, 3])} == {os.getpid()}
    finally:
        stop.set()
        other.join()
    monkeypatch.setenv(JOBS_ENV, "1")
    assert {pid for _, pid in fork_map(_pid_of, [1, 2, 3])} == {os.getpid()}


def test_a_failing_child_is_done_again_here_and_errors_raise_here(two: None) -> None:
    parent = os.getpid()

    def only_here(x: int) -> int:
        if os.getpid() != parent:
            raise RuntimeError("the child fails")
        return -x

    assert fork_map(only_here, [1, 2, 3, 4]) == [-1, -2, -3, -4]
    assert in_background(only_here, 5).result() == -5

    def everywhere(x: int) -> int:
        raise ValueError(f"bad {x}")

    with pytest.raises(ValueError, match="bad"):
        fork_map(everywhere, [1, 2])
    with pytest.raises(ValueError, match="bad 3"):
        in_background(everywhere, 3).result()


def test_background_result_and_cancel(two: None) -> None:
    pending = in_background(_pid_of, 4)
    assert pending.forked
    value, pid = pending.result()
    assert value == 16 and pid != os.getpid()
    slow = in_background(time.sleep, 30)
    start = time.perf_counter()
    slow.cancel()  # ends the child, does not wait for it
    assert time.perf_counter() - start < 5


def test_deal_balances_the_sums() -> None:
    ours, theirs = deal([5.0, 4.0, 3.0, 3.0, 1.0])
    assert sorted(ours + theirs) == [0, 1, 2, 3, 4]
    assert ours == [0, 3] and theirs == [1, 2, 4]  # 8 against 8
    assert deal([]) == ([], [])


# ---- the singular factors beside the generation, the kernel functions in numba's cache


@pytest.fixture
def fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """An empty cache directory and no kernel or singular factors known in this process."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv(kernel_module.INLINE_ENV, raising=False)
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    monkeypatch.setattr(kernel_module, "_POINTERS", {})
    monkeypatch.setattr(kernel_module, "_ELSEWHERE", {})
    monkeypatch.setattr(singular, "_MEMO", {})
    yield tmp_path / "cache"


def test_prefetched_singular_factors_are_the_serial_ones(fresh: Path, two: None) -> None:
    kin = _kinematics("four-mecanum-trailer")
    found = singular.prefetch(kin)()
    assert found == singular._singularities(kin)
    assert singular.singularities(kin) is found  # kept for the process
    assert singular.prefetch(kin)() is found  # and not factored again


@pytest.mark.slow
def test_kernel_functions_compiled_elsewhere_are_loaded_and_agree(fresh: Path, two: None) -> None:
    source = read(EXAMPLES / "omni-cart.toml")
    kernel = load_kernel(source.train, source.drives or None)
    assert kernel.origin == "generated"
    started = kernel_module._ELSEWHERE.get(kernel.path)
    assert started is not None and started[0].forked and 0 < len(started[1]) < len(SIGNATURES)
    kernel_pointers(kernel)
    assert kernel.path not in kernel_module._ELSEWHERE
    for name in SIGNATURES:
        assert getattr(kernel.module, name).signatures  # every function is there
    generic = simulate_batch(source, 20, inline=False)
    inlined = simulate_batch(source, 20, inline=True)
    assert generic.ok.all() and (generic.q == inlined.q).all()


@pytest.mark.slow
def test_a_failed_compilation_elsewhere_is_done_here(fresh: Path, two: None) -> None:
    source = read(EXAMPLES / "omni-cart.toml")
    kernel = load_kernel(source.train, source.drives or None, reduce=False)
    kernel_module._ELSEWHERE.pop(kernel.path)[0].cancel()
    parent = os.getpid()

    def fails_in_the_child(names: list[str]) -> bool:
        if os.getpid() != parent:
            os._exit(3)
        return compile_functions(kernel.module, names)

    names = ["prepare", "complete"]
    pending = in_background(fails_in_the_child, names)
    assert pending.forked
    kernel_functions(kernel.module, (pending, names))
    for name in SIGNATURES:
        assert getattr(kernel.module, name).signatures


def test_forks_only_with_an_idle_processor(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(parallel.threading, "active_count", lambda: 1)
    monkeypatch.delenv(JOBS_ENV, raising=False)
    monkeypatch.setattr(parallel.os, "sched_getaffinity", lambda pid: {0, 1})
    monkeypatch.setattr(parallel, "_IDLE", [0.9])
    assert forking()
    monkeypatch.setattr(parallel, "_IDLE", [0.2])
    assert not forking()  # the other processor is busy
    monkeypatch.setenv(JOBS_ENV, "2")
    assert forking()
    monkeypatch.setenv(JOBS_ENV, "1")
    assert not forking()
    monkeypatch.delenv(JOBS_ENV)
    monkeypatch.setattr(parallel, "_IDLE", [1.0])
    monkeypatch.setattr(parallel.os, "sched_getaffinity", lambda pid: {0})
    assert not forking()  # one processor


def test_idle_processors_is_a_share_of_the_processors() -> None:
    assert 0.0 <= parallel.idle_processors(0.05) <= (os.cpu_count() or 1)
