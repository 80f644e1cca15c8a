"""The warm path of a sweep: the problem recalled without SymPy gives the same table.

* a second ``mecatrail sweep`` of a preset or a train file imports neither SymPy, nor the
  model layer, nor ``scipy.linalg``, and writes the same bytes as the first;
* a :class:`~mecatrail.simulation.problem.Problem` integrates exactly as its scenario does,
  survives JSON and pickling, and refuses options it fixes;
* the index cannot go stale: another train file's bytes, a source change, a removed kernel
  or a damaged entry give a rebuild, never a wrong problem;
* the generated row checks agree with SymPy's factors (a wrong factor fails), and a worker
  with an empty cache writes the kernel it is sent;
* numba started without the BLAS probe still compiles ``np.dot``.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from mecatrail.analysis.factors import scale
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.singular import singularities
from mecatrail.core import cache
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.presets import preset
from mecatrail.simulation import kernel as kernel_module
from mecatrail.simulation import problem as problem_module
from mecatrail.simulation.batch import simulate_batch
from mecatrail.simulation.problem import Problem, problem, recall, remember
from mecatrail.simulation.rows import compile_checks
from mecatrail.simulation.sweep import plan, run_chunk

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = preset("four-mecanum-trailer")
REPORT = (
    "import sys; from mecatrail.cli import main; status = main(sys.argv[1:]); "
    "print(','.join(m for m in ('sympy', 'scipy.linalg', 'mecatrail.model.geometry') "
    "if m in sys.modules)); raise SystemExit(status)"
)


def _sweep(source: str, output: Path, env: dict[str, str]) -> str:
    """Run ``mecatrail sweep`` in a fresh process; the heavy modules it imported."""
    command = [sys.executable, "-c", REPORT, "sweep", source, "--samples", "300",
               "--vary", "b_S=0.08:0.16", "--vary", "alpha=1:2", "--t-end", "2",
               "--output", str(output)]  # fmt: skip
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


@pytest.mark.parametrize("source", ["four-mecanum-trailer", "examples/omni-cart.toml"])
def test_a_warm_sweep_skips_sympy_and_writes_the_same_bytes(tmp_path: Path, source: str) -> None:
    env = dict(os.environ)
    if source.endswith(".toml"):
        copy = tmp_path / "train.toml"
        copy.write_bytes((ROOT / source).read_bytes())
        source = str(copy)
    _sweep(source, tmp_path / "first.csv", env)  # fills the index (and the kernel cache)
    imported = _sweep(source, tmp_path / "second.csv", env)
    assert imported == "", f"a warm sweep imported {imported}"
    assert (tmp_path / "first.csv").read_bytes() == (tmp_path / "second.csv").read_bytes()


def test_another_train_file_is_another_problem(tmp_path: Path) -> None:
    """Same path, new bytes (a parameter changed): the warm path must not reuse the old
    problem; the table follows the file."""
    env = dict(os.environ)
    path = tmp_path / "train.toml"
    text = (ROOT / "examples" / "omni-cart.toml").read_text()
    path.write_text(text)
    _sweep(str(path), tmp_path / "a.csv", env)
    old = "[parameters.b_C]\nvalue = 0.3\n"
    assert old in text, "omni-cart.toml has b_C = 0.3"
    path.write_text(text.replace(old, "[parameters.b_C]\nvalue = 0.45\n"))
    _sweep(str(path), tmp_path / "b.csv", env)
    a = np.genfromtxt(tmp_path / "a.csv", delimiter=",", names=True)
    b = np.genfromtxt(tmp_path / "b.csv", delimiter=",", names=True)
    assert np.array_equal(a["b_S"], b["b_S"])  # the same draws ...
    assert not np.allclose(a["alpha"], b["alpha"])  # ... of another trailer


def test_a_problem_integrates_as_its_scenario() -> None:
    found, _ = problem(SCENARIO)
    draws = {"parameters": {"b_S": np.linspace(0.08, 0.16, 7)}, "initial": {"alpha": 1.2}}
    a = simulate_batch(SCENARIO, t_end=3.0, **draws)  # type: ignore[arg-type]
    b = simulate_batch(found, t_end=3.0, **draws)  # type: ignore[arg-type]
    assert np.array_equal(a.q_end, b.q_end) and np.array_equal(a.q_abs_max, b.q_abs_max)
    assert Problem.from_json(found.as_json()) == found
    assert pickle.loads(pickle.dumps(found)) == found
    with pytest.raises(MecatrailError, match="reduce") as error:
        simulate_batch(found, reduce=False)
    assert error.value.field == "reduce"
    with pytest.raises(MecatrailError, match="independent"):
        simulate_batch(found, independent=["x_C_dot", "y_C_dot", "psi_dot"])


@pytest.fixture
def sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    """A copy of the package's source that the cache hashes instead of the real one."""
    import shutil

    copy = tmp_path / "mecatrail"
    shutil.copytree(cache._ROOT, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "_ROOT", copy)
    cache.source_digest.cache_clear()
    yield copy
    cache.source_digest.cache_clear()


