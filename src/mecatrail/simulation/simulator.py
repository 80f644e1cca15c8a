r"""Integrate the kinematics :math:`\dot q = G(q)\,u(t)` of a train.

Two ways to drive it:

* **inputs** -- the independent velocities :math:`u(t)` (wheel rates, and ``psi_dot`` for the
  two-wheel Mecanum robot), each a constant or a function of time;
* **prescribed coordinates** -- DOF-many coordinates :math:`q_P(t)` as functions of time. Their
  rates :math:`\dot q_P(t)` become the independent velocities, :func:`~mecatrail.kinematics.
  solve` gives :math:`G` for that choice (or refuses a choice that does not determine the
  motion, before anything is integrated), and the rest of :math:`q` -- wheel angles included
  -- is integrated, with :math:`q_P` held at its prescribed values.

:math:`G` comes from :func:`~mecatrail.kinematics.solve` and is compiled once per train and
choice by :func:`~mecatrail.numeric.compile_kinematics`; the integrator is
:func:`scipy.integrate.solve_ivp` with the method and tolerances given.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp

from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.analysis.singular import check_parameters
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT
from mecatrail.model.geometry import Train
from mecatrail.model.presets import Scenario
from mecatrail.model.source import as_scenario
from mecatrail.numeric.evaluate import NumericKinematics, compile_kinematics
from mecatrail.simulation.initial import initial_state
from mecatrail.simulation.inputs import Signal, TimeLike, signal
from mecatrail.simulation.trajectory import Trajectory

_INITIAL_TOL = 1e-9
_DEFAULT_SAMPLES = 1000


class _Singular(Exception):
    """Raised inside the right-hand side when it is not finite; carries where."""

    def __init__(self, t: float, q: np.ndarray, reason: str) -> None:
        super().__init__(reason)
        self.t, self.q, self.reason = t, q, reason


@lru_cache(maxsize=64)
def numeric(kinematics: Kinematics) -> NumericKinematics:
    """The compiled :math:`G` of ``kinematics``, generated once per process."""
    return compile_kinematics(kinematics)


def _scenario(source: Train | Scenario | str) -> Scenario:
    return as_scenario(source, "simulate")


def sample_times(
    t_end: float, dt: float | None = None, t_eval: Sequence[float] | None = None
) -> np.ndarray:
    """Sample times: ``t_eval`` as given, else ``0, dt, 2 dt, ...`` up to ``t_end`` (and
    ``t_end`` itself), default ``dt = t_end / 1000``."""
    if not (math.isfinite(t_end) and t_end > 0):
        raise MecatrailError(f"t_end: {t_end!r} s must be a positive number")
    if t_eval is not None:
        times = np.asarray(t_eval, dtype=float)
        if times.ndim != 1 or times.size == 0 or np.any(np.diff(times) <= 0):
            raise MecatrailError("t_eval: must be a non-empty increasing sequence of times")
        if times[0] < 0 or times[-1] > t_end * (1 + 1e-12):
            raise MecatrailError(f"t_eval: times must lie in [0, t_end = {t_end:g}] s")
        return np.minimum(times, t_end)
    if dt is None:
        dt = t_end / _DEFAULT_SAMPLES
    if not (math.isfinite(dt) and dt > 0):
        raise MecatrailError(f"dt: {dt!r} s must be a positive number")
    n = math.floor(t_end / dt + 1e-9)
    if n > 10_000_000:
        raise MecatrailError(f"dt: {dt:g} s gives {n} samples over {t_end:g} s; choose a larger dt")
    times = dt * np.arange(n + 1)
    if t_end - times[-1] > 1e-9 * dt:
        times = np.append(times, t_end)
    return np.minimum(times, t_end)


def _describe(names: Sequence[str], q: np.ndarray) -> str:
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, q, strict=True))


def _resolve_independent(
    scenario: Scenario,
    user_inputs: Mapping[str, TimeLike],
    prescribe: Mapping[str, TimeLike],
    independent: Sequence[str] | None,
) -> tuple[tuple[str, ...] | None, dict[str, TimeLike]]:
    """The independent velocities and the inputs for them (prescribed rates excluded)."""
    default = scenario.independent or None
    chosen: tuple[str, ...] | None
    if prescribe:
        chosen = tuple(name + DOT for name in prescribe) + tuple(user_inputs)
        if default is not None and set(chosen) == set(default):
            chosen = default  # the same choice: reuse its derivation
        return chosen, dict(user_inputs)
    if independent is not None:
        chosen = tuple(independent)
    elif default is not None and set(user_inputs) <= set(default):
        chosen = default
    elif user_inputs:
        chosen = tuple(user_inputs)
    else:
        chosen = default
    values: dict[str, TimeLike] = {}
    if chosen == default:
        values.update(dict(scenario.inputs))
    values.update(user_inputs)
    return chosen, values


def simulate(
    source: Train | Scenario | str,
    inputs: Mapping[str, TimeLike] | None = None,
    *,
    initial: Mapping[str, float] | None = None,
    t_end: float | None = None,
    dt: float | None = None,
    t_eval: Sequence[float] | None = None,
    prescribe: Mapping[str, TimeLike] | None = None,
    parameters: Mapping[str, float] | None = None,
    independent: Sequence[str] | None = None,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = math.inf,
) -> Trajectory:
    r"""Integrate :math:`\dot q = G(q)\,u(t)` from :math:`q(0)` to ``t_end``.

    Parameters
    ----------
    source
        A train, a scenario, or a preset name; a scenario (preset) supplies the defaults for
        ``inputs``, ``initial`` and ``t_end`` -- the paper's example for that system.
    inputs
        Independent velocities by name (``{"phi1_dot": 10.0}``), each a number, an
        expression in ``t`` (``"10*cos(t)"``) or a callable of ``t`` [rad/s, m/s]. Names that
        are among the scenario's independent velocities override its values; otherwise the
        names given *are* the independent velocities (as many as the degrees of freedom).
    initial
        Initial coordinates by name [m, rad]. Not given: the scenario's value, else 0;
        trailer positions follow from the hitch closure (eq. 23) and are checked if given.
    t_end
        End time [s]; default the scenario's.
    dt, t_eval
        Samples every ``dt`` from 0 to ``t_end`` (default ``t_end / 1000``), or at the times
        ``t_eval``. The integrator steps on its own; samples come from its dense output.
    prescribe
        Coordinates as functions of time (``{"x_C": "0.2*t", "y_C": 0, "psi": "0.3*sin(t)"}``;
        a number, an expression in ``t``, a callable, or a pair of callables
        ``(f, f_dot)``). Their rates, with the names in ``inputs`` if any, are the
        independent velocities; the rest of the motion is found.
    parameters
        Parameter values to change (``{"delta": 0.6}``).
    independent
        The independent velocities, when ``inputs`` alone do not say.
    method, rtol, atol, max_step
        Passed to :func:`scipy.integrate.solve_ivp` (adaptive; default DOP853, ``rtol
        1e-10``, ``atol 1e-12``).

    Returns
    -------
    Trajectory
        Every coordinate and every rate at the sample times.

    Raises
    ------
    MecatrailError
        For unknown names, a missing input, a choice of independent velocities or prescribed
        coordinates that does not determine the motion (before integrating), or, while
        integrating, a right-hand side that stops being finite (a singular :math:`G`) or an
        integrator failure -- with the time and the state.

    Examples
    --------
    >>> traj = simulate("two-mecanum-trailer", t_end=2.0, dt=1.0)
    >>> round(float(traj["alpha"][0]), 6), float(traj["phi1_dot"][0])
    (1.570796, 10.0)
    """
    scenario = _scenario(source)
    train = scenario.train
    if parameters:
        train = train.with_parameters(dict(parameters))
    user_inputs = dict(inputs or {})
    prescribed = dict(prescribe or {})
    for name in prescribed:
        if name not in train.coordinates:
            raise unknown_name("prescribed coordinate", name, train.coordinates)
    chosen, input_values = _resolve_independent(scenario, user_inputs, prescribed, independent)
    try:
        # G is symbolic in the parameters: changed values need no new derivation
        kinematics = solve(scenario.train, chosen)
    except MecatrailError as exc:
        if not prescribed:
            raise
        raise MecatrailError(f"prescribe {', '.join(prescribed)}: {exc}") from None
    nk = numeric(kinematics)
    names = nk.independent
    for name in input_values:
        if name not in names:
            raise unknown_name(
                f"input (independent velocities are {', '.join(names)})", name, names
            )

    # time functions, in the order of the independent velocities
    signals: list[Signal] = []
    for name in names:
        if name[: -len(DOT)] in prescribed:
            base = name[: -len(DOT)]
            signals.append(signal(prescribed[base], f"prescribed {base}"))
        elif name in input_values:
            signals.append(signal(input_values[name], f"input {name}"))
        else:
            missing = [
                n for n in names if n not in input_values and n[: -len(DOT)] not in prescribed
            ]
            raise MecatrailError(
                f"inputs: no value for {', '.join(missing)} (independent velocities: "
                f"{', '.join(names)}); give each with inputs={{name: value}} or --input"
            )
    held = [
        (nk.coordinates.index(name[: -len(DOT)]), sig)
        for name, sig in zip(names, signals, strict=True)
        if name[: -len(DOT)] in prescribed
    ]

    # initial state
    values = {k: float(v) for k, v in scenario.initial if k not in prescribed}
    given = {k: float(v) for k, v in (initial or {}).items()}
    for index, sig in held:
        name = nk.coordinates[index]
        start = float(sig.value(0.0))
        if name in given and abs(given[name] - start) > _INITIAL_TOL:
            raise MecatrailError(
                f"initial value {name}: {given[name]!r} disagrees with the prescribed "
                f"{name}(0) = {start!r}; leave it out"
            )
        values[name] = start
    values.update(given)
    q0 = initial_state(dataclasses.replace(kinematics.constraints, train=train), values)

    t_end = float(scenario.t_end if t_end is None else t_end)
    times = sample_times(t_end, dt, t_eval)
    p = np.array([train.parameter_values[n] for n in nk.parameters])
    check_parameters(kinematics, train)
    # u_j(t): an input's value, or a prescribed coordinate's rate (0 if it is constant)
    u_funcs = [
        s.rate if name[: -len(DOT)] in prescribed else s.value
        for name, s in zip(names, signals, strict=True)
    ]
    u_fixed = [
        (0.0 if name[: -len(DOT)] in prescribed else s.constant) if s.constant is not None else None
        for name, s in zip(names, signals, strict=True)
    ]
    u_const = np.array([0.0 if v is None else v for v in u_fixed])
    constant = all(v is not None for v in u_fixed)

    def u_of(t: float) -> np.ndarray:
        if constant:
            return u_const
        return np.array([f(t) for f in u_funcs], dtype=float)

    def state(t: float, y: np.ndarray) -> np.ndarray:
        if not held:
            return y
        q = np.array(y, dtype=float)
        for index, sig in held:
            q[index] = sig.value(t)
        return q

    calls = [0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        q = state(t, y)
        try:
            u = u_of(t)
            out = nk.qdot(q, u, p)
        except (ZeroDivisionError, ValueError, OverflowError) as exc:
            raise _Singular(t, q, f"G(q) u is not defined ({exc})") from exc
        if not (np.all(np.isfinite(out)) and np.all(np.isfinite(u))):
            raise _Singular(t, q, "G(q) u is not finite")
        return out

    try:
        result = solve_ivp(
            rhs,
            (0.0, t_end),
            q0,
            method=method,
            t_eval=times,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
    except _Singular as exc:
        raise MecatrailError(
            f"simulate: stopped at t = {exc.t:.9g} s: {exc.reason}, the state has left the "
            f"domain of G for the independent velocities {', '.join(names)}; state: "
            f"{_describe(nk.coordinates, exc.q)}"
        ) from None
    if result.status != 0 or result.y.shape[1] != times.size:
        t_fail = float(result.t[-1]) if result.t.size else 0.0
        q_fail = result.y[:, -1] if result.y.size else q0
        raise MecatrailError(
            f"simulate: the integrator ({method}) stopped at t = {t_fail:.9g} s: "
            f"{result.message}; state: {_describe(nk.coordinates, q_fail)}"
        )
    q = np.array([state(t, y) for t, y in zip(result.t, result.y.T, strict=True)])
    qdot = np.array([rhs(t, y) for t, y in zip(result.t, q, strict=True)])
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qdot))):
        raise MecatrailError("simulate: the trajectory is not finite")  # pragma: no cover
    info = {
        "method": method,
        "rtol": rtol,
        "atol": atol,
        "nfev": int(result.nfev),
        "prescribed": ", ".join(prescribed),
    }
    return Trajectory(train, result.t, q, qdot, tuple(names), info)
