"""The warm path of a sweep: the problem recalled without SymPy gives the same table.

* a second ``mecatrail sweep`` of a preset or a train file imports neither SymPy, nor the
  model layer, nor ``scipy.linalg``, and writes the same bytes as the first;
* a :class:`~mecatrail.simulation.compiled.problem.Problem` integrates exactly as its scenario does,
  survives JSON and pickling, and refuses options it fixes;
* the index cannot go stale: another train file's bytes, a source change, a removed kernel
  or a damaged entry give a rebuild, never a wrong problem;
* the generated row checks agree with SymPy's factors (a wrong factor fails), and a worker
  with an empty cache writes the kernel it is sent;
* numba started without the BLAS probe still compiles ``np.dot``.
"""

from __future__ import annotations

import dataclasses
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
from mecatrail.io import trainfile
from mecatrail.model.presets import preset
from mecatrail.simulation.compiled import loader as kernel_module
from mecatrail.simulation.compiled import problem as problem_module
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.paths import Compiled
from mecatrail.simulation.compiled.problem import Problem, problem, recall, remember
from mecatrail.simulation.compiled.rows import compile_checks
from mecatrail.simulation.sweep import plan, run_chunk
from seeded import seed_integrators

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = preset("four-mecanum-trailer")
REPORT = (
    "import sys; from mecatrail.cli import main; status = main(sys.argv[1:]); "
    "print(','.join(m for m in ('sympy', 'scipy.linalg', 'mecatrail.model.geometry') "
    "if m in sys.modules)); raise SystemExit(status)"
)


