"""Every public verb takes its train the same four ways -- a preset name, a train file (``str``
or :class:`~pathlib.Path`), a :class:`Scenario`, a :class:`Train` -- through one function
(:func:`mecatrail.model.source.as_scenario`), and refuses anything else with a
:class:`MecatrailError` naming the verb.

The verbs are listed from ``mecatrail.__all__``: a new public function is either called here
or named in :data:`NOT_SOURCES` with the reason, else the test fails. Each verb's result is
reduced to numbers (:data:`VERBS`), which must agree across the four kinds: the file is the
preset written out, so a verb that read another train, or dropped a parameter, would differ.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mecatrail as mt
from mecatrail.core.errors import MecatrailError

NAME = "differential-trailer"
INPUTS = {"phi1_dot": 1.0, "phi2_dot": 2.0}
INITIAL = {"psi": 0.3, "alpha": 0.2}
#: What a sweep draws: every input and the initial angles (a Train has no example motion).
SWEEP = {"b_S": (0.1, 0.2), "phi1_dot": (1.0, 2.0), "phi2_dot": (2.0, 3.0), "psi": (0.3, 0.3),
         "alpha": (0.2, 0.3)}  # fmt: skip
#: The preset's masses: a Train carries none (they are the scenario's), so they are given.
MASSES = dict(mt.preset(NAME).masses)


def _trajectory() -> mt.Trajectory:
    return mt.simulate(NAME, INPUTS, initial=INITIAL, t_end=0.2, dt=0.05)


def _table(tmp: Path) -> Path:
    path = tmp / "run.csv"
    if not path.exists():
        _trajectory().to_csv(path)
    return path


def _log() -> dict[str, Any]:
    traj = _trajectory()
    return {n: traj[n] for n in ("t", "phi1", "phi2", "alpha")}


def _write(source: Any, tmp: Path) -> list[float]:
    out = tmp / "written.toml"
    mt.write(source, out)
    train = mt.read(out).train
    return [p.value for p in train.parameters] + [len(train.coordinates)]


#: verb -> a call with the source (and a scratch folder), reduced to a list of numbers.
VERBS: dict[str, Callable[[Any, Path], Any]] = {
    "analyze": lambda s, _: [(a := mt.analyze(s)).dof, a.equations, a.holonomic],
    "derive": lambda s, _: [len(mt.derive(s).rows)],
    "derive_dynamics": lambda s, _: list(mt.derive_dynamics(s).M.shape),
    "follow": lambda s, _: mt.follow(s, {"x_S": "0.1*t", "y_S": "0"}, t_end=0.2, dt=0.05)[
        "phi1_dot"
    ],
    "inverse_dynamics": lambda s, _: mt.inverse_dynamics(s, _trajectory(), parameters=MASSES)[
        "tau1"
    ],
    "odometry": lambda s, _: mt.odometry(s, _log(), initial={"psi": 0.3})["x_S"],
    # an open room: the first straight search finds the goal, the same plan from every source
    "plan": lambda s, _: mt.plan(s, _room(), (0.8, 1.0, 0.0), (2.2, 1.0, 0.0), seed=1)["x_S"],
    "read_table": lambda s, tmp: mt.read_table(_table(tmp), s).trajectory["x_S"],
    "simulate": lambda s, _: mt.simulate(s, INPUTS, initial=INITIAL, t_end=0.2, dt=0.05)["x_S"],
    "simulate_batch": lambda s, _: mt.simulate_batch(
        s, 2, inputs=INPUTS, initial=INITIAL, t_end=0.2
    ).q_end[:, 0],
    "simulate_dynamics": lambda s, _: mt.simulate_dynamics(
        s, {"tau1": 0.01}, initial=INITIAL, t_end=0.2, dt=0.05, parameters=MASSES
    )["x_C"],
    "solve": lambda s, _: [len(mt.solve(s).independent)],
    "sweep": lambda s, _: mt.sweep(s, 3, SWEEP, t_end=0.2).to_arrays()["x_S"],
    "twist": lambda s, _: mt.twist(s, [1.0, 2.0]).twist,
    # a stress motion: a train has no example motion for "paper"
    "validate": lambda s, _: mt.validate(s, "forward", mt.PhysicsOptions(rollers=4), t_end=0.1)[
        0
    ].ideal["phi1_dot"],
    "wheel_rates": lambda s, _: mt.wheel_rates(s, [0.1, 0.0, 0.2]),
    "write": _write,
}

#: The train of a verb where it is not :data:`NAME`: ``validate``'s stress motions need a
#: lead body that moves sideways.
TRAINS = {"validate": "four-mecanum"}

#: Public functions that take no train, and why.
NOT_SOURCES = {
    "conventional": "builds a wheel",
    "mecanum": "builds a wheel",
    "omni": "builds a wheel",
    "preset": "looks a preset up by its name",
    "read": "reads a train file: its one argument is the path",
    "view": "shows a trajectory (which carries its train)",
    "envelope": "sweeps a trajectory (which carries its train) over a map",
    "read_map": "reads a map file: its one argument is the path",
}


def _room() -> Any:
    import shapely

    from mecatrail.world.maps import WorldMap

    return WorldMap((), walls=shapely.box(0.0, 0.0, 4.0, 2.0), source="room")


def _sources(tmp: Path, name: str = NAME) -> dict[str, Any]:
    file = tmp / "train.toml"
    mt.write(mt.preset(name), file)
    scenario = mt.preset(name)
    return {
        "name": name,
        "file": str(file),
        "path": file,
        "scenario": scenario,
        "train": scenario.train,
    }


def test_every_public_function_is_classified() -> None:
    functions = {n for n in mt.__all__ if inspect.isfunction(getattr(mt, n))}
    assert functions == set(VERBS) | set(NOT_SOURCES)


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_each_verb_takes_the_four_kinds_of_source(verb: str, tmp_path: Path) -> None:
    sources = _sources(tmp_path, TRAINS.get(verb, NAME))
    results = {kind: VERBS[verb](s, tmp_path) for kind, s in sources.items()}
    reference = np.asarray(results["scenario"], dtype=float)
    assert reference.size > 0
    for kind, result in results.items():
        np.testing.assert_allclose(np.asarray(result, dtype=float), reference, rtol=1e-12,
                                   atol=1e-15, err_msg=f"{verb} from a {kind}")  # fmt: skip


@pytest.mark.parametrize(
    ("verb", "bad"),
    [
        (verb, bad)
        for verb in sorted(VERBS)
        for bad in (42, None, [NAME], NAME.encode())
        if not (verb == "read_table" and bad is None)  # None: the train the table names
    ],
    ids=repr,
)
def test_each_verb_refuses_anything_else(verb: str, bad: object, tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match="is not a preset name, a train file") as info:
        VERBS[verb](bad, tmp_path)
    assert info.value.field == "source"
    assert info.value.allowed is not None and "Train" in info.value.allowed


@pytest.mark.parametrize("verb", ["simulate", "analyze", "derive", "write"])
def test_a_missing_file_or_unknown_name_is_named(verb: str, tmp_path: Path) -> None:
    with pytest.raises(MecatrailError, match=r"train file '.*nope\.toml' does not exist"):
        VERBS[verb](tmp_path / "nope.toml", tmp_path)
    with pytest.raises(MecatrailError, match=r"unknown name 'nonesuch'.*or give a train file"):
        VERBS[verb]("nonesuch", tmp_path)
