"""A scenario as the compiled fast path sees it: :class:`Problem`, plain data without SymPy.

A batch or a sweep needs of a scenario only its compiled kernel (found by its cache key,
:func:`~mecatrail.simulation.compiled.loader.cached_kernel`) and the default values: parameters,
inputs, initial values, end time. :func:`problem` makes that from a scenario (deriving and
compiling the kernel on first use); :func:`remember` stores it under the identity of where
the scenario came from (a preset's name, a train file's bytes) and :func:`recall` finds it
again, so that a later process runs a sweep of the same source without SymPy and without
building the train (no ``model.geometry``).

The index key covers the identity and every source file of the package (path, size and
modification time, as Python's bytecode cache checks them) with the versions of SymPy,
NumPy and numba (:func:`~mecatrail.core.cache.source_stamp`): a change of a preset, the
train-file reader or anything that produced the kernel gives a new key, never a stale
problem.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

from mecatrail.core.cache import artefact_path, source_stamp, write_atomic
from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.compiled.loader import FastKernel, cached_kernel, load_kernel, train_key

if TYPE_CHECKING:
    from mecatrail.model.scenario import Scenario

#: The index's key covers every module of the package (``""``: the package root).
_EVERYTHING = ("",)
_KIND = "problems"


@dataclass(frozen=True)
class Problem:
    """What the compiled path needs of a scenario (see the module docstring); pickles small.

    Attributes
    ----------
    key
        Cache key of the kernel (:func:`~mecatrail.simulation.compiled.loader.train_key`).
    name
        The train's name, for messages.
    parameters, inputs, initial
        Default values ``(name, value)``: every parameter of the train; the scenario's
        inputs and initial values (other coordinates start at 0).
    t_end
        The scenario's end time [s].
    reduce, lift
        Which kernel (see :func:`~mecatrail.simulation.compiled.batch.simulate_batch`).
    train_text, scenario_text
        ``repr`` of the train's bodies, hitches and parameters, and of the scenario: what
        identifies a sweep on disk for resuming (:func:`mecatrail.io.progress.describe`),
        the same however the problem was found.
    """

    key: str
    name: str
    parameters: tuple[tuple[str, float], ...]
    inputs: tuple[tuple[str, float], ...]
    initial: tuple[tuple[str, float], ...]
    t_end: float
    reduce: bool = True
    lift: bool = True
    train_text: str = ""
    scenario_text: str = ""

    def kernel(self, text: str | None = None, sources: str = "") -> FastKernel:
        """The compiled kernel, from the cache directory (``text``, ``sources``: the generated
        module and what generated it, for a cache that lacks it, see
        :func:`~mecatrail.simulation.compiled.loader.cached_kernel`)."""
        kernel = cached_kernel(self.key, text, sources)
        if kernel is None:
            raise MecatrailError(
                f"kernel {self.key} of train {self.name!r} is not in the cache "
                "(it was removed?); run from the scenario again",
                field="kernel",
                value=self.key,
                allowed="a kernel in the cache directory",
            )
        return kernel

    def as_json(self) -> str:
        """The problem as JSON (read back by :meth:`from_json`)."""
        return json.dumps(
            {
                "key": self.key, "name": self.name, "parameters": self.parameters,
                "inputs": self.inputs, "initial": self.initial, "t_end": self.t_end,
                "reduce": self.reduce, "lift": self.lift, "train_text": self.train_text,
                "scenario_text": self.scenario_text,
            }
        )  # fmt: skip

    @classmethod
    def from_json(cls, text: str) -> Problem:
        """The problem written by :meth:`as_json`."""
        data = json.loads(text)

        def pairs(key: str) -> tuple[tuple[str, float], ...]:
            return tuple((str(name), float(value)) for name, value in data[key])

        return cls(
            str(data["key"]), str(data["name"]), pairs("parameters"), pairs("inputs"),
            pairs("initial"), float(data["t_end"]), bool(data["reduce"]), bool(data["lift"]),
            str(data["train_text"]), str(data["scenario_text"]),
        )  # fmt: skip


def problem(
    scenario: Scenario,
    independent: Sequence[str] | None = None,
    *,
    reduce: bool = True,
    lift: bool = True,
) -> tuple[Problem, FastKernel]:
    """The problem of ``scenario`` with its kernel (derived and compiled on first use), for
    the independent velocities ``independent`` (default: the scenario's drives, else the
    train's default choice)."""
    if independent is None and scenario.drives:
        independent = scenario.drives
    kernel = load_kernel(scenario.train, independent, reduce=reduce, lift=lift)
    choice = None if independent is None else tuple(independent)
    return _problem(scenario, choice, reduce, lift), kernel


@lru_cache(maxsize=256)
def _problem(
    scenario: Scenario, independent: tuple[str, ...] | None, reduce: bool, lift: bool
) -> Problem:
    """:func:`problem` without the kernel, memoized (the texts cost about a millisecond)."""
    train = scenario.train
    return Problem(
        key=train_key(train, independent, reduce, lift),
        name=train.name,
        parameters=tuple((p.name, p.value) for p in train.parameters),
        inputs=tuple(scenario.inputs),
        initial=tuple(scenario.initial),
        t_end=scenario.t_end,
        reduce=reduce,
        lift=lift,
        train_text=repr((train.bodies, train.hitches, train.parameters)),
        scenario_text=repr(scenario),
    )


def _index_key(identity: str) -> str:
    full = {"kind": _KIND, "source": identity, "stamp": source_stamp(_EVERYTHING)}
    return hashlib.sha256(json.dumps(full, sort_keys=True).encode()).hexdigest()[:24]


def remember(identity: str, found: Problem) -> None:
    """Store ``found`` as the problem of the source ``identity`` (e.g. ``"preset:NAME"``);
    a cache that cannot be written is skipped, never an error."""
    try:
        write_atomic(artefact_path(_KIND, _index_key(identity), ".json"), found.as_json().encode())
    except OSError:
        return


def recall(identity: str) -> Problem | None:
    """The problem stored for the source ``identity`` by :func:`remember`, if any and its
    kernel is still in the cache; ``None`` otherwise (a damaged entry is ignored)."""
    path = artefact_path(_KIND, _index_key(identity), ".json")
    try:
        found = Problem.from_json(path.read_text(encoding="utf-8"))
        kernel = cached_kernel(found.key)
    except (OSError, ValueError, KeyError, TypeError, MecatrailError):
        return None
    return found if kernel is not None else None
