r"""Inverse dynamics: the wheel torques a kinematic trajectory takes.

At each sample the independent velocities :math:`u` are read from the trajectory's rates,
their derivatives :math:`\dot u` from its ``<name>_ddot`` columns when it has them (a
forward-dynamics trajectory), else from a cubic spline through :math:`u(t)` (scipy's
:class:`~scipy.interpolate.CubicSpline`, not-a-knot). The torques solve

.. math::

    B(q)\,\tau = M(q)\,\dot u + h(q, u) - G^T Q(q, \dot q)

(:math:`Q` the rolling and roller resistance of the mass parameters ``c_rr``, ``c_sc``,
``c_r``, ``J_r``, ``c_ts``, :mod:`~mecatrail.simulation.dynamic.resistance`, 0 unless
given, as in :func:`~mecatrail.simulation.dynamic.forward.simulate_dynamics`) in the
least-squares sense with least norm, :math:`\tau = B^+ (M\dot u + h - G^T Q)`: for the
four-wheel robot (four torques, three degrees of freedom) the null space of :math:`B`, the
torque pattern that only strains the rollers, is left out. The residual
:math:`r = \|M\dot u + h - B\tau\|_\infty` [N m] is the part of the generalized force the
torques cannot supply and the constraints would have to (0 for a fully actuated train; for
an under-actuated one, such as the two-wheel Mecanum robot with ``psi_dot`` independent, the
motion is feasible only where it vanishes). The constraint forces follow from the full
equations in the coordinates,

.. math::

    A^T(q)\,\lambda = M_q\ddot q + c(q, \dot q) + c_w W\dot q - S\tau - Q, \qquad
    \ddot q = G\dot u + \dot G u,

solved in the least-squares sense with least norm (two coaxial wheels share a lateral
row): ``lambda_<row>`` is the multiplier of each derived constraint row
(:attr:`~mecatrail.constraints.derive.Constraints.rows`; a Mecanum wheel's row is the
contact force along its roller axis [N], a conventional wheel's ``_lat`` row its lateral
force [N], a hitch's ``_xi``, ``_eta`` rows the joint force in the trailer's frame [N]), and
``constraint_residual`` :math:`= \|A^T\lambda - (M_q\ddot q + \dots)\|_\infty` the
generalized force that neither the torques nor the constraint forces supply -- zero exactly
when the torques explain the motion. The trajectory's rates must be admissible:
:math:`\|\dot q - G(q)\,u\|_\infty` (reported as ``velocity_residual``) above 1e-6 of the
rates' scale is refused.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from scipy.interpolate import CubicSpline

from mecatrail.core.errors import MecatrailError
from mecatrail.core.limits import check_dynamic_carts
from mecatrail.core.symbols import DOT
from mecatrail.model.source import Source, as_scenario
from mecatrail.simulation.dynamic.forward import DynamicTrajectory
from mecatrail.simulation.dynamic.model import load_model
from mecatrail.simulation.dynamic.resistance import resistance_force, resistance_of
from mecatrail.simulation.dynamic.start import split_parameters
from mecatrail.simulation.trajectory import Trajectory

_ADMISSIBLE_TOL = 1e-6


def _accelerations(trajectory: Trajectory, names: Sequence[str]) -> np.ndarray:
    columns = set(trajectory.columns)
    ddot = [name[: -len(DOT)] + "_ddot" for name in names]
    if all(name in columns for name in ddot):
        return np.column_stack([trajectory[name] for name in ddot])
    if trajectory.t.size < 4:
        raise MecatrailError(
            f"trajectory: {trajectory.t.size} samples are too few to differentiate the rates "
            "(at least 4, or give the accelerations as <name>_ddot columns)",
            field="trajectory",
            allowed="at least 4 samples",
        )
    rates = np.column_stack([trajectory[name] for name in names])
    return np.asarray(CubicSpline(trajectory.t, rates, axis=0)(trajectory.t, 1))


def inverse_dynamics(
    source: Source,
    trajectory: Trajectory,
    *,
    parameters: Mapping[str, float] | None = None,
    independent: Sequence[str] | None = None,
) -> DynamicTrajectory:
    r"""The torques that ``trajectory`` takes (see the module docstring).

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`, with its mass parameters; its geometry must be the
        trajectory's.
    trajectory
        Samples of every coordinate and rate (from ``simulate``, ``follow`` or
        ``simulate_dynamics``).
    parameters
        Mass or geometry parameters to change.
    independent
        The independent velocities (default: the scenario's).

    Returns
    -------
    DynamicTrajectory
        The trajectory's columns, then ``T``, ``P``, ``tau1`` ..., the accelerations,
        the constraint forces ``lambda_...``, ``residual``, ``constraint_residual`` and
        ``velocity_residual``.

    Examples
    --------
    >>> from mecatrail.simulation.simulator import simulate
    >>> kinematic = simulate("four-mecanum", t_end=1.0, dt=0.1)
    >>> result = inverse_dynamics("four-mecanum", kinematic)
    >>> # constant wheel rates: no work, but torques, for the robot turns as it translates
    >>> bool(abs(result["P"]).max() < 1e-12), bool(abs(result["tau1"]).min() > 1e-3)
    (True, True)
    """
    scenario = as_scenario(source)
    # before the masses: a long train is refused first (docs/dynamics.md)
    check_dynamic_carts(len(scenario.train.hitches), scenario.train.name)
    train, masses = split_parameters(scenario, parameters)
    if trajectory.train.coordinates != train.coordinates:
        raise MecatrailError(
            f"trajectory: its coordinates ({', '.join(trajectory.train.coordinates)}) are not "
            f"those of {train.name or 'the train'} ({', '.join(train.coordinates)})",
            field="trajectory",
        )
    chosen = tuple(independent) if independent is not None else (scenario.independent or None)
    model = load_model(scenario.train, chosen)
    p = model.parameter_vector(train, masses)
    resistance = resistance_of(masses)
    rf = (
        resistance_force(train, masses, model.coordinates, resistance)
        if resistance.active
        else None
    )
    names = model.independent
    u_all = np.column_stack([trajectory[name] for name in names])
    udot_all = _accelerations(trajectory, names)
    numeric = model.numeric
    zero = np.zeros(len(model.torques))
    rows: dict[str, list[float]] = {
        "T": [], "P": [], "residual": [], "constraint_residual": [], "velocity_residual": []
    }  # fmt: skip
    taus, lambdas = [], []
    n_rows = len(model.constraint_forces)
    driven = [model.coordinates.index(w) for w in model.driven]
    for q, qdot, u, udot in zip(trajectory.q, trajectory.qdot, u_all, udot_all, strict=True):
        M, minus_h, qdot_model = numeric.terms(q, u, p, zero)
        B = numeric.B(q, p)
        G = model.kinematics.G(q, p[: len(model.kinematics.parameters)])
        Q = np.zeros(len(q)) if rf is None else rf.force(q, qdot)
        demand = M @ udot - minus_h - G.T @ Q
        tau, *_ = np.linalg.lstsq(B, demand, rcond=None)
        taus.append(tau)
        rows["T"].append(0.5 * u @ M @ u)
        rows["P"].append(tau @ (B.T @ u))
        rows["residual"].append(float(np.max(np.abs(demand - B @ tau))))
        rows["velocity_residual"].append(float(np.max(np.abs(qdot - qdot_model))))
        Mq, bias, Gdu, A = numeric.constraint_terms(q, qdot, u, p, n_rows)
        qddot = G @ udot + Gdu
        generalized = Mq @ qddot + bias - Q
        generalized[driven] -= tau
        lam, *_ = np.linalg.lstsq(A.T, generalized, rcond=None)
        lambdas.append(lam)
        rows["constraint_residual"].append(float(np.max(np.abs(A.T @ lam - generalized))))
    scale = max(1.0, float(np.max(np.abs(trajectory.qdot))))
    worst = int(np.argmax(rows["velocity_residual"]))
    if rows["velocity_residual"][worst] > _ADMISSIBLE_TOL * scale:
        raise MecatrailError(
            f"trajectory: at t = {trajectory.t[worst]:.9g} s its rates violate the velocity "
            f"constraints (|q_dot - G(q) u| = {rows['velocity_residual'][worst]:.3g}); inverse "
            "dynamics needs an admissible motion (from simulate, follow or dynamics)",
            field="trajectory",
            value=rows["velocity_residual"][worst],
            allowed=f"<= {_ADMISSIBLE_TOL * scale:g}",
        )
    tau_array = np.array(taus)
    extras: dict[str, np.ndarray] = {"T": np.array(rows["T"]), "P": np.array(rows["P"])}
    extras.update({name: tau_array[:, j] for j, name in enumerate(model.torques)})
    extras.update({name[: -len(DOT)] + "_ddot": udot_all[:, j] for j, name in enumerate(names)})
    lambda_array = np.array(lambdas).reshape(len(lambdas), n_rows)
    extras.update({name: lambda_array[:, j] for j, name in enumerate(model.constraint_forces)})
    extras["residual"] = np.array(rows["residual"])
    extras["constraint_residual"] = np.array(rows["constraint_residual"])
    extras["velocity_residual"] = np.array(rows["velocity_residual"])
    if not all(np.all(np.isfinite(v)) for v in extras.values()):
        raise MecatrailError("inverse dynamics: the torques are not finite", field="trajectory")
    info = dict(trajectory.info) | {"inverse": "least-norm torques"}
    return DynamicTrajectory(
        train, trajectory.t, trajectory.q, trajectory.qdot, names, info, extras
    )
