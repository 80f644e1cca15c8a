"""Build, cache and load the compiled kernel module of a train.

The first use of a train on a machine derives ``G(q)`` with SymPy, generates the kernel
module (:mod:`mecatrail.numeric.kernel`: the integrator template with the train's kinematics
inserted) and writes it to the cache directory; numba compiles it on first call and caches
the machine code beside it (``cache=True``). Later processes find the module by a hash of
the key of :mod:`mecatrail.numeric.cache` (the train's structure, the source of every
module that produced the kernel, SymPy's, NumPy's and numba's versions) and skip both SymPy
and compilation. Parameter values do not enter the key: the kernel takes them as an array.

Three paths run a batch (:func:`rows_function`), from the one template of
:mod:`mecatrail.simulation.compiled.dop853`, and give the same numbers bit for bit:

- *taped*: the integrator (:mod:`mecatrail.simulation.compiled.dop853_taped`, the template calling
  the interpreter), compiled once per installation, running the train's five kernel
  functions as programs (:mod:`mecatrail.simulation.compiled.tapevm`): nothing is compiled for the
  train, each step costs more;
- *compiled*: the same integrator calling the train's five small functions, compiled
  for it (a second or more, once per train and machine), through pointers;
- *inlined*: the per-train module (several seconds of compilation per train, some 40 ns
  less per kernel call).

A run takes the inlined module when it is already compiled on this machine (a marker beside
the generated module says so), when it has at least :data:`INLINE_ROWS` rows, or when
asked; otherwise the compiled functions when they are compiled already (a marker too) or
the run has at least :data:`TAPE_ROWS` rows, else the tape.
"""

from __future__ import annotations

import os
import re
import sys
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from mecatrail.core import cache, store
from mecatrail.core.cache import DERIVATION
from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.compiled import dop853
from mecatrail.simulation.compiled.dop853 import layout as integrator_layout
from mecatrail.simulation.compiled.pointers import KernelFunctions, kernel_functions
from mecatrail.simulation.compiled.rows import check_rows, compile_checks, singular_rows
from mecatrail.simulation.compiled.startup import start_numba
from mecatrail.simulation.compiled.tableau import E3, E5, A, B

if TYPE_CHECKING:
    from mecatrail.model.geometry import Train

#: What a compiled kernel is produced by: the derivation, the generator, the integrator.
_SOURCES = (
    *DERIVATION, "simulation/compiled/dop853.py", "simulation/compiled/tableau.py",
    "simulation/compiled/twist.py", "simulation/compiled/loader.py",
)  # fmt: skip
#: From this many rows a run compiles the inlined module of a train (once per train and
#: machine): about 6 s CPU of compilation, against more time per trajectory on the generic
#: path -- 0-20 % for the unlifted kernels (0.5-4 us of 13-40 us), 2.2x for the reduced,
#: lifted kernel of the Figs. 8-10 problem (13-14 us against 6 us), whose right-hand side is
#: so small that the calls through pointers weigh as much as the arithmetic; large sweeps,
#: and their warm targets, then run on the fastest path.
INLINE_ROWS = 50_000
#: From this many rows a run of a train whose five kernel functions are not compiled yet
#: compiles them (a second or more) instead of running them taped (see
#: ``docs/performance.md`` for the cost of each).
TAPE_ROWS = 5_000
#: Environment variable forcing the path: ``1`` inlined, ``0`` generic, unset: by size.
INLINE_ENV = "MECATRAIL_INLINE"
#: The kind of the generated kernel modules (:mod:`mecatrail.core.store`).
KIND = "kernel"
_META = (
    "coordinates", "independent", "parameters", "hitched", "guarded", "lifted", "step_guard",
    "n_const", "active", "linear", "linear_const", "singular", "lengths", "roller_angles",
    "hitch_angles", "checks",
)  # fmt: skip
_MODULE = "mecatrail_kernel_"
_KEY = re.compile("[0-9a-f]{24}")
#: Default largest turn [rad] of a heading or hitch angle in one step (see the integrator),
#: for kernels that ask for the guard (:attr:`FastKernel.guard`).
DEFAULT_GUARD = 2.0


