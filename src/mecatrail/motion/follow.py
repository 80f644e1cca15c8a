r"""``follow``: drive a train so that its last trailer's axle centre follows a path.

Without feedback and from the reference's own start, the result is the exact plan
(:mod:`mecatrail.motion.plan`): flat trains get it algebraically from the path's
derivatives, others from the hitch ODEs integrated in their stable direction. With
``feedback`` (or from an ``initial`` offset) the train is simulated in closed loop
(:mod:`mecatrail.motion.tracking`) or, with ``feedback=False``, open loop on the plan's
inputs -- which, in reverse, shows the instability the tracker removes.

The reference of the followed point is :attr:`Trajectory.reference` (``(N, 2)``
array, the columns ``x_ref``, ``y_ref`` of ``mecatrail follow``'s table).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path as FilePath
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.limits import MAX_T_END
from mecatrail.model.source import Source, as_scenario
from mecatrail.motion.dense import dense, largest_info
from mecatrail.motion.flatness import Structure, structure
from mecatrail.motion.grid import check_samples
from mecatrail.motion.limits import HITCH_LIMIT, advice, check_hitch, check_limit, check_wheels
from mecatrail.motion.path import Path, expression_path, read_waypoints, waypoint_path
from mecatrail.motion.plan import independent_of, retime, trajectory
from mecatrail.motion.reference import Reference
from mecatrail.motion.tracking import Tracker, track
from mecatrail.simulation.times import sample_times
from mecatrail.simulation.trajectory import Trajectory


def _path(
    st: Structure,
    path: Mapping[str, object] | None,
    waypoints: ArrayLike | str | FilePath | None,
    speed: float | None,
) -> Path:
    train = st.train
    items = dict(path or {})
    followed = st.followed
    extras = (train.bodies[0].heading, train.hitches[0].angle)
    allowed = (*followed, *extras)
    for name in items:
        if name not in allowed:
            raise unknown_name("path coordinate", name, allowed)
    given_extra = [n for n in items if n in extras]
    if given_extra and not st.omnidirectional:
        raise MecatrailError(
            f"path {given_extra[0]}: only an omnidirectional lead has its heading free (a flat "
            f"output); {train.bodies[0].name} of {train.name or 'this train'} cannot be "
            f"given {given_extra[0]}",
            field="path",
            value=given_extra[0],
            allowed=", ".join(followed),
        )
    if len(given_extra) > 1:
        raise MecatrailError(
            f"path: give {extras[0]} or {extras[1]}, not both",
            field="path",
            value=given_extra,
            allowed=f"one of {', '.join(extras)}",
        )
    if waypoints is not None:
        if any(n in items for n in followed):
            raise MecatrailError(
                f"path: {', '.join(followed)} come from the waypoints; do not give them too",
                field="path",
            )
        if speed is None:
            raise MecatrailError("waypoints: need a speed [m/s]", field="speed")
        points = (
            read_waypoints(waypoints)
            if isinstance(waypoints, str | FilePath)
            else np.asarray(waypoints, dtype=float)
        )
        base = waypoint_path(points, float(speed), followed)
        if not given_extra:
            return base
        extra = expression_path({given_extra[0]: items[given_extra[0]]})
        names = (*base.names, *extra.names)
        return Path(names, base.functions + extra.functions, base.t_end, base.text)
    missing = [n for n in followed if n not in items]
    if missing:
        raise MecatrailError(
            f"path: too few coordinates: {', '.join(missing)} missing (the path is the last "
            f"trailer's axle centre {', '.join(followed)}; or give waypoints)",
            field="path",
            value=sorted(items),
            allowed=f"{', '.join(followed)} (and optionally {' or '.join(extras)})",
        )
    return expression_path({n: items[n] for n in (*followed, *given_extra)})


def _plain(value: object) -> str:
    """``value`` for a message: a NumPy scalar as the Python number it holds."""
    return repr(value.item() if isinstance(value, np.generic) else value)


def _seconds(value: float) -> str:
    """A time for a message: ``1e+06``, ``-2``, or all the digits where ``g`` would round."""
    return f"{value:g}" if float(f"{value:g}") == value or not math.isfinite(value) else repr(value)


def _horizon(value: object) -> float:
    """The horizon of a ``follow``: a number of seconds in ``(0, MAX_T_END]``."""
    allowed = f"a time in (0, {_seconds(MAX_T_END)}] s"
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, int | float | np.integer | np.floating
    ):
        raise MecatrailError(f"t_end: {_plain(value)} is not a number", field="t_end",
                             value=value, allowed=allowed)  # fmt: skip
    try:
        end = float(value)
    except OverflowError:  # an int beyond the doubles
        end = math.inf
    if math.isfinite(end) and end > MAX_T_END:
        raise MecatrailError(
            f"t_end: {_seconds(end)} s is longer than the longest run, {_seconds(MAX_T_END)} s "
            "(11.6 days); follow a shorter horizon",
            field="t_end",
            value=end,
            allowed=allowed,
        )
    if not (end > 0 and math.isfinite(end)):
        raise MecatrailError(f"t_end: {_seconds(end)} s must be {allowed}", field="t_end",
                             value=end, allowed=allowed)  # fmt: skip
    return end


def _feedback(feedback: object) -> Tracker | None:
    """The tracker ``feedback`` asks for: ``True`` (or ``numpy.True_``) the default one, a
    :class:`Tracker` itself, ``False`` none; anything else is refused (``None`` and ``0`` are
    not switches)."""
    if isinstance(feedback, np.bool_):
        feedback = bool(feedback)
    if feedback is True:
        return Tracker()
    if isinstance(feedback, Tracker):
        return feedback
    if feedback is False:
        return None
    raise MecatrailError(
        f"feedback: {_plain(feedback)} is not True, False or a Tracker",
        field="feedback",
        value=feedback,
        allowed="True (the default tracker), a Tracker(...), or False (no feedback)",
    )


def _samples(horizon: float, dt: float) -> np.ndarray:
    times = sample_times(horizon, dt)
    check_samples(times.size, horizon, dt)
    return times


def follow(
    source: Source,
    path: Mapping[str, object] | None = None,
    *,
    waypoints: ArrayLike | str | FilePath | None = None,
    speed: float | None = None,
    reverse: bool = False,
    initial: Mapping[str, float] | None = None,
    feedback: bool | Tracker = False,
    hitch_limit: float = HITCH_LIMIT,
    wheel_limit: float | None = None,
    slow_down: bool = False,
    t_end: float | None = None,
    dt: float = 0.01,
    parameters: Mapping[str, float] | None = None,
) -> Trajectory:
    r"""Drive ``source`` so that its last trailer's axle centre follows a path.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`, with at least one trailer.
    path
        ``{"x_S": "0.3*t", "y_S": "0.5*sin(0.4*t)"}``: the followed point (the last
        trailer's ``x_S<k>``, ``y_S<k>``) as expressions in ``t``; optionally ``psi`` or the
        first hitch angle as well (omnidirectional leads only; default hitch angle 0).
    waypoints, speed
        Instead of ``x``, ``y`` expressions: points ``(n, 2)`` or a CSV file with columns
        ``x, y`` [m], followed at ``speed`` [m/s] along a quintic spline.
    reverse
        The trailer leads: its heading points against its travel (backing into a bay).
    initial
        Start coordinates that differ from the reference's (``{"y_C": 0.2}``); then the
        train is simulated from there, with or without feedback.
    feedback
        ``True`` (default weights) or a :class:`Tracker`: closed loop; ``False``: the plan,
        or open loop on its inputs from ``initial``. Nothing else is accepted.
    hitch_limit
        :math:`\alpha_{max}` [rad] for every hitch, default
        :data:`~mecatrail.motion.limits.HITCH_LIMIT` (1.4 rad), ``math.inf`` for none. The
        plan and every simulated run are held to it, on the plan's fine grid and the run's
        own steps (never the output samples): the first point beyond is refused with its
        time and value, the same at every ``dt``.
    wheel_limit
        :math:`\dot\varphi_{max}` [rad/s] for the lead body's wheels: a plan beyond it is
        refused (or retimed, ``slow_down``); in closed loop the tracker's input is projected
        onto the nearest admissible one (every lead wheel, dependent ones too, within the
        limit; :func:`~mecatrail.motion.saturate.saturate`); every run is checked, on the
        same grids as the hitch.
    slow_down
        Retime the reference (same path, slower) so that ``wheel_limit`` holds.
    t_end, dt
        Duration in (0, 1e6] s (default: the waypoints' length over the speed, else the
        scenario's) and sampling interval [s]; the plan, what is simulated and the limits do
        not depend on ``dt``, only where the result is sampled; at most
        :data:`~mecatrail.motion.grid.MAX_SAMPLES` (1,000,000) samples.
    parameters
        Parameter values to change.

    Returns
    -------
    Trajectory
        ``t``, every coordinate, every rate; :attr:`~Trajectory.reference` the followed point's
        reference at the sample times, ``info["mode"]`` (``"plan"``, ``"closed loop"``,
        ``"open loop"``), ``info["flatness"]``, the limits, the largest |hitch angle| and
        |lead wheel rate| found on the fine grid (``info["largest_alpha"]``,
        ``info["largest_wheel_rate"]``), and (closed loop) ``info["riccati_failures"]``.

    Examples
    --------
    >>> traj = follow("four-mecanum-trailer", {"x_S": "0.2*t", "y_S": "0"}, t_end=1.0)
    >>> round(float(traj["x_S"][-1]), 9), round(float(traj["alpha"][-1]), 9)
    (0.2, 0.0)
    """
    tracker = _feedback(feedback)
    scenario = as_scenario(source, "follow")
    base = scenario.train
    train = base.with_parameters(dict(parameters)) if parameters else base
    st = structure(train, base)
    reference_path = _path(st, path, waypoints, speed)
    horizon = _horizon(t_end if t_end is not None else reference_path.t_end or scenario.t_end)
    times = _samples(horizon, dt)
    if slow_down and wheel_limit is None:
        raise MecatrailError("slow_down: needs a wheel limit", field="slow_down")
    hitch_limit = check_limit("hitch_limit", hitch_limit)
    if wheel_limit is not None:
        wheel_limit = check_limit("wheel_limit", wheel_limit)
    reference = Reference(st, reference_path, horizon, reverse)
    independent = independent_of(base, scenario.drives)
    info: dict[str, Any] = {"path": reference_path.text, "reverse": reverse, "flatness": st.why}
    info["hitch_limit"] = hitch_limit
    if wheel_limit is not None:
        info["wheel_limit"] = wheel_limit
    info["horizon"] = horizon
    if reference_path.t_end is not None:
        info["path_t_end"] = reference_path.t_end
        info["speed"] = float(speed) if speed is not None else None
    headings = reference.headings
    conflicts = headings.conflicts if headings is not None else ()
    if headings is not None:
        info["hitch_ode"] = "; ".join(
            f"{'forwards' if r.forward else 'reversing'} {r.t0:.4g}-{r.t1:.4g} s"
            for r in headings.runs
        )
    timing = None
    if slow_down and wheel_limit is not None:
        timing = retime(reference, train, wheel_limit, dt, horizon, base)
        plan = trajectory(train, reference, timing.tau, independent, info, timing.rate,
                          timing.t, base)  # fmt: skip
        info["retimed"] = f"{horizon:g} s -> {timing.t[-1]:g} s"
    else:
        plan = trajectory(train, reference, times, independent, info, base=base)
    fine = dense(train, reference, independent, timing, base)
    why = advice("plan")
    if conflicts:
        t_c, gap = conflicts[0]
        why += (
            f" (at t = {t_c:.4g} s the path turns from reversing to driving forwards, where "
            f"the lead's heading would have to jump by {gap:.3g} rad: a train that is not flat "
            "cannot follow it exactly there)"
        )
    # the limits hold on the plan's fine grid, whatever the samples (issue 20, F2)
    check_hitch(fine.fine, hitch_limit, why)
    check_wheels(fine.fine, wheel_limit)
    followed = np.column_stack([plan[n] for n in st.followed])
    if tracker is None and not initial:
        result = plan
        result.info["mode"] = "plan"
        result.info.update(fine.largest())
    else:
        run = track(fine, plan.t, dict(initial or {}), tracker, wheel_limit=wheel_limit,
                    base=base)  # fmt: skip
        result = run.samples
        kind = "closed loop" if tracker is not None else "open loop"
        result.info.update(info)
        result.info["mode"] = kind
        most = float(fine.largest()["largest_alpha"])
        check_hitch(run.fine, hitch_limit, advice(kind, reverse=reverse, reference=most))
        slower = (
            "the tracker's corrections go beyond it"
            if tracker is not None
            else "open loop: start closer to the reference or use --feedback"
        )
        check_wheels(run.fine, wheel_limit, slower)
        result.info.update(largest_info(run.fine))
    result.info["plan_spline_error"] = fine.error
    if not (np.all(np.isfinite(result.q)) and np.all(np.isfinite(result.qdot))):
        raise MecatrailError("follow: the motion is not finite")  # pragma: no cover
    return dataclasses.replace(result, reference=followed)

