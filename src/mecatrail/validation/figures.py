"""A top view of the generated MuJoCo model, drawn with Matplotlib from the compiled model's
geoms (no OpenGL needed). The figures of a comparison are :mod:`mecatrail.present.comparison`'s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mecatrail.validation.engine import PhysicsModel, _mujoco
from mecatrail.validation.inspect import geom_points


def top_view(pm: PhysicsModel, path: str | Path) -> Path:
    """Draw the generated model from above (rollers from their mesh vertices, other geoms as
    their footprints) and write it to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.spatial import ConvexHull

    mj = _mujoco()
    model = pm.model
    data = mj.MjData(model)
    mj.mj_forward(model, data)
    fig, ax = plt.subplots(figsize=(6, 6))
    for pts in geom_points(pm, data).values():
        hull = ConvexHull(pts[:, :2])
        poly = pts[hull.vertices, :2]
        ax.fill(poly[:, 0], poly[:, 1], color=(0.9, 0.5, 0.1), alpha=0.5, lw=0.5, ec="k")
    for g in range(model.ngeom):
        kind = int(model.geom_type[g])
        if kind in (int(mj.mjtGeom.mjGEOM_BOX), int(mj.mjtGeom.mjGEOM_CYLINDER)):
            size = model.geom_size[g]
            rot = data.geom_xmat[g].reshape(3, 3)
            if kind == int(mj.mjtGeom.mjGEOM_BOX):
                corners = np.array([[sx, sy, 0] for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1))])
                local = corners * size
            else:  # a cylinder seen from above: its axial section
                local = np.array([[size[0], 0, size[1]], [size[0], 0, -size[1]],
                                  [-size[0], 0, -size[1]], [-size[0], 0, size[1]]])  # fmt: skip
            pts = data.geom_xpos[g] + local @ rot.T
            ax.fill(pts[:, 0], pts[:, 1], color=(0.5, 0.5, 0.6), alpha=0.35, lw=0.5, ec="k")
        elif kind == int(mj.mjtGeom.mjGEOM_ELLIPSOID):  # a smooth roller: sampled surface
            u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
            sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
            local = sphere.reshape(-1, 3) * model.geom_size[g]
            pts = data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
            hull = ConvexHull(pts[:, :2])
            poly = pts[hull.vertices, :2]
            ax.fill(poly[:, 0], poly[:, 1], color=(0.9, 0.5, 0.1), alpha=0.5, lw=0.5, ec="k")
        elif kind == int(mj.mjtGeom.mjGEOM_CAPSULE):
            a = data.geom_xpos[g] + data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g][1]
            b = 2 * data.geom_xpos[g] - a
            ax.plot([a[0], b[0]], [a[1], b[1]], "k-", lw=2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{pm.train.name or 'train'}: generated MuJoCo model, top view", fontsize=9)
    out = Path(path)
    fig.savefig(out, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return out
