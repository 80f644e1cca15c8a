r"""The generated model compiled by MuJoCo, placed, settled and driven by wheel rates.

The pose is read back in the kinematic model's coordinates: ``x_C, y_C, psi`` from the lead
body's frame; for each trailer its heading :math:`\chi_k` from its frame, the hitch angle
:math:`\alpha_k = \chi_k - \chi_{k-1}` (eq. 24) and its axle centre S, ``b_rear`` behind the
hitch joint. The slip at a contact is the tangential velocity of the wheel's (roller's)
material point there,

.. math:: \mathbf v_{slip} = (I - \mathbf n\mathbf n^T)\,(\mathbf v_g + \boldsymbol\omega_g
          \times (\mathbf p - \mathbf x_g)),

zero for ideal rolling; per wheel the largest over its contacts is kept. The loop's
optional correction closes a controller around the model.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.model.geometry import Train
from mecatrail.validation.inertial import ModelMasses
from mecatrail.validation.mjcf import WheelSpec, mjcf, wheel_specs
from mecatrail.validation.options import PhysicsOptions

Correction = Callable[[float, Mapping[str, float]], Mapping[str, float]]
"""A controller: ``(t, measured) -> corrections of the rates by name``."""

Observer = Callable[[Any, Any, np.ndarray], None]
"""Watches every physics step of the motion: ``(model, data, qvel before the step)``,
called after ``mj_step`` (:mod:`mecatrail.validation.energy` accounts the energy with it)."""


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - depends on the environment
        raise MecatrailError(
            "validation needs MuJoCo, which is not installed (pip install 'mecatrail[physics]')",
            field="mujoco",
            allowed="the optional extra 'physics'",
        ) from None
    return mujoco


def _yaw(xmat: np.ndarray) -> float:
    return math.atan2(float(xmat[3]), float(xmat[0]))


@dataclass(frozen=True, eq=False)
class PhysicsModel:
    """A train's compiled contact model.

    Attributes
    ----------
    train
        The train it was generated from.
    options
        The physics options used.
    xml
        The MJCF text.
    model
        The compiled ``mujoco.MjModel``.
    yaw_servo
        Whether the lead body's yaw has a velocity actuator.
    masses
        The ideal model's masses on the bodies, with torque actuators (``None``: the
        options' masses and velocity servos).
    """

    train: Train
    options: PhysicsOptions
    xml: str
    model: Any
    yaw_servo: bool = False
    masses: ModelMasses | None = None
    _wheel_of_geom: np.ndarray = field(init=False, repr=False)
    _specs: tuple[WheelSpec, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        mj = _mujoco()
        # the wheels' numbers once: evaluating the geometry is SymPy work, and a run asks
        # for the wheels at every recorded sample
        object.__setattr__(self, "_specs", wheel_specs(self.train))
        names = [s.name for s in self._specs]
        owner = np.full(self.model.ngeom, -1, dtype=int)
        for g in range(self.model.ngeom):
            name = mj.mj_id2name(self.model, mj.mjtObj.mjOBJ_GEOM, g) or ""
            for i, wheel in enumerate(names):
                if name == f"tyre_{wheel}" or name.startswith(f"roller_{wheel}_"):
                    owner[g] = i
        object.__setattr__(self, "_wheel_of_geom", owner)

    @property
    def wheels(self) -> tuple[str, ...]:
        """Every wheel's coordinate, in train order."""
        return tuple(s.name for s in self._specs)

    @property
    def driven(self) -> tuple[str, ...]:
        """The wheels with a velocity actuator (the lead body's)."""
        return tuple(s.name for s in self._specs if s.driven)

    def body_id(self, name: str) -> int:
        """Index of the model body of train body ``name``."""
        mj = _mujoco()
        return int(mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_BODY, f"body_{name}"))

    def geom_ids(self, wheel: str) -> list[int]:
        """Geoms that touch the floor for ``wheel``."""
        index = self.wheels.index(wheel)
        return [int(g) for g in np.flatnonzero(self._wheel_of_geom == index)]

    def wheel_of_geom(self, geom: int) -> int:
        """Index (in :attr:`wheels`) of the wheel a geom belongs to, ``-1`` for none."""
        return int(self._wheel_of_geom[geom])


def compile_model(
    train: Train,
    options: PhysicsOptions | None = None,
    *,
    yaw_servo: bool = False,
    masses: ModelMasses | None = None,
) -> PhysicsModel:
    """Generate the MJCF of ``train`` (:func:`~mecatrail.validation.mjcf.mjcf`) and compile it."""
    mj = _mujoco()
    options = options or PhysicsOptions()
    xml = mjcf(train, options, yaw_servo=yaw_servo, masses=masses)
    try:
        model = mj.MjModel.from_xml_string(xml)
    except ValueError as exc:  # pragma: no cover - a generator bug, not user input
        raise MecatrailError(f"MuJoCo refused the generated model: {exc}") from None
    return PhysicsModel(train, options, xml, model, yaw_servo, masses)


