"""Symbolic work spread over a second process: the cold start of a new train on two cores.

SymPy runs in one thread; a new train's derivation is a series of independent pieces
(each coefficient of :math:`G` simplified on its own, the singular factors beside the kernel
generation). :func:`fork_map` and :func:`in_background` run such pieces in a forked child
process, which starts with a copy of everything the parent has computed, and bring the
results back pickled through a pipe (SymPy expressions pickle as they are stored in the
cache, so the parent gets the same expressions it would have computed).

Nothing depends on the child: if ``os.fork`` is missing, other threads are running (a fork
copies only the calling thread, and their locks could be held), no processor is idle, the
environment variable :data:`JOBS_ENV` is ``1``, or the child fails in any way, the parent
computes the missing part itself, serially, and raises any error itself. The results are
those of the serial computation, in the same order.

The wall-time gain needs a free core; the CPU time is the serial one plus a fork and the
pickling of the results (a few milliseconds).
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import threading
import time
from collections.abc import Callable, Sequence
from typing import Generic, TypeVar

__all__ = [
    "JOBS_ENV",
    "Background",
    "deal",
    "fork_map",
    "forking",
    "idle_processors",
    "in_background",
]

T = TypeVar("T")
R = TypeVar("R")

#: ``MECATRAIL_JOBS=1`` keeps all work in the calling process, ``2`` forks whatever the
#: load; unset: forks when a processor is idle (see :func:`forking`).
JOBS_ENV = "MECATRAIL_JOBS"


def forking() -> bool:
    """Whether work may go to a forked child now: ``os.fork`` exists, this is the only
    thread, and either :data:`JOBS_ENV` is ``2`` (or more), or it is unset, at least two
    processors are usable and one of them is idle (:func:`idle_processors`, measured once
    per process). ``MECATRAIL_JOBS=1`` never forks.

    Why the idle processor: a child only helps on one. Without it the child takes turns with
    the parent and costs more CPU than it saves (each process fills its own SymPy cache):
    the three-trailer cold sweep at load 2.5 on two processors took 13.9-15.5 s forked,
    10.0-12.3 s in one process.
    """
    if not hasattr(os, "fork") or threading.active_count() != 1:
        return False
    jobs = os.environ.get(JOBS_ENV, "").strip()
    if jobs:
        return jobs != "1"
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cpus = os.cpu_count() or 1
    return cpus >= 2 and _idle() >= 0.5


_IDLE: list[float] = []


def _idle() -> float:
    if not _IDLE:
        _IDLE.append(idle_processors())
    return _IDLE[0]


def idle_processors(window: float = 0.1) -> float:
    """How many processors are idle, on average over the next ``window`` seconds (Linux:
    the idle and iowait time of ``/proc/stat``; steal time counts as busy). Elsewhere the
    processors less the one-minute load average. An instantaneous measure: the load
    average lags by a minute, so a user's previous command would count as busy."""
    try:
        first = _cpu_times()
        time.sleep(window)
        second = _cpu_times()
    except (OSError, ValueError, IndexError):
        cpus = os.cpu_count() or 1
        return max(0.0, cpus - os.getloadavg()[0])
    total = sum(second) - sum(first)
    idle = (second[3] + second[4]) - (first[3] + first[4])
    cpus = os.cpu_count() or 1
    return cpus * idle / total if total > 0 else 0.0


def _cpu_times() -> list[int]:
    """The aggregate ``cpu`` line of ``/proc/stat`` (user nice system idle iowait ...)."""
    with open("/proc/stat", encoding="ascii") as stat:
        fields = stat.readline().split()
    if fields[0] != "cpu":
        raise ValueError("no cpu line")
    return [int(v) for v in fields[1:9]]


