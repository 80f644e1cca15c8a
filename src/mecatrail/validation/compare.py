r"""The ideal kinematic model and the contact model along the same motion, side by side.

Both start at the same pose and get the same wheel rates (the ideal model's, ramped); the
contact model's yaw has a servo only when the ideal model takes ``psi_dot`` as an input.
Deviations are of displacements from the start, so settling on the floor does not count:

.. math:: e_q(t) = \bigl(q^{c}(t) - q^{c}(0)\bigr) - \bigl(q^{i}(t) - q^{i}(0)\bigr)

Positions are compared as the distance between the two points, :math:`|e_{x}, e_{y}|`, and
reported in metres and in percent of the distance travelled :math:`s`, the mean path length
of the lead body's wheel centres in the ideal model (so a turn on the spot travels too);
angles in radians. Slip speeds are the contact model's (zero in the ideal one), and as a
percentage of the mean wheel-centre speed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.presets import Scenario
from mecatrail.model.source import Source, as_scenario
from mecatrail.motion.tracking import correction
from mecatrail.simulation.simulator import sample_times, simulate
from mecatrail.simulation.trajectory import Trajectory
from mecatrail.validation.engine import ContactRun, compile_model, run
from mecatrail.validation.following import along
from mecatrail.validation.motions import STANDARD, MotionPlan, plan
from mecatrail.validation.options import PhysicsOptions
from mecatrail.validation.report import Validation


@dataclass(frozen=True)
class Deviation:
    """The largest deviation of one quantity.

    Attributes
    ----------
    quantity
        ``"C"`` (lead body position), a trailer's body name (its axle centre), or a
        coordinate or heading name (``psi``, ``alpha``, ``chi``).
    unit
        ``"m"`` or ``"rad"``.
    max
        Largest absolute deviation over the run [m, rad].
    at
        Time of the largest deviation [s].
    final
        Absolute deviation at the end [m, rad].
    percent
        ``max`` in percent of the distance travelled (positions only, else ``None``).
    """

    quantity: str
    unit: str
    max: float
    at: float
    final: float
    percent: float | None = None


@dataclass(frozen=True, eq=False)
class Comparison:
    """The ideal and the contact model along one motion, and their deviations.

    Attributes
    ----------
    motion
        The plan that was run.
    ideal
        The kinematic model's trajectory at the sample times.
    contact
        The contact model's run at the same times.
    deviations
        One per compared quantity.
    distance
        Distance travelled [m] (module docstring).
    slip
        Per wheel: ``{"max": m/s, "rms": m/s, "percent": rms in % of the mean speed}``.
    options
        The physics options.
    """

    motion: MotionPlan
    ideal: Trajectory
    contact: ContactRun
    deviations: tuple[Deviation, ...]
    distance: float
    slip: dict[str, dict[str, float]]
    options: PhysicsOptions
    errors: dict[str, np.ndarray] = field(repr=False, default_factory=dict)

    def deviation(self, quantity: str) -> Deviation:
        """The deviation of ``quantity``."""
        for d in self.deviations:
            if d.quantity == quantity:
                return d
        raise MecatrailError(
            f"deviation: unknown quantity {quantity!r}",
            field="quantity",
            value=quantity,
            allowed=", ".join(d.quantity for d in self.deviations),
        )

    def to_dict(self) -> dict[str, Any]:
        """The report as plain data (no time series but the errors, every 10th sample)."""
        return {
            "train": self.ideal.train.name,
            "motion": self.motion.summary(),
            "distance_m": self.distance,
            "deviations": [asdict(d) for d in self.deviations],
            "slip": self.slip,
            "options": asdict(self.options),
            "series": {
                "t": self.contact.t[::10].tolist(),
                **{k: v[::10].tolist() for k, v in self.errors.items()},
            },
        }

    def table(self) -> str:
        """A text table: quantity, max deviation, at time, final."""
        head = f"{self.ideal.train.name or 'train'} / {self.motion.name}: "
        head += f"{self.motion.description}; distance {self.distance:.3f} m"
        width = max([10, *(len(d.quantity) for d in self.deviations)])  # long wheel names
        lines = [head, f"{'quantity':<{width}} {'max deviation':>24} {'at [s]':>8} {'final':>16}"]
        for d in self.deviations:
            pct = f" ({d.percent:.2f} %)" if d.percent is not None else ""
            lines.append(
                f"{d.quantity:<{width}} {f'{d.max:.4g} {d.unit}{pct}':>24} {d.at:8.2f} "
                f"{f'{d.final:.4g} {d.unit}':>16}"
            )
        worst = max(self.slip.values(), key=lambda s: s["rms"]) if self.slip else None
        if worst is not None:
            lines.append(
                f"slip: rms up to {worst['rms']:.3g} m/s ({worst['percent']:.2f} % of the speed)"
                f", max {max(s['max'] for s in self.slip.values()):.3g} m/s"
            )
        return "\n".join(lines)


def _distance(traj: Trajectory) -> float:
    train = traj.train
    lead = train.bodies[0]
    values = {symbol(p.name): p.value for p in train.parameters}
    x, y, psi = traj[lead.position[0]], traj[lead.position[1]], traj[lead.heading]
    lengths = []
    for wheel in lead.wheels:
        xi, eta = (float(c.subs(values)) for c in wheel.position)
        wx = x + xi * np.cos(psi) - eta * np.sin(psi)
        wy = y + xi * np.sin(psi) + eta * np.cos(psi)
        lengths.append(float(np.sum(np.hypot(np.diff(wx), np.diff(wy)))))
    return float(np.mean(lengths))


def _initial(scenario: Scenario) -> dict[str, float]:
    return {k: float(v) for k, v in scenario.initial}


def compare(
    scenario: Scenario,
    motion: str | MotionPlan = "paper",
    options: PhysicsOptions | None = None,
    *,
    speed: float = 0.2,
    t_end: float | None = None,
    dt: float = 0.01,
) -> Comparison:
    """Run ``motion`` in the ideal and the contact model and compare them.

    Parameters
    ----------
    scenario
        The train, its example and initial state (a preset or a train file's scenario).
    motion
        A name from :data:`~mecatrail.validation.motions.MOTIONS` or a ready plan.
    options
        Physics options (default :class:`~mecatrail.validation.options.PhysicsOptions`).
    speed, t_end
        See :func:`~mecatrail.validation.motions.plan`.
    dt
        Sample interval [s] (default 0.01).

    Returns
    -------
    Comparison
        Deviations per quantity, slip per wheel, the two runs.
    """
    options = options or PhysicsOptions()
    chosen = (
        motion
        if isinstance(motion, MotionPlan)
        else plan(scenario, motion, speed=speed, t_end=t_end)
    )
    times = sample_times(chosen.t_end, dt)
    initial = _initial(scenario)
    if chosen.reference is not None:  # a follow plan: its rates vary; it is the ideal motion
        ideal = along(chosen.reference, times)
        initial = {}
    else:
        ideal = simulate(
            scenario, chosen.functions(), t_end=chosen.t_end, t_eval=list(times), rtol=1e-9,
            atol=1e-11,
        )  # fmt: skip
    train = scenario.train
    lead = train.bodies[0]
    heading_rate = lead.heading + DOT
    yaw_servo = heading_rate in ideal.independent
    pm = compile_model(train, options, yaw_servo=yaw_servo)
    rates = {f"{w}_dot": ideal[f"{w}_dot"] for w in pm.driven}
    if yaw_servo:
        rates[heading_rate] = ideal[heading_rate]
    start = {
        n: ideal[n][0] for n in (*lead.position, lead.heading, *(h.angle for h in train.hitches))
    }
    start.update({k: v for k, v in initial.items() if k in start})
    law = correction(ideal, base=train) if chosen.feedback else None
    contact = run(pm, times, rates, start, correction=law)
    distance = _distance(ideal)
    deviations: list[Deviation] = []
    errors: dict[str, np.ndarray] = {}
    t = contact.t

    def add(quantity: str, unit: str, err: np.ndarray) -> None:
        k = int(np.argmax(err))
        pct = 100.0 * float(err[k]) / distance if unit == "m" and distance > 0 else None
        deviations.append(
            Deviation(quantity, unit, float(err[k]), float(t[k]), float(err[-1]), pct)
        )
        errors[quantity] = err

    def delta(name: str, source: str = "contact") -> np.ndarray:
        series = contact[name] if source == "contact" else ideal[name]
        return np.asarray(series - series[0])

    for body in train.bodies:
        ex = delta(body.position[0]) - delta(body.position[0], "ideal")
        ey = delta(body.position[1]) - delta(body.position[1], "ideal")
        add(body.name, "m", np.hypot(ex, ey))
    for name in (lead.heading, *(h.angle for h in train.hitches), *train.derived_angles):
        add(name, "rad", np.abs(delta(name) - delta(name, "ideal")))
    mean_speed = distance / chosen.t_end if chosen.t_end > 0 else 0.0
    slip = slip_summary(contact, pm.wheels, mean_speed)
    return Comparison(chosen, ideal, contact, tuple(deviations), distance, slip, options, errors)


def slip_summary(contact: Any, wheels: Any, mean_speed: float) -> dict[str, dict[str, float]]:
    r"""Per wheel the largest and the RMS slip speed of the contact model's column
    ``slip_<wheel>`` [m/s], and the RMS in percent of the mean speed,
    :math:`100\,\sqrt{\overline{s^2}}/\bar v` (0 when the train stands still)."""
    slip: dict[str, dict[str, float]] = {}
    for wheel in wheels:
        s = contact[f"slip_{wheel}"]
        rms = float(np.sqrt(np.mean(s**2)))
        slip[wheel] = {
            "max": float(np.max(s)),
            "rms": rms,
            "percent": 100.0 * rms / mean_speed if mean_speed > 0 else 0.0,
        }
    return slip


def standard(
    scenario: Scenario, options: PhysicsOptions | None = None, *, speed: float = 0.2,
    t_end: float | None = None,
) -> list[Comparison]:  # fmt: skip
    """The standard set: the example (``paper``) and every stress motion the train can make
    (a lead body that cannot move sideways skips ``sideways`` and ``diagonal``)."""
    results = []
    for name in STANDARD:
        try:
            chosen = plan(scenario, name, speed=speed, t_end=t_end)
        except MecatrailError:
            if name == "paper":
                raise
            continue
        results.append(compare(scenario, chosen, options))
    return results


def validate(
    source: Source,
    motion: str | None = None,
    options: PhysicsOptions | None = None,
    *,
    speed: float = 0.2,
    t_end: float | None = None,
) -> Validation:
    """Compare the ideal and the contact model of ``source`` along ``motion``, or along the
    standard set (:func:`standard`) without one.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    motion
        A name from :data:`~mecatrail.validation.motions.MOTIONS`; ``None``: the standard
        set, every motion of :data:`~mecatrail.validation.motions.STANDARD` the train can
        make.
    options
        Physics options (default :class:`~mecatrail.validation.options.PhysicsOptions`).
    speed
        Largest wheel-centre speed of the lead body [m/s] (see
        :func:`~mecatrail.validation.motions.plan`).
    t_end
        Duration of each motion [s] (``None``: the motion's own).

    Returns
    -------
    Validation
        One comparison per motion (a sequence of them), with ``.table()``, ``.to_json()``
        and ``.plot()``.

    Raises
    ------
    MecatrailError
        For a source that is none of the four kinds, an unknown motion, or a motion the
        train cannot make (``sideways`` without a lead body that moves sideways).
    """
    scenario = as_scenario(source, "validate")
    if motion is None:
        return Validation(tuple(standard(scenario, options, speed=speed, t_end=t_end)))
    return Validation((compare(scenario, motion, options, speed=speed, t_end=t_end),))
