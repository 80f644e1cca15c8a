"""Keys and files of the on-disk cache: what an artefact depends on, hashed, so it cannot go
stale; artefacts stored and loaded by key.

The key of every cached artefact covers

* the train's *structure* (bodies, wheels, hitches, parameter names and units; values do
  not enter: the artefacts take them as an array) and the choice of independent velocities;
* the source of every module that produced it: the derivation (``core``, ``model``,
  ``constraints``, ``analysis``), the code generator (``numeric``) and, for compiled
  kernels, the integrator template;
* the versions of SymPy, NumPy and numba.

Cache directory: ``$MECATRAIL_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/mecatrail``, else
``~/.cache/mecatrail``.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import tempfile
from collections.abc import Callable, Iterable
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import TypeVar

_ROOT = Path(__file__).resolve().parent.parent

T = TypeVar("T")

#: The sub-packages whose source every derived artefact depends on.
DERIVATION = ("core", "model", "constraints", "analysis", "numeric")


def cache_dir() -> Path:
    """The cache directory (see the module docstring); not created here."""
    explicit = os.environ.get("MECATRAIL_CACHE_DIR")
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "mecatrail"


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:  # pragma: no cover - all three are dependencies
        return "absent"


def source_files(sources: Iterable[str]) -> list[Path]:
    """The ``.py`` files of ``sources``: sub-package names (``"analysis"``) or module paths
    relative to the package root (``"simulation/compiled/dop853.py"``), sorted."""
    files: list[Path] = []
    for source in sources:
        path = _ROOT / source
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    return files


@lru_cache(maxsize=16)
def source_digest(sources: tuple[str, ...]) -> str:
    """SHA-256 over the versions of SymPy, NumPy, numba and the bytes of ``sources``'s files.

    Memoized per process: the source of a running process does not change under it.
    """
    digest = hashlib.sha256()
    for package in ("sympy", "numpy", "numba"):
        digest.update(f"{package}={_version(package)};".encode())
    for path in source_files(sources):
        digest.update(str(path.relative_to(_ROOT)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


@lru_cache(maxsize=16)
def source_stamp(sources: tuple[str, ...]) -> str:
    """SHA-256 over the versions of SymPy, NumPy, numba and each of ``sources``'s files' path,
    size and modification time (ns): what Python's own bytecode cache checks, at a tenth of
    the cost of :func:`source_digest` (no file is read). An edit changes the stamp; so does a
    touch that changes nothing (a rebuild, never a stale artefact). Memoized per process."""
    digest = hashlib.sha256()
    for package in ("sympy", "numpy", "numba"):
        digest.update(f"{package}={_version(package)};".encode())
    for path in source_files(sources):
        stat = path.stat()
        digest.update(f"{path.relative_to(_ROOT)}:{stat.st_size}:{stat.st_mtime_ns};".encode())
    return digest.hexdigest()


def digest_key(content: dict[str, object], sources: tuple[str, ...], kind: str) -> str:
    """The cache key of artefact ``kind`` that depends on ``content`` (e.g. a train's
    structure, :func:`mecatrail.numeric.cache.train_structure`) and is produced by
    ``sources``."""
    full = {"kind": kind, "content": content, "sources": source_digest(sources)}
    return hashlib.sha256(json.dumps(full, sort_keys=True).encode()).hexdigest()[:24]


def artefact_path(kind: str, key: str, suffix: str) -> Path:
    """Where artefact ``kind`` with ``key`` lives in the cache directory."""
    return cache_dir() / kind / f"{kind}-{key}{suffix}"


def load_pickle(kind: str, key: str) -> object | None:
    """The artefact stored under ``kind``/``key``, or ``None`` if there is none or it cannot
    be read (a damaged file is ignored and will be rewritten)."""
    path = artefact_path(kind, key, ".pickle")
    try:
        with path.open("rb") as handle:
            return pickle.load(handle)
    except FileNotFoundError:
        return None
    except Exception:  # a damaged or foreign file: rebuild rather than fail
        return None


def store_pickle(kind: str, key: str, value: object) -> None:
    """Store ``value`` under ``kind``/``key`` (atomically); a cache that cannot be written is
    skipped, never an error."""
    try:
        write_atomic(artefact_path(kind, key, ".pickle"), pickle.dumps(value))
    except (OSError, pickle.PicklingError, RecursionError):
        return


def remembered(
    kind: str,
    key: str,
    memo: dict[str, T],
    expected: type[T],
    compute: Callable[[], T],
    keep: Callable[[T], bool] = lambda _: True,
) -> T:
    """The artefact ``kind``/``key``: from ``memo`` (this process), else from the disk (a
    stored value of another type is a miss), else ``compute()``, stored in both where
    ``keep`` says so (a result a wall-clock guard decided is not)."""
    if key in memo:
        return memo[key]
    stored = load_pickle(kind, key)
    if isinstance(stored, expected):
        memo[key] = stored
        return stored
    result = compute()
    if keep(result):
        store_pickle(kind, key, result)
        memo[key] = result
    return result


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename, so that a reader
    never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