@pytest.fixture(scope="module")
def private_cache(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """An environment with a cache of its own, holding only the shared integrators (compiled
    once, as ``precompile()`` after installing does; ``tests/test_shared.py`` compiles them
    in an empty cache): the first sweep of each source derives and compiles its train."""
    directory = tmp_path_factory.mktemp("cache")
    seed_integrators(directory)
    return dict(os.environ, MECATRAIL_CACHE_DIR=str(directory))


def _sweep(source: str, output: Path, env: dict[str, str]) -> str:
    """Run ``mecatrail sweep`` in a fresh process; the heavy modules it imported."""
    command = [sys.executable, "-c", REPORT, "sweep", source, "--samples", "300",
               "--vary", "b_S=0.08:0.16", "--vary", "alpha=1:2", "--t-end", "2",
               "--output", str(output)]  # fmt: skip
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


@pytest.mark.slow
@pytest.mark.parametrize("source", ["four-mecanum-trailer", "examples/omni-cart.toml"])
def test_a_warm_sweep_skips_sympy_and_writes_the_same_bytes(
    tmp_path: Path, source: str, private_cache: dict[str, str]
) -> None:
    if source.endswith(".toml"):
        copy = tmp_path / "train.toml"
        copy.write_bytes((ROOT / source).read_bytes())
        source = str(copy)
    cold = _sweep(source, tmp_path / "first.csv", private_cache)
    assert "sympy" in cold, "the first sweep in an empty cache must derive the train"
    warm = _sweep(source, tmp_path / "second.csv", private_cache)
    assert warm == "", f"a warm sweep imported {warm}"
    assert (tmp_path / "first.csv").read_bytes() == (tmp_path / "second.csv").read_bytes()


def test_another_train_file_is_another_problem(
    tmp_path: Path, private_cache: dict[str, str]
) -> None:
    """Same path, new bytes (a wheel rate of ``[motion.inputs]`` changed: the same train,
    the same derivation, another problem): the warm path must not reuse the old problem;
    the table follows the file."""
    path = tmp_path / "train.toml"
    text = (ROOT / "examples" / "omni-cart.toml").read_text()
    path.write_text(text)
    _sweep(str(path), tmp_path / "a.csv", private_cache)
    old = "[motion.inputs]\nphi1_dot = 2.0\n"
    assert old in text, "omni-cart.toml drives phi1_dot = 2.0"
    path.write_text(text.replace(old, "[motion.inputs]\nphi1_dot = 3.0\n"))
    _sweep(str(path), tmp_path / "b.csv", private_cache)
    a = np.genfromtxt(tmp_path / "a.csv", delimiter=",", names=True)
    b = np.genfromtxt(tmp_path / "b.csv", delimiter=",", names=True)
    assert np.array_equal(a["b_S"], b["b_S"])  # the same draws ...
    assert not np.allclose(a["alpha"], b["alpha"])  # ... driven otherwise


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


@pytest.mark.parametrize("option", ["reduce", "lift"])
def test_a_problem_keeps_its_own_options(option: str) -> None:
    """A problem of the full or the unlifted kernel runs as such by default, in a batch and
    in a sweep, and gives the scenario's numbers."""
    found, _ = problem(SCENARIO, **{option: False})  # type: ignore[arg-type]
    given = {"options": Compiled(lift=False)} if option == "lift" else {"reduce": False}
    a = simulate_batch(SCENARIO, 5, t_end=2.0, **given)  # type: ignore[arg-type]
    b = simulate_batch(found, 5, t_end=2.0)
    assert np.array_equal(a.q_end, b.q_end)
    the_plan = plan(found, 10, {"b_S": (0.1, 0.2)}, t_end=2.0)
    assert the_plan.reduce is found.reduce
    assert run_chunk(the_plan, 0, 10).failed.size == 0


def test_a_sweep_is_described_for_resuming_as_before() -> None:
    """``describe`` -- what a resumed sweep must match -- is the same for a problem found
    cold and recalled warm: the digest of the same strings as before problems existed."""
    import hashlib

    from mecatrail.io.progress import describe

    cold, _ = problem(SCENARIO)
    warm = Problem.from_json(cold.as_json())
    train = SCENARIO.train
    text = f"{(train.bodies, train.hitches, train.parameters)!r}\n{SCENARIO!r}"
    for found in (cold, warm):
        spec = describe(plan(found, 10, {"b_S": (0.1, 0.2)}), 5)
        assert spec["identity"] == hashlib.sha256(text.encode()).hexdigest()


def test_a_sweep_of_another_integration_is_another_sweep() -> None:
    """The full or unlifted integration is part of what a resumed sweep must match."""
    from mecatrail.io.progress import describe

    ranges = {"b_S": (0.1, 0.2)}
    default = describe(plan(SCENARIO, 10, ranges), 5)
    assert "integration" not in default  # specs written before stay valid
    for option in ("reduce", "lift"):
        found, _ = problem(SCENARIO, **{option: False})  # type: ignore[arg-type]
        assert describe(plan(found, 10, ranges), 5) != default


def test_a_damaged_kernel_module_is_made_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A module whose header reads but whose body does not: a miss for the warm path, made
    again by the cold one (not the same exception twice)."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    found, kern = problem(SCENARIO)
    text = kern.path.read_text()
    header = "".join(text.splitlines(keepends=True)[:2])
    kern.path.write_text(header + "def broken(:\n")
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    assert kernel_module.cached_kernel(found.key) is None
    again = kernel_module.load_kernel(SCENARIO.train, SCENARIO.drives)
    assert again.origin == "generated" and again.key == found.key
    assert simulate_batch(found, 2, t_end=1.0).ok.all()
    with pytest.raises(MecatrailError, match="without the digest") as error:
        kernel_module.cached_kernel("2" * 24, text)
    assert error.value.field == "sources"


def test_a_parameter_named_like_the_checks_argument() -> None:
    """Parameters are unpacked in the generated checks: no name may clash with its
    argument (a parameter called ``P``)."""
    text = (ROOT / "examples" / "four-mecanum.toml").read_text().replace("delta", "P")
    scenario = trainfile.loads(text)
    assert "P" in scenario.train.parameter_values
    result = simulate_batch(scenario, 3, parameters={"P": [0.5, 0.6, 0.7]}, t_end=1.0)
    assert result.ok.all()
    with pytest.raises(MecatrailError, match="roller_angle"):
        simulate_batch(scenario, 1, parameters={"P": 2.0}, t_end=1.0)


@pytest.fixture
def sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    """A copy of the package's source that the cache hashes instead of the real one."""
    import shutil

    copy = tmp_path / "mecatrail"
    shutil.copytree(cache._ROOT, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "_ROOT", copy)
    cache.source_digest.cache_clear()
    cache.source_stamp.cache_clear()
    yield copy
    cache.source_digest.cache_clear()
    cache.source_stamp.cache_clear()


def test_the_index_cannot_go_stale(sources: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(sources.parent / "cache"))
    found, _ = problem(SCENARIO)  # its kernel stays loaded in this process
    remember("preset:test-index", found)
    assert recall("preset:test-index") == found
    assert recall("preset:another") is None
    # any source change -- here a preset's module, which no kernel depends on -- gives a new key
    path = sources / "model" / "presets.py"
    path.write_text(path.read_text() + "\n# changed\n")
    cache.source_stamp.cache_clear()
    assert recall("preset:test-index") is None


def test_a_damaged_entry_or_a_removed_kernel_is_a_miss(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    found, _ = problem(SCENARIO)
    remember("preset:damaged", found)
    entry = cache.artefact_path("problems", problem_module._index_key("preset:damaged"), ".json")
    assert entry.exists()
    entry.write_text('{"key": 1')
    assert recall("preset:damaged") is None
    gone = Problem("0" * 24, "x", (), (), (), 1.0)
    remember("preset:gone", gone)
    assert recall("preset:gone") is None
    with pytest.raises(MecatrailError, match="not in the cache") as error:
        gone.kernel()
    assert error.value.field == "kernel"
    bad = Problem("../../etc", "x", (), (), (), 1.0)
    remember("preset:bad", bad)
    assert recall("preset:bad") is None
    with pytest.raises(MecatrailError, match="not a cache key"):
        bad.kernel()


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
        kernel_module.cached_kernel("1" * 24, "print('hello')\n", the_plan.kernel_sources)
    # a kernel generated by another mecatrail is refused, not run against this integrator
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "other"))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    with pytest.raises(MecatrailError, match="another mecatrail") as error:
        run_chunk(dataclasses.replace(shipped, kernel_sources="0" * 64), 0, 40)
    assert error.value.field == "kernel"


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
    angles = [w.roller_angle for w in scenario.train.wheels if not w.roller_angle.is_number]
    assert [text for _, text in kern.roller_angles] == [str(a) for a in angles]
    for j, angle in enumerate(angles):
        want = np.broadcast_to(sp.lambdify(symbols, angle, modules=[np])(*P.T), (50,))
        np.testing.assert_array_equal(np.broadcast_to(got[2 * len(factors) + j], (50,)), want)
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