def train_key(
    train: Train, independent: Sequence[str] | None, reduce: bool = True, lift: bool = True
) -> str:
    """The cache key of the kernel of ``train`` (:func:`mecatrail.numeric.cache.key`)."""
    return _train_key(train, None if independent is None else tuple(independent), reduce, lift)


@lru_cache(maxsize=256)
def _train_key(train: Train, independent: tuple[str, ...] | None, reduce: bool, lift: bool) -> str:
    from mecatrail.numeric.cache import key

    kind = ("kernel" if reduce else "kernel-full") + ("" if lift else "-unlifted")
    return key(train, independent, _SOURCES, kind)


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
        The layout vector of :func:`mecatrail.simulation.compiled.dop853.layout`.
    path
        The generated module on disk.
    origin
        ``"generated"`` (SymPy ran in this process) or ``"cache"`` (read from disk).
    singular
        The parameter factors of :math:`G`'s denominators
        (:func:`~mecatrail.analysis.singular.singularities`), as text: a parameter set where
        one vanishes makes :math:`G` undefined everywhere.
    lengths
        Names of the length parameters (positive in every row).
    roller_angles
        ``(wheel, angle as text)`` of each roller angle that depends on parameters.
    hitch_angles
        Names of the hitch angles, front to rear.
    checks
        Source of ``checks(P)``: the parameter factors, their scales
        (:func:`~mecatrail.analysis.singular.factor_scale`) and the roller angles per row of
        parameters (:func:`mecatrail.numeric.kernel.checks_source`), so that a batch checks
        its rows without SymPy (:meth:`check_rows`).
    module
        The compiled module: ``simulate_rows`` and the rest of
        :mod:`mecatrail.simulation.compiled.dop853`, with the train's ``prepare``, ``rhs``,
        ``close``.
    guard
        The kernel's default step guard [rad]: :data:`DEFAULT_GUARD`, or 0 (none) for the
        reduced, lifted kernel (why: :mod:`mecatrail.numeric.kernel`).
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
    guard: float = DEFAULT_GUARD
    singular: tuple[str, ...] = ()
    lengths: tuple[str, ...] = ()
    roller_angles: tuple[tuple[str, str], ...] = ()
    hitch_angles: tuple[str, ...] = ()
    checks: str = "def checks(_P):\n    return []\n"

    @property
    def key(self) -> str:
        """The cache key the kernel was found or generated under."""
        return self.path.stem.removeprefix(_MODULE)

    def check_rows(self, p: np.ndarray) -> np.ndarray:
        """Check the parameter rows ``p`` (``(N, len(parameters))``): raises for a length
        that is not positive or a roller angle outside (-90 deg, 90 deg)
        (:func:`~mecatrail.simulation.compiled.rows.check_rows`); returns which rows make a
        parameter factor of :math:`G` vanish
        (:func:`~mecatrail.simulation.compiled.rows.singular_rows`)."""
        values = compile_checks(self.checks)(p)
        n = len(self.singular)
        check_rows(self.parameters, p, self.lengths, self.roller_angles, values[2 * n :])
        return singular_rows(values[:n], values[n : 2 * n], p.shape[0])


