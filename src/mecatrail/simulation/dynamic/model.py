"""Generate, cache and load the numeric equations of motion of a train.

The first use of a train derives the equations with SymPy
(:func:`~mecatrail.dynamics.equations.derive_dynamics`), generates Python source
(:mod:`mecatrail.numeric.dynamics`, with ``G(q)`` from :mod:`mecatrail.numeric.evaluate`)
and writes it to the cache directory; the compiled kernel (the equations inserted into
:mod:`mecatrail.simulation.compiled.dop853`) is generated beside it on first use and compiled by
numba, which caches the machine code. The key is that of :mod:`mecatrail.numeric.cache`
(train structure, the source of every module that produced the file, library versions);
later processes skip SymPy and compilation.

A train of more than :data:`~mecatrail.core.limits.MAX_SYMBOLIC_CARTS` carts (up to
:data:`~mecatrail.core.limits.MAX_DYNAMIC_CARTS`) gets the per-link form instead
(:mod:`mecatrail.dynamics.perlink`, :mod:`mecatrail.numeric.chaindynamics`): the same
interface, the same equations, evaluated as numbers per state; cached the same way. It has
no compiled kernel (the ``"scipy"`` backend only).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core import store
from mecatrail.core.errors import MecatrailError
from mecatrail.core.limits import MAX_SYMBOLIC_CARTS, check_dynamic_carts
from mecatrail.model.geometry import Train
from mecatrail.numeric import cache
from mecatrail.numeric.cache import DERIVATION
from mecatrail.numeric.chaindynamics import ChainNumericDynamics, load_chain_dynamics
from mecatrail.numeric.dynamics import NumericDynamics
from mecatrail.numeric.evaluate import NumericKinematics
from mecatrail.numeric.printer import NAMESPACE
from mecatrail.simulation.compiled.arguments import TEMPLATE_SOURCES
from mecatrail.simulation.compiled.arguments import layout as integrator_layout
from mecatrail.simulation.compiled.loader import FastKernel

_SOURCES = (*DERIVATION, "dynamics", *TEMPLATE_SOURCES, "simulation/dynamic/model.py")
#: The kinds of the generated modules (:mod:`mecatrail.core.store`): the equations of motion
#: as Python, and their compiled kernel.
KIND, KERNEL_KIND, CHAIN_KIND = "dynamics", "dynamics_kernel", "chain_dynamics"
_META = (
    "coordinates", "independent", "parameters", "torques", "free_wheels", "hitched",
    "constraint_forces", "driven", "guarded", "kinematics_parameters",
)  # fmt: skip
#: Every metadata key the per-link form's file must hold (:func:`_load_chain` reads them
#: all; a file without one is made again).
_CHAIN_META = (
    "coordinates", "independent", "parameters", "torques", "selection", "driven", "wheels",
    "friction", "free_wheels", "hitched", "constraint_forces", "driven_names", "guarded",
)  # fmt: skip
_BODY_META = "# meta "


@dataclass(frozen=True, eq=False)
class DynamicModel:
    """The numeric equations of motion of one train and choice of independent velocities.

    Attributes
    ----------
    coordinates, independent, parameters, torques
        Names in the order of the arrays ``q``, ``u``, ``p`` (train parameters, then mass
        parameters) and ``tau``.
    free_wheels
        The trailers' wheels (not driven).
    hitched
        The trailer positions, which the hitch closure sets.
    constraint_forces
        Names of the multipliers of the derived constraint rows (``lambda_phi1`` ...).
    driven
        The wheel angles the torques drive.
    guarded
        Coordinates ``G(q)`` depends on (watched by the compiled integrator's step guard).
    numeric, kinematics
        The equations and ``G(q)`` as Python functions (the per-link form's for a train of
        more than :data:`~mecatrail.core.limits.MAX_SYMBOLIC_CARTS` carts).
    path
        The generated Python source on disk.
    """

    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    parameters: tuple[str, ...]
    torques: tuple[str, ...]
    free_wheels: tuple[str, ...]
    hitched: tuple[str, ...]
    constraint_forces: tuple[str, ...]
    driven: tuple[str, ...]
    guarded: tuple[str, ...]
    numeric: NumericDynamics | ChainNumericDynamics
    kinematics: NumericKinematics
    path: Path
    key: str
    _train: Train = field(repr=False)
    _independent: tuple[str, ...] | None = field(repr=False)

    @property
    def rates(self) -> tuple[str, ...]:
        """Names of the generalized velocities."""
        return tuple(name + "_dot" for name in self.coordinates)

    @staticmethod
    def torque_name(wheel: str) -> str:
        """The torque name of ``wheel`` (see :func:`mecatrail.dynamics.torque_name`)."""
        from mecatrail.dynamics.equations import torque_name

        return torque_name(wheel)

    def parameter_vector(self, train: Train, masses: Mapping[str, float]) -> np.ndarray:
        """``p``: the train's parameter values, then the mass parameters (checked; offsets
        and friction default to 0).

        Raises
        ------
        MecatrailError
            For a centre-of-mass offset ``xi_m<B>``, ``eta_m<B>`` other than 0: the numeric
            equations of motion (whole-train and per-link) put each body's centre of mass
            at its reference point, so an offset would be ignored -- a wrong answer that
            looks right. The symbolic ``derive_dynamics(..., offsets=True)`` keeps them.
        """
        from mecatrail.model.inertia import check_masses, offset_names

        values = dict(train.parameter_values) | check_masses(train, masses)
        for k in range(len(train.bodies)):
            for name in offset_names(train, k):
                if values[name] != 0.0 and name not in self.parameters:
                    raise MecatrailError(
                        f"mass parameter {name}: {values[name]:g} m; the numeric equations "
                        "of motion (simulate_dynamics, inverse_dynamics, 'mecatrail "
                        "dynamics', 'mecatrail torques') put each body's centre of mass at "
                        "its reference point and would ignore the offset; give 0 (offsets "
                        "are kept only by derive_dynamics(..., offsets=True))",
                        field=name,
                        value=values[name],
                        allowed="0",
                    )
        return np.array([values[name] for name in self.parameters], dtype=float)

    def kernel(self) -> FastKernel:
        """The compiled kernel (generated and compiled on first use, then cached)."""
        return self._kernel

    def _generate_kernel(self, path: Path) -> None:
        from mecatrail.dynamics.equations import derive_dynamics
        from mecatrail.numeric.dynamics import generate_kernel_block
        from mecatrail.numeric.render import insert_block

        dyn = derive_dynamics(self._train, self._independent)
        template = (Path(__file__).parent.parent / "compiled" / "dop853.py").read_text(
            encoding="utf-8"
        )
        header = f"# the dynamics kernel of train {self._train.name!r}\n"
        body = insert_block(generate_kernel_block(dyn), template, header)
        store.write(path, KERNEL_KIND, {"train": self._train.name}, body)

    @property
    def per_link(self) -> bool:
        """Whether the equations are the per-link form (a long train)."""
        return isinstance(self.numeric, ChainNumericDynamics)

    @cached_property
    def _kernel(self) -> FastKernel:
        if self.per_link:
            raise MecatrailError(
                f"backend 'compiled': train {self._train.name!r} has "
                f"{len(self._train.hitches)} carts; the compiled dynamics kernel is made for "
                f"trains of at most {MAX_SYMBOLIC_CARTS} carts; use backend 'scipy' (the "
                "per-link equations of motion)",
                field="backend",
                value="compiled",
                allowed=f"'scipy', or 'compiled' for at most {MAX_SYMBOLIC_CARTS} carts",
            )
        name = f"mecatrail_dynkernel_{self.key}"
        path = cache.cache_dir() / "kernels" / f"{name}.py"
        try:
            if store.read(path, KERNEL_KIND) is None:
                self._generate_kernel(path)
            module = store.load(path, name)
        except store.DAMAGED:  # a damaged body that still matches its digest: made again
            self._generate_kernel(path)
            module = store.load(path, name)
        n, m = len(self.coordinates), len(self.independent)
        guarded = [self.coordinates.index(g) for g in self.guarded]
        lay = integrator_layout(
            len(self.parameters) + len(self.torques), list(range(n + m)), [], [], guarded
        )
        return FastKernel(
            coordinates=self.coordinates + self.independent,
            independent=self.torques,
            parameters=self.parameters,
            hitched=(),
            guarded=self.guarded,
            layout=lay,
            path=path,
            origin="cache",
            module=module,
        )


_LOADED: dict[str, DynamicModel] = {}


def load_model(train: Train, independent: Sequence[str] | None = None) -> DynamicModel:
    """The numeric equations of motion of ``train`` (memoized; cached on disk); a train
    longer than :data:`~mecatrail.core.limits.MAX_DYNAMIC_CARTS` carts is refused."""
    check_dynamic_carts(len(train.hitches), train.name)
    chosen = None if independent is None else tuple(independent)
    per_link = len(train.hitches) > MAX_SYMBOLIC_CARTS
    key = _key(train, chosen, per_link)
    model = _LOADED.get(key)
    if model is None:
        load = _load_chain if per_link else _load
        model = _LOADED[key] = load(train, chosen, key)
    return model


@lru_cache(maxsize=256)
def _key(train: Train, independent: tuple[str, ...] | None, per_link: bool = False) -> str:
    return cache.key(train, independent, _SOURCES, CHAIN_KIND if per_link else "dynamics")


def _generate(train: Train, independent: tuple[str, ...] | None, path: Path) -> None:
    from mecatrail.dynamics.equations import derive_dynamics, wheel_coordinates
    from mecatrail.numeric.dynamics import constraint_names, generate_source
    from mecatrail.numeric.evaluate import generate_source as kinematics_source

    dyn = derive_dynamics(train, independent)
    kin = dyn.kinematics
    names = dyn.kinematics.constraints.parameter_symbols + dyn.masses
    meta = {
        "coordinates": [str(s) for s in kin.coordinates],
        "independent": [str(s) for s in kin.independent],
        "parameters": [str(s) for s in names],
        "torques": [str(s) for s in dyn.torques],
        "free_wheels": list(wheel_coordinates(train)[1]),
        "hitched": [str(s) for s in kin.constraints.hitched_positions],
        "constraint_forces": list(constraint_names(dyn)),
        "driven": list(dyn.driven),
        "guarded": [str(s) for s in kin.coordinates if kin.G.has(s)],
        "kinematics_parameters": [str(s) for s in kin.constraints.parameter_symbols],
    }
    body = (
        "# the equations of motion of a train (mecatrail.numeric.dynamics)\n"
        + generate_source(dyn).replace("def B(", "def B_matrix(")
        + "\n\n"
        + kinematics_source(kin)
    )
    store.write(path, KIND, meta, body)


def _read(path: Path) -> tuple[dict[str, Any], str] | None:
    found = store.read(path, KIND, _META)
    return None if found is None else (found.meta, found.text)


def _load(train: Train, independent: tuple[str, ...] | None, key: str) -> DynamicModel:
    path = cache.cache_dir() / "dynamics" / f"mecatrail_dynamics_{key}.py"
    found = _read(path)
    if found is None:
        _generate(train, independent, path)
        found = _read(path)
        if found is None:  # pragma: no cover - we just wrote it
            raise OSError(f"dynamics cache: could not read back {path}")
    meta, text = found
    namespace = dict(NAMESPACE)
    exec(compile(text, str(path), "exec"), namespace)
    namespace["B"] = namespace["B_matrix"]
    kin_namespace = dict(namespace)
    kinematics = NumericKinematics(
        coordinates=tuple(meta["coordinates"]),
        independent=tuple(meta["independent"]),
        parameters=tuple(meta["kinematics_parameters"]),
        source=text,
        _namespace=kin_namespace,
    )
    numeric = NumericDynamics(
        coordinates=tuple(meta["coordinates"]),
        independent=tuple(meta["independent"]),
        parameters=tuple(meta["parameters"]),
        torques=tuple(meta["torques"]),
        source=text,
        _namespace=namespace,
    )
    return DynamicModel(
        coordinates=tuple(meta["coordinates"]),
        independent=tuple(meta["independent"]),
        parameters=tuple(meta["parameters"]),
        torques=tuple(meta["torques"]),
        free_wheels=tuple(meta["free_wheels"]),
        hitched=tuple(meta["hitched"]),
        constraint_forces=tuple(meta["constraint_forces"]),
        driven=tuple(meta["driven"]),
        guarded=tuple(meta["guarded"]),
        numeric=numeric,
        kinematics=kinematics,
        path=path,
        key=key,
        _train=train,
        _independent=independent,
    )


def _generate_chain(train: Train, independent: tuple[str, ...] | None, path: Path) -> None:
    from mecatrail.analysis.chain import chain_of
    from mecatrail.analysis.kinematics import solve
    from mecatrail.dynamics.equations import wheel_coordinates
    from mecatrail.dynamics.perlink import derive_chain_dynamics
    from mecatrail.numeric.chaindynamics import chain_meta, generate_chain_dynamics
    from mecatrail.numeric.dynamics import row_names

    kin = solve(train, independent)
    chain = kin.chain or chain_of(kin.constraints, [str(s) for s in kin.independent])
    if chain is None:
        raise MecatrailError(
            f"dynamics: train {train.name!r} has {len(train.hitches)} carts and is not a "
            "chain driven from its lead body (an independent velocity of a trailer, or a "
            "constraint row that holds more than a body and the one in front); the equations "
            f"of motion of such a train are derived for at most {MAX_SYMBOLIC_CARTS} carts",
            field="train",
            value=len(train.hitches),
            allowed=f"a chain driven from its lead body, or at most {MAX_SYMBOLIC_CARTS} carts",
        )
    dyn = derive_chain_dynamics(chain)
    read = [e for block in dyn.program for _, e in block] + list(dyn.rates)
    meta = chain_meta(dyn) | {
        "free_wheels": list(wheel_coordinates(train)[1]),
        "hitched": [str(s) for s in kin.constraints.hitched_positions],
        "constraint_forces": list(row_names(kin.constraints)),
        "driven_names": list(dyn.driven),
        # the coordinates G depends on: those the program reads (kin.G, composed, is a
        # tree that grows with the carts; the program's expressions do not)
        "guarded": [str(s) for s in kin.coordinates if any(e.has(s) for e in read)],
    }
    # the metadata again inside the body, which the digest covers: a header changed after
    # writing (its values, not only its keys) is caught by :func:`_chain_meta_of`
    body = (
        "# the per-link equations of motion (mecatrail.numeric.chaindynamics)\n"
        f"{_BODY_META}{json.dumps(meta, sort_keys=True)}\n"
    )
    store.write(path, CHAIN_KIND, meta, body + generate_chain_dynamics(dyn))


def _chain_meta_of(found: store.Generated) -> dict[str, Any] | None:
    """The metadata of a per-link file if its header's equals the copy in its body (which
    the digest covers), else ``None``."""
    for line in found.text.splitlines()[2:4]:
        if line.startswith(_BODY_META):
            try:
                inner = json.loads(line[len(_BODY_META) :])
            except ValueError:
                return None
            return found.meta if inner == json.loads(json.dumps(found.meta)) else None
    return None


def _load_chain(train: Train, independent: tuple[str, ...] | None, key: str) -> DynamicModel:
    from mecatrail.analysis.kinematics import solve
    from mecatrail.numeric.evaluate import compiled

    path = cache.cache_dir() / "dynamics" / f"mecatrail_chain_dynamics_{key}.py"
    found = store.read(path, CHAIN_KIND, _CHAIN_META)
    numeric = None
    if found is not None:
        try:
            if _chain_meta_of(found) is not None:
                numeric = load_chain_dynamics(found.text, found.meta, train)
        except store.DAMAGED:  # a header whose values do not fit: made again, never used
            numeric = None
    if found is None or numeric is None:
        _generate_chain(train, independent, path)
        found = store.read(path, CHAIN_KIND, _CHAIN_META)
        if found is None:  # pragma: no cover - we just wrote it
            raise OSError(f"dynamics cache: could not read back {path}")
        numeric = load_chain_dynamics(found.text, found.meta, train)
    meta = found.meta
    return DynamicModel(
        coordinates=numeric.coordinates,
        independent=numeric.independent,
        parameters=numeric.parameters,
        torques=numeric.torques,
        free_wheels=tuple(meta["free_wheels"]),
        hitched=tuple(meta["hitched"]),
        constraint_forces=tuple(meta["constraint_forces"]),
        driven=tuple(meta["driven_names"]),
        guarded=tuple(meta["guarded"]),
        numeric=numeric,
        kinematics=compiled(solve(train, independent)),
        path=path,
        key=key,
        _train=train,
        _independent=independent,
    )
