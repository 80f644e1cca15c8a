r"""What odometry needs from a train's derivation, generated once per train and machine and
kept in the cache directory, so that a replay in a new process derives nothing and compiles
nothing.

A replay needs, from the geometry:

* each body's wheel rows :math:`a_i\cdot\nu + c_i\,\dot\varphi_i = 0`
  (:mod:`mecatrail.analysis.body`), at the train's parameter values;
* the hitch closure (eq. 23): each trailer's position from the other coordinates
  (:attr:`~mecatrail.constraints.derive.Constraints.hitched_positions`);
* for trailers without logged hitch angles, :math:`\dot q = G(q)\,u` with the lead body's
  velocities as :math:`u` (:func:`~mecatrail.estimation.trailers.lead_inputs`; for a long
  train printed from its chain, :func:`~mecatrail.numeric.chainsource.generate_chain_source`:
  each cart's link from the twist in front, :math:`O(N)` statements), integrated
  over each sample interval by the classical Runge-Kutta scheme (fourth order):

  .. math:: k_1 = f(q),\ k_2 = f(q + \tfrac h2 k_1),\ k_3 = f(q + \tfrac h2 k_2),\
            k_4 = f(q + h k_3),\quad q \leftarrow q + \tfrac h6 (k_1 + 2k_2 + 2k_3 + k_4).

The first replay of a train on a machine derives them with SymPy and writes one Python
module, ``odometry/mecatrail_odometry_<key>.py`` in the cache directory
through the one store of generated modules (:mod:`mecatrail.core.store`), as the
simulation does with its kernels: a header of JSON with the names and the printed
wheel rows and closure (plain Python in the printer's ``math`` names, run with NumPy's
functions, :data:`mecatrail.simulation.compiled.rows.NUMPY_NAMES`; the closure over whole
columns),
then the right-hand side and the Runge-Kutta loop, compiled by numba with ``cache=True``,
which keeps their machine code beside the module, for long replays; a short one of a
train whose loop is not compiled yet runs the same ``rhs`` on the tape interpreter
instead (:mod:`mecatrail.estimation.taped`: nothing compiled for the train, the same
poses). A later process reads the module and numba's cache: no derivation, no
compilation. The key (:func:`mecatrail.numeric.cache.key`)
covers the train's structure (not its parameter values: the functions take them as an
array), the choice of independent velocities, the source of the derivation and of this
generator, and SymPy's, NumPy's and numba's versions; a damaged module is made again.
"""

from __future__ import annotations

import math
import sys
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import sympy as sp

from mecatrail.analysis.body import BodyMap, BodyRows
from mecatrail.core import cache, store
from mecatrail.core.cache import DERIVATION
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.mathnames import MATH_NAMES
from mecatrail.model.geometry import Train
from mecatrail.simulation.compiled.rows import NUMPY_NAMES
from mecatrail.simulation.compiled.startup import start_numba

#: What the module is produced by: the derivation, the printer, this generator.
_SOURCES = (*DERIVATION, "estimation/compiled.py", "estimation/trailers.py")
#: The kind of the generated modules (:mod:`mecatrail.core.store`).
KIND = "odometry"
_META = ("coordinates", "parameters", "hitched", "independent", "lead_error", "bodies", "close")
_MODULE = "mecatrail_odometry_"
_HOLONOMIC_TOL = 1e-9
_DAMAGED = store.DAMAGED

#: The Runge-Kutta loop (the module docstring's scheme), ``sub`` steps per interval. The four
#: stages run in one loop, so ``rhs`` has one call site: compiled (and inlined) once, not four
#: times (a long train's ``rhs`` is the bulk of the compile time).
_RK4 = '''
@njit(cache=True, error_model="numpy")
def rk4(q0, u, dt, p, sub):
    n = q0.size
    out = np.empty((u.shape[0] + 1, n))
    q, y = q0.copy(), np.empty(n)
    out[0] = q
    k = np.zeros((4, n))
    for i in range(u.shape[0]):
        h = dt[i] / sub
        ui = u[i]
        for _ in range(sub):
            for s in range(4):
                if s == 0:
                    for j in range(n):
                        y[j] = q[j]
                else:
                    a = h if s == 3 else 0.5 * h
                    for j in range(n):
                        y[j] = q[j] + a * k[s - 1, j]
                rhs(y, ui, p, k[s])
            for j in range(n):
                q[j] += (h / 6.0) * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
        out[i + 1] = q
    return out
'''


