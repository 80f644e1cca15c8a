r"""Closed-loop tracking of a reference by any train: a gain-scheduled LQR on the kinematics.

The method is the linear-quadratic tracker about a feasible reference of Ljungqvist, Evestedt,
Axehill, Cirillo and Pettersson, *A path planning and path-following control framework for a
general 2-trailer with a car-like tractor*, J. Field Robotics 36 (2019), arXiv:1904.01651,
Sec. 6, applied to the time-parametrized reference and to any train mecatrail derives. With
the reduced state :math:`z` (lead body ``x, y``, heading, every hitch angle; trailer positions
follow from the hitch closures, wheel angles do not enter :math:`G`) and the independent
velocities :math:`u`:

.. math::
    \dot z = G_z(z)\,u,\qquad
    \delta\dot z \approx A(t)\,\delta z + B(t)\,\delta u,\quad
    A = \frac{\partial (G_z u_{ref})}{\partial z}\Big|_{ref},\ B = G_z(z_{ref}),

    u = u_{ref}(t) - K(t)\,(z - z_{ref}(t)),\qquad
    K = R^{-1}B^TP,\quad A^TP + PA - PBR^{-1}B^TP + W = 0,

:math:`W = w_S\,J^TJ + w_z I`, :math:`J = \partial S/\partial z` (the followed point),
:math:`R = w_u I`, all in the reference's frame (:func:`_schedule`). :math:`K` is found every
``update`` seconds along the reference (frozen-time Riccati,
:func:`scipy.linalg.solve_continuous_are`) and interpolated linearly.

Guarantee: along a reference of constant curvature and speed (a line, a circle) the error
dynamics in the reference's frame are time-invariant, so the LQR makes the reference locally
exponentially stable, forwards and in reverse, whenever :math:`(A, B)` is stabilizable (it is
for every train here while the reference moves). For slowly varying references the same
holds by the frozen-time argument; far from the reference, or where the reference stops
(:math:`(A, B)` loses stabilizability; the last gain is held), nothing is guaranteed: the
test runs say how far it reaches.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline
from threadpoolctl import threadpool_limits

from mecatrail.analysis.kinematics import solve
from mecatrail.constraints.derive import Constraints
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train
from mecatrail.motion.dense import Dense
from mecatrail.motion.saturate import saturate as _saturate
from mecatrail.numeric.evaluate import compiled as numeric
from mecatrail.simulation.initial import initial_state
from mecatrail.simulation.trajectory import Trajectory


@dataclass(frozen=True)
class Tracker:
    """The tracker's weights (its gains follow from them by the Riccati equation).

    Attributes
    ----------
    followed
        :math:`w_S`, weight of the followed point's position error [1/m^2].
    state
        :math:`w_z`, weight of each reduced coordinate's error [1/m^2, 1/rad^2].
    effort
        :math:`w_u`, weight of the inputs' deviation [s^2/rad^2 or s^2/m^2].
    update
        Spacing of the gain schedule along the reference [s].
    """

    followed: float = 100.0
    state: float = 1.0
    effort: float = 1.0
    update: float = 0.05

    def __post_init__(self) -> None:
        for name in ("followed", "state", "effort", "update"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise MecatrailError(
                    f"tracker {name}: {value!r} must be a positive number",
                    field=name,
                    value=value,
                    allowed="> 0",
                )


#: Right-hand-side evaluations after which a closed-loop run is refused as too stiff.
_MAX_CALLS = 400_000


def _reduced(train: Train) -> list[str]:
    return [*train.bodies[0].position, train.bodies[0].heading, *(h.angle for h in train.hitches)]


def _wrap(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2 * np.pi) - np.pi


def _setup(reference: Trajectory, base: Train | None) -> tuple[Any, ...]:
    """What :func:`track` and :func:`correction` share: the kinematics of the reference's
    independent velocities, their numeric form and parameter vector, the coordinate names,
    the indices of the reduced coordinates ``z`` and of the inputs, and which of ``z`` are
    angles."""
    train = reference.train
    kinematics = solve(base or train, reference.independent)
    nk = numeric(kinematics)
    p = np.array([train.parameter_values[n] for n in nk.parameters])
    coords = list(train.coordinates)
    reduced = _reduced(train)
    zi = [coords.index(n) for n in reduced]
    angles = np.array([n not in train.bodies[0].position for n in reduced])
    ui = [coords.index(n[: -len("_dot")]) for n in reference.independent]
    return kinematics, nk, p, coords, zi, angles, ui


@dataclass(frozen=True, eq=False)
class Run:
    """A simulated run: ``samples`` at the output times, ``fine`` at the integrator's own
    steps and the plan's fine grid (where its limits are checked, whatever the samples)."""

    samples: Trajectory
    fine: Trajectory


