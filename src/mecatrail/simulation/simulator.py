r"""Integrate the kinematics :math:`\dot q = G(q)\,u(t)` of a train: :func:`simulate`.

Two ways to drive it:

* **inputs** -- the independent velocities :math:`u(t)` (wheel rates, and ``psi_dot`` for the
  two-wheel Mecanum robot), each a constant or a function of time;
* **prescribed coordinates** -- DOF-many coordinates :math:`q_P(t)` as functions of time. Their
  rates :math:`\dot q_P(t)` become the independent velocities, :func:`~mecatrail.analysis.
  kinematics.solve` gives :math:`G` for that choice (or refuses a choice that does not
  determine the motion, before anything is integrated), and the rest of :math:`q` -- wheel
  angles included -- is integrated, with :math:`q_P` held at its prescribed values.

The steps: :func:`~mecatrail.simulation.request.resolve` checks the request and compiles
:math:`G`; a backend integrates (:func:`scipy.integrate.solve_ivp` with the singular factors
of :math:`G` as terminal events, or the compiled DOP853 of the batch path); the samples
become a :class:`~mecatrail.simulation.trajectory.Trajectory`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from mecatrail.core.errors import MecatrailError
from mecatrail.model.source import Source
from mecatrail.simulation.events import NEAR, singular_events
from mecatrail.simulation.flags import check_reduce
from mecatrail.simulation.inputs import TimeLike
from mecatrail.simulation.request import Request, resolve
from mecatrail.simulation.single import (
    EVALUATIONS_PER_STEP,
    MAX_STEPS,
    check_max_steps,
    compiled_run,
    near_hint,
    too_much_work,
    where,
)
from mecatrail.simulation.times import sample_times
from mecatrail.simulation.trajectory import Trajectory

__all__ = ["BACKENDS", "EVALUATIONS_PER_STEP", "MAX_STEPS", "sample_times", "simulate"]

#: The integrators :func:`simulate` can use.
BACKENDS = ("scipy", "compiled")


class _Budget(Exception):
    """Raised inside the right-hand side when the evaluations run out; carries where."""

    def __init__(self, t: float, q: np.ndarray) -> None:
        super().__init__("too many evaluations")
        self.t, self.q = t, q


class _Singular(Exception):
    """Raised inside the right-hand side when it is not finite; carries where."""

    def __init__(self, t: float, q: np.ndarray, reason: str) -> None:
        super().__init__(reason)
        self.t, self.q, self.reason = t, q, reason


def simulate(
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
    backend: str = "scipy",
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = math.inf,
    reduce: bool | None = None,
    max_steps: int = MAX_STEPS,
) -> Trajectory:
    r"""Integrate :math:`\dot q = G(q)\,u(t)` from :math:`q(0)` to ``t_end``.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`; a scenario (a preset, a train file) supplies the defaults
        for ``inputs``, ``initial`` and ``t_end`` -- the paper's example for that system.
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
    backend
        ``"scipy"`` (default): :func:`scipy.integrate.solve_ivp`, any inputs, prescribed
        coordinates, and the singular factors of :math:`G` as terminal events.
        ``"compiled"``: the compiled DOP853 of :func:`~mecatrail.simulation.compiled.batch.
        simulate_batch` for one trajectory (constant inputs, nothing prescribed), the same
        numbers as a batch row.
    method, rtol, atol, max_step
        Method and tolerances (adaptive; default DOP853, ``rtol 1e-10``, ``atol 1e-12``);
        ``method`` and ``max_step`` apply to the SciPy backend only.
    reduce
        Integrate only the coordinates the holonomic integrals leave free and recover the
        rest (:mod:`mecatrail.analysis.reduction`), or every coordinate (``False``).
        Default: reduced on ``"compiled"`` (constant inputs: constant rates advanced exactly,
        a constant twist's pose in closed form), full on ``"scipy"``, where ``True``
        recovers by the integrals with any inputs but costs Python calls per step; with
        prescribed coordinates ``True`` is refused. ``info["reduce"]`` says which ran.
    max_steps
        The integrator's work bound: the compiled DOP853 takes at most this many steps
        (accepted and rejected), the SciPy backend at most :data:`EVALUATIONS_PER_STEP`
        (12, DOP853's stages per step) times as many evaluations of :math:`G(q)\,u`; a run
        that needs more stops with an error naming the time reached. Default 100,000.

    Returns
    -------
    Trajectory
        Every coordinate and every rate at the sample times.

    Raises
    ------
    MecatrailError
        For unknown names, a missing input, a choice of independent velocities or prescribed
        coordinates that does not determine the motion, a ``t_end`` over
        :data:`~mecatrail.model.values.MAX_T_END` or too many samples (before integrating),
        or, while integrating, a crossing of a singular configuration (the factor of
        :math:`G` that vanishes, the time and the state, on both backends), a right-hand
        side that stops being finite, more work than ``max_steps`` or an integrator failure
        -- with the time and the state.

    Examples
    --------
    >>> traj = simulate("two-mecanum-trailer", t_end=2.0, dt=1.0)
    >>> round(float(traj["alpha"][0]), 6), float(traj["phi1_dot"][0])
    (1.570796, 10.0)
    """
    if backend not in BACKENDS:
        raise MecatrailError(
            f"backend: {backend!r} is not one of {', '.join(BACKENDS)}",
            field="backend",
            value=backend,
            allowed=", ".join(BACKENDS),
        )
    request = resolve(
        source,
        inputs,
        initial=initial,
        t_end=t_end,
        dt=dt,
        t_eval=t_eval,
        prescribe=prescribe,
        parameters=parameters,
        independent=independent,
    )
    max_steps = check_max_steps(max_steps)
    reduce = check_reduce(reduce)
    if reduce and request.held:
        raise MecatrailError(
            "reduce: True does not take prescribed coordinates (the integrals recover the "
            f"state from the integrated part; {', '.join(request.prescribed)} are prescribed); "
            "leave reduce out or pass False",
            field="reduce",
            value=reduce,
            allowed="False or None with prescribed coordinates",
        )
    if backend == "compiled":
        reduce = reduce is not False
        q, info = compiled_run(request, rtol, atol, reduce, max_steps)
    elif reduce:  # y = q_I, the state recovered by the integrals
        from mecatrail.numeric.recovery import compile_recovery

        recovery = compile_recovery(request.kinematics)
        full, rows = recovery.state(request.q0, request.p), list(recovery.integrated)
        q, info = _scipy(
            request, method, rtol, atol, max_step, max_steps, lambda _, t, y: full(y), rows
        )
        info["integrated"] = len(rows)
    else:
        q, info = _scipy(request, method, rtol, atol, max_step, max_steps)
    qdot = np.array([_rhs(request, t, y) for t, y in zip(request.times, q, strict=True)])
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qdot))):
        raise MecatrailError("simulate: the trajectory is not finite")  # pragma: no cover
    info |= {"backend": backend, "rtol": rtol, "atol": atol, "reduce": bool(reduce)}
    info["prescribed"] = ", ".join(request.prescribed)
    return Trajectory(request.train, request.times, q, qdot, request.independent, info)


def _state(request: Request, t: float, y: np.ndarray) -> np.ndarray:
    """The full state at ``t``: ``y`` with the prescribed coordinates set."""
    held = request.held
    if not held:
        return y
    q = np.array(y, dtype=float)
    for index, sig in held:
        q[index] = sig.value(t)
    return q


State = Callable[[Request, float, np.ndarray], np.ndarray]


def _rhs(
    request: Request, t: float, y: np.ndarray, state: State = _state, rows: list[int] | None = None
) -> np.ndarray:
    r""":math:`G(q)\,u(t)` (``rows``) at ``q = state(request, t, y)``, or :class:`_Singular`."""
    q = state(request, t, y)
    try:
        u = request.u(t)
        out = request.numeric.qdot(q, u, request.p)
        if rows is not None:
            out = out[rows]
    except (ZeroDivisionError, ValueError, OverflowError) as exc:
        raise _Singular(t, q, f"G(q) u is not defined ({exc})") from exc
    if not (np.all(np.isfinite(out)) and np.all(np.isfinite(u))):
        raise _Singular(t, q, "G(q) u is not finite")
    return out


def _scipy(
    request: Request,
    method: str,
    rtol: float,
    atol: float,
    max_step: float,
    max_steps: int = MAX_STEPS,
    state: State = _state,
    rows: list[int] | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """``solve_ivp`` on the full state, or on its ``rows`` (``state``: the full state),
    with at most ``EVALUATIONS_PER_STEP * max_steps`` evaluations of the right-hand side."""
    times, t_end = request.times, float(request.times[-1])
    if t_end == 0:
        return request.q0[None, :].copy(), {"method": method, "nfev": 0}
    names, events = singular_events(request, state)
    budget = EVALUATIONS_PER_STEP * max_steps
    count = [0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        count[0] += 1
        if count[0] > budget:
            raise _Budget(t, state(request, t, y))
        return _rhs(request, t, y, state, rows)

    try:
        result = solve_ivp(
            rhs,
            (0.0, t_end),
            request.q0 if rows is None else request.q0[rows],
            method=method,
            t_eval=times,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            events=events or None,
        )
    except _Singular as exc:
        raise MecatrailError(
            f"simulate: stopped at {where(request, exc.t, exc.q)}: {exc.reason}"
            f"{near_hint(request, exc.q)}, the state has left the domain of G for the independent "
            f"velocities {', '.join(request.independent)}"
        ) from None
    except _Budget as exc:
        spent = f"{budget:,} evaluations of G(q) u, {EVALUATIONS_PER_STEP} per step"
        raise too_much_work(request, exc.t, exc.q, max_steps, spent) from None
    if result.status == 1:
        k = next(i for i, te in enumerate(result.t_events) if te.size)
        t_hit = float(result.t_events[k][0])
        q_hit = state(request, t_hit, result.y_events[k][0])
        raise MecatrailError(
            f"simulate: stopped at {where(request, t_hit, q_hit)}: the state reaches the "
            f"singular configuration {names[k]} (relative size {NEAR:g}), where G is undefined "
            f"for the independent velocities {', '.join(request.independent)}",
            field="state",
            value=t_hit,
            allowed=f"states with {names[k].replace('= 0', '!= 0')}",
        )
    if result.status != 0 or result.y.shape[1] != times.size:
        t_fail = float(result.t[-1]) if result.t.size else 0.0
        q_fail = state(request, t_fail, result.y[:, -1]) if result.y.size else request.q0
        raise MecatrailError(
            f"simulate: the integrator ({method}) stopped at {where(request, t_fail, q_fail)}: "
            f"{result.message}{near_hint(request, q_fail)}"
        )
    q = np.array([state(request, t, y) for t, y in zip(result.t, result.y.T, strict=True)])
    return q, {"method": method, "nfev": int(result.nfev)}
