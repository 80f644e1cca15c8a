r"""Every body's pose along a curve of the followed point: the flat map, in the path's own
parameter, for the search.

Along a curve :math:`P(s)` of the last trailer's axle centre (driven with sign
:math:`\sigma`) the geometry alone fixes the train, whatever the timing: going forward along
the train (:mod:`mecatrail.motion.flatness`),

.. math::
    \theta_S = \operatorname{atan2}(\sigma P'_y, \sigma P'_x),\qquad
    Q = P + b_{rear}\,e(\theta_S),\qquad
    \theta_{front} = \operatorname{atan2}(\sigma Q'_y, \sigma Q'_x)\ \text{(on-axle)},

and the omnidirectional lead takes :math:`\psi = \theta - \alpha_0` (its hitch angle held at
:math:`\alpha_0`, default 0), :math:`C = Q + b_{front}\,e(\psi)`. Derivatives in :math:`s`
are carried as jets (:mod:`mecatrail.motion.jet`), so this is the same map
:class:`~mecatrail.motion.reference.Reference` evaluates in time (a test checks that the two
agree). An off-axle hitch has no algebraic heading (an ODE); the search takes its
steady-state value, the heading of :math:`\dot Q` (exact along a straight line, off by
:math:`O(b\kappa)` in a turn), and the realised plan is checked exactly afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecatrail.motion.flatness import Structure
from mecatrail.motion.jet import Jet, atan2, sincos


@dataclass(frozen=True, eq=False)
class Poses:
    """Poses ``(bodies, N, 3)`` (``x, y, heading``) and hitch angles ``(hitches, N)`` along
    a curve, and the smallest speed of the followed point ``|P'|`` (its parameter's)."""

    poses: np.ndarray
    alpha: np.ndarray
    slowest: float


def order_for(structure: Structure) -> int:
    """The derivatives of :math:`P` the chain needs: one per hitch whose front heading is a
    heading of motion, plus one."""
    return 1 + sum(1 for link in structure.links if link.kind != "given")


def _heading(px: Jet, py: Jet, sign: float, near: np.ndarray | float) -> Jet:
    """The heading of ``(px', py')`` driven with ``sign``, continued along the samples and
    on the branch nearest ``near`` at the first one."""
    theta = atan2(py.d() * sign, px.d() * sign)
    raw = np.unwrap(theta.c[0])
    first = near[0] if isinstance(near, np.ndarray) else near
    raw = raw + 2 * np.pi * np.round((first - raw[0]) / (2 * np.pi))
    c = theta.c.copy()
    c[0] = raw
    return Jet(c)


def along(
    structure: Structure,
    derivatives: list[np.ndarray],
    sign: float,
    chi0: float,
    alpha0: float = 0.0,
) -> Poses:
    """The train's poses along a curve given by ``derivatives`` ``[P, P', ...]`` (each
    ``(N, 2)``, at least :func:`order_for` of them beyond ``P``) driven with ``sign``; the
    followed heading is continued from the branch of ``chi0``."""
    px = Jet.from_derivatives([d[:, 0] for d in derivatives])
    py = Jet.from_derivatives([d[:, 1] for d in derivatives])
    speed = np.hypot(derivatives[1][:, 0], derivatives[1][:, 1])
    nb = len(structure.train.bodies)
    n = speed.size
    poses = np.zeros((nb, n, 3))
    theta = _heading(px, py, sign, chi0)
    bodies = {nb - 1: (px, py, theta)}
    for link in reversed(structure.links):
        rx, ry, rth = bodies[link.index + 1]
        s, c = sincos(rth)
        qx, qy = rx + c * link.b_rear, ry + s * link.b_rear
        if link.kind == "given":
            heading = rth.truncate(max(rth.order - 1, 0)) - alpha0
        else:
            heading = _heading(qx, qy, sign, rth.c[0])
        hs, hc = sincos(heading)
        front = link.b_front if link.kind != "on-axle" else 0.0
        bodies[link.index] = (qx + hc * front, qy + hs * front, heading)
    for k, (x, y, th) in bodies.items():
        poses[k, :, 0], poses[k, :, 1], poses[k, :, 2] = x.c[0], y.c[0], th.c[0]
    alpha = np.diff(poses[:, :, 2], axis=0)
    alpha = (alpha + np.pi) % (2 * np.pi) - np.pi
    return Poses(poses, alpha, float(speed.min(initial=np.inf)))
