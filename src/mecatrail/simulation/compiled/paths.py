"""The three compiled run paths: the options that name one (:class:`Compiled`), the choice
``"auto"`` makes, and the function that runs a batch on it.

All three run the one integrator template (:mod:`mecatrail.simulation.compiled.dop853`)
and give the same numbers bit for bit:

- ``"taped"``: the shared taped integrator (:mod:`mecatrail.simulation.compiled.shared`)
  runs the train's five kernel functions as programs of the interpreter
  (:mod:`mecatrail.simulation.compiled.tapevm`): nothing is compiled for the train, each
  step costs more;
- ``"linked"``: the shared linked integrator calls the train's five functions, compiled for
  it (a second or more, once per train and machine), through pointers
  (:mod:`mecatrail.simulation.compiled.pointers`);
- ``"inlined"``: the train's own module (:attr:`~mecatrail.simulation.compiled.loader.
  FastKernel.module`), its kinematics inlined into the integrator (several seconds of
  compilation per train, the least time per step).

``"auto"`` (:func:`choose_path`) takes the inlined module when it is compiled on this
machine already (a marker beside the generated module says so) or the run has at least
:data:`INLINED_ROWS` rows; else the linked functions when they are compiled already (a
marker too) or the run has at least :data:`LINKED_ROWS` rows; else the tape.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mecatrail.core import cache
from mecatrail.core.errors import MecatrailError, check_choice
from mecatrail.simulation.compiled.arguments import Outputs, Settings, layout, outputs, settings
from mecatrail.simulation.compiled.loader import FastKernel
from mecatrail.simulation.compiled.pointers import KernelFunctions, kernel_functions
from mecatrail.simulation.compiled.shared import integrator
from mecatrail.simulation.compiled.startup import start_numba
from mecatrail.simulation.flags import check_reduce

#: The run paths: ``"auto"`` and the three it chooses from.
PATHS = ("auto", "taped", "linked", "inlined")

#: From this many rows ``"auto"`` compiles the train's inlined module (once per train and
#: machine, several seconds): large sweeps, and the runs after them, take the fastest path.
INLINED_ROWS = 50_000
#: From this many rows ``"auto"`` compiles a train's five kernel functions (a second or
#: more) instead of running them taped.
LINKED_ROWS = 5_000


def _plain(value: object) -> object:
    return value.item() if isinstance(value, np.generic) else value


def _count(name: str, value: object, allowed: str) -> int:
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise MecatrailError(
            f"{name}: {_plain(value)!r} is not {allowed}", field=name, value=_plain(value),
            allowed=allowed,
        )  # fmt: skip
    if value < 1:
        raise MecatrailError(
            f"{name}: {int(value)} is not {allowed}", field=name, value=int(value),
            allowed=allowed,
        )  # fmt: skip
    return int(value)


@dataclass(frozen=True)
class Compiled:
    """Options of the compiled path: which run path (see the module docstring), the lift, the
    step guard, the step limit and the threads.

    Attributes
    ----------
    path
        ``"auto"`` (default): inlined when the train's module is compiled already or for
        batches of :data:`INLINED_ROWS` rows or more; else linked when its functions are
        compiled already or from :data:`LINKED_ROWS` rows; else taped.
        ``"taped"``, ``"linked"``, ``"inlined"``: that path (a kernel that cannot be taped
        runs linked).
    lift
        Integrate the cosines and sines of the angles beside them (no trigonometry per stage,
        :mod:`mecatrail.numeric.kernel`); ``False``: evaluate them per stage; ``None``
        (default): a :class:`~mecatrail.simulation.compiled.problem.Problem`'s own, else
        ``True``.
    guard
        Largest turn [rad] of a guarded coordinate in one step, 0 for none; ``None``
        (default): the kernel's
        (:attr:`~mecatrail.simulation.compiled.loader.FastKernel.guard`).
    max_steps
        Largest number of steps (accepted and rejected) of one trajectory.
    threads
        Threads to run on; ``None`` (default): numba's thread count, all cores.

    Raises
    ------
    MecatrailError
        For a path that is not one of :data:`PATHS`, a ``lift`` that is not ``True``,
        ``False`` or ``None``, a guard that is not a finite number >= 0, or a step limit or
        thread count that is not a whole number >= 1.
    """

    path: str = "auto"
    lift: bool | None = None
    guard: float | None = None
    max_steps: int = 100_000
    threads: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.path, str) or self.path not in PATHS:
            allowed = ", ".join(PATHS)
            raise MecatrailError(
                f"path: {_plain(self.path)!r} is not one of {allowed}", field="path",
                value=_plain(self.path), allowed=allowed,
            )  # fmt: skip
        object.__setattr__(self, "lift", check_reduce(self.lift, field="lift"))
        if self.guard is not None:
            guard = _plain(self.guard)
            if isinstance(guard, bool) or not isinstance(guard, int | float):
                guard = math.nan  # refused below, named as given
            if not (math.isfinite(guard) and guard >= 0):
                shown = _plain(self.guard)
                raise MecatrailError(
                    f"guard: {shown!r} is not a finite angle >= 0 [rad] (0: no guard)",
                    field="guard", value=shown, allowed="a finite number >= 0, or None",
                )  # fmt: skip
            object.__setattr__(self, "guard", float(guard))
        object.__setattr__(
            self, "max_steps", _count("max_steps", self.max_steps, "a whole number >= 1")
        )
        if self.threads is not None:
            threads = _count("threads", self.threads, "a whole number >= 1, or None")
            object.__setattr__(self, "threads", threads)


#: ``simulate_rows(lay, q0, p, u, t_eval, settings, out, start, stop)`` of one path.
RowsFunction = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, Settings,
                         Outputs, int, int], None]  # fmt: skip


def _marker(kernel: FastKernel, path: str) -> Path:
    """The file beside the generated module saying that ``path`` is compiled for it."""
    return kernel.path.with_suffix("." + path)


def choose_path(kernel: FastKernel, rows: int, path: str = "auto") -> str:
    """The path (``"taped"``, ``"linked"`` or ``"inlined"``) a run of ``rows`` rows takes:
    ``path`` itself unless ``"auto"``, else chosen as the module docstring says."""
    if path != "auto":
        check_choice("path", path, PATHS)
        return path
    if rows >= INLINED_ROWS or _marker(kernel, "inlined").exists():
        return "inlined"
    if rows >= LINKED_ROWS or _marker(kernel, "linked").exists():
        return "linked"
    return "taped"


def kernel_pointers(kernel: FastKernel) -> KernelFunctions:
    """The kernel functions of ``kernel`` as first-class function pointers (compiled or
    loaded from numba's cache once per process), for the linked path."""
    found = _POINTERS.get(kernel.path)
    if found is None:
        found = _POINTERS[kernel.path] = kernel_functions(kernel.module)
        mark(kernel, "linked")
    return found


_POINTERS: dict[Path, KernelFunctions] = {}


def rows_function(kernel: FastKernel, path: str) -> RowsFunction:
    """``simulate_rows(lay, q0, p, u, t_eval, settings, out, start, stop)`` of ``path``
    (``"taped"``, ``"linked"`` or ``"inlined"``; a kernel that cannot be taped runs
    linked). The taped function gives each call a register file of its own (one call per
    thread)."""
    start_numba()
    if path == "inlined":
        run: RowsFunction = kernel.module.simulate_rows
        return run
    if path == "taped":  # imported here: a warm run of a compiled kernel never needs it
        from mecatrail.simulation.compiled.taped import kernel_tape

        programs = kernel_tape(kernel)
        if programs is not None:  # else (a kernel that does not tape) the linked functions
            found = programs
            taped = integrator("taped").simulate_rows

            def taped_rows(*args: object) -> None:
                taped(found.for_thread(), *args)

            return taped_rows
    functions = kernel_pointers(kernel)
    linked = integrator("linked").simulate_rows

    def linked_rows(*args: object) -> None:
        linked(functions, *args)

    return linked_rows


def mark(kernel: FastKernel, path: str) -> None:
    """Record beside the generated module of ``kernel`` that ``path`` is compiled for it
    (numba cached it), once."""
    marker = _marker(kernel, path)
    if not marker.exists():
        cache.write_atomic(marker, b"compiled by numba; numba's cache is beside this file\n")


def precompile() -> None:
    """Compile the linked and the taped integrator now (or load them from numba's cache),
    e.g. once after installing, so that even the first train on a machine starts in seconds.

    Renders both into the cache directory (:func:`mecatrail.simulation.compiled.shared.
    integrator`) and runs a body at rest through each, with the argument types of every run:
    the linked one with the template's stand-in kernel, the taped one with the same as
    programs.
    """
    from mecatrail.numeric.tape import STORE, Program
    from mecatrail.simulation.compiled.tapevm import NAMES, Tape

    start_numba()
    at_rest = Program("rhs", np.array([[STORE, 2, 0, 0]], dtype=np.int64), np.zeros(1), 1)
    nothing = Program("", np.zeros((0, 4), dtype=np.int64), np.zeros(0), 0)
    tape = Tape.of({name: at_rest if name == "rhs" else nothing for name in NAMES})
    linked = integrator("linked")
    at_one = settings(1.0, 1e-10, 1e-12, 2.0, 100)
    for module, kern in ((linked, kernel_functions(linked)), (integrator("taped"), tape)):
        rows = np.zeros((1, 1))
        out = outputs(1, 0, 1)
        lay = layout(1, [0], [], [], [])
        module.simulate_rows(
            kern, lay, rows.copy(), rows.copy(), rows.copy(), np.zeros(0), at_one, out, 0, 1
        )
        if out[2][0, 0] != 0:  # pragma: no cover - a body at rest cannot fail
            raise RuntimeError(f"precompile: {module.__name__} returned status {out[2][0, 0]}")
