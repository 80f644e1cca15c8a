"""Batches of trajectories on the compiled fast path: :func:`simulate_batch`.

Each trajectory has its own parameters, constant inputs and initial state, and its own
adaptive DOP853 steps (:mod:`mecatrail.simulation.compiled.dop853`). Chunks of the batch run
in threads, as many as numba's thread count (all cores by default), on a compiled function
that releases the GIL, on the path :class:`~mecatrail.simulation.compiled.paths.Compiled`
names or ``"auto"`` chooses (:mod:`mecatrail.simulation.compiled.paths`); chunks are handed
out as threads finish, so uneven trajectories balance.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import ArrayLike

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.simulation.compiled.arguments import outputs, settings
from mecatrail.simulation.compiled.loader import (
    DEFAULT_GUARD,  # noqa: F401 - importable from here as before
    FastKernel,
)
from mecatrail.simulation.compiled.paths import Compiled, choose_path, mark, rows_function
from mecatrail.simulation.compiled.problem import Problem, problem
from mecatrail.simulation.flags import check_reduce
from mecatrail.simulation.times import check_end, check_eval

if TYPE_CHECKING:
    from mecatrail.model.source import Source

#: Status of a row whose parameters make a factor of G's denominators vanish (not integrated).
SINGULAR_PARAMETERS = 4

_STATUS = {1: "too many steps", 2: "step size too small", 3: "state not finite",
           SINGULAR_PARAMETERS: "singular parameters: a parameter factor of G is zero"}  # fmt: skip


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Trajectories of a batch, as arrays named like :class:`Train.coordinates`.

    Attributes
    ----------
    coordinates
        Names of the coordinates, in the order of the last axis.
    t
        Output times ``(k,)`` [s] (empty when none were asked for).
    q
        States at ``t``, ``(N, k, n)``.
    q_end
        States at the end time, ``(N, n)``.
    q_abs_max
        Largest ``|q_i|``, ``(N, n)``: over the accepted steps for the integrated
        coordinates (the hitch angles), over ``t = 0``, the output times and the end for
        those in closed form or recovered.
    status
        0 for success, else the integrator's failure code, or ``SINGULAR_PARAMETERS`` (4,
        the row's parameters make a factor of :math:`G`'s denominators vanish; its states
        are NaN), ``(N,)``.
    steps, rejected
        Accepted and rejected steps per trajectory, ``(N,)``.
    """

    coordinates: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    q_end: np.ndarray
    q_abs_max: np.ndarray
    status: np.ndarray
    steps: np.ndarray
    rejected: np.ndarray

    def __len__(self) -> int:
        return int(self.q_end.shape[0])

    def _index(self, name: str) -> int:
        if name not in self.coordinates:
            raise unknown_name("coordinate", name, self.coordinates)
        return self.coordinates.index(name)

    def __getitem__(self, name: str) -> np.ndarray:
        """Values of coordinate ``name`` at ``t``, ``(N, k)``."""
        return self.q[:, :, self._index(name)]

    def end(self, name: str) -> np.ndarray:
        """Values of coordinate ``name`` at the end time, ``(N,)``."""
        return self.q_end[:, self._index(name)]

    def abs_max(self, name: str) -> np.ndarray:
        """Largest ``|name|`` per trajectory, ``(N,)``: over the accepted steps for an
        integrated coordinate, over ``t = 0``, the output times and the end for one in closed
        form or recovered (see :attr:`q_abs_max`)."""
        return self.q_abs_max[:, self._index(name)]

    @property
    def ok(self) -> np.ndarray:
        """Which trajectories reached the end time, ``(N,)`` bool."""
        return np.asarray(self.status == 0)


def _columns(
    field: str,
    names: Sequence[str],
    given: Mapping[str, ArrayLike],
    defaults: Mapping[str, float],
    n: int,
) -> np.ndarray:
    out = np.empty((n, len(names)))
    for name in given:
        if name not in names:
            raise unknown_name(field, name, names)
    for j, name in enumerate(names):
        if name in given:
            out[:, j] = given[name]
        elif name in defaults:
            out[:, j] = defaults[name]
        else:
            raise MecatrailError(f"{field} {name}: no value given and no default")
    bad = ~np.isfinite(out)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise MecatrailError(f"{field} {names[j]}: value {out[i, j]!r} (row {i}) is not finite")
    return out


