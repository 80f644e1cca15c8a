"""The one store of generated modules: a header with metadata, a digest of the body, and one
rule for what is damaged (rebuilt, never run)."""

from __future__ import annotations

from pathlib import Path

import pytest

from mecatrail.core import store
from mecatrail.model.presets import preset
from mecatrail.simulation.compiled import loader as kernel_module
from mecatrail.simulation.dynamic import model as dynamic_cache

BODY = "def f(x):\n    return 2 * x\n"


def test_a_written_module_reads_back_and_loads(tmp_path: Path) -> None:
    path = tmp_path / "mod_a.py"
    store.write(path, "kernel", {"n": 3}, BODY)
    found = store.read(path, "kernel", ["n"])
    assert found is not None and found.meta == {"n": 3}
    assert store.load(path, "mod_a").f(21) == 42


@pytest.mark.parametrize(
    "damage",
    [
        lambda t: t.replace("2 * x", "3 * x"),  # an edited body
        lambda t: t.replace("# mecatrail kernel", "# mecatrail dynamics"),  # another kind
        lambda t: t.replace('{"n": 3}', '{"n": 3'),  # a header that does not parse
        lambda t: t.replace('{"n": 3}', '{"m": 3}'),  # a required key missing
        lambda t: "\n".join(t.splitlines()[1:]),  # no header
        lambda t: t[: len(t) // 2],  # cut short
    ],
)
def test_a_damaged_or_foreign_module_is_a_miss(tmp_path: Path, damage: object) -> None:
    path = tmp_path / "mod_b.py"
    text = store.write(path, "kernel", {"n": 3}, BODY)
    path.write_text(damage(text))  # type: ignore[operator]
    assert store.read(path, "kernel", ["n"]) is None


def test_a_kernel_whose_body_was_edited_is_made_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The body digest catches an edit that is still valid Python (it would run otherwise)."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    scenario = preset("four-mecanum")
    kern = kernel_module.load_kernel(scenario.train, scenario.drives)
    text = kern.path.read_text()
    assert "def rhs(" in text
    edited = text.replace("def rhs(y, c, out):\n", "def rhs(y, c, out):\n    return\n", 1)
    kern.path.write_text(edited)
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    assert kernel_module.cached_kernel(kern.key) is None
    again = kernel_module.load_kernel(scenario.train, scenario.drives)
    assert again.origin == "generated" and again.path.read_text() == text


@pytest.mark.slow
def test_both_caches_write_the_same_header(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(dynamic_cache, "_LOADED", {})
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    scenario = preset("four-mecanum")
    model = dynamic_cache.load_model(scenario.train, scenario.drives)
    kern = kernel_module.load_kernel(scenario.train, scenario.drives)
    assert store.read(model.path, dynamic_cache.KIND) is not None
    assert store.read(kern.path, kernel_module.KIND) is not None
    for path in (model.path, kern.path):
        assert path.read_text().splitlines()[1].startswith("# body sha256 ")