class _Child:
    """A forked child computing ``func()``; :meth:`collect` its result or ``None``."""

    def __init__(self, func: Callable[[], object]) -> None:
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child (coverage does not follow it)
            os.close(read)
            status = 0
            try:
                data = pickle.dumps(func(), protocol=pickle.HIGHEST_PROTOCOL)
                with os.fdopen(write, "wb") as out:
                    out.write(data)
            except BaseException:
                status = 1
            finally:
                os._exit(status)
        os.close(write)
        self._pid, self._read = pid, read

    def kill(self) -> None:
        """End the child and reap it (``SIGKILL``: it may have inherited a handler of
        ``SIGTERM``; what it leaves half-written is a temporary file, numba and the cache
        write atomically)."""
        os.close(self._read)
        with contextlib.suppress(ProcessLookupError):  # it may have ended already
            os.kill(self._pid, signal.SIGKILL)
        os.waitpid(self._pid, 0)

    def collect(self) -> tuple[bool, object]:
        """``(True, result)``, or ``(False, None)`` if the child failed."""
        with os.fdopen(self._read, "rb") as stream:
            data = stream.read()
        _, status = os.waitpid(self._pid, 0)
        if status != 0 or not data:
            return False, None
        try:
            return True, pickle.loads(data)
        except Exception:
            return False, None


def deal(weights: Sequence[float]) -> tuple[list[int], list[int]]:
    """Indices of ``weights`` split in two of about equal sums (the heaviest first, each to
    the lighter side; ties to the first), each in increasing order.

    >>> deal([3.0, 1.0, 1.0, 2.0])
    ([0, 2], [1, 3])
    """
    loads = [0.0, 0.0]
    share: list[list[int]] = [[], []]
    for i in sorted(range(len(weights)), key=lambda k: -weights[k]):
        side = 0 if loads[0] <= loads[1] else 1
        share[side].append(i)
        loads[side] += weights[i]
    return sorted(share[0]), sorted(share[1])


def fork_map(
    func: Callable[[T], R], items: Sequence[T], cost: Callable[[T], float] | None = None
) -> list[R]:
    """``[func(x) for x in items]``, the items split between this process and a child.

    ``cost`` estimates each item's work (default: all equal); the items are dealt, the
    dearest first, to whichever of the two has less so far. Falls back to the serial list
    (see the module docstring).
    """
    items = list(items)
    if len(items) < 2 or not forking():
        return [func(x) for x in items]
    ours, theirs = deal([cost(x) if cost else 1.0 for x in items])
    child = _Child(lambda: [func(items[i]) for i in theirs])
    results: dict[int, R] = {i: func(items[i]) for i in ours}
    ok, found = child.collect()
    if ok and isinstance(found, list) and len(found) == len(theirs):
        results.update(zip(theirs, found, strict=True))
    else:
        results.update((i, func(items[i])) for i in theirs)
    return [results[i] for i in range(len(items))]


class Background(Generic[R]):
    """``func(*args)`` under way in a forked child (or nothing yet, when not forking);
    :meth:`result` waits for it, or computes it here if the child is absent or failed."""

    def __init__(self, func: Callable[..., R], *args: object) -> None:
        self._func, self._args = func, args
        self._child = _Child(lambda: func(*args)) if forking() else None
        self._lock = threading.Lock()

    @property
    def forked(self) -> bool:
        """Whether a child is (or was) computing it."""
        return self._child is not None

    def result(self) -> R:
        """The value of ``func(*args)`` (from any thread; the child is collected once)."""
        with self._lock:
            if self._child is not None:
                child, self._child = self._child, None
                ok, found = child.collect()
                if ok:
                    return found  # type: ignore[return-value]
        return self._func(*self._args)

    def cancel(self) -> None:
        """End the child if it is still running (its result is not needed)."""
        with self._lock:
            if self._child is not None:
                child, self._child = self._child, None
                child.kill()


def in_background(func: Callable[..., R], *args: object) -> Background[R]:
    """Start ``func(*args)`` in a forked child; ``.result()`` gives its value."""
    return Background(func, *args)
