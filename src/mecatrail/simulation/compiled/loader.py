"""Build, cache and load the compiled kernel module of a train.

The first use of a train on a machine derives ``G(q)`` with SymPy, generates the kernel
module (:mod:`mecatrail.numeric.kernel`: the integrator template with the train's kinematics
inserted) and writes it to the cache directory; numba compiles it on first call and caches
the machine code beside it (``cache=True``). Later processes find the module by a hash of
the key of :mod:`mecatrail.numeric.cache` (the train's structure, the source of every
module that produced the kernel, SymPy's, NumPy's and numba's versions) and skip both SymPy
and compilation. Parameter values do not enter the key: the kernel takes them as an array.

The kernel runs on one of three paths (:mod:`mecatrail.simulation.compiled.paths`): taped
(its functions as programs of a shared interpreter), linked (its functions compiled and
called through pointers by a shared integrator) or inlined (the generated module's own
integrator, the train's kinematics inlined into it).
"""

from __future__ import annotations

import re
import sys
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from mecatrail.core import cache, store
from mecatrail.core.cache import DERIVATION
from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.compiled.arguments import TEMPLATE_SOURCES
from mecatrail.simulation.compiled.arguments import layout as integrator_layout
from mecatrail.simulation.compiled.rows import check_rows, compile_checks, singular_rows
from mecatrail.simulation.compiled.tableau import E3, E5, A, B

if TYPE_CHECKING:
    from mecatrail.model.geometry import Train

#: What a compiled kernel is produced by: the derivation, the generator, the integrator.
_SOURCES = (*DERIVATION, *TEMPLATE_SOURCES, "simulation/compiled/loader.py")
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
        The layout vector of :func:`mecatrail.simulation.compiled.arguments.layout`.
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
        The generated module: the integrator template
        (:mod:`mecatrail.simulation.compiled.dop853`) with the train's kernel inlined, its
        ``simulate_rows`` the inlined path, its kernel functions those the linked path
        compiles.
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
    from mecatrail.analysis.chain.factors import singularities_of
    from mecatrail.analysis.kinematics import solve
    from mecatrail.analysis.singular import factor_scale
    from mecatrail.numeric.kernel import checks_source, generate_kernel
    from mecatrail.numeric.render import Tableau, module_source

    kinematics = solve(train, independent)
    if kinematics.chain is not None:  # a long train: O(N) statements from its links
        from mecatrail.numeric.chainkernel import generate_chain_kernel

        kernel = generate_chain_kernel(kinematics, reduce=reduce, lift=lift)
    else:
        kernel = generate_kernel(kinematics, reduce=reduce, lift=lift)
    parameter_factors = [f.expr for f in singularities_of(kinematics).parameter]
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
