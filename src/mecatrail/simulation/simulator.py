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

from mecatrail.analysis.singular import closest
from mecatrail.core.errors import MecatrailError
from mecatrail.model.source import Source
from mecatrail.simulation.events import NEAR, singular_events
from mecatrail.simulation.flags import check_reduce
from mecatrail.simulation.inputs import TimeLike
from mecatrail.simulation.request import Request, resolve
from mecatrail.simulation.times import sample_times
from mecatrail.simulation.trajectory import Trajectory

__all__ = ["BACKENDS", "sample_times", "simulate"]

#: The integrators :func:`simulate` can use.
BACKENDS = ("scipy", "compiled")


class _Singular(Exception):
    """Raised inside the right-hand side when it is not finite; carries where."""

    def __init__(self, t: float, q: np.ndarray, reason: str) -> None:
        super().__init__(reason)
        self.t, self.q, self.reason = t, q, reason


def _describe(names: Sequence[str], q: np.ndarray) -> str:
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, q, strict=True))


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

    Returns
    -------
    Trajectory
        Every coordinate and every rate at the sample times.

    Raises
    ------
    MecatrailError
        For unknown names, a missing input, a choice of independent velocities or prescribed
        coordinates that does not determine the motion (before integrating), or, while
        integrating, a crossing of a singular configuration (the factor of :math:`G` that
        vanishes, the time and the state), a right-hand side that stops being finite or an
        integrator failure -- with the time and the state.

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
        q, info = _compiled(request, rtol, atol, reduce)
    elif reduce:  # y = q_I, the state recovered by the integrals
        from mecatrail.numeric.recovery import compile_recovery

        recovery = compile_recovery(request.kinematics)
        full, rows = recovery.state(request.q0, request.p), list(recovery.integrated)
        q, info = _scipy(request, method, rtol, atol, max_step, lambda _, t, y: full(y), rows)
        info["integrated"] = len(rows)
    else:
        q, info = _scipy(request, method, rtol, atol, max_step)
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


def _where(request: Request, t: float, q: np.ndarray) -> str:
    return f"t = {t:.9g} s; state: {_describe(request.numeric.coordinates, q)}"


def _scipy(
    request: Request,
    method: str,
    rtol: float,
    atol: float,
    max_step: float,
    state: State = _state,
    rows: list[int] | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """``solve_ivp`` on the full state, or on its ``rows`` (``state``: the full state)."""
    times, t_end = request.times, float(request.times[-1])
    if t_end == 0:
        return request.q0[None, :].copy(), {"method": method, "nfev": 0}
    names, events = singular_events(request, state)
    try:
        result = solve_ivp(
            lambda t, y: _rhs(request, t, y, state, rows),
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
            f"simulate: stopped at {_where(request, exc.t, exc.q)}: {exc.reason}, the state "
            "has left the domain of G for the independent velocities "
            f"{', '.join(request.independent)}"
        ) from None
    if result.status == 1:
        k = next(i for i, te in enumerate(result.t_events) if te.size)
        t_hit = float(result.t_events[k][0])
        q_hit = state(request, t_hit, result.y_events[k][0])
        raise MecatrailError(
            f"simulate: stopped at {_where(request, t_hit, q_hit)}: the state reaches the "
            f"singular configuration {names[k]} (relative size {NEAR:g}), where G is undefined "
            f"for the independent velocities {', '.join(request.independent)}",
            field="state",
            value=t_hit,
            allowed=f"states with {names[k].replace('= 0', '!= 0')}",
        )
    if result.status != 0 or result.y.shape[1] != times.size:
        t_fail = float(result.t[-1]) if result.t.size else 0.0
        q_fail = state(request, t_fail, result.y[:, -1]) if result.y.size else request.q0
        near = closest(request.kinematics, q_fail)
        hint = (
            f"; it is near the singular configuration {near[0]} (relative size {near[1]:.2g})"
            if near is not None and near[1] < 10 * NEAR
            else ""
        )
        raise MecatrailError(
            f"simulate: the integrator ({method}) stopped at {_where(request, t_fail, q_fail)}: "
            f"{result.message}{hint}"
        )
    q = np.array([state(request, t, y) for t, y in zip(result.t, result.y.T, strict=True)])
    return q, {"method": method, "nfev": int(result.nfev)}


def _compiled(
    request: Request, rtol: float, atol: float, reduce: bool
) -> tuple[np.ndarray, dict[str, object]]:
    from mecatrail.simulation.compiled.batch import run_rows, status_message
    from mecatrail.simulation.compiled.loader import load_kernel

    u = request.constant_inputs
    if u is None:
        raise MecatrailError(
            "backend 'compiled': takes constant inputs and no prescribed coordinates; "
            "use backend 'scipy' for inputs that vary in time or prescribed coordinates",
            field="backend",
            value="compiled",
            allowed="constant inputs",
        )
    kernel = load_kernel(request.train, request.independent, reduce=reduce)
    order = [request.numeric.coordinates.index(n) for n in kernel.coordinates]
    p = np.array([request.train.parameter_values[n] for n in kernel.parameters])
    q_end, q_out, _, info = run_rows(
        kernel, request.q0[order][None, :], p[None, :], u[None, :], float(request.times[-1]),
        request.times, rtol=rtol, atol=atol, guard=kernel.guard, max_steps=100_000,
    )  # fmt: skip
    back = [kernel.coordinates.index(n) for n in request.numeric.coordinates]
    if info[0, 0] != 0:  # q_end: the state of the last accepted step
        q_fail = q_end[0][back]
        near = closest(request.kinematics, q_fail) if np.all(np.isfinite(q_fail)) else None
        hint = (
            f"; it is near the singular configuration {near[0]} (relative size {near[1]:.2g}), "
            f"where G is undefined for the independent velocities "
            f"{', '.join(request.independent)}"
            if near is not None and near[1] < 10 * NEAR
            else ""
        )
        raise MecatrailError(
            f"simulate: the compiled integrator stopped after {int(info[0, 1])} steps: "
            f"{status_message(int(info[0, 0]))}; state: "
            f"{_describe(request.numeric.coordinates, q_fail)}{hint}",
            field="state",
            value=dict(zip(request.numeric.coordinates, map(float, q_fail), strict=True)),
            allowed="a motion that stays off the singular configurations",
        )
    steps = {"method": "DOP853 (compiled)", "steps": int(info[0, 1])}
    return q_out[0][:, back], steps
