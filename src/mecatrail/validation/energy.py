r"""Where the energy goes in the contact model: an energy balance over a run, term by term.

Every physics step :math:`k` of length :math:`h` adds the work of each generalized force
:math:`f` over the step at the mean velocity of the step,
:math:`W = h\, f \cdot \tfrac12 (v_k + v_{k+1})`; with MuJoCo's (semi-implicit) update
:math:`M (v_{k+1} - v_k) = h\, f` this is exactly the change of :math:`\tfrac12 v^T M v` at
fixed :math:`M`, so the terms below add up to the change of the kinetic and potential
energy up to the change of :math:`M(q)` within a step (the residual, reported).

* ``motors``: the actuators' work, :math:`\sum h\,\tau \cdot \bar v`;
* ``gravity``: minus the change of the potential energy (``mjENBL_ENERGY``);
* each contact's force :math:`f_c` (normal :math:`n`, tangents :math:`t_1, t_2`, MuJoCo's
  contact frame) works on the relative velocity :math:`J_c \bar v` in that frame; the
  tangential part is split along the roller's axis :math:`a` projected onto the tangent
  plane (``along``, the direction the no-slip law forbids) and across it (``across``, the
  rolling direction of the roller, resisted only by the roller's own inertia and damping),
  and the normal part (``normal``, the soft contact's damping); the work in the first
  ``changeover`` seconds of each new roller-floor contact is also reported on its own
  (``changeover``, the impacts of the roller changeover, included in the three terms);
* joint damping, :math:`-c\,v_{k+1}\cdot\bar v` (the implicit integrator takes the damping
  at the new velocity): ``roller_damping``, ``hub_damping``, ``hitch_damping``;
* per wheel touching at several points (a conventional wheel's cylinder at both edges of
  its tread): ``patch_spin``, the part of its contacts' tangential work that is not the
  patch's net force at the patch's mean slip, :math:`h \sum_j f_j \cdot (v_j - \bar v)`
  (the scrub of the patch turning about the vertical; included in ``across``), and
  ``yaw_turn``, :math:`\int |\Omega|\,dt` of its hub's yaw rate over every step (a tyre's
  contacts come and go: the soft contact chatters), so that
  :meth:`EnergyBalance.scrub_moment` is the mean moment the tread resists the yaw with;
* ``roller_spin``: the rollers' own spin kinetic energy :math:`\tfrac12 (I_a + J_{arm})
  \dot\theta_r^2` at the end (a part of the kinetic energy, reported to compare).

Only for elliptic friction cones (MuJoCo's pyramidal cone has other constraint rows;
:class:`EnergyMeter` refuses it: its split had friction doing positive work). The balance
closes when ``motors + gravity + contacts + damping = kinetic change``; the residual is
reported in J and as a fraction of the motors' work.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.validation.engine import PhysicsModel, _mujoco

#: How long after a roller first touches the floor its contact counts as a changeover [s].
CHANGEOVER = 0.005


@dataclass(frozen=True)
class EnergyBalance:
    """The energy terms of one contact-model run [J] (module docstring); work done on the
    model is positive, so dissipation is negative."""

    motors: float
    gravity: float
    along: float
    across: float
    normal: float
    changeover: float
    roller_damping: float
    hub_damping: float
    hitch_damping: float
    kinetic_change: float
    roller_spin: float
    steps: int
    patch_spin: dict[str, float] = field(default_factory=dict)
    yaw_turn: dict[str, float] = field(default_factory=dict)

    def scrub_moment(self, wheel: str) -> float:
        """``-patch_spin / yaw_turn`` of ``wheel`` [N m]: the mean moment its contact patch
        resists the yaw with, weighted by the yaw rate."""
        if wheel not in self.patch_spin:
            raise MecatrailError(
                f"scrub_moment: wheel {wheel!r} never touched at two points",
                field="wheel", value=wheel, allowed=", ".join(sorted(self.patch_spin)) or "none",
            )  # fmt: skip
        return -self.patch_spin[wheel] / max(self.yaw_turn[wheel], 1e-300)

    @property
    def contacts(self) -> float:
        """Work of all contact forces."""
        return self.along + self.across + self.normal

    @property
    def residual(self) -> float:
        """``motors + gravity + contacts + damping - kinetic_change``."""
        damping = self.roller_damping + self.hub_damping + self.hitch_damping
        return self.motors + self.gravity + self.contacts + damping - self.kinetic_change

    @property
    def closure(self) -> float:
        """``|residual|`` as a fraction of the motors' work."""
        return abs(self.residual) / max(abs(self.motors), 1e-300)

    def as_dict(self) -> dict[str, float]:
        """Every term, the residual and the closure, by name."""
        names = (
            "motors", "gravity", "along", "across", "normal", "changeover", "roller_damping",
            "hub_damping", "hitch_damping", "kinetic_change", "roller_spin",
        )  # fmt: skip
        out = {n: float(getattr(self, n)) for n in names}
        return out | {"residual": self.residual, "closure": self.closure}


