r"""The ideal dynamics and the contact model under the same wheel torques, side by side.

Both models have the same masses and inertias (the scenario's mass parameters, split onto
the contact model's bodies by :mod:`mecatrail.validation.inertial`), start from rest at the
same pose and get the same torques on the lead body's wheels: the ideal model through
:func:`~mecatrail.simulation.dynamic.forward.simulate_dynamics`, the contact model through ``motor``
actuators on its hubs. Deviations are, as in :mod:`mecatrail.validation.compare`, of
displacements from the start for the pose, and of the values for the rates: every wheel
rate :math:`\dot\varphi_i` and the lead body's twist in its own frame,

.. math:: v_\xi = \cos\psi\,\dot x_C + \sin\psi\,\dot y_C,\qquad
          v_\eta = -\sin\psi\,\dot x_C + \cos\psi\,\dot y_C,\qquad \omega = \dot\psi .

Rates are reported in their units and in percent of the largest value the ideal model
reaches (of any wheel rate, of :math:`|(v_\xi, v_\eta)|`, of :math:`|\omega|`).

Torque plans (``n`` driven wheels, ``k = 0 .. n-1``, level :math:`\tau_0`):

* ``equal``: :math:`\tau_k = \tau_0`, straight ahead (no roller turns);
* ``constant``: :math:`\tau_k = \tau_0 (k + 1) / n`, which both drives and turns;
* ``varying``: :math:`\tau_k(t) = \tau_0 \cos(2\pi t / t_{end} + 2\pi k / n)`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.dynamics.equations import torque_name
from mecatrail.model.geometry import Body, Train, WheelKind
from mecatrail.model.presets import Scenario
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.resistance import Resistance, shown
from mecatrail.simulation.dynamic.start import split_parameters
from mecatrail.simulation.times import sample_times
from mecatrail.validation.compare import Comparison, Deviation, _distance, slip_summary
from mecatrail.validation.engine import compile_model, run
from mecatrail.validation.inertial import split_masses
from mecatrail.validation.mjcf import ROLLER_HINGE, TREAD, wheel_specs
from mecatrail.validation.motions import MotionPlan
from mecatrail.validation.options import PhysicsOptions

PLANS = ("equal", "constant", "varying", "follow", "reverse-follow")
#: The plans whose torques come from a ``follow`` plan (trains with a trailer only).
FOLLOW_PLANS = ("follow", "reverse-follow")

#: The contact model for the dynamics comparison: light rollers (0.002 kg; the ideal model's
#: are massless), contacts five times stiffer than the kinematic comparison's (``solref``
#: timeconst 0.002 s, two timesteps), smooth ellipsoid rollers (a meshed barrel's facet
#: edges resist the rollers' spin; with ``roller_shape="barrel"`` the mesh is four times
#: finer around and twice along, 160 x 65) and one roller per wheel on the floor
#: (``changeover="single"``: two overlapping rollers touching at once lock the wheel's
#: sideways freedom, which made every turning torque run lag by 25-95 %).
#: ``docs/validation.md`` (Part 3) measures each.
DYNAMIC_OPTIONS = PhysicsOptions(
    mass_roller=0.002, solref=(0.002, 1.0), mesh_around=160, mesh_stations=65,
    roller_shape="ellipsoid", changeover="single",
)  # fmt: skip

#: How much of the Coulomb moment :math:`\mu N t R / 2` of two equally loaded tread edges
#: the contact model's tyre loses per unit of its tread width :math:`t` (a fraction of
#: :math:`R`): its moment is :math:`(1 - k_t t)\,\mu N t R / 2` (:func:`tread_scrub_share`).
#: A free-rolling tyre touching at two edges slides at both only while their loads are equal;
#: with loads :math:`N_1 \ne N_2` its rolling settles where the edges' longitudinal forces
#: balance, the heavier edge sticks and the moment is :math:`2 \mu N_{light}\, t R / 2` --
#: and the edges' load difference grows with their distance :math:`t R` (the tyre tilts
#: with its cart). Identified with the :class:`~mecatrail.validation.energy.EnergyMeter` on
#: one motion (``four-mecanum-trailer``, ``equal``, 0.1 N m, :math:`t = 0.5`: 0.950 of the
#: Coulomb moment), validated on a contact model with the tread doubled (:math:`t = 1`:
#: measured 0.903, :math:`1 - k_t t` = 0.90) and on the other plans and levels
#: (``docs/validation.md`` Part 3).
TREAD_EDGE_LOSS = 0.1


def tread_scrub_share(tread: float) -> float:
    """:math:`1 - k_t t`: the contact model's tread-scrub moment as a fraction of the Coulomb
    moment of a tread ``tread`` radii wide (:data:`TREAD_EDGE_LOSS`), ``0 < tread < 1 / k_t``."""
    if not (
        isinstance(tread, int | float) and not isinstance(tread, bool)
        and 0.0 < tread < 1.0 / TREAD_EDGE_LOSS
    ):  # fmt: skip
        raise MecatrailError(
            f"tread: {shown(tread)} is not a tread width between 0 and "
            f"{1.0 / TREAD_EDGE_LOSS:g} radii",
            field="tread", value=tread, allowed=f"0 < tread < {1.0 / TREAD_EDGE_LOSS:g}",
        )  # fmt: skip
    return 1.0 - TREAD_EDGE_LOSS * tread


#: The share for the generator's tread (:data:`~mecatrail.validation.mjcf.TREAD`, 0.5): 0.95.
TREAD_SCRUB_SHARE = tread_scrub_share(TREAD)
#: The yaw rate [rad/s] over which the contact model's tread moment falls from the full
#: Coulomb moment at rest (its static value, :math:`s_t = 1 / (1 - k_t t)`) to the sliding
#: one: measured at 0.1 N m (``equal``), 0.150 N m below 0.05 rad/s, 0.149 at 0.1-0.2, 0.140
#: above 0.5 rad/s for the two tyres (``docs/validation.md`` Part 3). Identified, not
#: validated: chosen among 0.1 / 0.3 / 1.0 rad/s having seen the 0.03 N m runs.
TREAD_STRIBECK = 0.3
#: :math:`\varepsilon_\Omega` of the tread scrub's smooth sign for the contact model [rad/s]:
#: its tread sticks (the measured moment is the full one from 0.01 rad/s on).
TREAD_YAW_SMOOTHING = 0.01


def contact_resistance(train: Train, options: PhysicsOptions, rolling: float = 0.0) -> Resistance:
    r"""The resistance the contact model's rollers put on the ideal model, from its own
    parameters: the roller hinge's damping :math:`c_r` and the roller's spin inertia
    :math:`J_{r,i} = m_r (d R_i)^2 / 2 + J_{arm}` (the generator's :math:`I_a` plus the
    hinge's armature, :data:`~mecatrail.validation.mjcf.ROLLER_HINGE`; ``d`` the roller
    depth, ``R_i`` the radius of wheel ``i``, on any body: ``roller_mass`` :math:`m_r` and
    ``roller_inertia`` :math:`J_{arm}`), ``options.rollers`` and
    ``options.roller_depth``; and the tread scrub of every conventional wheel (a MuJoCo
    cylinder touches the floor at both edges of its tread, ``0.5 R`` wide, the generator's)
    with the contact model's friction :math:`\mu` times :func:`tread_scrub_share` (the
    edges' unequal loads, identified on one motion), the full Coulomb moment at rest
    falling to that over :data:`TREAD_STRIBECK`, and the smooth sign
    :data:`TREAD_YAW_SMOOTHING`; ``rolling`` is :math:`c_{rr}` (default 0)."""
    damping, armature = ROLLER_HINGE
    rollers = any(s.kind is not WheelKind.CONVENTIONAL for s in wheel_specs(train))
    return Resistance(
        rolling=rolling, roller_damping=damping if rollers else 0.0, rollers=options.rollers,
        roller_radius=options.roller_depth, roller_inertia=armature if rollers else 0.0,
        roller_mass=options.mass_roller if rollers else 0.0,
        tread_scrub=options.friction * tread_scrub_share(TREAD), tread=TREAD,
        yaw_smoothing=TREAD_YAW_SMOOTHING, tread_static=1.0 / tread_scrub_share(TREAD),
        tread_stribeck=TREAD_STRIBECK,
    )  # fmt: skip


def torque_plan(
    torques: tuple[str, ...], name: str, level: float, t_end: float
) -> dict[str, float | Callable[[float], float]]:
    """The torques of plan ``name`` (module docstring), numbers or functions of time [N m]."""
    n = len(torques)
    if name == "equal":
        return {tau: level for tau in torques}
    if name == "constant":
        return {tau: level * (k + 1) / n for k, tau in enumerate(torques)}
    if name == "varying":
        w = 2.0 * math.pi / t_end

        def wave(phase: float) -> Callable[[float], float]:
            return lambda t: level * math.cos(w * t + phase)

        return {tau: wave(2.0 * math.pi * k / n) for k, tau in enumerate(torques)}
    raise MecatrailError(
        f"torque plan {name!r} is not one of {', '.join(PLANS)}",
        field="plan",
        value=name,
        allowed=", ".join(PLANS),
    )


#: Where a follow plan's torques start, as a fraction of the plan's duration: in the quarter
#: circle (the path is 1 m straight, the arc, 0.5 m straight; the arc spans 0.33-0.84).
FOLLOW_START = 0.4


def follow_torques(
    scenario: Scenario, plan: str, level: float, t_end: float, dt: float
) -> tuple[dict[str, float | Callable[[float], float]], dict[str, float]]:
    """The torques of a ``follow`` plan and the pose they start from.

    The plan is :func:`~mecatrail.validation.following.follow_plan`'s (the trailer along 1 m,
    a quarter circle and 0.5 m, forwards or backed), taken from :data:`FOLLOW_START` of its
    duration (in the arc) and retimed from rest there
    (:func:`~mecatrail.validation.following.along`); the torques are the ideal inverse
    dynamics of that motion, scaled so that the largest is ``level``, linear between the
    samples every ``dt``. Returns the torques and the start pose (lead body and hitches).
    """
    from mecatrail.simulation.dynamic.inverse import inverse_dynamics
    from mecatrail.simulation.trajectory import Trajectory
    from mecatrail.validation.following import along, follow_plan

    times = sample_times(t_end, dt)
    reference = follow_plan(scenario, plan).reference
    if reference is None:  # pragma: no cover - follow_plan always sets it
        raise MecatrailError(f"torque plan {plan!r}: no path")
    i0 = int(np.searchsorted(reference.t, FOLLOW_START * float(reference.t[-1])))
    part = Trajectory(
        reference.train, reference.t[i0:] - reference.t[i0], reference.q[i0:],
        reference.qdot[i0:], reference.independent, dict(reference.info),
    )  # fmt: skip
    motion = along(part, times)
    back = inverse_dynamics(scenario, motion)
    names = [n for n in back.extras if n.startswith("tau")]
    peak = max(float(np.max(np.abs(back[n]))) for n in names)
    scale = level / peak if peak > 0 else 0.0

    def table(values: np.ndarray) -> Callable[[float], float]:
        return lambda t: float(np.interp(t, times, values))

    train = scenario.train
    lead = train.bodies[0]
    pose = [*lead.position, lead.heading, *(h.angle for h in train.hitches)]
    start = {n: float(motion[n][0]) for n in pose}
    return {n: table(scale * np.asarray(back[n])) for n in names}, start


def compare_dynamics(
    scenario: Scenario,
    plan: str = "equal",
    options: PhysicsOptions | None = None,
    *,
    level: float = 0.1,
    t_end: float = 1.0,
    dt: float = 0.01,
    ideal_parameters: Mapping[str, float] | None = None,
    resistance: Resistance | None = None,
    reuse: Comparison | None = None,
) -> Comparison:
    """Drive both models with the torques of ``plan`` from rest and compare them.

    Parameters
    ----------
    scenario
        The train with its initial pose and mass parameters.
    plan
        ``"equal"``, ``"constant"`` or ``"varying"`` (module docstring).
    options
        Physics options (default :data:`DYNAMIC_OPTIONS`).
    level
        Torque level :math:`\\tau_0` [N m] (default 0.1).
    t_end, dt
        Duration and sample interval [s].
    ideal_parameters
        Mass parameters changed in the ideal model only (to show that the comparison fails
        for a wrong model); the contact model keeps the scenario's.
    resistance
        Resistance added to the ideal model (:func:`contact_resistance` gives the contact
        model's; default none, the ideal model).
    reuse
        A comparison of the same train, plan, level, duration, samples and options whose
        contact run to take instead of running the contact model again (to compare two
        ideal models with one contact run); anything else is refused.

    Returns
    -------
    Comparison
        Deviations of pose, wheel rates and twist, with the plan as its ``motion``.
    """
    options = options or DYNAMIC_OPTIONS
    if not (isinstance(level, int | float) and math.isfinite(level) and level > 0):
        raise MecatrailError(
            f"level: {level!r} is not a positive torque", field="level", value=level,
            allowed="a positive number [N m]",
        )  # fmt: skip
    times = sample_times(t_end, dt)
    train, masses = split_parameters(scenario, None)
    pm = compile_model(train, options, masses=split_masses(train, masses, options))
    torque_names = tuple(torque_name(w) for w in pm.driven)
    initial: dict[str, float] = {}
    if plan in FOLLOW_PLANS:
        torques, initial = follow_torques(scenario, plan, float(level), t_end, dt)
    else:
        torques = torque_plan(torque_names, plan, float(level), t_end)
    ideal = simulate_dynamics(
        scenario, torques=torques, t_end=t_end, dt=dt, parameters=dict(ideal_parameters or {}),
        resistance=resistance, initial=initial,
    )
    schedule = {
        n: np.array([f(float(t)) if callable(f) else f for t in times]) for n, f in torques.items()
    }
    lead = train.bodies[0]
    start = {n: float(ideal[n][0]) for n in (*lead.position, lead.heading)}
    start.update({h.angle: float(ideal[h.angle][0]) for h in train.hitches})
    if reuse is not None:
        _check_reuse(reuse, plan, float(level), t_end, times, options, train)
        contact = reuse.contact
    else:
        contact = run(pm, times, schedule, start, controls=list(torque_names))
    deviations: list[Deviation] = []
    errors: dict[str, np.ndarray] = {}
    t = contact.t
    distance = _distance(ideal)

    def add(quantity: str, unit: str, err: np.ndarray, scale: float | None) -> None:
        k = int(np.argmax(err))
        pct = 100.0 * float(err[k]) / scale if scale and scale > 1e-6 else None
        deviations.append(
            Deviation(quantity, unit, float(err[k]), float(t[k]), float(err[-1]), pct)
        )
        errors[quantity] = err

    def delta(name: str, series: Any) -> np.ndarray:
        values = np.asarray(series[name])
        return values - values[0]

    for body in train.bodies:
        ex = delta(body.position[0], contact) - delta(body.position[0], ideal)
        ey = delta(body.position[1], contact) - delta(body.position[1], ideal)
        add(body.name, "m", np.hypot(ex, ey), distance)
    for name in (lead.heading, *(h.angle for h in train.hitches)):
        add(name, "rad", np.abs(delta(name, contact) - delta(name, ideal)), None)
    wheel_peak = max(float(np.max(np.abs(ideal[f"{w}_dot"]))) for w in pm.driven)
    for wheel in pm.wheels:
        rate = f"{wheel}_dot"
        add(rate, "rad/s", np.abs(contact[rate] - ideal[rate]), wheel_peak)
    twist = {k: _twist(s, lead) for k, s in (("contact", contact), ("ideal", ideal))}
    speed_peak = float(np.max(np.hypot(*twist["ideal"][:2])))
    v_err = np.hypot(*(twist["contact"][i] - twist["ideal"][i] for i in range(2)))
    add("v", "m/s", v_err, speed_peak)
    omega_peak = float(np.max(np.abs(twist["ideal"][2])))
    add("omega", "rad/s", np.abs(twist["contact"][2] - twist["ideal"][2]), omega_peak)
    slip = slip_summary(contact, pm.wheels, distance / t_end)
    inputs = tuple((n, float(schedule[n][0])) for n in torque_names)
    what = {
        "follow": "a follow plan's (forwards) scaled to a peak tau0",
        "reverse-follow": "a follow plan's (in reverse) scaled to a peak tau0",
        "equal": "tau_k = tau0",
        "constant": "tau_k = tau0 (k+1)/n",
        "varying": "tau_k = tau0 cos(2 pi t/T + 2 pi k/n)",
    }[plan]
    description = f"torques {what}, tau0 = {level:g} N m, from rest"
    resisted = resistance is not None and resistance.active
    if resisted:
        description += ", the ideal model with the contact model's roller resistance"
    name = f"dynamics-{plan}{'+resistance' if resisted else ''}"
    motion = MotionPlan(name, inputs, t_end, 1.0, description)
    return Comparison(motion, ideal, contact, tuple(deviations), distance, slip, options, errors)


def _check_reuse(
    reuse: Comparison, plan: str, level: float, t_end: float, times: np.ndarray,
    options: PhysicsOptions, train: Train,
) -> None:
    """Refuse a contact run of another experiment (``reuse`` of :func:`compare_dynamics`)."""
    want = f"{plan}, tau0 = {level:g} N m, t_end = {t_end:g} s"
    name = reuse.motion.name.removeprefix("dynamics-").removesuffix("+resistance")
    got = f"{name}, tau0 = {_level(reuse.motion.description)} N m, t_end = {reuse.motion.t_end:g} s"
    same_times = len(reuse.contact.t) == len(times) and np.allclose(reuse.contact.t, times)
    if got != want or not same_times or reuse.options != options or reuse.ideal.train != train:
        raise MecatrailError(
            f"reuse: the contact run is of {got} (or other samples, options or train), "
            f"not of {want}", field="reuse", value=got, allowed=want,
        )  # fmt: skip


def _level(description: str) -> str:
    """The ``tau0`` of a comparison's description (``"..., tau0 = 0.1 N m, ..."``)."""
    tail = description.partition("tau0 = ")[2]
    return tail.split(" ", 1)[0] if tail else "?"


def _twist(series: Any, lead: Body) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:math:`(v_\\xi, v_\\eta, \\omega)` of the lead body (module docstring)."""
    x, y = lead.position
    psi = lead.heading
    get = series.__getitem__
    c, s = np.cos(get(psi)), np.sin(get(psi))
    xd, yd = get(f"{x}_dot"), get(f"{y}_dot")
    return c * xd + s * yd, -s * xd + c * yd, np.asarray(get(f"{psi}_dot"))
