r"""The plan as functions of time, on a grid that does not depend on the output samples.

A run that ``follow`` simulates (closed loop, or open loop from an offset) needs the plan's
reduced coordinates and inputs at every time its integrator asks for, and the plan's limits
must be checked where the plan actually goes, not at whichever times were asked for. Both
come from the plan on its internal grid (:mod:`mecatrail.motion.grid`) with every interval
split in two, :math:`\tau_0 < \tau_1 < \dots < \tau_M`:

* :attr:`Dense.fine` is the exact plan (:func:`mecatrail.motion.plan.trajectory`) at those
  times; its limits are checked there and its largest hitch angle and wheel rate read there.
* :meth:`Dense.state` (:meth:`Dense.q`, :meth:`Dense.qdot`) are quintic interpolating splines
  (:class:`~mecatrail.motion.grid.Spline`, one per span between the path's kinks) of every
  coordinate and rate through the fine plan, against the reference's own time :math:`\tau`.
  For a retimed reference (:func:`mecatrail.motion.plan.retime`) the map is applied in
  closed form, :math:`q(t) = Q(\tau(t))`, :math:`\dot q(t) = \dot Q(\tau(t))\,d\tau/dt`
  (the kinematics is linear in the velocities).

The splines' error is measured, not assumed: the splines through every other point are
compared with the exact plan at the points between; their largest error relative to each
column's largest magnitude (absolute below 1 m, rad, m/s, rad/s), :attr:`Dense.error`,
bounds that of the splines through all points (a quintic spline's error falls as
:math:`h^6`, so those are about 64 times better).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecatrail.model.geometry import Train
from mecatrail.motion.grid import Spline, split
from mecatrail.motion.limits import largest
from mecatrail.motion.plan import Timing, trajectory
from mecatrail.motion.reference import Reference
from mecatrail.simulation.trajectory import Trajectory


@dataclass(frozen=True, eq=False)
class Dense:
    """The plan on its fine grid and as functions of time (see the module doc).

    Attributes
    ----------
    fine
        The exact plan at the fine grid's times (retimed if ``timing`` is given).
    timing
        The retiming, or ``None``.
    error
        Measured relative error of the splines through every other point (an upper bound).
    """

    fine: Trajectory
    timing: Timing | None
    error: float
    _both: Spline

    @property
    def t_end(self) -> float:
        """The plan's last time [s]."""
        return float(self.fine.t[-1])

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Every coordinate and every rate at the time ``t`` (what an integrator asks)."""
        rate = 1.0
        tau = float(t)
        if self.timing is not None:
            at, rates = self.timing.tau_of(tau)
            tau, rate = float(at), float(rates)
        both = self._both(min(max(tau, 0.0), float(self._both.edges[-1])))
        n = both.size // 2
        return both[:n], both[n:] * rate

    def q(self, t: float) -> np.ndarray:
        """Every coordinate at the time ``t``."""
        return self.state(t)[0]

    def qdot(self, t: float) -> np.ndarray:
        """Every rate at the time ``t``."""
        return self.state(t)[1]

    def largest(self) -> dict[str, float | str | int]:
        """The fine plan's largest |hitch angle| and |lead wheel rate| (for ``info``)."""
        return largest_info(self.fine)


def largest_info(traj: Trajectory) -> dict[str, float | str | int]:
    """:func:`~mecatrail.motion.limits.largest` of ``traj`` as ``info`` entries, with the
    number of points they were read on."""
    hitch, alpha, wheel, rate = largest(traj)
    return {"largest_hitch": hitch, "largest_alpha": alpha, "largest_wheel": wheel,
            "largest_wheel_rate": rate, "checked_points": int(traj.t.size)}  # fmt: skip


def dense(
    train: Train,
    reference: Reference,
    independent: tuple[str, ...],
    timing: Timing | None = None,
    base: Train | None = None,
) -> Dense:
    """The :class:`Dense` plan of ``reference`` (retimed by ``timing``, if given)."""
    grid = reference.grid
    tau = split(grid, np.full(grid.size - 1, 2))
    if timing is not None:
        tau = tau[tau <= float(timing.grid[-1])]
    plan = trajectory(train, reference, tau, independent, base=base)
    kinks = (reference.path.t_end,) if reference.path.t_end else ()
    values = np.hstack([plan.q, plan.qdot])
    both = Spline(tau, values, kinks)
    error = 0.0
    if tau.size > 2:
        half = Spline(tau[0::2], values[0::2], kinks)
        scale = np.maximum(np.abs(values).max(axis=0), 1.0)
        error = float((np.abs(half(tau[1::2]) - values[1::2]) / scale).max())
    fine = plan
    if timing is not None:
        t, rate = timing.t_of(tau)
        fine = Trajectory(train, t, plan.q, plan.qdot * rate[:, None], independent)
    return Dense(fine, timing, error, both)