def _generate(
    train: Train, independent: Sequence[str] | None, reduce: bool, lift: bool, path: Path
) -> None:
    from mecatrail.analysis.kinematics import solve
    from mecatrail.analysis.singular import factor_scale, singularities
    from mecatrail.numeric.kernel import checks_source, generate_kernel
    from mecatrail.numeric.render import Tableau, module_source

    kinematics = solve(train, independent)
    kernel = generate_kernel(kinematics, reduce=reduce, lift=lift)
    parameter_factors = [f.expr for f in singularities(kinematics).parameter]
    angles = [(w.name, w.roller_angle) for w in train.wheels if not w.roller_angle.is_number]
    checks = checks_source(
        kinematics.constraints.parameter_symbols,
        [*parameter_factors, *(factor_scale(f) for f in parameter_factors)],
        [angle for _, angle in angles],
    )
    meta = {
        "coordinates": kernel.coordinates,
        "independent": kernel.independent,
        "parameters": kernel.parameters,
        "hitched": kernel.hitched,
        "guarded": kernel.guarded,
        "lifted": kernel.lifted,
        "step_guard": kernel.step_guard,
        "n_const": kernel.n_const,
        "active": kernel.active,
        "linear": kernel.linear,
        "linear_const": kernel.linear_const,
        "singular": [str(f) for f in parameter_factors],
        "lengths": [p.name for p in train.parameters if p.unit == "m"],
        "roller_angles": [[name, str(angle)] for name, angle in angles],
        "hitch_angles": [h.angle for h in train.hitches],
        "checks": checks,
    }
    header = f"# the compiled kernel of train {train.name!r} (mecatrail.numeric.kernel)\n"
    template = (Path(__file__).parent / "dop853.py").read_text(encoding="utf-8")
    tableau = Tableau(A.tolist(), B.tolist(), E5.tolist(), E3.tolist())
    store.write(path, KIND, meta, module_source(kernel, template, header, tableau))


def _read_meta(path: Path) -> dict[str, Any] | None:
    found = store.read(path, KIND, _META)
    return None if found is None else found.meta


def load_kernel(
    train: Train,
    independent: Sequence[str] | None = None,
    *,
    reduce: bool = True,
    lift: bool = True,
) -> FastKernel:
    """The compiled kernel of ``train`` for the independent velocities ``independent``.

    ``reduce``: integrate only the coordinates the integrals leave free (default); ``False``:
    the full integration (see :mod:`mecatrail.numeric.kernel`). ``lift``: integrate the
    cosines and sines the right-hand side uses (default); ``False``: evaluate them. Memoized
    in the process; across processes, the generated module and numba's machine code come from
    the cache directory.
    """
    key = train_key(train, independent, reduce, lift)
    kernel = _LOADED.get(key)
    if kernel is None:
        with _LOCK:  # one thread generates and imports a module; the others wait for it
            kernel = _LOADED.get(key)
            if kernel is None:
                kernel = _LOADED[key] = _load(train, independent, reduce, lift, key)
    return kernel


_LOADED: dict[str, FastKernel] = {}
_LOCK = threading.RLock()


def _load(
    train: Train, independent: Sequence[str] | None, reduce: bool, lift: bool, key: str
) -> FastKernel:
    path = kernel_path(key)
    origin = "cache"
    if _read_meta(path) is None:
        _generate(train, independent, reduce, lift, path)
        origin = "generated"
    try:
        kernel = _from_file(path, origin)
    except _DAMAGED:  # a module with a good header and a damaged body: made again
        sys.modules.pop(path.stem, None)
        _generate(train, independent, reduce, lift, path)
        kernel = _from_file(path, "generated")
    if kernel is None:  # pragma: no cover - we just wrote it
        raise OSError(f"kernel cache: could not read back {path}")
    return kernel


_DAMAGED = store.DAMAGED


def kernel_path(key: str) -> Path:
    """Where the generated module with cache key ``key`` lives."""
    return cache.cache_dir() / "kernels" / f"{_MODULE}{key}.py"


def kernel_sources() -> str:
    """The digest of everything a kernel module is produced by and runs with (the sources
    of :data:`_SOURCES`, SymPy's, NumPy's and numba's versions): a module generated where
    it differs may not run here (:func:`cached_kernel`)."""
    return cache.source_digest(_SOURCES)