@dataclass(frozen=True, eq=False)
class OdometryCode:
    """The numeric odometry of one train at its parameter values, from the cached module.

    Attributes
    ----------
    train
        The train.
    coordinates, parameters
        Names in the order of the arrays ``q`` and ``p``.
    hitched
        The trailer positions the hitch closure gives, in order.
    independent
        The lead body's velocities :math:`u` of the trailers' integration; empty where the
        lead body does not determine the motion (:attr:`lead_error` says why).
    lead_error
        Why the trailers cannot be integrated from the lead body, else ``""``.
    bodies
        Each body's numeric wheel rows (:class:`~mecatrail.analysis.body.BodyMap`).
    lengths
        ``(b_front, b_rear)`` of each hitch, front to back [m].
    p
        The parameter values.
    path
        The generated module.
    origin
        ``"generated"`` (derived in this process) or ``"cache"`` (read from disk).
    """

    train: Train
    coordinates: tuple[str, ...]
    parameters: tuple[str, ...]
    hitched: tuple[str, ...]
    independent: tuple[str, ...]
    lead_error: str
    bodies: tuple[BodyMap, ...]
    lengths: tuple[tuple[float, float], ...]
    p: np.ndarray
    path: Path
    origin: str
    _close: Callable[..., None]
    _module: ModuleType

    def positions(self, q: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The trailers' positions (eq. 23) from the other coordinates ``q`` (by name, arrays
        of one shape; those the closure does not read may be left out)."""
        shape = np.shape(next(iter(q.values())))
        columns = np.zeros((len(self.coordinates), *shape))
        for j, name in enumerate(self.coordinates):
            if name in q and name not in self.hitched:
                columns[j] = q[name]
        out = np.zeros((len(self.hitched), *shape))
        self._close(columns, self.p, out)
        return dict(zip(self.hitched, out, strict=True))

    def initial_state(self, values: Mapping[str, float]) -> np.ndarray:
        """The full coordinate vector from the values given, as
        :func:`~mecatrail.simulation.initial.initial_state` makes it: 0 where not given,
        trailer positions from the hitch closure (a given one must agree to 1e-9 m).

        Raises
        ------
        MecatrailError
            For an unknown name, a value that is not finite, or a trailer position that
            breaks the hitch closure.
        """
        for name, value in values.items():
            if name not in self.coordinates:
                if name in self.train.derived_angles:
                    angles = ", ".join(h.angle for h in self.train.hitches)
                    raise MecatrailError(
                        f"initial value: {name!r} is a trailer heading, not a coordinate; give "
                        f"the hitch angle instead ({angles})"
                    )
                raise unknown_name("initial value", name, self.coordinates)
            if not math.isfinite(float(value)):
                raise MecatrailError(f"initial value {name}: {float(value)!r} is not finite")
        q = np.array([float(values.get(n, 0.0)) for n in self.coordinates])
        free = {n: np.array(x) for n, x in zip(self.coordinates, q, strict=True)}
        closed = self.positions({n: x for n, x in free.items() if n not in self.hitched})
        for name, position in closed.items():
            x = float(position)
            if name in values and abs(float(values[name]) - x) > _HOLONOMIC_TOL:
                raise MecatrailError(
                    f"initial value {name}: {float(values[name])!r} breaks the hitch closure "
                    f"(eq. 23), which gives {name} = {x!r}; leave it out or give that value"
                )
            q[self.coordinates.index(name)] = x
        return q

    def integrate(
        self, q0: np.ndarray, u: np.ndarray, dt: np.ndarray, substeps: int = 1,
        path: str = "auto",
    ) -> np.ndarray:  # fmt: skip
        """Coordinates ``(N + 1, n)`` from ``q0`` under the lead body's velocities ``u``
        ``(N, m)``, each held over its interval ``dt`` ``(N,)`` (the module docstring's
        scheme, ``substeps`` steps per interval). ``path``: ``"taped"`` (the shared loop
        runs ``rhs`` on the interpreter, nothing compiled for the train), ``"compiled"``
        (the module's own loop) or ``"auto"`` (:func:`mecatrail.estimation.taped.choose`:
        taped for a short replay of a train not compiled yet); the same poses."""
        from mecatrail.estimation import taped

        if self.lead_error:
            raise MecatrailError(self.lead_error, field="independent", value=self.independent)
        start_numba()
        q0, u, dt = (np.ascontiguousarray(a, dtype=float) for a in (q0, u, dt))
        chosen = taped.choose(self.path, len(dt) * int(substeps), path)
        if chosen == "taped":
            sizes = {"q": len(self.coordinates), "u": len(self.independent),
                     "p": len(self.parameters), "out": len(self.coordinates)}  # fmt: skip
            program = taped.rhs_tape(self.path, sizes)
            if program is not None:
                return taped.integrate(program, q0, u, dt, self.p, int(substeps))
        found: np.ndarray = self._module.rk4(q0, u, dt, self.p, int(substeps))
        taped.marker(self.path).touch()
        return found


def odometry_code(train: Train, independent: Sequence[str] | None = None) -> OdometryCode:
    """The :class:`OdometryCode` of ``train``, preferring the independent velocities
    ``independent`` (a scenario's choice) where they are the lead body's (memoized; from the
    cache directory when there, else derived and written there)."""
    from mecatrail.estimation.trailers import lead_choice

    return _code(train, lead_choice(train, independent))


@lru_cache(maxsize=32)
def _code(train: Train, independent: tuple[str, ...] | None) -> OdometryCode:
    from mecatrail.numeric.cache import key

    found = _load(train, independent, key(train, independent, _SOURCES, "odometry"))
    module, meta, close, origin = found
    values = train.parameter_values
    p = np.array([values[name] for name in meta["parameters"]], dtype=float)
    p.setflags(write=False)
    bodies = tuple(
        _body_map(train, k, body, p, meta["parameters"]) for k, body in enumerate(meta["bodies"])
    )
    hitch_lengths = np.zeros(2 * len(train.hitches))
    _run(meta["lengths"], "lengths")(p, hitch_lengths)
    return OdometryCode(
        train=train,
        coordinates=tuple(meta["coordinates"]),
        parameters=tuple(meta["parameters"]),
        hitched=tuple(meta["hitched"]),
        independent=tuple(meta["independent"]),
        lead_error=meta["lead_error"],
        bodies=bodies,
        lengths=tuple(zip(hitch_lengths[::2].tolist(), hitch_lengths[1::2].tolist(), strict=True)),
        p=p,
        path=Path(module.__file__ or ""),
        origin=origin,
        _close=close,
        _module=module,
    )


def _body_map(
    train: Train, k: int, body: dict[str, Any], p: np.ndarray, parameters: Sequence[str]
) -> BodyMap:
    """Body ``k``'s wheel rows at the parameter values ``p``, from their printed form (no
    SymPy): the numbers :func:`~mecatrail.analysis.body.body_map` gives; the rows
    (:class:`~mecatrail.analysis.body.BodyRows`) hold them as numbers too."""
    n = len(body["labels"])
    values = np.zeros(4 * n)
    _run(body["rows"], "rows")(p, values)
    a, c = values[: 3 * n].reshape(n, 3), values[3 * n :]
    a.setflags(write=False)
    c.setflags(write=False)
    rows = BodyRows(
        train, k, tuple(body["wheels"]), tuple(body["labels"]), sp.Matrix(a.tolist()),
        tuple(sp.Float(x) for x in c.tolist()), tuple(body["wheel_of_row"]),
    )  # fmt: skip
    return BodyMap(rows, a, c, np.array(rows.wheel_of_row, dtype=int))


def _run(source: str, name: str) -> Callable[..., None]:
    """Function ``name`` of printed ``source``, run with NumPy's functions."""
    namespace = dict(NUMPY_NAMES)
    exec(compile(source, f"<mecatrail odometry {name}>", "exec"), namespace)
    function: Callable[..., None] = namespace[name]
    return function


