"""One front end for every simulation: a request resolved and checked, in steps a reader can
follow, before anything is integrated.

:func:`resolve` turns what a user gives :func:`~mecatrail.simulation.simulator.simulate`
(a preset name, a :class:`Scenario` or a :class:`Train`; inputs, prescribed coordinates,
initial values, parameters, times) into a :class:`Request`:

1. the scenario (:func:`~mecatrail.model.source.as_scenario`) and its parameters;
2. the independent velocities (:func:`choose_independent`) and ``G`` for them;
3. a time function per independent velocity (:func:`signals`);
4. the initial state (trailer positions from the hitch, prescribed values at ``t = 0``);
5. the sample times (:func:`~mecatrail.simulation.times.sample_times`; the batch path
   checks its times with the same functions).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mecatrail.analysis.chain.factors import check_parameters_of
from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT
from mecatrail.model.geometry import Train
from mecatrail.model.scenario import Scenario
from mecatrail.model.source import Source, as_scenario
from mecatrail.numeric.evaluate import NumericKinematics, compiled
from mecatrail.simulation.initial import initial_state
from mecatrail.simulation.inputs import Signal, TimeLike, signal
from mecatrail.simulation.times import sample_times

_INITIAL_TOL = 1e-9


def choose_independent(
    scenario: Scenario,
    inputs: Mapping[str, TimeLike],
    prescribe: Mapping[str, TimeLike],
    independent: Sequence[str] | None,
) -> tuple[tuple[str, ...] | None, dict[str, TimeLike]]:
    """The independent velocities and the values for them (prescribed rates excluded).

    Prescribed coordinates' rates come first, then the names in ``inputs``; without
    prescriptions, ``independent`` if given, else the scenario's when ``inputs`` are among
    them (its input values are the defaults), else the names of ``inputs``.
    """
    default = scenario.drives or None
    chosen: tuple[str, ...] | None
    if prescribe:
        chosen = tuple(name + DOT for name in prescribe) + tuple(inputs)
        if default is not None and set(chosen) == set(default):
            chosen = default  # the same choice: reuse its derivation
        return chosen, dict(inputs)
    if independent is not None:
        chosen = tuple(independent)
    elif default is not None and set(inputs) <= set(default):
        chosen = default
    elif inputs:
        chosen = tuple(inputs)
    else:
        chosen = default
    values: dict[str, TimeLike] = {}
    if chosen == default:
        values.update(dict(scenario.inputs))
    values.update(inputs)
    return chosen, values


@dataclass(frozen=True, eq=False)
class Request:
    """A checked simulation request, ready to integrate.

    Attributes
    ----------
    train
        The train, with the parameter values asked for.
    kinematics, numeric
        ``G`` for the independent velocities, symbolic and compiled.
    independent
        Names of the independent velocities, in ``u`` order.
    signals
        One time function per independent velocity: an input's value, or a prescribed
        coordinate (whose *rate* is the input).
    prescribed
        Names of the prescribed coordinates.
    q0, times, p
        Initial state, sample times, parameter values in ``numeric.parameters`` order.
    """

    train: Train
    kinematics: Kinematics
    numeric: NumericKinematics
    independent: tuple[str, ...]
    signals: tuple[Signal, ...]
    prescribed: tuple[str, ...]
    q0: np.ndarray
    times: np.ndarray
    p: np.ndarray

    @property
    def held(self) -> list[tuple[int, Signal]]:
        """``(index in q, signal)`` of each prescribed coordinate."""
        return [
            (self.numeric.coordinates.index(name[: -len(DOT)]), s)
            for name, s in zip(self.independent, self.signals, strict=True)
            if name[: -len(DOT)] in self.prescribed
        ]

    @property
    def constant_inputs(self) -> np.ndarray | None:
        """``u`` if every input is a constant and nothing is prescribed, else ``None``."""
        if self.prescribed or any(s.constant is None for s in self.signals):
            return None
        return np.array([float(s.constant) for s in self.signals if s.constant is not None])

    def u(self, t: float) -> np.ndarray:
        """The independent velocities at ``t``: inputs' values, prescribed coordinates'
        rates."""
        return np.array(
            [
                s.rate(t) if name[: -len(DOT)] in self.prescribed else s.value(t)
                for name, s in zip(self.independent, self.signals, strict=True)
            ],
            dtype=float,
        )


def signals(
    names: Sequence[str], inputs: Mapping[str, TimeLike], prescribed: Mapping[str, TimeLike]
) -> tuple[Signal, ...]:
    """A :class:`Signal` per independent velocity, refusing unknown or missing names."""
    for name in inputs:
        if name not in names:
            raise unknown_name(
                f"input (independent velocities are {', '.join(names)})", name, names
            )
    result = []
    for name in names:
        base = name[: -len(DOT)]
        if base in prescribed:
            result.append(signal(prescribed[base], f"prescribed {base}"))
        elif name in inputs:
            result.append(signal(inputs[name], f"input {name}"))
        else:
            missing = [n for n in names if n not in inputs and n[: -len(DOT)] not in prescribed]
            raise MecatrailError(
                f"inputs: no value for {', '.join(missing)} (independent velocities: "
                f"{', '.join(names)}); give each with inputs={{name: value}} or --input",
                field="inputs",
                value=missing,
                allowed=", ".join(names),
            )
    return tuple(result)


def _start(
    scenario: Scenario,
    kinematics: Kinematics,
    train: Train,
    held: list[tuple[str, Signal]],
    initial: Mapping[str, float] | None,
) -> np.ndarray:
    """The initial state: the scenario's values, prescribed ``q(0)``, then the user's."""
    prescribed = {name for name, _ in held}
    values = {k: float(v) for k, v in scenario.initial if k not in prescribed}
    given = {k: float(v) for k, v in (initial or {}).items()}
    for name, sig in held:
        start = float(sig.value(0.0))
        if name in given and abs(given[name] - start) > _INITIAL_TOL:
            raise MecatrailError(
                f"initial value {name}: {given[name]!r} disagrees with the prescribed "
                f"{name}(0) = {start!r}; leave it out",
                field=name,
                value=given[name],
                allowed=f"{start!r}",
            )
        values[name] = start
    values.update(given)
    return initial_state(dataclasses.replace(kinematics.constraints, train=train), values)


def resolve(
    source: Source,
    inputs: Mapping[str, TimeLike] | None = None,
    *,
    initial: Mapping[str, float] | None = None,
    t_end: float | None = None,
    dt: float | None = None,
    t_eval: Sequence[float] | None = None,
    prescribe: Mapping[str, TimeLike] | None = None,
    parameters: Mapping[str, float] | None = None,
    independent: Sequence[str] | None = None,
) -> Request:
    """Resolve and check a simulation request (see the module docstring; the parameters
    are :func:`~mecatrail.simulation.simulator.simulate`'s)."""
    scenario = as_scenario(source, "simulate")
    train = scenario.train.with_parameters(dict(parameters)) if parameters else scenario.train
    prescribed = dict(prescribe or {})
    for name in prescribed:
        if name not in train.coordinates:
            raise unknown_name("prescribed coordinate", name, train.coordinates)
    # the times first: a horizon or a sample count no run could finish is refused before
    # any derivation or integration
    times = sample_times(scenario.t_end if t_end is None else t_end, dt, t_eval)
    chosen, values = choose_independent(scenario, dict(inputs or {}), prescribed, independent)
    try:
        # G is symbolic in the parameters: changed values need no new derivation
        kinematics = solve(scenario.train, chosen)
    except MecatrailError as exc:
        if not prescribed:
            raise
        raise MecatrailError(f"prescribe {', '.join(prescribed)}: {exc}") from None
    nk = compiled(kinematics)
    names = nk.independent
    sigs = signals(names, values, prescribed)
    held = [
        (name[: -len(DOT)], s)
        for name, s in zip(names, sigs, strict=True)
        if name[: -len(DOT)] in prescribed
    ]
    q0 = _start(scenario, kinematics, train, held, initial)
    check_parameters_of(kinematics, train)
    p = np.array([train.parameter_values[n] for n in nk.parameters])
    return Request(train, kinematics, nk, names, sigs, tuple(prescribed), q0, times, p)