@dataclass(frozen=True, eq=False)
class ContactRun:
    """The sampled motion of the contact model.

    Attributes
    ----------
    t
        Sample times [s] from the start of the motion (after settling).
    series
        By name: ``x_C y_C psi``, every hitch angle, every trailer's heading and
        ``x_<S> y_<S>``, every wheel angle [m, rad]; the lead body's ``x_C_dot y_C_dot
        psi_dot`` and every wheel's rate [m/s, rad/s]; ``slip_<wheel>``: the largest slip
        speed at the wheel's contacts [m/s].
    """

    t: np.ndarray
    series: dict[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.series[name]


def _place(pm: PhysicsModel, data: Any, initial: dict[str, float]) -> None:
    mj = _mujoco()
    model, train = pm.model, pm.train
    lead = train.bodies[0]
    jid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, f"free_{lead.name}")
    adr = model.jnt_qposadr[jid]
    psi = initial.get(lead.heading, 0.0)
    x = initial.get(lead.position[0], 0.0)
    y = initial.get(lead.position[1], 0.0)
    data.qpos[adr : adr + 3] = [x, y, model.body_pos[pm.body_id(lead.name)][2] + 1e-4]
    data.qpos[adr + 3 : adr + 7] = [math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)]
    for hitch in train.hitches:
        jid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, hitch.angle)
        adr = model.jnt_qposadr[jid]
        a = initial.get(hitch.angle, 0.0)
        data.qpos[adr : adr + 4] = [math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)]
    mj.mj_forward(model, data)


def _pose(pm: PhysicsModel, data: Any, rears: list[float]) -> dict[str, float]:
    train = pm.train
    out: dict[str, float] = {}
    heading_front = 0.0
    for k, body in enumerate(train.bodies):
        b = pm.body_id(body.name)
        xmat = data.xmat[b]
        heading = _yaw(xmat)
        if k == 0:
            out[body.position[0]], out[body.position[1]] = data.xpos[b][:2]
            out[body.heading] = heading
        else:
            rear = rears[k - 1]
            out[body.position[0]] = float(data.xpos[b][0] - rear * xmat[0])
            out[body.position[1]] = float(data.xpos[b][1] - rear * xmat[3])
            out[body.heading] = heading
            out[train.hitches[k - 1].angle] = heading - heading_front
        heading_front = heading
    return out


def _slips(pm: PhysicsModel, data: Any) -> np.ndarray:
    mj = _mujoco()
    slips = np.zeros(len(pm.wheels))
    velocity = np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        for geom in (contact.geom1, contact.geom2):
            w = pm.wheel_of_geom(geom)
            if w < 0:
                continue
            mj.mj_objectVelocity(pm.model, data, mj.mjtObj.mjOBJ_GEOM, geom, velocity, 0)
            arm = contact.pos - data.geom_xpos[geom]
            v = velocity[3:] + np.cross(velocity[:3], arm)
            normal = contact.frame[:3]
            tangential = v - normal * float(v @ normal)
            slips[w] = max(slips[w], float(np.linalg.norm(tangential)))
    return slips


def select_contacts(pm: PhysicsModel, data: Any) -> None:
    """With ``options.changeover == "single"``: let only the lowest roller of each wheel
    touch the floor in the next step (switches the rollers' ``geom_contype``)."""
    if pm.options.changeover != "single":
        return
    model = pm.model
    for wheel in pm.wheels:
        ids = np.array(pm.geom_ids(wheel), dtype=int)
        if ids.size < 2:
            continue
        model.geom_contype[ids] = 0
        model.geom_contype[ids[int(np.argmin(data.geom_xpos[ids, 2]))]] = 1