def cached_kernel(key: str, text: str | None = None, sources: str = "") -> FastKernel | None:
    """The kernel with cache key ``key`` (:func:`train_key`) from the cache directory alone,
    without the train (no SymPy), or ``None`` if it is not there (or cannot be read).

    ``text``: the generated module (the content of :attr:`FastKernel.path`), written first
    where it is missing, e.g. on a cluster worker with a cache of its own; ``sources``: the
    :func:`kernel_sources` of the process that generated it, required with ``text`` and
    equal to this process's (the module imports this installation's integrator). A damaged
    module gives ``None`` (:func:`load_kernel` makes it again). Memoized like
    :func:`load_kernel`.

    Raises
    ------
    MecatrailError
        For a ``key`` that is not a cache key, a ``text`` that is not a generated kernel, a
        ``text`` without ``sources``, or a ``text`` from another mecatrail (``sources``
        differ).
    """
    kernel = _LOADED.get(key)
    if kernel is not None:
        return kernel
    if not _KEY.fullmatch(key):
        raise MecatrailError(
            f"kernel key: {key!r} is not a cache key", field="kernel", value=key,
            allowed="24 hexadecimal digits",
        )  # fmt: skip
    with _LOCK:
        kernel = _LOADED.get(key)
        if kernel is not None:
            return kernel
        path = kernel_path(key)
        if text is not None and _read_meta(path) is None:
            if store.parse(text, KIND, _META) is None:
                raise MecatrailError(
                    "kernel text: not a generated mecatrail kernel", field="kernel", value=key,
                    allowed="the text of a module mecatrail generated",
                )  # fmt: skip
            if not sources:
                raise MecatrailError(
                    f"kernel {key}: text without the digest of its sources", field="sources",
                    value=sources, allowed="kernel_sources() of the generating process",
                )  # fmt: skip
            if sources != kernel_sources():
                raise MecatrailError(
                    f"kernel {key}: generated by another mecatrail (sources {sources[:12]!r}, "
                    f"here {kernel_sources()[:12]!r}); install the same version everywhere",
                    field="kernel", value=key, allowed="the same mecatrail on every worker",
                )  # fmt: skip
            cache.write_atomic(path, text.encode())
        try:
            kernel = _from_file(path, "cache")
        except _DAMAGED:  # a damaged file: load_kernel makes it again from the train
            sys.modules.pop(path.stem, None)
            return None
        if kernel is not None:
            _LOADED[key] = kernel
        return kernel


def _from_file(path: Path, origin: str) -> FastKernel | None:
    meta = _read_meta(path)
    if meta is None:
        return None
    module = store.load(path, path.stem)
    guarded = [meta["coordinates"].index(g) for g in meta["guarded"]]
    lay = integrator_layout(
        meta["n_const"],
        list(meta["active"]),
        list(meta["linear"]),
        list(meta["linear_const"]),
        [meta["active"].index(g) for g in guarded],
        [meta["active"].index(meta["coordinates"].index(s)) for s in meta.get("lifted", [])],
    )
    return FastKernel(
        coordinates=tuple(meta["coordinates"]),
        independent=tuple(meta["independent"]),
        parameters=tuple(meta["parameters"]),
        hitched=tuple(meta["hitched"]),
        guarded=tuple(meta["guarded"]),
        layout=lay,
        guard=DEFAULT_GUARD if meta.get("step_guard", True) else 0.0,
        path=path,
        origin=origin,
        module=module,
        singular=tuple(meta["singular"]),
        lengths=tuple(meta["lengths"]),
        roller_angles=tuple((wheel, angle) for wheel, angle in meta["roller_angles"]),
        hitch_angles=tuple(meta["hitch_angles"]),
        checks=meta["checks"],
    )


def _marker(kernel: FastKernel) -> Path:
    return kernel.path.with_suffix(".inlined")


def kernel_pointers(kernel: FastKernel) -> KernelFunctions:
    """The kernel functions of ``kernel`` as first-class function pointers (compiled or
    loaded from numba's cache once per process)."""
    found = _POINTERS.get(kernel.path)
    if found is None:
        found = _POINTERS[kernel.path] = kernel_functions(kernel.module)
        _mark(_compiled_marker(kernel))
    return found


_POINTERS: dict[Path, KernelFunctions] = {}


def _compiled_marker(kernel: FastKernel) -> Path:
    return kernel.path.with_suffix(".compiled")


def choose_tape(kernel: FastKernel, rows: int) -> bool:
    """Whether a run of ``rows`` rows that does not take the inlined module runs the kernel
    taped: when its functions are not compiled on this machine yet and ``rows <
    TAPE_ROWS`` (see the module docstring)."""
    return rows < TAPE_ROWS and not _compiled_marker(kernel).exists()


