"""Build, cache and load the compiled kernel module of a train.

The first use of a train on a machine derives ``G(q)`` with SymPy, generates the kernel
module (:mod:`mecatrail.fast.codegen`: the integrator template with the train's kinematics
inserted) and writes it to the cache directory; numba compiles it on first call and caches
the machine code beside it (``cache=True``). Later processes find the module by a hash of
the train's *structure* (bodies, wheels, hitches, parameter names and units, independent
velocities) and of the code generator, and skip both SymPy and compilation. Parameter
values do not enter the hash: the kernel takes them as an array.

Cache directory: ``$MECATRAIL_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/mecatrail``, else
``~/.cache/mecatrail``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numba
import numpy as np

from mecatrail.fast.integrator import layout as integrator_layout
from mecatrail.geometry import Train

_GENERATOR_FILES = ("codegen.py", "integrator.py", "tableau.py", "build.py")
_PREFIX = "# mecatrail kernel "


def cache_dir() -> Path:
    """The cache directory (see the module docstring); not created here."""
    explicit = os.environ.get("MECATRAIL_CACHE_DIR")
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "mecatrail"


@lru_cache(maxsize=1)
def _generator_digest() -> str:
    digest = hashlib.sha256(numba.__version__.encode())
    here = Path(__file__).parent
    for name in _GENERATOR_FILES:
        digest.update((here / name).read_bytes())
    return digest.hexdigest()


def train_key(train: Train, independent: Sequence[str] | None) -> str:
    """Hash of what the kernel depends on: the train's structure and the code generator."""
    return _train_key(train, None if independent is None else tuple(independent))


@lru_cache(maxsize=256)
def _train_key(train: Train, independent: tuple[str, ...] | None) -> str:
    structure = {
        "bodies": repr(train.bodies),
        "hitches": repr(train.hitches),
        "parameters": [(p.name, p.unit) for p in train.parameters],
        "independent": None if independent is None else list(independent),
        "generator": _generator_digest(),
    }
    return hashlib.sha256(json.dumps(structure, sort_keys=True).encode()).hexdigest()[:24]


@dataclass(frozen=True, eq=False)
class FastKernel:
    """The compiled kernel module of a train, with the names of its array slots.

    Attributes
    ----------
    coordinates, independent, parameters
        Names in the order of the arrays ``q``, ``u`` and ``p``.
    hitched
        Coordinates set by the hitch closure (trailer positions).
    guarded
        Coordinates ``G(q)`` depends on; the step guard watches their rates.
    layout
        The layout vector of :func:`mecatrail.fast.integrator.layout`.
    path
        The generated module on disk.
    origin
        ``"generated"`` (SymPy ran in this process) or ``"cache"`` (read from disk).
    module
        The compiled module: ``simulate_rows`` and the rest of
        :mod:`mecatrail.fast.integrator`, with the train's ``prepare``, ``rhs``, ``close``.
    """

    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    parameters: tuple[str, ...]
    hitched: tuple[str, ...]
    guarded: tuple[str, ...]
    layout: np.ndarray
    path: Path
    origin: str
    module: ModuleType


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".py")
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        handle.write(text)
    os.replace(tmp, path)


def _generate(train: Train, independent: Sequence[str] | None, path: Path) -> None:
    from mecatrail.fast.codegen import generate_kernel, module_source
    from mecatrail.kinematics import solve

    kernel = generate_kernel(solve(train, independent))
    meta = {
        "coordinates": kernel.coordinates,
        "independent": kernel.independent,
        "parameters": kernel.parameters,
        "hitched": kernel.hitched,
        "guarded": kernel.guarded,
        "n_const": kernel.n_const,
        "active": kernel.active,
        "linear": kernel.linear,
        "linear_const": kernel.linear_const,
    }
    header = (
        f"{_PREFIX}{json.dumps(meta)}\n"
        f"# generated for train {train.name!r} by mecatrail.fast.codegen; do not edit\n"
    )
    _write_atomic(path, module_source(kernel, header))


def _read_meta(path: Path) -> dict[str, Any] | None:
    try:
        with path.open(encoding="utf-8") as handle:
            first = handle.readline()
    except OSError:
        return None
    if not first.startswith(_PREFIX):
        return None
    meta: dict[str, Any] = json.loads(first[len(_PREFIX) :])
    return meta


def _import(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - a .py path always has one
        raise ImportError(f"cannot import the kernel {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def load_kernel(train: Train, independent: Sequence[str] | None = None) -> FastKernel:
    """The compiled kernel of ``train`` for the independent velocities ``independent``.

    Memoized in the process; across processes, the generated module and numba's machine
    code come from the cache directory.
    """
    key = train_key(train, independent)
    kernel = _LOADED.get(key)
    if kernel is None:
        kernel = _LOADED[key] = _load(train, independent, key)
    return kernel


_LOADED: dict[str, FastKernel] = {}


def _load(train: Train, independent: Sequence[str] | None, key: str) -> FastKernel:
    name = f"mecatrail_kernel_{key}"
    path = cache_dir() / "kernels" / f"{name}.py"
    meta = _read_meta(path)
    origin = "cache"
    if meta is None:
        _generate(train, independent, path)
        meta = _read_meta(path)
        origin = "generated"
        if meta is None:  # pragma: no cover - we just wrote it
            raise OSError(f"kernel cache: could not read back {path}")
    module = _import(path, name)
    guarded = [meta["coordinates"].index(g) for g in meta["guarded"]]
    lay = integrator_layout(
        meta["n_const"],
        list(meta["active"]),
        list(meta["linear"]),
        list(meta["linear_const"]),
        [meta["active"].index(g) for g in guarded],
    )
    return FastKernel(
        coordinates=tuple(meta["coordinates"]),
        independent=tuple(meta["independent"]),
        parameters=tuple(meta["parameters"]),
        hitched=tuple(meta["hitched"]),
        guarded=tuple(meta["guarded"]),
        layout=lay,
        path=path,
        origin=origin,
        module=module,
    )
