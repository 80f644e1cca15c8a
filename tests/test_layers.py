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
    "world", "motion", "planning", "estimation", "validation", "present", "io", "export",
    "bench", "cli",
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


#: Inside ``simulation/``, bottom to top: the shared pieces of every run, the compiled path,
#: the dynamics runs, the front end (requests, the two backends of ``simulate``, sweeps). A
#: module may import its own group and any group before it.
SIMULATION = (
    ("times", "flags", "inputs", "initial", "trajectory", "poses"),
    ("compiled",),
    ("dynamic",),
    ("request", "events", "single", "simulator", "sweep", "cluster"),
)


def _simulation_group(parts: tuple[str, ...]) -> int | None:
    """The group of ``simulation`` module ``parts`` (path parts below ``simulation``)."""
    if not parts or parts[0] == "__init__":
        return None
    for k, group in enumerate(SIMULATION):
        if parts[0] in group:
            return k
    raise AssertionError(f"simulation/{'/'.join(parts)} is in no group of SIMULATION")


def simulation_upward(path: Path, root: Path = SRC) -> list[str]:
    """Each import of a ``simulation`` module that reaches a later group than its own."""
    relative = path.relative_to(root)
    own = _simulation_group(relative.with_suffix("").parts[1:])
    if own is None:
        return []
    package = "mecatrail." + ".".join(relative.with_suffix("").parts[:-1])
    visitor = _Imports(package)
    visitor.visit(ast.parse(path.read_text(encoding="utf-8")))
    bad = []
    for line, module, _ in visitor.found:
        parts = module.split(".")
        if parts[:2] != ["mecatrail", "simulation"] or len(parts) < 3:
            continue
        group = _simulation_group(tuple(parts[2:]))
        if group is not None and group > own:
            bad.append(f"{relative}:{line} imports {module} (a later group of simulation/)")
    return bad


@pytest.mark.parametrize(
    "path",
    sorted((SRC / "simulation").rglob("*.py")),
    ids=lambda p: str(p.relative_to(SRC)),
)
def test_simulation_groups_import_downwards(path: Path) -> None:
    assert simulation_upward(path) == []


def test_the_simulation_check_can_fail(tmp_path: Path) -> None:
    fake = tmp_path / "mecatrail" / "simulation" / "compiled"
    fake.mkdir(parents=True)
    bad = fake / "oops.py"
    bad.write_text("from mecatrail.simulation.simulator import simulate\n")
    found = simulation_upward(bad, tmp_path / "mecatrail")
    assert len(found) == 1 and "later group" in found[0]


#: Generated modules may be longer; their first line says so.
MAX_LINES = 400
#: Modules per sub-package (``__init__.py`` not counted); ``cli/`` holds one per command.
MAX_MODULES = 15


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_no_module_is_over_400_lines(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    if text.startswith("# generated"):
        return
    assert text.count("\n") <= MAX_LINES, f"{path.relative_to(SRC)}: split it"


def test_no_subpackage_has_more_than_15_modules() -> None:
    folders = {p.parent for p in _modules()} - {SRC / "cli"}
    for folder in folders:
        modules = [p for p in folder.glob("*.py") if p.name != "__init__.py"]
        assert len(modules) <= MAX_MODULES, f"{folder.relative_to(SRC)}: {len(modules)} modules"
