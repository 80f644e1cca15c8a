r"""Replays on the tape interpreter: nothing compiled per train.

A train's odometry module (:mod:`mecatrail.estimation.compiled`) holds its right-hand side
and the Runge-Kutta loop, which numba compiles on the train's first replay on a machine
(seconds for ten carts, most of a first ``odometry``). As ``simulate`` does for a new train
(:mod:`mecatrail.simulation.compiled.paths`), a replay runs instead on one loop shared by
every train: the loop of :data:`mecatrail.estimation.compiled._RK4` with its call
``rhs(y, ui, p, k[s])`` handed to the interpreter
(:func:`mecatrail.simulation.compiled.tapevm.run`), which runs the train's ``rhs`` as a
program (:mod:`mecatrail.numeric.tape`) read from the same module. The program performs the
source's floating-point operations one by one in the source's order, so a taped replay
gives the compiled replay's poses (a test compares them).

The shared loop is written by :func:`mecatrail.core.store.write` to
``<cache>/integrators/mecatrail_rk4_taped_<key>.py`` (beside the shared integrators of
``simulate``) and compiled by numba once per
installation, its machine code cached beside it; the key covers every file it is rendered
from or imports (:data:`SOURCES`) and the library versions.

``"auto"`` (:func:`choose`) replays taped unless the train's own loop is compiled on this
machine already (a marker beside its module says so) or the replay has at least
:data:`COMPILED_STEPS` steps (a taped step costs about nine times a compiled one).
"""

from __future__ import annotations

import ast
import sys
import threading
from pathlib import Path
from types import ModuleType
from typing import NamedTuple

import numpy as np

from mecatrail.core import cache, store
from mecatrail.core.errors import check_choice
from mecatrail.numeric.tape import TapeError, tape

#: What the shared loop is rendered from or imports (the key's sources).
SOURCES = (
    "estimation/compiled.py", "estimation/taped.py", "simulation/compiled/tapevm.py",
    "simulation/compiled/twist.py", "numeric/tape.py",
)  # fmt: skip
KIND = "odometry_loop"
#: From this many Runge-Kutta steps (samples times substeps) ``"auto"`` compiles the train's
#: own loop (once per train and machine) instead of replaying taped: for ten carts a taped
#: step costs 6 us, a compiled one 0.65 us, compiling them 4 s.
COMPILED_STEPS = 200_000
#: The replay paths.
PATHS = ("auto", "taped", "compiled")


class RhsTape(NamedTuple):
    """A train's replay ``rhs(q, u, p, out)`` as a program: rows, constants, the span of
    both (as :class:`~mecatrail.simulation.compiled.tapevm.Tape` packs them) and a register
    file."""

    code: np.ndarray
    consts: np.ndarray
    span: np.ndarray
    registers: np.ndarray


def render(template: str) -> str:
    """The shared loop: ``template`` (the compiled loop) with the train's ``rhs`` run by the
    interpreter. Raises ``ValueError`` if the template no longer has the call it replaces."""
    head, call = "def rk4(q0, u, dt, p, sub):", "rhs(y, ui, p, k[s])"
    if template.count(head) != 1 or template.count(call) != 1:
        raise ValueError("odometry: the Runge-Kutta template changed; update estimation/taped")
    body = template.replace(head, "def rk4(code, consts, span, r, q0, u, dt, p, sub):")
    body = body.replace(call, "run(code, consts, span, r, y, ui, p, k[s], 0.0)")
    return (
        "# the taped odometry loop, rendered from mecatrail.estimation.compiled\n"
        "import numpy as np\nfrom numba import njit\n\n"
        "from mecatrail.simulation.compiled.tapevm import run\n" + body
    )


def loop_path() -> Path:
    """Where the shared loop lives in the cache directory."""
    key = cache.digest_key({"loop": "taped"}, SOURCES, KIND)
    return cache.cache_dir() / "integrators" / f"mecatrail_rk4_taped_{key}.py"


def shared_loop() -> ModuleType:
    """The shared loop's module, rendered into the cache directory where missing or damaged
    and imported from there (memoized per process by its path)."""
    from mecatrail.estimation.compiled import _RK4

    path = loop_path()
    with _LOCK:
        module = _LOADED.get(path)
        if module is None:
            if store.read(path, KIND, ("loop",)) is None:
                store.write(path, KIND, {"loop": "taped"}, render(_RK4))
            try:
                module = store.load(path, path.stem)
            except store.DAMAGED:  # a body that matches its digest but does not import
                sys.modules.pop(path.stem, None)
                store.write(path, KIND, {"loop": "taped"}, render(_RK4))
                module = store.load(path, path.stem)
            _LOADED[path] = module
    return module


_LOADED: dict[Path, ModuleType] = {}
_LOCK = threading.RLock()


def rhs_tape(module: Path, sizes: dict[str, int]) -> RhsTape | None:
    """The ``rhs`` of the odometry module at ``module`` as a program, ``None`` if it cannot
    be taped or an element it reads or writes lies outside its array (``sizes``: the
    length of ``q``, ``u``, ``p`` and ``out``); then the replay is compiled. Memoized."""
    from mecatrail.simulation.compiled.taped import _in_bounds

    if module not in _TAPES:
        arrays = ("q", "u", "p", "out")
        try:
            program = tape(ast.parse(module.read_text(encoding="utf-8")), "rhs", arrays)
        except (TapeError, SyntaxError, ValueError, OSError):
            _TAPES[module] = None
        else:
            fits = _in_bounds(program, arrays, sizes)
            span = np.array([0, len(program.code), 0, len(program.consts)], dtype=np.int64)
            code = np.ascontiguousarray(program.code.reshape(-1, 4), dtype=np.int64)
            registers = np.zeros(program.registers + 1)  # + the scalar slot
            found = RhsTape(code, program.consts.astype(np.float64), span, registers)
            _TAPES[module] = found if fits else None
    return _TAPES[module]


_TAPES: dict[Path, RhsTape | None] = {}


def marker(module: Path) -> Path:
    """The file beside an odometry module saying that its own loop is compiled."""
    return module.with_suffix(".compiled")


def choose(module: Path, steps: int, path: str = "auto") -> str:
    """``"taped"`` or ``"compiled"`` for a replay of ``steps`` steps (module docstring)."""
    if path != "auto":
        check_choice("path", path, PATHS)
        return path
    if steps >= COMPILED_STEPS or marker(module).exists():
        return "compiled"
    return "taped"


def integrate(
    program: RhsTape, q0: np.ndarray, u: np.ndarray, dt: np.ndarray, p: np.ndarray, sub: int
) -> np.ndarray:
    """The replay of :meth:`~mecatrail.estimation.compiled.OdometryCode.integrate` on the
    shared loop (``p`` copied: the interpreter may write any of its arrays, so numba types
    them writable)."""
    code, consts, span, registers = program
    found: np.ndarray = shared_loop().rk4(
        code, consts, span, registers, q0, u, dt, np.array(p), sub
    )
    return found


def precompile() -> None:
    """Compile the shared loop now (or load it from numba's cache), e.g. once after
    installing beside :func:`mecatrail.simulation.compiled.paths.precompile`: a program that
    does nothing, with the argument types of every replay."""
    nothing = RhsTape(
        np.zeros((0, 4), dtype=np.int64), np.zeros(0), np.zeros(4, dtype=np.int64), np.zeros(1)
    )
    integrate(nothing, np.zeros(1), np.zeros((1, 1)), np.ones(1), np.zeros(1), 1)
