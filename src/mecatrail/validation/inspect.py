r"""What the compiled model really is, read back from MuJoCo: rolling radius and roller angles.

For each wheel the rolling radius :math:`R(\theta)` over a full turn is the support function
of its rollers' mesh vertices (:func:`~mecatrail.validation.rollers.rolling_radius`), with the
vertices taken from the compiled model (after MuJoCo's own re-centring of each mesh); for
ellipsoidal rollers the exact support function of each ellipsoid as MuJoCo placed it
(:func:`~mecatrail.validation.rollers.ellipsoid_support`). The
roller angle of roller :math:`k` is the signed angle of its hinge axis :math:`\gamma_k` with
the wheel plane,

.. math:: |\delta_k| = \arcsin|\gamma_k\cdot\mathbf a|,

:math:`\mathbf a` the hub's hinge axis; the sign follows from the bottom roller, whose axis
points along :math:`\cos\delta\,e(\beta) + \sin\delta\,e(\beta + \pi/2)`; every other
roller is that one turned about the hub axis, so with the outward radial :math:`\mathbf n_k`
and :math:`\mathbf t_k = \mathbf n_k\times\mathbf a`,
:math:`\delta_k = \operatorname{atan2}(\gamma_k\cdot\mathbf a, \gamma_k\cdot\mathbf t_k)`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mecatrail.validation.engine import PhysicsModel, _mujoco
from mecatrail.validation.mjcf import wheel_specs
from mecatrail.validation.rollers import ellipsoid_support, phase_directions, rolling_radius


@dataclass(frozen=True)
class WheelCheck:
    """A wheel of the compiled model, measured.

    Attributes
    ----------
    name
        The wheel's coordinate.
    radius
        Nominal radius :math:`R` [m].
    rolling
        Measured rolling radius at 720 phases over a turn [m] (empty for a cylinder wheel).
    roller_angles
        Measured signed roller angle of every roller [rad].
    roller_angle
        Nominal roller angle [rad].
    """

    name: str
    radius: float
    rolling: np.ndarray
    roller_angles: np.ndarray
    roller_angle: float

    @property
    def ripple(self) -> float:
        """Largest deviation of the rolling radius from :math:`R`, relative to :math:`R`."""
        if self.rolling.size == 0:
            return 0.0
        return float(np.max(np.abs(self.rolling - self.radius)) / self.radius)


def geom_points(pm: PhysicsModel, data: Any | None = None) -> dict[int, np.ndarray]:
    """World coordinates of every mesh geom's vertices at the model's reference pose."""
    mj = _mujoco()
    model = pm.model
    if data is None:
        data = mj.MjData(model)
        mj.mj_forward(model, data)
    result = {}
    for g in range(model.ngeom):
        if int(model.geom_type[g]) != int(mj.mjtGeom.mjGEOM_MESH):
            continue
        mesh = model.geom_dataid[g]
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        local = model.mesh_vert[start : start + count]
        result[g] = data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
    return result


def check_wheels(pm: PhysicsModel) -> list[WheelCheck]:
    """Measure every wheel of the compiled model (module docstring)."""
    mj = _mujoco()
    model = pm.model
    data = mj.MjData(model)
    mj.mj_forward(model, data)
    points = geom_points(pm, data)
    ellipsoid = int(mj.mjtGeom.mjGEOM_ELLIPSOID)
    checks = []
    for spec in wheel_specs(pm.train):
        hub = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, f"hub_{spec.name}")
        joint = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, spec.name)
        axis = np.array(data.xaxis[joint])
        centre = np.array(data.xpos[hub])
        geoms = [g for g in pm.geom_ids(spec.name) if g in points]
        smooth = [g for g in pm.geom_ids(spec.name) if int(model.geom_type[g]) == ellipsoid]
        if geoms:
            cloud = np.concatenate([points[g] for g in geoms]) - centre
            rolling = rolling_radius(cloud, axis)
        elif smooth:
            directions = phase_directions(axis)
            rolling = np.max(
                [
                    ellipsoid_support(
                        directions, data.geom_xpos[g] - centre,
                        data.geom_xmat[g].reshape(3, 3)[:, 2], *model.geom_size[g][1:],
                    )
                    for g in smooth
                ],
                axis=0,
            )  # fmt: skip
            geoms = smooth
        else:
            rolling = np.zeros(0)
        angles = []
        for g in geoms:
            body = model.geom_bodyid[g]
            rj = model.body_jntadr[body]
            gamma = np.array(data.xaxis[rj])
            outward = data.xpos[body] - centre
            outward = outward - axis * float(outward @ axis)
            tangent = np.cross(outward, axis)  # forward when the roller is at the bottom
            tangent /= np.linalg.norm(tangent)
            angles.append(float(np.arctan2(float(gamma @ axis), float(gamma @ tangent))))
        checks.append(
            WheelCheck(spec.name, spec.radius, rolling, np.array(angles), spec.roller_angle)
        )
    return checks
