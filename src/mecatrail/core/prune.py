"""What the cache directory holds, and keeping it within a size bound.

Every artefact in the cache is named by a 24-hex-digit key (:func:`mecatrail.core.cache.
digest_key`); the files that share a key form one *entry* (a generated kernel module, its
markers and numba's machine code beside it). An entry's age is the last time any of its
files was written or read (the newest of their modification and access times). Pruning
removes whole entries, least recently used first, so that no half of an entry stays behind:
what is removed is only work done again on next use, never a result.

The bound: ``$MECATRAIL_CACHE_MAX_MB`` (default :data:`DEFAULT_MAX_MB`); the cache is pruned
to it at most once per process, when an artefact is written and the directory has grown
past it.
"""

from __future__ import annotations

import os
import re
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from mecatrail.core.cache import cache_dir
from mecatrail.core.errors import MecatrailError

#: The default size bound of the cache [MB].
DEFAULT_MAX_MB = 2000.0
#: Environment variable that sets the bound [MB].
MAX_ENV = "MECATRAIL_CACHE_MAX_MB"
_KEY = re.compile(r"[0-9a-f]{24}")


@dataclass(frozen=True)
class Entry:
    """The files of one cache key: ``kind`` (the folder), total ``size`` [bytes], ``used``
    (seconds since the epoch, the newest access or write of any file)."""

    kind: str
    key: str
    files: tuple[Path, ...]
    size: int
    used: float


@dataclass(frozen=True)
class Summary:
    """The cache at ``root``: its entries, and files that belong to no key."""

    root: Path
    entries: tuple[Entry, ...]
    loose: tuple[Path, ...]

    @property
    def size(self) -> int:
        """Total size [bytes] of the entries and loose files."""
        loose = sum(_size(p) for p in self.loose)
        return sum(e.size for e in self.entries) + loose

    def by_kind(self) -> dict[str, tuple[int, int]]:
        """``kind -> (entries, bytes)``, sorted by kind."""
        out: dict[str, tuple[int, int]] = {}
        for e in self.entries:
            n, size = out.get(e.kind, (0, 0))
            out[e.kind] = (n + 1, size + e.size)
        return dict(sorted(out.items()))


def _size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError:
        return 0


def _files(root: Path) -> Iterable[Path]:
    for folder, _dirs, names in os.walk(root):
        for name in names:
            if not name.startswith(".tmp-"):
                yield Path(folder, name)


def summary(root: Path | None = None) -> Summary:
    """The entries of the cache directory (default :func:`mecatrail.core.cache.cache_dir`)."""
    root = cache_dir() if root is None else root
    groups: dict[tuple[str, str], list[Path]] = {}
    loose: list[Path] = []
    if root.is_dir():
        for path in _files(root):
            found = _KEY.search(path.name)
            if found is None:
                loose.append(path)
                continue
            kind = path.relative_to(root).parts[0] if path.parent != root else ""
            groups.setdefault((kind, found.group()), []).append(path)
    entries = []
    for (kind, key), files in sorted(groups.items()):
        stats = [p.stat() for p in files if p.exists()]
        used = max((max(s.st_mtime, s.st_atime) for s in stats), default=0.0)
        size = sum(s.st_size for s in stats)
        entries.append(Entry(kind, key, tuple(sorted(files)), size, used))
    return Summary(root, tuple(entries), tuple(sorted(loose)))


def max_bytes() -> int:
    """The size bound [bytes] from :data:`MAX_ENV`, else :data:`DEFAULT_MAX_MB`."""
    text = os.environ.get(MAX_ENV, "").strip()
    if not text:
        return int(DEFAULT_MAX_MB * 1e6)
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not (value > 0 and value < 1e9):
        raise MecatrailError(
            f"{MAX_ENV}={text!r}: the cache's size bound must be a number of MB, > 0 and "
            "< 1e9",
            field=MAX_ENV,
            value=text,
            allowed="a number of megabytes > 0 and < 1e9",
        )
    return int(value * 1e6)


def prune(
    *,
    limit: int | None = None,
    older_than: float | None = None,
    everything: bool = False,
    root: Path | None = None,
) -> tuple[int, int]:
    """Remove whole entries: all (``everything``), those unused for ``older_than`` days,
    then the least recently used until the cache holds at most ``limit`` bytes. Returns
    ``(entries removed, bytes freed)``."""
    found = summary(root)
    entries = sorted(found.entries, key=lambda e: e.used)
    now = time.time()
    removed: list[Entry] = []
    total = found.size
    for entry in entries:
        stale = older_than is not None and now - entry.used > older_than * 86400.0
        if everything or stale or (limit is not None and total > limit):
            for path in entry.files:
                path.unlink(missing_ok=True)
            removed.append(entry)
            total -= entry.size
    return len(removed), sum(e.size for e in removed)


_CHECKED = [False]


def keep_bounded() -> None:
    """Prune the cache to :func:`max_bytes` once per process (called after a write)."""
    if _CHECKED[0]:
        return
    _CHECKED[0] = True
    bound = max_bytes()
    if summary().size > bound:
        prune(limit=int(0.8 * bound))