def test_the_index_cannot_go_stale(sources: Path) -> None:
    found, _ = problem(SCENARIO)
    remember("preset:test-index", found)
    assert recall("preset:test-index") == found
    assert recall("preset:another") is None
    # any source change -- here a preset's module, which no kernel depends on -- gives a new key
    path = sources / "model" / "presets.py"
    path.write_text(path.read_text() + "\n# changed\n")
    cache.source_digest.cache_clear()
    assert recall("preset:test-index") is None


def test_a_damaged_entry_or_a_removed_kernel_is_a_miss(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    found, _ = problem(SCENARIO)
    index = problem_module._index_key("preset:damaged")
    remember("preset:damaged", found)
    entry = cache.artefact_path("problems", index, ".json")
    entry.write_text('{"key": 1')
    assert recall("preset:damaged") is None
    gone = Problem("0" * 24, "x", (), (), (), 1.0)
    remember("preset:gone", gone)
    assert recall("preset:gone") is None
    with pytest.raises(MecatrailError, match="not in the cache") as error:
        gone.kernel()
    assert error.value.field == "kernel"


def test_a_worker_with_an_empty_cache_writes_the_kernel_it_is_sent(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    the_plan = plan(SCENARIO, 40, {"b_S": (0.08, 0.16)}, seed=3, t_end=2.0)
    here = run_chunk(the_plan, 0, 40)
    shipped = pickle.loads(pickle.dumps(the_plan))
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "worker"))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    there = run_chunk(shipped, 0, 40)
    assert (tmp_path / "worker" / "kernels").is_dir()
    for name, values in here.columns.items():
        assert np.array_equal(values, there.columns[name]), name
    with pytest.raises(MecatrailError, match="not a generated"):
        kernel_module.cached_kernel("1" * 24, "print('hello')\n")


@pytest.mark.parametrize("name", ["four-mecanum-trailer", "two-mecanum-trailer"])
def test_the_generated_checks_agree_with_sympy(name: str) -> None:
    """The factors and scales of ``checks(P)`` against the SymPy factors evaluated by
    ``lambdify`` at random rows; a wrong factor (a sign flipped) must fail."""
    scenario = preset(name)
    kern = kernel_module.load_kernel(scenario.train, scenario.drives or None)
    kinematics = solve(scenario.train, scenario.drives or None)
    factors = [f.expr for f in singularities(kinematics).parameter]
    rng = np.random.default_rng(5)
    values = np.array(
        [rng.uniform(0.5, 1.5, 50) * v for v in dict(scenario.train.parameter_values).values()]
    ).T
    names = [p.name for p in scenario.train.parameters]
    P = values[:, [names.index(n) for n in kern.parameters]]
    got = compile_checks(kern.checks)(P)
    symbols = [symbol(n) for n in kern.parameters]
    for k, f in enumerate(factors):
        want = np.broadcast_to(sp.lambdify(symbols, f, modules=[np])(*P.T), (50,))
        want_scale = np.broadcast_to(sp.lambdify(symbols, scale(f), modules=[np])(*P.T), (50,))
        np.testing.assert_allclose(np.broadcast_to(got[k], (50,)), want, rtol=1e-13)
        np.testing.assert_allclose(
            np.broadcast_to(got[len(factors) + k], (50,)), want_scale, rtol=1e-13
        )
        wrong = np.broadcast_to(sp.lambdify(symbols, -f, modules=[np])(*P.T), (50,))
        assert not np.allclose(np.broadcast_to(got[k], (50,)), wrong)
    assert len(got) == 2 * len(factors) + len(kern.roller_angles)


def test_numba_started_without_the_blas_probe_still_compiles_dot() -> None:
    code = (
        "import sys, numpy as np\n"
        "from mecatrail.simulation.startup import start_numba\n"
        "start_numba()\n"
        "assert 'scipy.linalg' not in sys.modules, 'the probe ran'\n"
        "from numba import njit\n"
        "f = njit(lambda a, b: np.dot(a, b))\n"
        "a = np.arange(6.0).reshape(2, 3)\n"
        "assert np.array_equal(f(a, a.T), a @ a.T)\n"
        "g = njit(lambda a, b: np.correlate(a, b))\n"
        "assert np.allclose(g(np.arange(5.0), np.ones(3)), np.correlate(np.arange(5.0), np.ones(3)))\n"  # noqa: E501
        "print('ok')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"