_LOADED: dict[str, tuple[ModuleType, dict[str, Any], Callable[..., None]]] = {}
_LOCK = threading.RLock()


def module_path(key: str) -> Path:
    """Where the generated module with cache key ``key`` lives."""
    return cache.cache_dir() / "odometry" / f"{_MODULE}{key}.py"


def _load(
    train: Train, independent: tuple[str, ...] | None, key: str
) -> tuple[ModuleType, dict[str, Any], Callable[..., None], str]:
    with _LOCK:
        found = _LOADED.get(key)
        if found is not None:
            return (*found, "cache")
        path = module_path(key)
        origin = "cache"
        if _read_meta(path) is None:
            _generate(train, independent, path)
            origin = "generated"
        try:
            module, meta, close = _from_file(path)
        except _DAMAGED:  # a good header and a damaged body: made again
            sys.modules.pop(path.stem, None)
            _generate(train, independent, path)
            module, meta, close = _from_file(path)
            origin = "generated"
        _LOADED[key] = (module, meta, close)
        return module, meta, close, origin


def _read_meta(path: Path) -> dict[str, Any] | None:
    found = store.read(path, KIND, _META)
    return None if found is None else found.meta


def _from_file(path: Path) -> tuple[ModuleType, dict[str, Any], Callable[..., None]]:
    meta = _read_meta(path)
    if meta is None:
        raise ValueError(f"odometry module {path}: no header")
    module = store.load(path, path.stem)
    if not meta["lead_error"] and not hasattr(module, "rk4"):
        raise ImportError(f"odometry module {path}: no integrator")
    close = _run(meta["close"], "close")
    for name in ("coordinates", "parameters", "hitched", "independent", "bodies"):
        if not isinstance(meta[name], list):
            raise TypeError(f"odometry module {path}: {name} is not a list")
    return module, meta, close