def track(
    plan: Dense,
    times: np.ndarray,
    initial: dict[str, float],
    tracker: Tracker | None,
    *,
    wheel_limit: float | None = None,
    base: Train | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    deadline: float | None = None,
) -> Run:
    """Drive ``plan.fine.train`` from ``initial`` along ``plan`` (a feasible plan), sampled
    at ``times`` (ending at the plan's end).

    The reference :math:`z_{ref}(t)`, :math:`u_{ref}(t)` is the plan's own
    (:class:`~mecatrail.motion.dense.Dense`, from its fine grid), never an interpolation
    of the output samples, and the integrator (DOP853) steps the same whatever ``times``
    are: the run at a time is the same for every ``dt`` (to the dense output's rounding).
    ``tracker=None`` drives open loop (the reference's inputs only). ``initial``: coordinates
    that differ from the reference's start (trailer positions follow from the hitches).
    ``wheel_limit`` [rad/s]: the input is projected (:func:`_saturate`) so that every wheel
    of the lead body, dependent ones too, keeps it. ``base``: the
    geometry whose derivation to reuse (the train with other parameter values).
    ``deadline``: a ``time.perf_counter()`` value; the run stops there with a
    :class:`MecatrailError` naming ``time_limit`` and how far it got.
    """
    reference = plan.fine
    train = reference.train
    names = reference.independent
    kinematics, nk, p, _coords, zi, angles, ui = _setup(reference, base)
    coords = list(train.coordinates)
    lead_wheels = [coords.index(w.name) for w in train.bodies[0].wheels]

    start = reference.at(0)
    start.update(initial)
    trailers = {n for body in train.bodies[1:] for n in body.position}
    for name in list(start):
        if name in trailers and name not in initial:
            del start[name]
    constraints = dataclasses.replace(kinematics.constraints, train=train)
    q0 = initial_state(constraints, start)
    position = _position_function(kinematics.constraints, train)
    schedule = None if tracker is None else _schedule(
        plan.t_end, plan.q, plan.qdot, tracker, nk, p, zi, ui, position)  # fmt: skip
    nz = len(zi)

    def control(t: float, q: np.ndarray) -> np.ndarray:
        q_ref, qdot_ref = plan.state(t)
        u = qdot_ref[ui]
        if schedule is None:
            return u
        zr = q_ref[zi]
        e = q[zi] - zr
        e[angles] = _wrap(e[angles])
        du = -_interp(schedule.times, schedule.gains, t) @ (_frame(float(zr[2]), nz) @ e)
        if wheel_limit is not None:
            return _saturate(nk.G(q, p)[lead_wheels], u, du, wheel_limit)
        return np.asarray(u + du, dtype=float)

    def rates(t: float, q: np.ndarray) -> np.ndarray:
        return np.asarray(nk.qdot(q, control(t, q), p))

    calls = [0]

    def rhs(t: float, q: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > _MAX_CALLS:
            raise MecatrailError(
                f"tracking: the closed loop needs ever smaller steps at t = {t:.6g} s (its "
                "gains are too high for this offset); start closer to the reference (a "
                "smaller --initial offset) or give the path more time; in Python, soften the "
                "gains with a larger effort weight, feedback=Tracker(effort=10)",
                field="feedback",
                value=t,
                allowed="a tracker whose closed loop is not stiff",
            )
        return rates(t, q)

    if deadline is not None and time.perf_counter() >= deadline:
        raise MecatrailError("tracking: out of time before the run began", field="time_limit",
                             value=0.0, allowed="a longer time limit")  # fmt: skip

    def timed(t: float, y: np.ndarray) -> np.ndarray:
        if deadline is not None and time.perf_counter() >= deadline:
            raise MecatrailError(
                f"tracking: out of time at t = {t:.3g} s of {plan.t_end:.3g} s",
                field="time_limit", value=float(t), allowed="a longer time limit",
            )  # fmt: skip
        return rhs(t, y)

    result = solve_ivp(timed, (0.0, plan.t_end), q0, method="DOP853", dense_output=True,
                       rtol=rtol, atol=atol)  # fmt: skip
    if result.status != 0 or result.sol is None:
        raise MecatrailError(f"tracking: the integrator stopped: {result.message}")
    info: dict[str, Any] = {"method": "DOP853", "rtol": rtol, "atol": atol}
    info["feedback"] = "LQR" if tracker else "none"
    if schedule is not None:
        info.update(riccati_solves=schedule.solves, riccati_failures=schedule.failures,
                    gain_points=int(schedule.times.size))  # fmt: skip
    info["steps"] = int(result.t.size - 1)
    check = np.union1d(result.t, reference.t[0::2])  # the steps and the plan's own grid
    return Run(_sampled(train, times, result.sol, rates, names, info),
               _sampled(train, check, result.sol, rates, names, dict(info)))  # fmt: skip


def _sampled(
    train: Train, times: np.ndarray, sol: Any, rates: Any, names: tuple[str, ...],
    info: dict[str, Any],
) -> Trajectory:  # fmt: skip
    """The run at ``times`` from the integrator's dense output, its rates from the law."""
    q = np.asarray(sol(times)).T
    qdot = np.array([rates(t, x) for t, x in zip(times, q, strict=True)])
    return Trajectory(train, np.asarray(times, dtype=float), q, qdot, names, info)


def _interp(times: np.ndarray, table: np.ndarray, t: float) -> np.ndarray:
    k = min(max(int(np.searchsorted(times, t)) - 1, 0), len(times) - 2)
    w = min(max((t - times[k]) / (times[k + 1] - times[k]), 0.0), 1.0)
    return np.asarray((1 - w) * table[k] + w * table[k + 1])


def _position_function(constraints: Constraints, train: Train) -> Any:
    """The followed point's position as a function of the full coordinates (eq. 23), at
    ``train``'s parameter values."""
    hitched = constraints.hitched_positions
    values = {symbol(p.name): p.value for p in train.parameters}
    target = [hitched[symbol(n)].subs(values) for n in train.bodies[-1].position]
    return sp.lambdify([list(constraints.coordinates)], target, modules="numpy")


def _frame(psi: float, nz: int) -> np.ndarray:
    r""":math:`T = \operatorname{diag}(R(\psi)^T, I)`: lead position errors in the
    reference's frame, angle errors as they are."""
    t, (c, s) = np.eye(nz), (math.cos(psi), math.sin(psi))
    t[:2, :2] = [[c, s], [-s, c]]
    return t


@dataclass(frozen=True, eq=False)
class Schedule:
    """Gains ``(points, inputs, states)`` at ``times``; ``solves`` Riccati solves tried,
    ``failures`` of them without a stabilizing solution (the last gain held there)."""

    times: np.ndarray
    gains: np.ndarray
    solves: int
    failures: int


@threadpool_limits.wrap(limits=1, user_api="blas")  # 6x6 Riccati: 4.8 ms; 2 threads: 49
def _schedule(
    t_end: float,
    q_of: Any,
    qdot_of: Any,
    tracker: Tracker,
    nk: Any,
    p: np.ndarray,
    zi: list[int],
    ui: list[int],
    position: Any,
) -> Schedule:
    r"""Gains :math:`K_b` on the errors in the reference's frame, :math:`e_b = T e`, whose
    linearization :math:`A_b = TAT^T + \operatorname{diag}(-\omega J, 0)`, :math:`B_b = TB`
    is constant along lines and circles; a gain is reused while :math:`(A_b, B_b)` changes by
    less than 1e-3 (relative), so those cost one Riccati solve. Where a solve fails (the
    reference stands: :math:`(A, B)` is not stabilizable) the last gain is held, zero before
    the first; the failures are counted, and a schedule without any gain is refused."""
    times = np.linspace(0.0, t_end, max(2, math.ceil(t_end / tracker.update) + 1))
    nz, m = len(zi), len(ui)
    table = np.zeros((times.size, m, nz))
    last = np.zeros((m, nz))
    solved: tuple[np.ndarray, np.ndarray] | None = None
    solves = failures = 0
    h = 1e-6
    spin = np.zeros((nz, nz))
    for k, t in enumerate(times):
        q, qdot = q_of(t), qdot_of(t)
        u = qdot[ui]
        a = np.zeros((nz, nz))
        jac = np.zeros((2, nz))
        for j, index in enumerate(zi):
            plus, minus = q.copy(), q.copy()
            plus[index] += h
            minus[index] -= h
            a[:, j] = (nk.qdot(plus, u, p)[zi] - nk.qdot(minus, u, p)[zi]) / (2 * h)
            jac[:, j] = (np.array(position(plus)) - np.array(position(minus))) / (2 * h)
        frame = _frame(float(q[zi[2]]), nz)
        spin[:2, :2] = [[0.0, qdot[zi[2]]], [-qdot[zi[2]], 0.0]]
        a_b = frame @ a @ frame.T + spin
        b_b = frame @ nk.G(q, p)[zi]
        scale = 1.0 + np.abs(a_b).max() + np.abs(b_b).max()
        if solved is None or (
            np.abs(a_b - solved[0]).max() + np.abs(b_b - solved[1]).max() > 1e-3 * scale
        ):
            jac_b = jac @ frame.T
            w = tracker.followed * jac_b.T @ jac_b + tracker.state * np.eye(nz)
            r = tracker.effort * np.eye(m)
            solves += 1
            try:
                x = scipy.linalg.solve_continuous_are(a_b, b_b, w, r)
                last = np.linalg.solve(r, b_b.T @ x)
                solved = (a_b, b_b)
            except (np.linalg.LinAlgError, ValueError):
                failures += 1  # not stabilizable here (the reference stops): hold the last
        table[k] = last
    if solved is None:
        raise MecatrailError(
            f"tracking: no stabilizing gain anywhere along the reference (the Riccati "
            f"equation failed at all {solves} points tried; does the reference move?); "
            "drive without feedback or change the path",
            field="feedback",
            value=solves,
            allowed="a reference along which the linearized train is stabilizable",
        )
    return Schedule(times, table, solves, failures)


def correction(
    reference: Trajectory, tracker: Tracker | None = None, *, base: Train | None = None
) -> Any:
    r"""The tracker's feedback on its own, for a plant that is not this kinematic model:
    a function ``(t, measured) -> {rate name: correction}`` with

    .. math:: \delta\dot q = G(q_{ref}(t))\,\bigl(-K(t)\,T(t)\,(z - z_{ref}(t))\bigr),

    ``measured`` holding the reduced coordinates :math:`z` (lead ``x, y``, heading, every
    hitch angle) by name; every rate of :math:`\dot q` (``phi4_dot`` too) is returned.
    Added to the reference's rates it is the law :func:`track` integrates.
    """
    train = reference.train
    reduced = _reduced(train)
    kinematics, nk, p, coords, zi, angles, ui = _setup(reference, base)
    position = _position_function(kinematics.constraints, train)
    q_of = make_interp_spline(reference.t, reference.q, k=3)
    qdot_of = make_interp_spline(reference.t, reference.qdot, k=3)
    t_end = float(reference.t[-1])
    schedule = _schedule(t_end, q_of, qdot_of, tracker or Tracker(), nk, p, zi, ui, position)
    times, table = schedule.times, schedule.gains
    rates = [f"{n}_dot" for n in coords]

    def law(t: float, measured: Any) -> dict[str, float]:
        q = q_of(min(max(t, float(reference.t[0])), float(reference.t[-1])))
        e = np.array([measured[n] for n in reduced]) - q[zi]
        e[angles] = _wrap(e[angles])
        du = -_interp(times, table, t) @ (_frame(float(q[zi[2]]), len(zi)) @ e)
        return dict(zip(rates, (nk.G(q, p) @ du).tolist(), strict=True))

    return law
