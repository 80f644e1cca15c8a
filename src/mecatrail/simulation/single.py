"""One trajectory on the compiled DOP853 (``simulate(..., backend="compiled")``), and what
both backends of a single run share: the work bound and the messages naming where a run
stopped.

A run stops with a :class:`~mecatrail.core.errors.MecatrailError` that says, on either
backend, the time, the state and -- where the state is near one -- the singular
configuration (the factor of :math:`G` that vanishes,
:func:`~mecatrail.analysis.singular.closest`). The compiled integrator does not report the
time it stopped at; with constant inputs (the only ones it takes) every independent
coordinate advances exactly as :math:`q_i(t) = q_i(0) + u_i t`, so the time is read off the
one with the largest rate.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mecatrail.analysis.chain.factors import closest_of
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT
from mecatrail.simulation.events import NEAR
from mecatrail.simulation.request import Request

__all__ = [
    "EVALUATIONS_PER_STEP", "MAX_STEPS", "check_max_steps", "compiled_run", "near_hint",
    "too_much_work", "where",
]  # fmt: skip

MAX_STEPS = 100_000
"""Default work bound of a single run: steps of the compiled DOP853; the SciPy backend
allows :data:`EVALUATIONS_PER_STEP` times as many evaluations of the right-hand side."""

EVALUATIONS_PER_STEP = 12
"""Evaluations of the right-hand side per DOP853 step (its stages)."""


def check_max_steps(max_steps: object) -> int:
    """``max_steps`` as an int, refused unless it is a whole number >= 1."""
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 1:
        raise MecatrailError(
            f"max_steps: {max_steps!r} is not a whole number >= 1",
            field="max_steps",
            value=max_steps,
            allowed="a whole number >= 1",
        )
    return int(max_steps)


def describe(names: Sequence[str], q: np.ndarray) -> str:
    """``x_C=0.1, y_C=2, ...`` for a message."""
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, q, strict=True))


def where(request: Request, t: float, q: np.ndarray) -> str:
    """``t = ... s; state: ...`` for a message."""
    return f"t = {t:.9g} s; state: {describe(request.numeric.coordinates, q)}"


def near_hint(request: Request, q: np.ndarray) -> str:
    """``"; it is near the singular configuration ..."`` if ``q`` is near one, else ``""``."""
    near = _near(request, q)
    if near is None:
        return ""
    return f"; it is near the singular configuration {near[0]} (relative size {near[1]:.2g})"


def _near(request: Request, q: np.ndarray) -> tuple[str, float] | None:
    near = closest_of(request.kinematics, q) if np.all(np.isfinite(q)) else None
    return near if near is not None and near[1] < 10 * NEAR else None


def too_much_work(
    request: Request, t: float, q: np.ndarray, max_steps: int, spent: str
) -> MecatrailError:
    """The error of a run that used up its work bound at time ``t``."""
    t_end = float(request.times[-1])
    return MecatrailError(
        f"simulate: stopped at {where(request, t, q)}: the integrator used up its work bound, "
        f"max_steps = {max_steps:,} ({spent}), {t:.6g} s into t_end = {t_end:g} s"
        f"{near_hint(request, q)}; shorten t_end, loosen rtol/atol or raise max_steps",
        field="max_steps",
        value=max_steps,
        allowed=f"enough steps for t_end = {t_end:g} s",
    )


def _time_of(request: Request, u: np.ndarray, q: np.ndarray) -> float | None:
    """The time the state ``q`` was reached, from the independent coordinate with the
    largest constant rate (``None`` if every rate is zero)."""
    if not np.any(u != 0) or not np.all(np.isfinite(q)):
        return None
    k = int(np.argmax(np.abs(u)))
    i = request.numeric.coordinates.index(request.independent[k][: -len(DOT)])
    return float((q[i] - request.q0[i]) / u[k])


def compiled_run(
    request: Request, rtol: float, atol: float, reduce: bool, max_steps: int = MAX_STEPS
) -> tuple[np.ndarray, dict[str, object]]:
    """Integrate ``request`` on the compiled DOP853 (one batch row); the samples in
    ``request.numeric.coordinates`` order and the run's info."""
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
        request.times, rtol=rtol, atol=atol, guard=kernel.guard, max_steps=max_steps,
    )  # fmt: skip
    back = [kernel.coordinates.index(n) for n in request.numeric.coordinates]
    if info[0, 0] != 0:  # q_end: the state of the last accepted step
        raise _stopped(request, u, q_end[0][back], int(info[0, 0]), int(info[0, 1]), max_steps,
                       status_message(int(info[0, 0])))  # fmt: skip
    steps = {"method": "DOP853 (compiled)", "steps": int(info[0, 1])}
    return q_out[0][:, back], steps


def _stopped(
    request: Request,
    u: np.ndarray,
    q_fail: np.ndarray,
    status: int,
    accepted: int,
    max_steps: int,
    reason: str,
) -> MecatrailError:
    """The error of a compiled run that stopped: the singular configuration first where the
    state is near one, as the SciPy backend says it."""
    t = _time_of(request, u, q_fail)
    at = where(request, t, q_fail) if t is not None else (
        f"state: {describe(request.numeric.coordinates, q_fail)}"
    )  # fmt: skip
    state = dict(zip(request.numeric.coordinates, map(float, q_fail), strict=True))
    near = _near(request, q_fail)
    if near is not None:
        return MecatrailError(
            f"simulate: stopped at {at}: the state reaches the singular configuration "
            f"{near[0]} (relative size {near[1]:.2g}), where G is undefined for the "
            f"independent velocities {', '.join(request.independent)} (the compiled "
            f"integrator: {reason} after {accepted} steps)",
            field="state",
            value=t if t is not None else state,
            allowed=f"states with {near[0].replace('= 0', '!= 0')}",
        )
    if status == 1 and t is not None:  # too many steps
        return too_much_work(request, t, q_fail, max_steps, "steps of the compiled DOP853")
    return MecatrailError(
        f"simulate: the compiled integrator stopped at {at}: {reason} after {accepted} steps",
        field="state",
        value=state,
        allowed="a motion that stays off the singular configurations",
    )
