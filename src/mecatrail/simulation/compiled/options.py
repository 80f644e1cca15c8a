"""The options of the compiled path in one record: :class:`Compiled`.

A batch (:func:`~mecatrail.simulation.compiled.batch.simulate_batch`) runs on one of three
paths, which give the same numbers bit for bit (:mod:`mecatrail.simulation.compiled.paths`):

- ``"taped"``: the train's kernel functions run as programs of an interpreter that is
  compiled once and shared by every train (nothing is compiled for the train);
- ``"linked"``: a shared integrator calls the train's own compiled functions through
  pointers (they compile in a second or more, once per train and machine);
- ``"inlined"``: the train's own module, its kinematics inlined into the integrator
  (several seconds of compilation per train, the fastest per step);

and ``"auto"`` chooses by the batch's size and by what is compiled already.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.flags import check_reduce

#: The run paths: ``"auto"`` and the three it chooses from.
PATHS = ("auto", "taped", "linked", "inlined")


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
    """Options of the compiled path (see the module docstring).

    Attributes
    ----------
    path
        ``"auto"`` (default): inlined when the train's module is compiled already or for
        batches of :data:`~mecatrail.simulation.compiled.paths.INLINED_ROWS` rows or more;
        else linked when its functions are compiled already or from
        :data:`~mecatrail.simulation.compiled.paths.LINKED_ROWS` rows; else taped.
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
