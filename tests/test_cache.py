"""Cache keys that cannot go stale: a change to any source module that produced an artefact,
or to SymPy's, NumPy's or numba's version, gives a new key and a rebuild; parameter values
do not."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from mecatrail.core import cache
from mecatrail.model.presets import preset
from mecatrail.simulation.compiled import loader as kernel

TRAIN = preset("four-mecanum").train


@pytest.fixture
def sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A copy of the package's source that the cache hashes instead of the real one, and
    an empty cache directory."""
    copy = tmp_path / "mecatrail"
    shutil.copytree(cache._ROOT, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "_ROOT", copy)
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    cache.source_digest.cache_clear()
    kernel._train_key.cache_clear()
    kernel._LOADED.clear()
    yield copy
    cache.source_digest.cache_clear()
    kernel._train_key.cache_clear()
    kernel._LOADED.clear()


def _fresh_key() -> str:
    cache.source_digest.cache_clear()
    kernel._train_key.cache_clear()
    return kernel.train_key(TRAIN, None)


@pytest.mark.parametrize(
    "module", ["constraints/laws.py", "analysis/kinematics.py", "numeric/kernel.py",
               "simulation/compiled/dop853.py", "core/symbols.py"],
)  # fmt: skip
def test_a_source_change_changes_the_key(sources: Path, module: str) -> None:
    before = _fresh_key()
    path = sources / module
    path.write_text(path.read_text() + "\n# changed\n")
    assert _fresh_key() != before


def test_a_module_outside_the_derivation_does_not(sources: Path) -> None:
    before = _fresh_key()
    path = sources / "present" / "plotting.py"
    path.write_text(path.read_text() + "\n# changed\n")
    assert _fresh_key() == before


def test_a_new_library_version_changes_the_key(
    sources: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    before = _fresh_key()
    real = cache._version
    monkeypatch.setattr(cache, "_version", lambda p: "99.0" if p == "sympy" else real(p))
    assert _fresh_key() != before


def test_parameter_values_do_not(sources: Path) -> None:
    other = TRAIN.with_parameters({"R_C": 0.07})
    assert kernel.train_key(other, None) == kernel.train_key(TRAIN, None)


@pytest.mark.slow
def test_a_stale_kernel_is_rebuilt(sources: Path) -> None:
    first = kernel.load_kernel(TRAIN)
    assert first.origin == "generated"
    kernel._LOADED.clear()
    assert kernel.load_kernel(TRAIN).origin == "cache"  # same source: loaded
    path = sources / "constraints" / "laws.py"
    path.write_text(path.read_text() + "\n# a changed law\n")
    cache.source_digest.cache_clear()
    kernel._train_key.cache_clear()
    kernel._LOADED.clear()
    rebuilt = kernel.load_kernel(TRAIN)
    assert rebuilt.origin == "generated" and rebuilt.path != first.path


def test_the_derivation_and_analysis_come_from_disk(
    sources: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A second solve/analyze of the same train (a new process: the in-process memo
    cleared) reads the stored result; a changed law's source makes it derive again."""
    from mecatrail.analysis import kinematics, report

    kinematics._solve_cached.cache_clear()
    first = kinematics.solve(TRAIN)
    analysis = report.analyze(TRAIN)
    calls: list[str] = []
    real = kinematics.solve_uncached

    def counting(*args: object, **kwargs: object) -> kinematics.Kinematics:
        calls.append("solve")
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(kinematics, "solve_uncached", counting)
    kinematics._solve_cached.cache_clear()
    again = kinematics.solve(TRAIN)
    assert calls == [] and again.G == first.G and again is not first
    assert report.analyze(TRAIN).to_dict() == analysis.to_dict()
    # other parameter values are another artefact (decisions are taken at those values)
    kinematics.solve(TRAIN.with_parameters({"R_C": 0.07}))
    assert calls == ["solve"]
    path = sources / "constraints" / "laws.py"
    path.write_text(path.read_text() + "\n# a changed law\n")
    cache.source_digest.cache_clear()
    kinematics._solve_cached.cache_clear()
    kinematics.solve(TRAIN)
    assert calls == ["solve", "solve"]
    kinematics._solve_cached.cache_clear()


def test_a_renamed_train_reuses_the_stored_solution(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The key leaves the name out; a stored solution of the same train under another name
    once failed the equality check and was derived again (and overwritten, so two names in
    turn derived every time). It is now this train's, with this train's name."""
    import dataclasses

    import numpy as np
    import sympy as sp

    from mecatrail.analysis import kinematics

    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    first = kinematics.solve(TRAIN)
    renamed = dataclasses.replace(TRAIN, name="my-robot")
    kinematics._solve_cached.cache_clear()

    def refuse(*args: object, **kwargs: object) -> object:
        raise AssertionError("derived again")

    monkeypatch.setattr(kinematics, "solve_uncached", refuse)
    again = kinematics.solve(renamed)
    assert again.train == renamed and again.constraints.train.name == "my-robot"
    point = {s: 0.3 + 0.1 * k for k, s in enumerate(sorted(first.G.free_symbols, key=str))}
    assert np.allclose(np.array(sp.N(again.G.subs(point)), dtype=float),
                       np.array(sp.N(first.G.subs(point)), dtype=float))  # fmt: skip
    kinematics._solve_cached.cache_clear()
