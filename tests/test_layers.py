"""The sub-packages are the layers, and imports point only downwards.

Every ``import`` and ``from ... import`` in ``src/mecatrail`` -- at module level or inside a
function, ``TYPE_CHECKING`` blocks aside -- is parsed; one that reaches a layer above the
importing module's own fails the test. The one sanctioned exception is a result object's
convenience method that hands itself to the presentation layer (``Trajectory.plot``,
``Validation.plot``), listed
in ``CONVENIENCE`` with the function it sits in.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "mecatrail"

#: Bottom to top. A layer may import itself and any layer before it.
LAYERS = (
    "core", "formats", "model", "constraints", "analysis", "dynamics", "numeric", "simulation",
    "motion", "estimation", "validation", "present", "io", "bench", "cli",
)  # fmt: skip

#: (module, function) pairs allowed to import the presentation layer: convenience methods
#: of results.
CONVENTIONS = "present"
CONVENIENCE = {
    ("simulation/trajectory.py", "plot"),
    ("simulation/trajectory.py", "view"),
    ("simulation/trajectory.py", "_repr_html_"),
    ("validation/report.py", "plot"),
}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "mecatrail":
        return None
    return parts[1] if len(parts) > 1 else ""


class _Imports(ast.NodeVisitor):
    def __init__(self, package: str) -> None:
        self.package = package
        self.found: list[tuple[int, str, str | None]] = []
        self.function: list[str] = []
        self.type_checking = 0

    def visit_FunctionDef(self, node: ast.FunctionDef) -> None:
        self.function.append(node.name)
        self.generic_visit(node)
        self.function.pop()

    visit_AsyncFunctionDef = visit_FunctionDef  # type: ignore[assignment]

    def visit_If(self, node: ast.If) -> None:
        if isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            return  # annotations only
        self.generic_visit(node)

    def _add(self, node: ast.AST, module: str) -> None:
        where = self.function[-1] if self.function else None
        self.found.append((getattr(node, "lineno", 0), module, where))

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._add(node, alias.name)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:  # relative: resolve against the package
            base = self.package.split(".")[: len(self.package.split(".")) - node.level + 1]
            module = ".".join(base + ([node.module] if node.module else []))
        else:
            module = node.module or ""
        if module == "mecatrail":  # from mecatrail import parts -> mecatrail.parts
            for alias in node.names:
                self._add(node, f"mecatrail.{alias.name}")
        else:
            self._add(node, module)


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if p.parent != SRC)


def upward_imports(path: Path, root: Path = SRC) -> list[str]:
    """Each import of ``path`` (a module under ``root``) that reaches a layer above its
    own, as text."""
    relative = path.relative_to(root)
    own = relative.parts[0]
    package = "mecatrail." + ".".join(relative.with_suffix("").parts[:-1])
    visitor = _Imports(package)
    visitor.visit(ast.parse(path.read_text(encoding="utf-8")))
    bad = []
    for line, module, function in visitor.found:
        layer = _layer(module)
        if layer is None or layer == own:
            continue
        if layer not in LAYERS:
            bad.append(f"{relative}:{line} imports {module}, which is in no layer")
        elif LAYERS.index(layer) > LAYERS.index(own):
            if (str(relative), function) in CONVENIENCE and layer == CONVENTIONS:
                continue
            bad.append(f"{relative}:{line} imports {module} ({layer} is above {own})")
    return bad


def test_every_subpackage_is_a_layer() -> None:
    packages = {p.parent.relative_to(SRC).parts[0] for p in _modules()}
    assert packages <= set(LAYERS), packages - set(LAYERS)


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_down(path: Path) -> None:
    assert upward_imports(path) == []


def test_the_check_can_fail(tmp_path: Path) -> None:
    """A model module that imports the simulation layer is caught, at module level and
    inside a function."""
    fake_root = tmp_path / "mecatrail"
    (fake_root / "model").mkdir(parents=True)
    bad = fake_root / "model" / "oops.py"
    bad.write_text(
        "from mecatrail.simulation.simulator import simulate\n"
        "def f():\n    import mecatrail.present.plotting\n"
        "from mecatrail.core.errors import MecatrailError\n"
    )
    found = upward_imports(bad, fake_root)
    assert len(found) == 2
    assert "simulation is above model" in found[0] and "present is above model" in found[1]
