r"""Odometry of a whole train from a log of wheel angles (and hitch angles, a gyro).

Per sample interval :math:`[t_k, t_{k+1}]` the lead body's twist follows from the wheel
angle deltas through its derived wheel rows, in least squares where the body is
over-actuated (:meth:`~mecatrail.analysis.body.BodyMap.twist`; the map is linear, so the
increment is the twist of :math:`\Delta\varphi/\Delta t` times :math:`\Delta t`):

.. math:: A\,d_k = -c\odot\Delta\varphi_k, \qquad d_k = (d_\xi, d_\eta, d_\psi)

with :math:`d_\psi = \Delta\psi_{\mathrm{gyro}}` where the log has ``psi``. The pose then
follows by the SE(2) exponential (``exact``, no error for a constant twist) or by
semi-implicit Euler (``euler``, as ros2_controllers integrates) -- :mod:`~mecatrail.
estimation.se2`. Trailers follow from the logged hitch angles or from integrating the
train's kinematics (:mod:`~mecatrail.estimation.trailers`); the residuals of what the log
over-determines form the :class:`~mecatrail.estimation.slip.SlipReport`. Rates are central
finite differences of the poses (:func:`~mecatrail.numeric.difference.gradient`,
second order on the log's time grid).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mecatrail.analysis.body import BodyMap, TwistFit
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT
from mecatrail.estimation import se2
from mecatrail.estimation.checks import plain
from mecatrail.estimation.compiled import odometry_code
from mecatrail.estimation.log import Log, LogOptions, from_table, read_log
from mecatrail.estimation.slip import Residual, SlipReport
from mecatrail.estimation.thresholds import (
    HITCH_RESOLUTION,
    SLIP_THRESHOLD,
    STEPS,
    TRAILER_FLOOR,
    lead_bounds,
    trailer_bounds,
)
from mecatrail.estimation.trailers import integrate_train, rolling_rates
from mecatrail.model.source import Source, as_scenario
from mecatrail.numeric.difference import gradient
from mecatrail.simulation.trajectory import Trajectory

#: Default threshold of the slip report's gyro row [rad/s] (the wheel rows' defaults follow
#: from the sensors' resolution: :mod:`~mecatrail.estimation.thresholds`).
GYRO_THRESHOLD = 0.05
_AGREE = 1e-9

LogLike = Log | str | Path | Mapping[str, object]


@dataclass(frozen=True, eq=False)
class Odometry(Trajectory):
    """A :class:`~mecatrail.simulation.trajectory.Trajectory` estimated from a log, with its
    slip and consistency :attr:`report`.

    Attributes
    ----------
    report
        The residuals of the over-determined constraints along the log
        (:class:`~mecatrail.estimation.slip.SlipReport`).
    """

    report: SlipReport | None = None


def odometry(
    source: Source,
    log: LogLike,
    *,
    initial: Mapping[str, float] | None = None,
    method: str = "exact",
    options: LogOptions | None = None,
    slip_threshold: float | None = None,
    trailer_threshold: float | None = None,
    gyro_threshold: float = GYRO_THRESHOLD,
    hitch_resolution: float = HITCH_RESOLUTION,
    substeps: int = 1,
) -> Odometry:
    r"""Poses of every body of the train from a log.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`; a scenario supplies the initial pose.
    log
        A :class:`~mecatrail.estimation.log.Log`, a file (CSV, Parquet, ROS bag) or arrays
        by column name (``t``, ``phi1`` ..., optionally ``psi``, ``alpha`` ..., ``theta1``
        ...).
    initial
        Initial coordinates [m, rad]; default the scenario's, else 0. Trailer positions
        follow from the hitch (eq. 23). With a gyro, ``psi`` is the heading at the first
        sample and the gyro gives its change. A logged coordinate given here must agree.
    method
        ``exact`` (SE(2) exponential) or ``euler`` (semi-implicit Euler).
    options
        How to read a file or check arrays (:class:`~mecatrail.estimation.log.LogOptions`).
    slip_threshold
        Residual magnitude [m/s] that flags an interval in the lead body's wheel rows;
        default from the encoders' resolution where the log counts ticks (two ticks per
        wheel at the median interval, :func:`~mecatrail.estimation.thresholds.lead_bounds`),
        else :data:`~mecatrail.estimation.thresholds.SLIP_THRESHOLD` (0.005 m/s).
    trailer_threshold
        The same for the trailers' rows; default per row from the hitch sensors' and the
        trailer encoders' resolution
        (:func:`~mecatrail.estimation.thresholds.trailer_bounds`).
    gyro_threshold
        The same for the gyro row [rad/s].
    hitch_resolution
        The hitch-angle sensors' reading error [rad] (their step, or about three standard
        deviations of their noise) for the trailers' default thresholds; default one step
        of a 14-bit sensor, 3.8e-4 rad.
    substeps
        Runge-Kutta steps per interval for trailers without logged hitch angles.

    Returns
    -------
    Odometry
        A trajectory (every coordinate, every rate) with the slip report.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> log = {"t": t, **{f"phi{i}": 2.0 * t for i in range(1, 5)}}   # 0.1 m/s ahead
    >>> est = odometry("four-mecanum", log, initial={"psi": 0.0})
    >>> round(float(est["x_C"][-1]), 12), float(est.report.flags.sum())
    (0.1, 0.0)
    """
    scenario = as_scenario(source, "odometry")
    train = scenario.train
    if method not in se2.METHODS:
        raise MecatrailError(
            f"method: {method!r} is not one of {', '.join(se2.METHODS)}",
            field="method",
            value=method,
            allowed=", ".join(se2.METHODS),
        )
    for name, value in (
        ("slip_threshold", slip_threshold),
        ("trailer_threshold", trailer_threshold),
        ("gyro_threshold", gyro_threshold),
        ("hitch_resolution", hitch_resolution),
    ):
        if value is None and name in ("slip_threshold", "trailer_threshold"):
            continue
        if not _positive(value):
            raise MecatrailError(f"{name}: {plain(value)} must be a positive number", field=name)
    data = _as_log(log, train, options)
    t, dt = data.t, np.diff(data.t)
    typical = float(np.median(dt))  # the interval the default thresholds assume
    lead = train.bodies[0]
    given = dict(initial or {})
    values = {k: v for k, v in scenario.initial}
    values.update(given)
    for name in data.values:
        if name in given and name != lead.heading and abs(given[name] - data[name][0]) > _AGREE:
            raise MecatrailError(
                f"initial value {name}: {plain(given[name])} disagrees with the log's first "
                f"value {plain(data[name][0])}; leave it out",
                field=name,
                value=given[name],
            )
        if name != lead.heading:
            values[name] = float(data[name][0])
    code = odometry_code(train, scenario.independent)  # derived once per train and machine
    q0 = code.initial_state(values)
    start = dict(zip(train.coordinates, q0.tolist(), strict=True))

    # the lead body: twist increments from the wheel deltas (and the gyro)
    lead_map = code.bodies[0]
    wheels = np.column_stack([data[w] for w in lead_map.wheels])
    rates = np.diff(wheels, axis=0) / dt[:, None]
    residuals: list[Residual] = []
    gyro = lead.heading in data
    omega = np.diff(data[lead.heading]) / dt if gyro else None
    fit = _wheel_fit(lead_map, rates)
    if omega is not None:
        chosen = lead_map.twist(rates, omega)
        if fit is not None:
            residuals.append(
                Residual(
                    f"gyro {lead.heading}{DOT}", fit.twist[:, 2] - omega, "rad/s", gyro_threshold
                )
            )
    else:
        # without a gyro the wheels must determine the twist (twist() raises, naming why)
        chosen = fit if fit is not None else lead_map.twist(rates)
    shown, unknowns = (fit, 3) if fit is not None else (chosen, 2)
    if len(shown.labels) > unknowns:  # more rows than the fit's unknowns: over-determined
        design = lead_map.A[:, :unknowns]
        bounds = lead_bounds(design, lead_map.c, lead_map.wheel_of_row, data.ticks_per_rev, typical)
        for j, label in enumerate(shown.labels):
            limit = slip_threshold if slip_threshold is not None else float(bounds[j])
            residuals.append(Residual(label, shown.residual[:, j], "m/s", limit))
    increments = chosen.twist * dt[:, None]
    psi0 = start[lead.heading]
    headings = psi0 + (data[lead.heading] - data[lead.heading][0]) if gyro else None
    poses = se2.integrate(
        (start[lead.position[0]], start[lead.position[1]], psi0), increments, method, headings
    )
    q = {lead.position[0]: poses[:, 0], lead.position[1]: poses[:, 1], lead.heading: poses[:, 2]}
    q.update({w: data[w] for w in lead_map.wheels})
    info: dict[str, object] = {"method": method, "log": data.source}

    # trailers: from the logged hitch angles, or integrated
    hitches = [h.angle for h in train.hitches]
    logged = [a for a in hitches if a in data]
    if logged and len(logged) != len(hitches):
        missing = [a for a in hitches if a not in data]
        raise MecatrailError(
            f"log: has {', '.join(logged)} but not {', '.join(missing)}; log every hitch angle "
            "or none",
            field=missing[0],
        )
    if hitches and logged:
        q.update({a: data[a] for a in hitches})
        info["trailers"] = "hitch angles logged (eq. 23)"
    elif hitches:
        u = _lead_velocities(code.independent, lead_map, chosen.twist, poses, dt, train)
        integrated = integrate_train(code, q0, u, dt, substeps)
        for a in hitches:
            q[a] = integrated[:, train.coordinates.index(a)]
        info["trailers"] = f"integrated (RK4, {substeps} substeps per interval)"
    if hitches:
        q.update(code.positions(q))
    heading = q[lead.heading]
    for k, (body, hitch) in enumerate(zip(train.bodies[1:], train.hitches, strict=True), 1):
        heading = heading + q[hitch.angle]
        trailer_pose = np.column_stack([q[body.position[0]], q[body.position[1]], heading])
        d = se2.relative(trailer_pose)
        bmap = code.bodies[k]
        steps = rolling_rates(bmap, d)
        for j, w in enumerate(bmap.wheels):
            q[w] = start[w] + np.concatenate([[0.0], np.cumsum(steps[:, j])])
        if trailer_threshold is not None:
            limits = np.full(len(bmap.rows.labels), float(trailer_threshold))
        else:
            speed = float(np.max(np.hypot(d[:, 0], d[:, 1]) / dt))
            encoders = data.ticks_per_rev if any(w in data for w in bmap.wheels) else None
            resolution = hitch_resolution if logged else None
            limits = trailer_bounds(
                bmap.A, bmap.c, k, code.lengths, typical, speed, resolution, encoders
            )
        residuals += _trailer_residuals(bmap, d, data, dt, bool(logged), limits)

    qs = np.empty((t.size, len(train.coordinates)))
    for j, n in enumerate(train.coordinates):
        qs[:, j] = q[n]
    qdot = gradient(qs, t)
    chosen_by = {
        "lead_threshold": "given" if slip_threshold is not None else (
            f"{STEPS:g} ticks of {data.ticks_per_rev:g} per revolution per wheel"
            if data.ticks_per_rev is not None
            else f"{SLIP_THRESHOLD:g} m/s (wheel angles in radians: resolution unknown)"
        ),
        "trailer_threshold": "given" if trailer_threshold is not None else (
            f"{TRAILER_FLOOR:g} m/s"
            + (f" + hitch sensors of {hitch_resolution:.3g} rad" if logged else "")
        ),
        "median_interval": typical,
    }  # fmt: skip
    report = SlipReport(t[:-1], t[1:], tuple(residuals), data.skipped, method, chosen_by)
    info["skipped_rows"] = data.skipped
    return Odometry(train, t, qs, qdot, (), info, report)


def _positive(value: object) -> bool:
    """Whether ``value`` is a positive, finite number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    return math.isfinite(value) and value > 0


def _as_log(log: LogLike, train: object, options: LogOptions | None) -> Log:
    if isinstance(log, Log):
        return log
    if isinstance(log, str | Path):
        return read_log(log, train, options)  # type: ignore[arg-type]
    if isinstance(log, Mapping):
        return from_table(log, train, options)  # type: ignore[arg-type]
    raise MecatrailError(
        f"log: {type(log).__name__} is not a Log, a file name or a mapping of columns",
        field="log",
        allowed="a Log, a path, or {name: array}",
    )


def _wheel_fit(bmap: BodyMap, rates: np.ndarray) -> TwistFit | None:
    """The wheels-only fit, or None if the wheels do not determine the twist."""
    try:
        return bmap.twist(rates)
    except MecatrailError:
        return None


def _lead_velocities(
    independent: tuple[object, ...],
    bmap: BodyMap,
    twist: np.ndarray,
    poses: np.ndarray,
    dt: np.ndarray,
    train: object,
) -> np.ndarray:
    """The independent velocities of the lead body per interval: wheel rates of the fitted
    twist, its heading rate, or its world velocity at the interval's middle heading."""
    wheel_rates = rolling_rates(bmap, twist)
    lead = bmap.rows.train.bodies[0]
    mid = poses[:-1, 2] + 0.5 * twist[:, 2] * dt
    c, s = np.cos(mid), np.sin(mid)
    columns = []
    for item in independent:
        name = str(item)[: -len(DOT)]
        if name in bmap.wheels:
            columns.append(wheel_rates[:, bmap.wheels.index(name)])
        elif name == lead.heading:
            columns.append(twist[:, 2])
        elif name == lead.position[0]:
            columns.append(c * twist[:, 0] - s * twist[:, 1])
        else:
            columns.append(s * twist[:, 0] + c * twist[:, 1])
    return np.column_stack(columns)


def _trailer_residuals(
    bmap: BodyMap,
    d: np.ndarray,
    data: Log,
    dt: np.ndarray,
    hitch_logged: bool,
    thresholds: np.ndarray,
) -> list[Residual]:
    """A trailer's wheel rows for its increments: no lateral slip (hitch logged), rolling
    against logged wheel angles; ``thresholds`` per row."""
    out = []
    nu = d / dt[:, None]
    along = np.einsum("nj,ij->ni", nu, bmap.A)
    for j, label in enumerate(bmap.rows.labels):
        wheel = bmap.wheels[bmap.wheel_of_row[j]]
        if bmap.c[j] == 0:
            if hitch_logged:
                out.append(Residual(label, along[:, j], "m/s", float(thresholds[j])))
        elif wheel in data:
            logged = np.diff(data[wheel]) / dt
            residual = along[:, j] + bmap.c[j] * logged
            out.append(Residual(label, residual, "m/s", float(thresholds[j])))
    return out
