r"""The limits a followed motion is held to, and their messages.

* Hitch angles: :math:`|\alpha_k| \le \alpha_{max}` for every hitch, default
  :data:`HITCH_LIMIT` = 1.4 rad (80 deg). At :math:`\pi/2` the rod stands across the body in
  front of it -- a folded train for any real hitch -- and in reverse the pushed trailer folds
  fastest there (driving the lead at :math:`v` turns the hitch at
  :math:`|v|\sin\alpha/b_S`). 1.4 rad keeps 0.17 rad of margin below that for a tracker's
  transient; the tests' plans that are not meant to fold stay below 1.0 rad. ``math.inf``
  switches the check off.
* Wheel rates: :math:`|\dot\varphi_i| \le \dot\varphi_{max}` for the lead body's (driven)
  wheels, no default.

Every check names the first point beyond the limit, its time and value, with enough digits
that value and limit differ, and advice that fits what was checked (:func:`advice`): a plan
(the reference itself), a closed-loop run (the tracker's transient) or an open-loop run.
``follow`` checks a plan on its fine grid (:mod:`mecatrail.motion.dense`) and a simulated
run at its integrator's steps and the plan's grid, never at the output samples, so a coarse
``dt`` cannot step over a fold and the refusal is the same at every ``dt``.
"""

from __future__ import annotations

import math

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.simulation.trajectory import Trajectory

#: Default hitch-angle limit [rad] (see the module doc).
HITCH_LIMIT = 1.4


def check_limit(name: str, value: object) -> float:
    """A limit as a float: positive; ``inf`` (no limit) allowed for the hitch."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise MecatrailError(f"{name}: {value!r} is not a number", field=name, value=value)
    limit = float(value)
    if math.isnan(limit) or limit <= 0 or (limit == math.inf and name != "hitch_limit"):
        allowed = "> 0 (inf: no limit)" if name == "hitch_limit" else "a finite number > 0"
        raise MecatrailError(
            f"{name}: {value!r} must be positive", field=name, value=value, allowed=allowed
        )
    return limit


def _pair(value: float, limit: float) -> tuple[str, str]:
    """``value`` and ``limit`` printed with enough digits that ``|value|`` and the limit
    differ."""
    for digits in range(4, 18):
        shown = f"{value:.{digits}g}"
        if f"{abs(value):.{digits}g}" != f"{limit:.{digits}g}":
            return shown, f"{limit:g}" if float(f"{limit:g}") == limit else f"{limit:.{digits}g}"
    return repr(value), repr(limit)  # pragma: no cover - value > limit differ at 17 digits


def advice(kind: str, *, reverse: bool = False, reference: float | None = None) -> str:
    """What to change when a hitch leaves its limit in a ``kind`` of motion: ``"plan"``,
    ``"closed loop"`` or ``"open loop"``; ``reference``: the plan's largest |alpha|."""
    within = f" (the plan reaches {reference:.3g} rad)" if reference is not None else ""
    if kind == "plan":
        return "the reference folds the train; choose a wider path or a longer hitch"
    if kind == "closed loop":
        return (
            f"the tracker's transient goes beyond it{within}; start closer to the reference "
            "(a smaller --initial offset), or give the path more time or make it gentler; "
            "in Python, a larger effort weight softens the gains: feedback=Tracker(effort=10)"
        )
    if reverse:
        return (
            f"open loop{within}: reversing from an offset is unstable (the pushed trailer "
            "folds); use --feedback (feedback=True in Python)"
        )
    return (
        f"open loop{within}: start closer to the reference or use --feedback "
        "(feedback=True in Python)"
    )


def check_hitch(traj: Trajectory, limit: float | None, why: str = "") -> None:
    """Refuse a motion where a hitch angle leaves ``[-limit, limit]``, naming the first
    time; ``why``: the advice (:func:`advice`)."""
    if limit is None or limit == math.inf:
        return
    for hitch in traj.train.hitches:
        alpha = traj[hitch.angle]
        bad = np.abs(alpha) > limit
        if bad.any():
            k = int(np.argmax(bad))
            shown, bound = _pair(float(alpha[k]), limit)
            raise MecatrailError(
                f"hitch limit: {hitch.angle} = {shown} rad at t = {traj.t[k]:.4g} s exceeds "
                f"{bound} rad (jackknife){'; ' + why if why else ''}",
                field="hitch_limit",
                value=float(alpha[k]),
                allowed=f"|{hitch.angle}| <= {limit:g} rad",
            )


def check_wheels(traj: Trajectory, limit: float | None, why: str = "") -> None:
    """Refuse a motion where a lead wheel turns faster than ``limit``, naming the first
    time; ``why``: the advice (default: drive slower or retime)."""
    if limit is None:
        return
    lead = np.column_stack([traj[w.name + "_dot"] for w in traj.train.bodies[0].wheels])
    bad = np.abs(lead) > limit * (1 + 1e-9)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        name = traj.train.bodies[0].wheels[j].name + "_dot"
        shown, bound = _pair(float(lead[k, j]), limit)
        raise MecatrailError(
            f"wheel limit: {name} = {shown} rad/s at t = {traj.t[k]:.4g} s exceeds "
            f"{bound} rad/s; {why or 'drive slower or use --slow-down'}",
            field="wheel_limit",
            value=float(lead[k, j]),
            allowed=f"|{name}| <= {limit:g} rad/s",
        )


def largest(traj: Trajectory) -> tuple[str, float, str, float]:
    """The largest |hitch angle| and the largest |lead wheel rate|, with their names."""
    hitch, alpha = max(
        ((h.angle, float(np.abs(traj[h.angle]).max())) for h in traj.train.hitches),
        key=lambda item: item[1],
    )
    wheel, rate = max(
        ((w.name + "_dot", float(np.abs(traj[w.name + "_dot"]).max()))
         for w in traj.train.bodies[0].wheels),
        key=lambda item: item[1],
    )  # fmt: skip
    return hitch, alpha, wheel, rate