def _size(n: int | None, *groups: Mapping[str, ArrayLike] | None) -> int:
    sizes: dict[int, str] = {}
    for group in groups:
        for name, value in (group or {}).items():
            shape = np.shape(value)
            if len(shape) > 1:
                raise MecatrailError(f"{name}: values must be a number or a 1-d array")
            if shape:
                sizes.setdefault(shape[0], name)
    if len(sizes) > 1:
        (a, name_a), (b, name_b) = list(sizes.items())[:2]
        raise MecatrailError(f"{name_a} has {a} values but {name_b} has {b}; give equal lengths")
    found = next(iter(sizes), None)
    if n is not None and found is not None and n != found:
        raise MecatrailError(f"n = {n} but the arrays have {found} values")
    size = n if n is not None else (found if found is not None else 1)
    if size < 1:
        raise MecatrailError(f"n: {size} trajectories; need at least 1")
    return size


def run_rows(
    kernel: FastKernel,
    q0: np.ndarray,
    p: np.ndarray,
    u: np.ndarray,
    t_end: float,
    t_eval: np.ndarray,
    *,
    rtol: float,
    atol: float,
    guard: float,
    max_steps: int,
    threads: int | None = None,
    progress: Callable[[int], None] | None = None,
    path: str = "auto",
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the rows of ``q0`` (overwritten by the final states) in chunks on threads.

    Returns ``(q_end, q_out, q_abs_max, info)``; ``progress`` is called with the number of
    rows each finished chunk held. ``path``: ``"taped"``, ``"linked"``, ``"inlined"`` or
    ``"auto"`` (:func:`~mecatrail.simulation.compiled.paths.choose_path`; the results do not
    depend on it).
    """
    n_rows, n = q0.shape
    t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
    out = outputs(n_rows, t_eval.shape[0], n)
    workers = max(1, threads if threads is not None else numba.get_num_threads())
    chunk = max(32, min(2048, math.ceil(n_rows / (8 * workers))))
    bounds = [(a, min(a + chunk, n_rows)) for a in range(0, n_rows, chunk)]
    chosen = choose_path(kernel, n_rows, path)
    run = rows_function(kernel, chosen)
    # one record of fixed types: one compiled signature of each shared integrator
    run_settings = settings(t_end, rtol, atol, guard, max_steps)
    lay = kernel.layout

    def work(a: int, b: int) -> int:
        run(lay, q0, p, u, t_eval, run_settings, out, a, b)
        return b - a

    if workers == 1 or len(bounds) == 1:
        for a, b in bounds:
            done = work(a, b)
            if progress is not None:
                progress(done)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(work, a, b) for a, b in bounds]
            for future in as_completed(futures):
                done = future.result()
                if progress is not None:
                    progress(done)
    if chosen == "inlined":
        mark(kernel, "inlined")
    return q0, *out


def simulate_batch(
    source: Source | Problem,
    n: int | None = None,
    *,
    parameters: Mapping[str, ArrayLike] | None = None,
    inputs: Mapping[str, ArrayLike] | None = None,
    initial: Mapping[str, ArrayLike] | None = None,
    independent: Sequence[str] | None = None,
    t_end: float | None = None,
    t_eval: ArrayLike | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    reduce: bool | None = None,
    options: Compiled | None = None,
    progress: Callable[[int], None] | None = None,
) -> BatchResult:
    """Integrate ``N`` trajectories of ``q_dot = G(q; p) u`` with constant inputs ``u``.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` (its
        train, independent velocities, inputs, initial values and ``t_end`` are the
        defaults, as are a preset's and a train file's), a :class:`~mecatrail.Train`
        (``t_end`` 10 s unless given), or a
        :class:`~mecatrail.simulation.compiled.problem.Problem` (no SymPy: its kernel,
        independent velocities, ``reduce`` and ``options.lift`` are fixed; giving others is
        an error).
    n
        Number of trajectories; default: the length of the arrays given, else 1.
    parameters, inputs, initial
        Values by name, each a number (the same for all) or an array of ``N``. Parameters
        default to the train's, inputs and initial values to the scenario's; other
        coordinates start at 0 and trailer positions always follow from the hitch (eq. 23).
    independent
        Names of the independent velocities (default: the scenario's, else the train's
        default choice).
    t_end, t_eval
        End time [s] (default: the scenario's) and output times in ``[0, t_end]``.
    rtol, atol
        Tolerances of DOP853.
    reduce
        Integrate only the coordinates the holonomic integrals leave free and recover the
        rest (:mod:`mecatrail.analysis.reduction`; ``None``: a problem's own, else this);
        ``False``: the full integration.
    options
        The compiled path's options
        (:class:`~mecatrail.simulation.compiled.paths.Compiled`): the run path
        (``"auto"``, ``"taped"``, ``"linked"``, ``"inlined"``; the same numbers on each),
        the lift, the step guard, the step limit and the threads. Default:
        ``Compiled()``.
    progress
        Called with the number of trajectories each finished chunk held.

    Raises
    ------
    MecatrailError
        For an unknown name, a value that is not finite, a length that is not positive,
        arrays of unequal lengths, a trailer position given as initial value, or
        ``options`` that are not a ``Compiled``.
    """
    if options is None:
        options = Compiled()
    elif not isinstance(options, Compiled):
        raise MecatrailError(
            f"options: {type(options).__name__} is not the compiled path's options",
            field="options", value=type(options).__name__,
            allowed="mecatrail.simulation.compiled.paths.Compiled(...) or None",
        )  # fmt: skip
    the_problem, kernel = _problem(source, independent, check_reduce(reduce), options.lift)
    end = check_end(the_problem.t_end if t_end is None else t_end)
    times = np.zeros(0) if t_eval is None else check_eval(t_eval, end)
    size = _size(n, parameters, inputs, initial)
    for name in initial or {}:
        if name in kernel.hitched:
            raise MecatrailError(
                f"initial value {name}: a trailer position follows from the hitch closure "
                "(eq. 23); leave it out"
            )
    p = _columns(
        "parameter", kernel.parameters, parameters or {}, dict(the_problem.parameters), size
    )
    # a row whose parameters make G undefined everywhere is not integrated (on both paths)
    singular = kernel.check_rows(p)
    u = _columns("input", kernel.independent, inputs or {}, dict(the_problem.inputs), size)
    start = {name: 0.0 for name in kernel.coordinates} | dict(the_problem.initial)
    q0 = _columns("initial value", kernel.coordinates, initial or {}, start, size)
    keep = np.flatnonzero(~singular)
    step_guard = kernel.guard if options.guard is None else options.guard
    run = partial(run_rows, kernel, t_end=end, t_eval=times, rtol=rtol, atol=atol, guard=step_guard,
                  max_steps=options.max_steps, threads=options.threads, progress=progress,
                  path=options.path)  # fmt: skip
    if keep.size == size:
        q_end, q_out, q_max, info = run(q0, p, u)
    else:
        q_end, q_max = np.full(q0.shape, np.nan), np.full(q0.shape, np.nan)
        q_out = np.full((size, times.shape[0], q0.shape[1]), np.nan)
        info = np.zeros((size, 3), dtype=np.int64)
        info[singular] = (SINGULAR_PARAMETERS, 0, 0)
        if progress is not None:
            progress(int(singular.sum()))
        q_end[keep], q_out[keep], q_max[keep], info[keep] = run(
            np.ascontiguousarray(q0[keep]), p[keep], u[keep]
        )
    return BatchResult(
        coordinates=kernel.coordinates,
        t=times,
        q=q_out,
        q_end=q_end,
        q_abs_max=q_max,
        status=info[:, 0].copy(),
        steps=info[:, 1].copy(),
        rejected=info[:, 2].copy(),
    )


def _problem(
    source: Source | Problem,
    independent: Sequence[str] | None,
    reduce: bool | None,
    lift: bool | None,
) -> tuple[Problem, FastKernel]:
    """The problem and kernel of ``source`` (a :class:`Problem`: the options given must be
    its own; ``None``: its own, or ``True`` for other sources)."""
    if not isinstance(source, Problem):
        from mecatrail.model.source import as_scenario

        scenario = as_scenario(source, "simulate_batch")
        return problem(scenario, independent, reduce=reduce is not False, lift=lift is not False)
    kernel = source.kernel()
    for field, given, fixed in (
        ("independent", None if independent is None else tuple(independent), kernel.independent),
        ("reduce", reduce, source.reduce),
        ("lift", lift, source.lift),
    ):
        if given is not None and given != fixed:
            raise MecatrailError(
                f"{field}: {given!r} differs from the problem's {fixed!r}; a Problem fixes it",
                field=field,
                value=given,
                allowed=repr(fixed),
            )
    return source, kernel


def status_message(code: int) -> str:
    """What a nonzero :attr:`BatchResult.status` means."""
    return _STATUS.get(int(code), "success" if code == 0 else f"unknown status {code}")
