"""``docs/design.md`` lists every module of the package under its sub-package, and nothing
that is not there: the map of the house cannot drift from the house."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src" / "mecatrail"
_SECTION = re.compile(r"^### `([a-z/]+)/`", re.M)
_ROW = re.compile(r"^\| `([a-z_0-9]+\.py)` \|", re.M)


def listed(text: str) -> set[str]:
    """``package/module.py`` of every row of the doc's module tables."""
    found: set[str] = set()
    heads = list(_SECTION.finditer(text))
    for k, head in enumerate(heads):
        end = heads[k + 1].start() if k + 1 < len(heads) else len(text)
        found |= {f"{head.group(1)}/{m.group(1)}" for m in _ROW.finditer(text, head.end(), end)}
    return found


def modules() -> set[str]:
    return {
        p.relative_to(SRC).as_posix()
        for p in SRC.rglob("*.py")
        if p.parent != SRC and p.name != "__init__.py"
    }


def test_every_module_is_listed_and_every_listed_module_exists() -> None:
    doc = listed((ROOT / "docs" / "design.md").read_text(encoding="utf-8"))
    actual = modules()
    assert actual - doc == set(), "modules missing from docs/design.md"
    assert doc - actual == set(), "docs/design.md lists modules that do not exist"


def test_the_check_can_fail() -> None:
    text = "### `core/` — x\n\n| module | what |\n|---|---|\n| `errors.py` | e |\n"
    assert listed(text) == {"core/errors.py"}
    assert "core/cache.py" in modules() - listed(text)