def _generate(train: Train, independent: tuple[str, ...] | None, path: Path) -> None:
    """Derive what a replay of ``train`` needs and write the module (module docstring)."""
    from mecatrail.analysis.body import body_rows
    from mecatrail.constraints.derive import derived
    from mecatrail.estimation.trailers import lead_inputs
    from mecatrail.numeric.chainsource import generate_chain_source
    from mecatrail.numeric.evaluate import generate_source
    from mecatrail.numeric.printer import function_source

    constraints = derived(train)
    hitched = constraints.hitched_positions
    arrays = {"q": constraints.coordinates, "p": constraints.parameter_symbols}
    bodies = []
    for k in range(len(train.bodies)):
        rows = body_rows(train, k)
        exprs = [*(rows.A[i, j] for i in range(rows.A.rows) for j in range(3)), *rows.c]
        bodies.append({
            "wheels": list(rows.wheels),
            "labels": list(rows.labels),
            "wheel_of_row": list(rows.wheel_of_row),
            "rows": function_source("rows", {"p": constraints.parameter_symbols}, exprs),
        })  # fmt: skip
    try:
        kinematics = lead_inputs(train, independent or ())
        lead_error, chosen = "", [str(s) for s in kinematics.independent]
    except MecatrailError as exc:
        kinematics, lead_error, chosen = None, str(exc), []
    meta = {
        "coordinates": [str(q) for q in constraints.coordinates],
        "parameters": [str(s) for s in constraints.parameter_symbols],
        "hitched": [str(q) for q in hitched],
        "independent": chosen,
        "lead_error": lead_error,
        "bodies": bodies,
        "close": function_source("close", arrays, list(hitched.values())),
        "lengths": function_source(
            "lengths", {"p": constraints.parameter_symbols},
            [e for h in train.hitches for e in (h.b_front, h.b_rear)],
        ),
    }  # fmt: skip
    text = (
        f"# the odometry of train {train.name!r} (mecatrail.estimation.compiled)\n"
        "import numpy as np\nfrom numba import njit\n\n"
        f"from math import {', '.join(MATH_NAMES)}\n\nAbs = abs\n\n"
    )
    if kinematics is not None:
        # a long train's G from its chain: O(N) statements, nothing expanded
        chain = kinematics.chain
        printed = generate_source(kinematics) if chain is None else generate_chain_source(chain)
        source = printed.replace(
            "\ndef ", '\n@njit(cache=True, error_model="numpy")\ndef '
        )
        text += '\n@njit(cache=True, error_model="numpy")\n' + source.lstrip("\n") + "\n" + _RK4
    store.write(path, KIND, meta, text)
