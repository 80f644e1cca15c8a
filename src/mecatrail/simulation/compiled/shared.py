"""The integrators every train shares, rendered from the template into the user cache.

Two renderings of the integrator template (:mod:`mecatrail.simulation.compiled.dop853`)
have types that do not depend on the train, so numba compiles each once and every train
runs on it:

- **linked**: the template's text as it is; it takes the train's compiled kernel functions
  as numba function pointers (:mod:`mecatrail.simulation.compiled.pointers`);
- **taped**: the text with every kernel call handed to the interpreter
  (:func:`taped_calls`); it takes the train's kernel as programs
  (:mod:`mecatrail.simulation.compiled.tapevm`).

Each is written by :func:`mecatrail.core.store.write` to
``<cache>/integrators/mecatrail_<name>_<key>.py`` and imported from there
(:func:`integrator`), so numba caches its machine code beside it in the user cache, never
in the source tree. numba's cache checks only the module's own file, not what it imports;
the key is therefore the digest of every file the module is produced from or imports
(:data:`SOURCES`) with the versions of numba, NumPy and SymPy: an edit of any of them gives
a new module with a cache of its own, never stale machine code.
"""

from __future__ import annotations

import re
import sys
import threading
from functools import lru_cache
from pathlib import Path
from types import ModuleType

from mecatrail.core import cache, store
from mecatrail.simulation.compiled.arguments import TEMPLATE_SOURCES

#: The shared integrators, by the path they run.
NAMES = ("linked", "taped")
_COMMON = (*TEMPLATE_SOURCES, "simulation/compiled/shared.py")
#: What each integrator is produced from or imports (its key's sources): the template, the
#: tableau and the SE(2) exponential it imports, the types of its arguments, this renderer,
#: and the kernel's own type (the pointers) or the interpreter.
SOURCES = {
    "linked": (*_COMMON, "simulation/compiled/pointers.py"),
    "taped": (*_COMMON, "simulation/compiled/tapevm.py"),
}
#: The kind of the generated modules (:mod:`mecatrail.core.store`).
KIND = "integrator"
_TEMPLATE = Path(__file__).with_name("dop853.py")


def integrator_key(name: str) -> str:
    """The cache key of integrator ``name`` (one of :data:`NAMES`)."""
    return _key(name, SOURCES[name])


@lru_cache(maxsize=16)
def _key(name: str, sources: tuple[str, ...]) -> str:
    return cache.digest_key({"integrator": name}, sources, KIND)


def integrator_path(name: str) -> Path:
    """Where integrator ``name`` lives in the cache directory."""
    return cache.cache_dir() / "integrators" / f"mecatrail_{name}_{integrator_key(name)}.py"


def render(name: str) -> str:
    """The source of integrator ``name``: the template, as it is or taped."""
    template = _TEMPLATE.read_text(encoding="utf-8")
    body = template if name == "linked" else taped_calls(template)
    return f"# the {name} integrator, rendered from mecatrail.simulation.compiled.dop853\n" + body


def integrator(name: str) -> ModuleType:
    """The module of integrator ``name`` (``"linked"`` or ``"taped"``), rendered into the
    cache directory where it is missing or damaged and imported from there. Memoized per
    process by its key: once imported, a module stays in use (numba's machine code beside
    it) even if the cache directory changes."""
    key = integrator_key(name)
    module = _LOADED.get(key)
    if module is None:
        with _LOCK:  # one thread renders and imports a module; the others wait for it
            module = _LOADED.get(key)
            if module is None:
                module = _LOADED[key] = _load(name, integrator_path(name))
    return module


_LOADED: dict[str, ModuleType] = {}
_LOCK = threading.Lock()


def _load(name: str, path: Path) -> ModuleType:
    if store.read(path, KIND, ("integrator",)) is None:
        store.write(path, KIND, {"integrator": name}, render(name))
    try:
        return store.load(path, path.stem)
    except store.DAMAGED:  # a body that matches its digest but does not import: made again
        sys.modules.pop(path.stem, None)
        store.write(path, KIND, {"integrator": name}, render(name))
        return store.load(path, path.stem)


def taped_calls(template: str) -> str:
    """The integrator template's text calling a :class:`~mecatrail.simulation.compiled.tapevm.
    Tape` ``kern``: ``kern.rhs(...)`` becomes ``kernel_rhs(kern, ...)`` (and so for the other
    four kernel functions), the interpreter's entry points, which it imports. Nothing else
    changes, so the taped integrator does the linked one's arithmetic."""
    calls = _CALL.sub(r"kernel_\1(kern, ", template)
    head = calls.index("\nfrom mecatrail.simulation.compiled.twist import")
    return calls[:head] + _IMPORT + calls[head:]


_CALL = re.compile(r"\bkern\.(prepare|rhs|close|anchor|complete)\(")
_IMPORT = (
    "\nfrom mecatrail.simulation.compiled.tapevm import (\n"
    "    kernel_anchor,\n    kernel_close,\n    kernel_complete,\n    kernel_prepare,\n"
    "    kernel_rhs,\n)"
)