def run(
    pm: PhysicsModel,
    times: np.ndarray,
    rates: dict[str, np.ndarray],
    initial: dict[str, float],
    *,
    controls: list[str] | None = None,
    correction: Correction | None = None,
    observer: Observer | None = None,
) -> ContactRun:
    r"""Drive the lead body's wheels at ``rates`` (linear between ``times``) and record.

    Parameters
    ----------
    pm
        The compiled model.
    times
        Sample times from 0 [s], increasing; the run ends at ``times[-1]`` and records there.
    rates
        Wheel rate of every driven wheel (``"phi1_dot"``...) at ``times`` [rad/s]; with the yaw
        servo also the heading rate (``"psi_dot"``).
    initial
        Initial ``x_C, y_C, psi`` and hitch angles [m, rad]; the model settles there for
        ``options.settle`` seconds with the wheels held (with torque actuators: free) before
        the motion starts.
    controls
        The keys of ``rates`` in actuator order, for torque actuators (``"tau1"`` ... [N m]).
    correction
        Closes a loop: called at every sample time ``t`` after recording with the measured
        pose and rates (:attr:`ContactRun.series` keys), it returns a correction for each
        key of ``rates`` (missing keys: 0), added to the scheduled rates and held until
        the next sample (a discrete controller at the sample rate).
    observer
        Called after every physics step of the motion (not the settling) with the model,
        the data and the velocities before the step (:data:`Observer`).
    """
    mj = _mujoco()
    model = pm.model
    data = mj.MjData(model)
    train = pm.train
    names = controls if controls is not None else [f"{w}_dot" for w in pm.driven]
    if pm.yaw_servo and controls is None:
        names.append(f"{train.bodies[0].heading}_dot")
    for name in names:
        if name not in rates:
            raise MecatrailError(f"run: no rate for {name}", field="rates", value=sorted(rates))
    schedule = np.array([np.asarray(rates[n], dtype=float) for n in names])
    if not np.all(np.isfinite(schedule)):
        raise MecatrailError("run: wheel rates are not finite", field="rates")
    rears = [float(h.b_rear.subs(train.parameter_symbols)) for h in train.hitches]
    _place(pm, data, initial)
    dt = model.opt.timestep
    for _ in range(round(pm.options.settle / dt)):
        data.ctrl[:] = 0.0
        select_contacts(pm, data)
        mj.mj_step(model, data)
    start = data.time
    joints = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, w) for w in pm.wheels]
    wheel_adr, wheel_dof = model.jnt_qposadr[joints], model.jnt_dofadr[joints]
    wheel_zero = np.array([data.qpos[a] for a in wheel_adr])
    lead = train.bodies[0]
    free = model.jnt_dofadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, f"free_{lead.name}")]
    records: list[dict[str, float]] = []
    slips: list[np.ndarray] = []
    unwrap: dict[str, float] = {}

    def record() -> None:
        pose = _pose(pm, data, rears)
        for key in [
            train.bodies[0].heading,
            *train.derived_angles,
            *(h.angle for h in train.hitches),
        ]:
            if key in unwrap:
                pose[key] += 2 * math.pi * round((unwrap[key] - pose[key]) / (2 * math.pi))
            unwrap[key] = pose[key]
        for name, adr, zero in zip(pm.wheels, wheel_adr, wheel_zero, strict=True):
            pose[name] = float(data.qpos[adr] - zero)
        for name, dof in zip(pm.wheels, wheel_dof, strict=True):
            pose[f"{name}_dot"] = float(data.qvel[dof])
        pose[f"{lead.position[0]}_dot"], pose[f"{lead.position[1]}_dot"] = data.qvel[
            free : free + 2
        ]
        omega = data.xmat[pm.body_id(lead.name)].reshape(3, 3) @ data.qvel[free + 3 : free + 6]
        pose[f"{lead.heading}_dot"] = float(omega[2])
        records.append(pose)
        slips.append(_slips(pm, data))

    # the scheduled targets at every step, at the end of the step (linear between samples)
    steps = (np.arange(math.ceil(float(times[-1]) / dt) + 2) + 1) * dt
    targets = np.array([np.interp(steps, times, row) for row in schedule]).T
    hold = np.zeros(len(names))
    k = 0
    record()
    for t_next in times[1:]:
        if correction is not None:
            change = correction(float(data.time - start), records[-1])
            hold = np.array([float(change.get(n, 0.0)) for n in names])
            if not np.all(np.isfinite(hold)):
                raise MecatrailError("run: the correction is not finite", field="correction")
        while data.time - start < t_next - 0.5 * dt:
            data.ctrl[:] = targets[min(k, len(targets) - 1)] + hold
            select_contacts(pm, data)
            if observer is None:
                mj.mj_step(model, data)
            else:
                before = data.qvel.copy()
                mj.mj_step(model, data)
                observer(model, data, before)
            k += 1
        record()
    if not all(math.isfinite(v) for rec in records for v in rec.values()):
        raise MecatrailError("the contact model diverged; lower options.timestep")
    series = {key: np.array([rec[key] for rec in records]) for key in records[0]}
    slip = np.array(slips)
    for i, wheel in enumerate(pm.wheels):
        series[f"slip_{wheel}"] = slip[:, i]
    return ContactRun(np.asarray(times, dtype=float) - times[0], series)
