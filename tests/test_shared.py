"""The integrators every train shares live in the user cache, keyed by what they are made of.

numba's cache checks only a jitted module's own file, not the modules it imports; so the
shared integrators are rendered into the cache directory under a key that covers every file
they are produced from or import, and numba caches their machine code beside them. Checked
here: the key covers every ``mecatrail`` module the rendered text imports; an edit of one of
them (a copy of the sources, edited) or a longer source list gives a new module; a damaged
module is rendered again; and a run on every path writes no numba cache file into the
package's source tree.
"""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

import mecatrail
from mecatrail.core import cache, store
from mecatrail.simulation.compiled import shared

PACKAGE = Path(mecatrail.__file__).resolve().parent


_PREFIXES = tuple(f"mecatrail_{name}_" for name in shared.NAMES)


@pytest.fixture
def fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """An empty cache directory and no integrator imported in this process (the modules
    imported before are registered again afterwards: numba finds them by name)."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(shared, "_LOADED", {})
    saved = {k: v for k, v in sys.modules.items() if k.startswith(_PREFIXES)}
    yield tmp_path / "cache"
    for name in [k for k in sys.modules if k.startswith(_PREFIXES)]:
        del sys.modules[name]
    sys.modules.update(saved)


def _mecatrail_imports(text: str) -> set[str]:
    """The ``mecatrail`` modules ``text`` imports, as paths relative to the package."""
    found = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mecatrail."):
            found.add(node.module.removeprefix("mecatrail.").replace(".", "/") + ".py")
    return found


@pytest.mark.parametrize("name", shared.NAMES)
def test_the_key_covers_every_module_an_integrator_imports(name: str) -> None:
    imported = _mecatrail_imports(shared.render(name))
    assert "simulation/compiled/tableau.py" in imported
    assert imported | {"simulation/compiled/dop853.py", "simulation/compiled/shared.py"} <= set(
        shared.SOURCES[name]
    )
    if name == "taped":
        assert "simulation/compiled/tapevm.py" in imported


def test_a_longer_source_list_gives_a_new_module(
    fresh: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    before = shared.integrator("linked")
    path = shared.integrator_path("linked")
    assert Path(before.__file__ or "") == path and path.is_relative_to(fresh)
    more = (*shared.SOURCES["linked"], "simulation/compiled/rows.py")
    longer = {**shared.SOURCES, "linked": more}
    monkeypatch.setattr(shared, "SOURCES", longer)
    assert shared.integrator_path("linked") != path
    after = shared.integrator("linked")
    assert after is not before and Path(after.__file__ or "") == shared.integrator_path("linked")
    assert store.read(shared.integrator_path("linked"), shared.KIND) is not None


@pytest.fixture
def edited_tableau(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """The package's root moved to a copy of the integrators' sources with ``tableau.py``
    edited (a digit of the tableau changed), for the keys of this test only."""
    root = tmp_path / "package"
    for source in {s for sources in shared.SOURCES.values() for s in sources}:
        (root / source).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(PACKAGE / source, root / source)
    tableau = root / "simulation/compiled/tableau.py"
    text = tableau.read_text(encoding="utf-8")
    assert "0.05260015195876773" in text
    tableau.write_text(text.replace("0.05260015195876773", "0.05260015195876774"), "utf-8")
    cache.source_digest.cache_clear()
    shared._key.cache_clear()
    monkeypatch.setattr(cache, "_ROOT", root)
    try:
        yield root
    finally:
        monkeypatch.undo()
        cache.source_digest.cache_clear()
        shared._key.cache_clear()


def test_an_edit_of_an_imported_module_gives_a_new_key(edited_tableau: Path) -> None:
    edited = {name: shared.integrator_key(name) for name in shared.NAMES}
    (edited_tableau / "simulation/compiled/tableau.py").write_bytes(
        (PACKAGE / "simulation/compiled/tableau.py").read_bytes()
    )
    cache.source_digest.cache_clear()
    shared._key.cache_clear()
    unedited = {name: shared.integrator_key(name) for name in shared.NAMES}
    for name in shared.NAMES:
        assert edited[name] != unedited[name]


@pytest.mark.parametrize("name", shared.NAMES)
def test_a_damaged_integrator_is_rendered_again(name: str, fresh: Path) -> None:
    path = shared.integrator_path(name)
    text = store.render(shared.KIND, {"integrator": name}, "def simulate_rows(:\n")
    path.parent.mkdir(parents=True)
    path.write_text(text, encoding="utf-8")  # a good header, a body that does not import
    module = shared.integrator(name)
    assert hasattr(module, "simulate_rows") and hasattr(module, "integrate")
    assert store.read(path, shared.KIND, ("integrator",)) is not None
    path.write_text("# edited by hand\n" + path.read_text(encoding="utf-8"), encoding="utf-8")
    shared._LOADED.clear()
    assert store.read(path, shared.KIND) is None  # the digest no longer matches
    assert hasattr(shared.integrator(name), "simulate_rows")
    assert store.read(path, shared.KIND) is not None


def _numba_files(root: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in root.rglob("*") if p.suffix in (".nbi", ".nbc")}


_RUN = """
import numpy as np
from mecatrail.simulation.compiled.batch import simulate_batch
from mecatrail.simulation.compiled.paths import Compiled
from mecatrail.simulation.compiled.paths import precompile
from mecatrail.simulation.compiled.shared import integrator

precompile()
linked, taped = integrator("linked"), integrator("taped")
assert len(linked.simulate_rows.signatures) == 1, linked.simulate_rows.signatures
assert len(taped.simulate_rows.signatures) == 1, taped.simulate_rows.signatures
precompile()  # nothing new
runs = [simulate_batch("differential-trailer", 3, options=Compiled(path=path))
        for path in ("taped", "linked")]
assert all(r.ok.all() for r in runs)
assert all(np.array_equal(r.q_end, runs[0].q_end) for r in runs)
rng = np.random.default_rng(14)
for path in ("taped", "linked"):  # a new train with every kind of option, either integrator
    simulate_batch("four-mecanum-trailer", 2, parameters={"b_S": rng.uniform(0.08, 0.16, 2)},
                   initial={"alpha": rng.uniform(-1.5, 1.5, 2)}, t_eval=np.linspace(0, 1, 3),
                   options=Compiled(path=path), rtol=1e-9)
# precompile used the types of every run: nothing was compiled again
assert len(linked.simulate_rows.signatures) == 1, linked.simulate_rows.signatures
assert len(taped.simulate_rows.signatures) == 1, taped.simulate_rows.signatures
"""


@pytest.mark.slow
def test_a_run_writes_no_numba_cache_into_the_source_tree(tmp_path: Path) -> None:
    """A fresh cache, numba's cache beside the modules (no ``NUMBA_CACHE_DIR``): precompile
    compiles each shared integrator once, with the types of every later run (two trains,
    every option, either path: nothing compiled again); it and the runs on the taped and
    the linked path leave the package's source tree as it was,
    and numba's files lie beside the generated modules in the cache directory (the
    integrators' and the train's compiled functions'; the inlined module is one more module
    of the same cache, and ``tests/test_coldstart.py`` compiles it)."""
    before = _numba_files(PACKAGE)
    env = dict(os.environ, MECATRAIL_CACHE_DIR=str(tmp_path / "cache"))
    env.pop("NUMBA_CACHE_DIR", None)
    subprocess.run([sys.executable, "-c", _RUN], env=env, check=True, timeout=1800)
    assert _numba_files(PACKAGE) == before
    beside = {p.parent.parent.name for p in _numba_files(tmp_path / "cache")}
    assert beside == {"integrators", "kernels"}
