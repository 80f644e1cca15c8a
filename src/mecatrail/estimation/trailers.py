r"""Trailer poses behind a lead body whose motion is known: from the hitch angles, or by
integrating the train's kinematics with the lead's motion as the input.

* **Hitch angles logged.** Each trailer's heading is :math:`\chi_k = \psi + \sum_{j\le k}
  \alpha_j` (eq. 24) and its axle centre follows from the hitch closure (eq. 23),
  :math:`\overrightarrow{OS} = \overrightarrow{OC} - b_C\,e(\psi) - b_S\,e(\chi)`, as derived
  by :attr:`~mecatrail.constraints.derive.Constraints.hitched_positions`
  (:meth:`~mecatrail.estimation.compiled.OdometryCode.positions`).
* **No hitch angles.** The train's kinematics :math:`\dot q = G(q)\,u` (the equations
  ``simulate`` integrates, :func:`~mecatrail.analysis.kinematics.solve`) with independent
  velocities :math:`u` of the lead body -- its wheel rates and heading rate, which are
  constant over a sample interval when its twist is -- are integrated by the classical
  Runge-Kutta scheme (fourth order, ``substeps`` steps per interval), compiled with numba
  once per train and machine (:mod:`~mecatrail.estimation.compiled`).

Trailer wheel angles follow from each trailer's rolling rows
(:mod:`mecatrail.analysis.body`) and its constant-twist increments
(:func:`~mecatrail.estimation.se2.relative`):
:math:`\Delta\theta_i = -a_i\cdot d / c_i`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mecatrail.analysis.body import BodyMap
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT
from mecatrail.model.geometry import Train

if TYPE_CHECKING:  # pragma: no cover
    from mecatrail.analysis.kinematics import Kinematics
    from mecatrail.estimation.compiled import OdometryCode


def rolling_rates(bmap: BodyMap, increments: np.ndarray) -> np.ndarray:
    r"""Wheel-angle increments ``(N, n_wheels)`` of a body from its body-frame increments
    ``(N, 3)``: :math:`-a_i\cdot d / c_i` over the rolling rows (the body's wheels in order)."""
    out = np.zeros((increments.shape[0], len(bmap.wheels)))
    rolling = bmap.c != 0
    along = np.einsum("nj,ij->ni", increments, bmap.A[rolling])
    out[:, bmap.wheel_of_row[rolling]] = -along / bmap.c[rolling]
    return out


def lead_choice(train: Train, independent: Sequence[str] | None) -> tuple[str, ...] | None:
    """``independent`` (a scenario's choice) where all are velocities of the lead body, else
    ``None`` (the default choice of :func:`~mecatrail.analysis.kinematics.solve`)."""
    lead = train.bodies[0]
    allowed = {n + DOT for n in (*lead.position, lead.heading, *(w.name for w in lead.wheels))}
    if independent and set(independent) <= allowed:
        return tuple(independent)
    return None


def lead_inputs(train: Train, scenario_independent: Sequence[str]) -> Kinematics:
    """The kinematics with independent velocities of the lead body only (wheel rates,
    heading rate, position rates), preferring the scenario's choice. Only the first replay
    of a train on a machine needs it (:mod:`~mecatrail.estimation.compiled`)."""
    from mecatrail.analysis.kinematics import solve  # lazy: a warm replay solves nothing

    choice = lead_choice(train, scenario_independent)
    if choice is not None:
        return solve(train, choice)
    kinematics = solve(train)
    chosen = tuple(str(s) for s in kinematics.independent)
    if lead_choice(train, chosen) is None:
        raise MecatrailError(
            f"odometry: the motion of train {train.name!r} is not determined by its lead body "
            f"(its independent velocities are {', '.join(chosen)}); log the hitch angles",
            field="independent",
            value=chosen,
            allowed="independent velocities of the lead body",
        )
    return kinematics


def integrate_train(
    code: OdometryCode, q0: np.ndarray, u: np.ndarray, dt: np.ndarray, substeps: int = 1
) -> np.ndarray:
    r"""Coordinates ``(N + 1, n)`` from ``q0`` under inputs ``u`` ``(N, m)`` held over the
    intervals ``dt`` ``(N,)``: fourth-order Runge-Kutta on :math:`\dot q = G(q)\,u`, compiled
    once per train and machine (:meth:`~mecatrail.estimation.compiled.OdometryCode.integrate`).
    """
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise MecatrailError(
            f"substeps: {substeps!r} must be a positive whole number", field="substeps"
        )
    q = code.integrate(q0, u, dt, substeps)
    if not np.all(np.isfinite(q)):
        k = int(np.argmax(~np.all(np.isfinite(q), axis=1)))
        raise MecatrailError(
            f"odometry: the trailers' kinematics stopped being finite at sample {k}; "
            "the train reached a singular configuration"
        )
    return np.asarray(q)