def choose_inline(kernel: FastKernel, rows: int, inline: bool | None = None) -> bool:
    """Whether a run of ``rows`` rows takes the inlined module (see the module docstring).

    ``inline`` ``True``/``False`` decides; ``None``: the environment variable
    :data:`INLINE_ENV` if set, else inlined when compiled already or ``rows >= INLINE_ROWS``.
    """
    if inline is not None:
        return inline
    forced = os.environ.get(INLINE_ENV, "").strip()
    if forced:
        if forced not in ("0", "1"):
            raise MecatrailError(
                f"{INLINE_ENV}={forced!r}: set it to 1 (inlined integrator), 0 (generic) "
                "or leave it unset (chosen by size)",
                field=INLINE_ENV,
                value=forced,
                allowed="1 (inlined), 0 (generic) or unset (by size)",
            )
        return forced == "1"
    return rows >= INLINE_ROWS or _marker(kernel).exists()


def rows_function(kernel: FastKernel, inline: bool, taped: bool = False) -> Callable[..., None]:
    """``simulate_rows(lay, q0, p, u, ...)`` of the chosen path (the generic one with the
    train's function pointers or, ``taped``, its tape bound; see the module docstring).
    The taped function gives each call a register file of its own (one call per thread)."""
    start_numba()
    if inline:
        run: Callable[..., None] = kernel.module.simulate_rows
        return run
    if taped:  # imported here: a warm run of a compiled kernel never needs them
        from mecatrail.simulation.compiled import dop853_taped
        from mecatrail.simulation.compiled.taped import kernel_tape

        programs = kernel_tape(kernel)
        if programs is not None:  # else (a kernel that does not tape) the compiled functions
            found = programs

            def taped_rows(*args: object) -> None:
                dop853_taped.simulate_rows(found.for_thread(), *args)

            return taped_rows
    functions = kernel_pointers(kernel)

    def generic(*args: object) -> None:
        dop853.simulate_rows(functions, *args)

    return generic


def mark_inlined(kernel: FastKernel) -> None:
    """Record that the inlined module of ``kernel`` is compiled (numba cached it)."""
    _mark(_marker(kernel))


def _mark(marker: Path) -> None:
    """Write the marker file ``marker`` beside a generated module, once."""
    if not marker.exists():
        cache.write_atomic(marker, b"compiled by numba; numba's cache is beside this file\n")


def precompile() -> None:
    """Compile the generic and the taped integrator now (or load them from numba's cache),
    e.g. once after installing, so that even the first train on a machine starts in seconds.

    Runs a body at rest through :func:`mecatrail.simulation.compiled.dop853.simulate_rows` (the
    template's stand-in kernel) and :func:`mecatrail.simulation.compiled.dop853_taped.simulate_rows`
    (the same as programs) with the argument types of every run.
    """
    from mecatrail.numeric.tape import STORE, Program
    from mecatrail.simulation.compiled import dop853_taped
    from mecatrail.simulation.compiled.tapevm import NAMES, Tape

    at_rest = Program("rhs", np.array([[STORE, 2, 0, 0]], dtype=np.int64), np.zeros(1), 1)
    nothing = Program("", np.zeros((0, 4), dtype=np.int64), np.zeros(0), 0)
    taped = Tape.of({name: at_rest if name == "rhs" else nothing for name in NAMES})
    for module, kern in ((dop853, kernel_functions(dop853)), (dop853_taped, taped)):
        lay = integrator_layout(1, [0], [], [], [])
        rows = np.zeros((1, 1))
        info = np.zeros((1, 3), dtype=np.int64)
        module.simulate_rows(
            kern, lay, rows.copy(), rows.copy(), rows.copy(), 1.0, np.zeros(0), 1e-10, 1e-12,
            2.0, 100, np.empty((1, 0, 1)), np.empty((1, 1)), info, 0, 1,
        )  # fmt: skip
        if info[0, 0] != 0:  # pragma: no cover - a body at rest cannot fail
            raise RuntimeError(f"precompile: {module.__name__} returned status {info[0, 0]}")