@pytest.mark.slow
def test_numba_started_without_the_blas_probe_still_compiles_dot(tmp_path: Path) -> None:
    """After :func:`start_numba` the target is initialised (numba's NumPy implementations
    loaded) without ``scipy.linalg``; then ``np.dot`` compiles and imports SciPy's BLAS,
    ``np.correlate`` takes the BLAS path as it would have, a numba extension registered by
    an entry point was loaded with SciPy available, and another thread may import
    ``scipy.linalg`` meanwhile (the refusal is this thread's only)."""
    dist = tmp_path / "fakeext-0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: fakeext\nVersion: 0\n")
    (dist / "entry_points.txt").write_text("[numba_extensions]\ninit = fakeext:init\n")
    (tmp_path / "fakeext.py").write_text(
        "LOADED = []\ndef init():\n    import scipy.linalg\n    LOADED.append(True)\n"
    )
    plain = (
        "import sys, numpy as np\n"
        "from mecatrail.simulation.compiled.startup import start_numba\n"
        "start_numba()\n"
        "assert 'numba.np.arraymath' in sys.modules, 'the target did not start'\n"
        "assert 'scipy.linalg' not in sys.modules, 'the probe imported SciPy'\n"
        "from numba.np import arraymath\n"
        "assert arraymath._HAVE_BLAS is True, 'the flag was not restored'\n"
        "from numba import njit\n"
        "g = njit(lambda a, b: np.correlate(a, b))\n"
        "x = np.arange(5.0)\n"
        "assert np.allclose(g(x, np.ones(3)), np.correlate(x, np.ones(3)))\n"
        "print('ok')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", plain], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    code = (
        "import sys, numpy as np\n"
        "from mecatrail.simulation.compiled.startup import start_numba\n"
        "start_numba()\n"
        "assert 'numba.np.arraymath' in sys.modules, 'the target did not start'\n"
        "import fakeext\n"
        "assert fakeext.LOADED == [True], 'the extension was not loaded'\n"
        "from numba.np import arraymath\n"
        "assert arraymath._HAVE_BLAS\n"
        "from numba import njit\n"
        "f = njit(lambda a, b: np.dot(a, b))\n"
        "a = np.arange(6.0).reshape(2, 3)\n"
        "assert np.array_equal(f(a, a.T), a @ a.T)\n"
        "assert 'scipy.linalg' in sys.modules\n"
        "g = njit(lambda a, b: np.correlate(a, b))\n"
        "x = np.arange(5.0)\n"
        "assert np.allclose(g(x, np.ones(3)), np.correlate(x, np.ones(3)))\n"
        "print('ok')\n"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


def test_the_refusal_is_one_threads() -> None:
    """While one thread is refused ``scipy.linalg``, another imports it."""
    code = (
        "import sys, threading\n"
        "from mecatrail.simulation.compiled.startup import _Refuse\n"
        "finder = _Refuse(threading.get_ident())\n"
        "sys.meta_path.insert(0, finder)\n"
        "try:\n"
        "    import scipy.linalg\n"
        "    raise SystemExit('not refused')\n"
        "except ImportError:\n"
        "    pass\n"
        "seen = []\n"
        "t = threading.Thread(target=lambda: seen.append(__import__('scipy.linalg')))\n"
        "t.start(); t.join()\n"
        "assert seen and 'scipy.linalg' in sys.modules\n"
        "print('ok')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr


def test_a_command_typed_with_an_underscore_lists_every_command(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from mecatrail.cli import main

    with pytest.raises(SystemExit) as stop:
        main(["bench_derivation"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "'bench-derivation'" in err and "'analyze'" in err and "'sweep'" in err


def test_a_sweep_to_a_pipe_arrives_whole(tmp_path: Path) -> None:
    """The CLI freezes the collector at exit (``cli._exit_without_collecting``): nothing
    written is lost on the way out; CSV on standard output equals the file, byte for byte."""
    args = ["sweep", "four-mecanum-trailer", "--samples", "700", "--vary", "b_S=0.08:0.16",
            "--t-end", "1", "--chunk", "300"]  # fmt: skip
    base = [sys.executable, "-m", "mecatrail.cli", *args]
    piped = subprocess.run(base, capture_output=True, timeout=600)
    assert piped.returncode == 0, piped.stderr
    done = subprocess.run([*base, "--output", str(tmp_path / "s.csv")], timeout=600)
    assert done.returncode == 0
    assert piped.stdout == (tmp_path / "s.csv").read_bytes()
    assert piped.stdout.count(b"\n") == 701