@dataclass
class EnergyMeter:
    """An :data:`~mecatrail.validation.engine.Observer` that sums the terms step by step.

    Pass :meth:`__call__` as ``observer=`` to :func:`~mecatrail.validation.engine.run`, then
    read :meth:`balance`. The last step's work is left out so that the energies (which
    MuJoCo computes at the start of each step) and the work cover the same steps.
    """

    pm: PhysicsModel
    _sums: dict[str, float] = field(default_factory=dict)
    _pending: dict[str, float] | None = None
    _energy0: float | None = None
    _energy: float = 0.0
    _kinetic0: float = 0.0
    _kinetic: float = 0.0
    _potential0: float = 0.0
    _potential: float = 0.0
    _spin: float = 0.0
    _steps: int = 0
    _first_touch: dict[int, float] = field(default_factory=dict)
    _setup: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.pm.options.cone != "elliptic":  # pyramidal: efc rows are the pyramid's edges
            raise MecatrailError(
                f"EnergyMeter: cone {self.pm.options.cone!r} is not 'elliptic' (a pyramidal "
                "cone's constraint rows are not the contact frame's forces)",
                field="cone", value=self.pm.options.cone, allowed="'elliptic'",
            )  # fmt: skip
        mj = _mujoco()
        model = self.pm.model
        model.opt.enableflags |= int(mj.mjtEnableBit.mjENBL_ENERGY)
        kind: dict[str, list[int]] = {"roller": [], "hub": [], "hitch": []}
        rollers: list[tuple[int, float]] = []
        for j in range(model.njnt):
            name = mj.mj_id2name(model, mj.mjtObj.mjOBJ_JOINT, j) or ""
            dof = int(model.jnt_dofadr[j])
            width = {0: 6, 1: 3}.get(int(model.jnt_type[j]), 1)
            dofs = list(range(dof, dof + width))
            if name.startswith("roller_"):
                kind["roller"] += dofs
                body = int(model.jnt_bodyid[j])
                rollers.append((dof, float(model.body_inertia[body][2] + model.dof_armature[dof])))
            elif name in self.pm.wheels:
                kind["hub"] += dofs
            elif int(model.jnt_type[j]) == 1:
                kind["hitch"] += dofs
        self._setup = {k: np.array(v, dtype=int) for k, v in kind.items()} | {"spins": rollers}
        self._setup["hubs"] = [
            mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, f"hub_{w}") for w in self.pm.wheels
        ]
        self._sums = dict.fromkeys(
            ("motors", "along", "across", "normal", "changeover", "roller_damping",
             "hub_damping", "hitch_damping"), 0.0,
        )  # fmt: skip

    def __call__(self, model: Any, data: Any, before: np.ndarray) -> None:
        mj = _mujoco()
        kinetic, potential = float(data.energy[1]), float(data.energy[0])
        if self._energy0 is None:
            self._kinetic0, self._potential0 = kinetic, potential
            self._energy0 = 0.0
        elif self._pending is not None:  # the previous step's work: its end state is known now
            for key, value in self._pending.items():
                self._sums[key] = self._sums.get(key, 0.0) + value
            self._steps += 1
            self._kinetic, self._potential = kinetic, potential
            spins = self._setup["spins"]
            self._spin = sum(0.5 * inertia * float(before[d]) ** 2 for d, inertia in spins)
        h = float(model.opt.timestep)
        after = data.qvel
        mean = 0.5 * (before + after)
        work: dict[str, float] = {"motors": h * float(data.qfrc_actuator @ mean)}
        damping = model.dof_damping
        for key in ("roller", "hub", "hitch"):
            dofs = self._setup[key]
            work[f"{key}_damping"] = -h * float(np.sum(damping[dofs] * after[dofs] * mean[dofs]))
        relative = np.zeros(data.nefc)
        if data.nefc:
            mj.mj_mulJacVec(model, data, relative, mean)
        along = across = normal = changeover = 0.0
        t = float(data.time)
        touching: set[int] = set()
        patches: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
        for i in range(data.ncon):
            contact = data.contact[i]
            adr, dim = int(contact.efc_address), int(contact.dim)
            if adr < 0:
                continue
            force = np.asarray(data.efc_force[adr : adr + dim])
            speed = relative[adr : adr + dim]
            frame = np.asarray(contact.frame).reshape(3, 3)
            p_normal = h * float(force[0] * speed[0])
            if dim >= 3:
                f_t, v_t = force[1:3] @ frame[1:3], speed[1:3] @ frame[1:3]
            else:
                f_t = v_t = np.zeros(3)
            axis = self._axis(model, data, contact)
            if axis is None:
                p_along, p_across = 0.0, h * float(f_t @ v_t)
            else:
                p_along = h * float(f_t @ axis) * float(v_t @ axis)
                p_across = h * float(f_t @ v_t) - p_along
            normal += p_normal
            along += p_along
            across += p_across
            geom = contact.geom2 if self.pm.wheel_of_geom(contact.geom2) >= 0 else contact.geom1
            geom = int(geom)
            if self.pm.wheel_of_geom(geom) >= 0:
                patches.setdefault(self.pm.wheel_of_geom(geom), []).append((f_t, v_t))
            touching.add(geom)
            start = self._first_touch.setdefault(geom, t)
            if t - start < CHANGEOVER:
                changeover += p_normal + p_along + p_across
        for geom in list(self._first_touch):
            if geom not in touching:
                del self._first_touch[geom]
        work.update(along=along, across=across, normal=normal, changeover=changeover)
        for wheel, name in enumerate(self.pm.wheels):  # every step, touching or not
            yaw = float(data.cvel[self._setup["hubs"][wheel]][2])
            work[f"turn:{name}"] = h * abs(yaw)
        for wheel, patch in patches.items():
            if len(patch) < 2:
                continue
            name = self.pm.wheels[wheel]
            mean_slip = np.mean([v for _, v in patch], axis=0)
            net = np.sum([f for f, _ in patch], axis=0)
            spin = sum(float(f @ v) for f, v in patch) - float(net @ mean_slip)
            work[f"spin:{name}"] = h * spin
        self._pending = work

    def _axis(self, model: Any, data: Any, contact: Any) -> np.ndarray | None:
        """The roller axis of the contact's wheel geom, in the tangent plane, unit."""
        for geom in (int(contact.geom1), int(contact.geom2)):
            if self.pm.wheel_of_geom(geom) < 0:
                continue
            body = int(model.geom_bodyid[geom])
            if model.jnt_type[model.body_jntadr[body]] != 3 or not (
                _mujoco().mj_id2name(model, _mujoco().mjtObj.mjOBJ_BODY, body) or ""
            ).startswith("roller_"):
                return None
            a = data.xmat[body].reshape(3, 3)[:, 2]
            n = np.asarray(contact.frame[:3])
            a = a - n * float(a @ n)
            norm = float(np.linalg.norm(a))
            return a / norm if norm > 1e-9 else None
        return None

    def balance(self) -> EnergyBalance:
        """The terms summed so far."""
        s = self._sums
        return EnergyBalance(
            motors=s["motors"],
            gravity=-(self._potential - self._potential0),
            along=s["along"],
            across=s["across"],
            normal=s["normal"],
            changeover=s["changeover"],
            roller_damping=s["roller_damping"],
            hub_damping=s["hub_damping"],
            hitch_damping=s["hitch_damping"],
            kinetic_change=self._kinetic - self._kinetic0,
            roller_spin=self._spin,
            steps=self._steps,
            patch_spin={k[5:]: v for k, v in s.items() if k.startswith("spin:")},
            yaw_turn={k[5:]: v for k, v in s.items() if f"spin:{k[5:]}" in s and k[:5] == "turn:"},
        )
