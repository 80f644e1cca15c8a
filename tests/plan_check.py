"""An independent collision check of a planned table (test helper): not the planner's.

Every body's outline (the train's data, densified to 5 mm) is placed at every sample from
the table's own coordinates (lead ``x_C, y_C, psi``; body ``k`` at its reference point
with heading ``psi + alpha_1 + ... + alpha_k``, eq. 24), and its distance to the map's
polygon edges computed in NumPy (point-to-segment), a point inside an obstacle or outside
the walls (even-odd rule) counting as distance 0. Between two samples every outline point
moves at most its displacement ``d`` (plus the sagitta ``r dtheta^2 / 8`` of a turn), so
the distance there is at least ``min(d_i, d_{i+1}) - d/2 - r dtheta^2/8``.
"""

from __future__ import annotations

import itertools

import numpy as np

from mecatrail.simulation.trajectory import Trajectory


def _dense(points: np.ndarray, spacing: float = 0.005) -> np.ndarray:
    ring = np.vstack([points, points[:1]])
    out = []
    for a, b in itertools.pairwise(ring):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing)))
        out.append(a + (np.arange(n)[:, None] / n) * (b - a))
    return np.vstack(out)


def _inside(p: np.ndarray, ring: np.ndarray) -> np.ndarray:
    x, y = p[:, 0], p[:, 1]
    a, b = ring, np.roll(ring, -1, axis=0)
    crosses = ((a[:, 1][None] > y[:, None]) != (b[:, 1][None] > y[:, None])) & (
        x[:, None]
        < (b[:, 0] - a[:, 0])[None] * (y[:, None] - a[:, 1][None])
        / np.where(b[:, 1] == a[:, 1], 1e-300, b[:, 1] - a[:, 1])[None]
        + a[:, 0][None]
    )
    return np.asarray(crosses.sum(axis=1) % 2 == 1)


def _to_edges(p: np.ndarray, ring: np.ndarray) -> np.ndarray:
    a, b = ring, np.roll(ring, -1, axis=0)
    ab = b - a
    t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(-1) / (ab * ab).sum(-1)[None], 0, 1)
    nearest = a[None] + t[..., None] * ab[None]
    return np.asarray(np.hypot(*(p[:, None, :] - nearest).transpose(2, 0, 1)).min(axis=1))


def smallest_clearance(
    traj: Trajectory, obstacles: list[np.ndarray], walls: np.ndarray | None
) -> float:
    """The smallest distance of any outline to the map along ``traj`` (samples and the
    motion between them), by the module doc's own formulas."""
    train = traj.train
    heading = traj[train.bodies[0].heading].copy()
    worst = np.full(traj.t.size, np.inf)
    moved = np.zeros(traj.t.size - 1)
    for k, (body, outline) in enumerate(zip(train.bodies, train.outlines, strict=True)):
        if k:
            heading = heading + traj[train.hitches[k - 1].angle]
        local = _dense(np.asarray(outline.points, dtype=float))
        radius = float(np.hypot(local[:, 0], local[:, 1]).max())
        x, y = traj[body.position[0]], traj[body.position[1]]
        c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
        px = x[:, None] + c * local[:, 0] - s * local[:, 1]
        py = y[:, None] + s * local[:, 0] + c * local[:, 1]
        pts = np.stack([px, py], -1)
        step = np.hypot(*np.diff(pts, axis=0).transpose(2, 0, 1)).max(axis=1)
        moved = np.maximum(moved, step + radius * np.diff(heading) ** 2 / 8)
        flat = pts.reshape(-1, 2)
        distance = np.full(flat.shape[0], np.inf)
        for ring in obstacles:
            d = _to_edges(flat, ring)
            distance = np.minimum(distance, np.where(_inside(flat, ring), 0.0, d))
        if walls is not None:
            d = _to_edges(flat, walls)
            distance = np.minimum(distance, np.where(_inside(flat, walls), d, 0.0))
        worst = np.minimum(worst, distance.reshape(pts.shape[:2]).min(axis=1))
    between = np.minimum(worst[:-1], worst[1:]) - moved / 2
    return float(min(worst.min(), between.min(initial=np.inf)))
