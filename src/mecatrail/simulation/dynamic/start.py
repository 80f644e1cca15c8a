"""The start of a forward-dynamics run (:mod:`mecatrail.simulation.dynamic.forward`): parameters
split into geometry and masses, torques as time functions, and an initial state whose
velocities satisfy the constraints."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model.geometry import Train
from mecatrail.model.scenario import Scenario
from mecatrail.simulation.dynamic.model import DynamicModel
from mecatrail.simulation.inputs import Signal, TimeLike, signal

_VELOCITY_TOL = 1e-9


def split_parameters(
    scenario: Scenario, parameters: Mapping[str, float] | None
) -> tuple[Train, dict[str, float]]:
    """The train with changed geometry parameters and the mass parameters (the scenario's,
    changed by ``parameters``), checked."""
    from mecatrail.model import inertia

    train = scenario.train
    geometric = {}
    masses = dict(scenario.masses)
    names = set(inertia.required(train)) | set(inertia.optional(train))
    for name, value in (parameters or {}).items():
        if name in names:
            masses[name] = value
        elif name in train.parameter_values:
            geometric[name] = value
        else:
            raise unknown_name("parameter", name, [*train.parameter_values, *sorted(names)])
    if geometric:
        train = train.with_parameters(geometric)
    return train, inertia.check_masses(train, masses)


def torque_signals(model: DynamicModel, torques: Mapping[str, TimeLike]) -> list[Signal]:
    """One signal per torque of ``model`` (0 where not given).

    Raises
    ------
    MecatrailError
        For a torque on a wheel that does not exist or on a trailer wheel.
    """
    for name in torques:
        if name not in model.torques:
            free = model.free_wheels
            wheel = name[4:] if name.startswith("tau_") else name
            if wheel in free or name in {model.torque_name(w) for w in free}:
                raise MecatrailError(
                    f"torque {name}: {wheel if wheel in free else name} is a trailer wheel, "
                    f"which is free; torques drive the lead body's wheels "
                    f"({', '.join(model.torques)})",
                    field=name,
                    allowed=", ".join(model.torques),
                )
            raise unknown_name("torque", name, model.torques)
    return [_signal(torques.get(name, 0.0), f"torque {name}") for name in model.torques]


def _signal(value: TimeLike, field: str) -> Signal:
    """A signal; plain finite numbers take a short path (no parsing)."""
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
        number = float(value)
        return Signal(lambda t: number, lambda t: 0.0, number, repr(number))
    return signal(value, field)


def initial_velocities(
    model: DynamicModel, q0: np.ndarray, p: np.ndarray, given: Mapping[str, float]
) -> np.ndarray:
    """The independent velocities ``u(0)`` from the rates given (the rest 0 where they do not
    follow), checked against the constraints at ``q0``.

    Raises
    ------
    MecatrailError
        If the rates given violate the velocity constraints (no ``u`` reproduces them to
        1e-9).
    """
    rates = model.rates
    G = model.kinematics.G(q0, p)
    rows = [rates.index(name) for name in given]
    values = [float(v) for v in given.values()]
    index = {name: j for j, name in enumerate(model.independent)}
    for name in model.independent:
        if name in given:
            continue
        candidate = np.array(G[[*rows, rates.index(name)], :])
        if np.linalg.matrix_rank(candidate) > np.linalg.matrix_rank(G[rows, :]) or not rows:
            rows.append(rates.index(name))
            values.append(0.0)
    a, b = G[rows, :], np.array(values)
    if not rows:
        return np.zeros(len(index))
    u, *_ = np.linalg.lstsq(a, b, rcond=None)
    residual = np.abs(a @ u - b)
    scale = max(1.0, float(np.max(np.abs(b))))
    if np.max(residual) > _VELOCITY_TOL * scale:
        names = [rates[i] for i in rows]
        raise _violated(a, b, names, [n for n in names if n not in given], model.independent)
    return np.asarray(u, dtype=float)


def _term(coefficient: float, name: str, first: bool) -> str:
    """``+ 0.5*phi1_dot`` (``phi1_dot`` for 1, ``- phi1_dot`` for -1) in a relation."""
    size = abs(coefficient)
    body = name if abs(size - 1) < 1e-9 else f"{size:.6g}*{name}"
    if first:
        return body if coefficient > 0 else f"-{body}"
    return f" + {body}" if coefficient > 0 else f" - {body}"


def _violated(
    a: np.ndarray,
    b: np.ndarray,
    names: list[str],
    zeros: list[str],
    independent: tuple[str, ...],
) -> MecatrailError:
    r"""The error for rates ``b`` of ``names`` that no ``u`` gives: ``b`` not in the range of
    :math:`A = G_{rows}`. Each left null vector :math:`w` of :math:`A` (:math:`w^T A = 0`) is a
    relation :math:`\sum_i w_i \dot q_i = 0` the constraints impose on those rates; the one
    the given rates break most is written out, solved for one rate (a dependent one where
    it can), with what the rest make of it and by how much the given value is off."""
    left, singular_values, _ = np.linalg.svd(a)
    rank = int(np.sum(singular_values > 1e-9 * max(float(singular_values[0]), 1e-300)))
    null = left[:, rank:].T  # rows w with w @ a = 0
    worst = int(np.argmax(np.abs(null @ b)))
    w = null[worst]
    w = np.where(np.abs(w) > 1e-12 * np.abs(w).max(), w, 0.0)
    dependent = [i for i, n in enumerate(names) if n not in independent and w[i] != 0]
    pool = dependent or [i for i in range(len(names)) if w[i] != 0]
    k = max(pool, key=lambda i: abs(w[i]))
    relation = -w / w[k]  # q_k = sum_{i != k} relation_i q_i
    others = [i for i in range(len(names)) if i != k and relation[i] != 0]
    rhs = "".join(_term(relation[i], names[i], j == 0) for j, i in enumerate(others)) or "0"
    implied = float(sum(relation[i] * b[i] for i in others))
    given = float(b[k])
    taken = [names[i] for i in others if names[i] in zeros]
    zero_note = f" ({', '.join(taken)} not given, taken as 0)" if taken else ""
    stated = "was given" if names[k] not in zeros else "when not given"
    more = len(null) - 1
    also = f"; {more} more relation{'s' if more > 1 else ''} among them" if more else ""
    return MecatrailError(
        f"initial velocity {names[k]}: the rates given violate the velocity constraints "
        f"(rolling, hitch): at the initial state {names[k]} = {rhs}, which the other rates "
        f"make{zero_note} {implied:.6g}, but {names[k]} = {given:.6g} {stated} (off by "
        f"{abs(given - implied):.3g}){also}; give {names[k]} = {implied:.6g}, or only "
        f"independent velocities ({', '.join(independent)})",
        field=names[k],
        value=given,
        allowed=f"{implied:.9g}",
    )


def initial_coordinates(
    model: DynamicModel, train: Train, values: Mapping[str, float], p: np.ndarray
) -> np.ndarray:
    """``q(0)`` from the values given: others 0, trailer positions from the hitch closure
    (eq. 23; a trailer position given must agree with it to 1e-9 m)."""
    for name, value in values.items():
        if name not in model.coordinates:
            if name in train.derived_angles:
                raise MecatrailError(
                    f"initial value: {name!r} is a trailer heading, not a coordinate; give the "
                    f"hitch angle instead ({', '.join(h.angle for h in train.hitches)})",
                    field=name,
                )
            raise unknown_name("initial value", name, model.coordinates)
        if not math.isfinite(value):
            raise MecatrailError(f"initial value {name}: {value!r} is not finite", field=name)
    q0 = np.array([values.get(name, 0.0) for name in model.coordinates], dtype=float)
    model.numeric.close(q0, p)
    for name in model.hitched:
        closed = q0[model.coordinates.index(name)]
        if name in values and abs(values[name] - closed) > _VELOCITY_TOL:
            raise MecatrailError(
                f"initial value {name}: {values[name]!r} breaks the hitch closure (eq. 23), "
                f"which gives {name} = {closed!r}; leave it out or give that value",
                field=name,
                value=values[name],
                allowed=repr(closed),
            )
    return q0
