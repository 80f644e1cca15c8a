r"""Forward dynamics: integrate :math:`\dot q = G(q)\,u`, :math:`M(q)\,\dot u = B(q)\,\tau(t) -
h(q, u)` from :math:`q(0)`, :math:`u(0)` under wheel torques.

The state is :math:`y = (q, u)`. Torques are numbers, expressions in ``t`` or callables (the
input machinery of :func:`~mecatrail.simulation.simulator.simulate`). Two backends, the same
equations (:mod:`mecatrail.numeric.dynamics`):

* ``"scipy"`` (default): :func:`scipy.integrate.solve_ivp` on the generated Python
  functions, for any torques and method;
* ``"compiled"`` (constant torques, ``method="DOP853"``): the equations inserted into the
  compiled DOP853 template (:mod:`mecatrail.simulation.compiled.dop853`), cached on disk like
  the kinematic kernels (:mod:`mecatrail.simulation.dynamic.model`).

The result is a :class:`DynamicTrajectory`: the usual columns, then the kinetic energy
``T`` :math:`= \tfrac12 u^T M u`, the power of the torques ``P`` :math:`= \sum_i \tau_i
\dot\varphi_i`, the torques and the accelerations :math:`\dot u` (``phi1_ddot`` ...).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.limits import check_dynamic_carts
from mecatrail.core.symbols import DOT
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_scenario
from mecatrail.simulation.compiled.arguments import outputs, settings
from mecatrail.simulation.dynamic.model import DynamicModel, load_model
from mecatrail.simulation.dynamic.resistance import (
    Resistance,
    ResistanceForce,
    resistance_force,
    resistance_of,
)
from mecatrail.simulation.dynamic.start import (
    initial_coordinates,
    initial_velocities,
    split_parameters,
    torque_signals,
)
from mecatrail.simulation.inputs import Signal, TimeLike
from mecatrail.simulation.times import sample_times
from mecatrail.simulation.trajectory import Trajectory

_VELOCITY_TOL = 1e-9
_GUARD = 2.0
_MAX_STEPS = 10_000_000
#: The backends of :func:`simulate_dynamics`.
BACKENDS = ("scipy", "compiled")


@dataclass(frozen=True, eq=False)
class DynamicTrajectory(Trajectory):
    """A :class:`Trajectory` with extra columns after the rates (``T``, ``P``, ``tau1`` ...,
    ``phi1_ddot`` ...), by name.

    Attributes
    ----------
    extras
        The extra columns by name, one value per sample each.
    """

    extras: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        super().__post_init__()
        frozen = {}
        for name, values in self.extras.items():
            array = np.array(values, dtype=float)
            if array.shape != self.t.shape:
                raise MecatrailError(f"trajectory: column {name} has shape {array.shape}")
            array.setflags(write=False)
            frozen[name] = array
        object.__setattr__(self, "extras", frozen)

    @property
    def columns(self) -> tuple[str, ...]:
        """``t``, every coordinate, every rate, then the extras."""
        return (*super().columns, *self.extras)

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.extras:
            return self.extras[name]
        return super().__getitem__(name)



def simulate_dynamics(
    source: Source,
    torques: Mapping[str, TimeLike] | None = None,
    *,
    initial: Mapping[str, float] | None = None,
    t_end: float | None = None,
    dt: float | None = None,
    t_eval: Sequence[float] | None = None,
    parameters: Mapping[str, float] | None = None,
    independent: Sequence[str] | None = None,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = math.inf,
    backend: str = "scipy",
    resistance: Resistance | None = None,
) -> DynamicTrajectory:
    r"""Integrate the equations of motion from :math:`q(0)`, :math:`u(0)` under torques.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`; a scenario supplies the initial pose, the mass
        parameters and ``t_end``.
    torques
        Wheel torques by name [N m] (``{"tau1": 0.1, "tau2": "0.1*sin(t)"}``), each a number,
        an expression in ``t`` or a callable; those not given are 0.
    initial
        Initial coordinates [m, rad] and rates [m/s, rad/s] by name (``{"psi": 0.3,
        "phi1_dot": 2.0}``). Rates not given are 0 unless the constraints fix them from
        those given; rates that violate the constraints are refused.
    t_end, dt, t_eval
        End time [s] (default the scenario's) and sample times (see
        :func:`~mecatrail.simulation.simulator.sample_times`).
    parameters
        Geometry or mass parameters to change (``{"m_C": 12.0, "c_w": 0.01}``).
    independent
        The independent velocities ``u`` (default: the scenario's).
    method, rtol, atol, max_step
        The integrator and its tolerances (``max_step``: SciPy only).
    backend
        ``"scipy"`` (default) or ``"compiled"``: the compiled DOP853 (constant torques and
        ``method="DOP853"`` only). Its first use for a train generates and compiles a kernel
        (tens of seconds, then cached on disk); each run is then about a thousand times
        faster than on SciPy. Trains of at most
        :data:`~mecatrail.core.limits.MAX_SYMBOLIC_CARTS` carts only: a longer one (up to
        :data:`~mecatrail.core.limits.MAX_DYNAMIC_CARTS`) runs the per-link equations of
        motion (:mod:`mecatrail.dynamics.perlink`) on SciPy.
    resistance
        Rolling and roller resistance added as a generalized force :math:`G^T Q`
        (:mod:`mecatrail.simulation.dynamic.resistance`); default: the mass parameters
        ``c_rr``, ``c_sc``, ``c_r``, ``J_r``, ``c_ts`` (12 rollers, roller depth 0.3), all 0 unless
        given, which is the ideal model.
        SciPy backend only; the trajectory then has a column ``D``, the resistance's power.

    Returns
    -------
    DynamicTrajectory
        The usual columns, then ``T``, ``P``, the torques and the accelerations.

    Raises
    ------
    MecatrailError
        For bad names or values (masses that are not positive, a torque on a missing or
        trailer wheel, inconsistent initial rates), an unknown backend, torques or a method
        the compiled backend does not take, and integrator failures.

    Examples
    --------
    >>> traj = simulate_dynamics("four-mecanum", {"tau1": 0.01}, t_end=1.0, dt=0.5)
    >>> traj.columns[-3:], bool(traj["T"][-1] > 0)
    (('phi1_ddot', 'phi2_ddot', 'phi3_ddot'), True)
    """
    if backend not in BACKENDS:
        raise MecatrailError(
            f"backend: {backend!r} is not one of {', '.join(BACKENDS)}", field="backend",
            value=backend, allowed=", ".join(BACKENDS),
        )  # fmt: skip
    scenario = as_scenario(source)
    # before the masses: a long train is refused first (docs/dynamics.md)
    check_dynamic_carts(len(scenario.train.hitches), scenario.train.name)
    train, masses = split_parameters(scenario, parameters)
    chosen = tuple(independent) if independent is not None else (scenario.independent or None)
    model = load_model(scenario.train, chosen)
    p = model.parameter_vector(train, masses)
    signals = torque_signals(model, dict(torques or {}))

    given = dict(initial or {})
    rate_values = {k: float(v) for k, v in given.items() if k.endswith(DOT)}
    for name in rate_values:
        if name not in model.rates:
            raise unknown_name("initial velocity", name, model.rates)
    values = {k: float(v) for k, v in scenario.initial}
    values.update({k: float(v) for k, v in given.items() if not k.endswith(DOT)})
    q0 = initial_coordinates(model, train, values, p)
    u0 = initial_velocities(model, q0, p, rate_values)
    t_end = float(scenario.t_end if t_end is None else t_end)
    times = sample_times(t_end, dt, t_eval)
    constant = all(s.constant is not None for s in signals)
    compiled = backend == "compiled"
    if compiled and not (constant and method == "DOP853"):
        raise MecatrailError(
            "backend 'compiled': takes constant torques and method DOP853; use backend "
            "'scipy' for torques that vary in time or another method",
            field="backend",
            value=backend,
            allowed="'scipy', or 'compiled' with constant torques and DOP853",
        )
    y0 = np.concatenate([q0, u0])
    if resistance is None:
        resistance = resistance_of(masses)
    rf = None
    if resistance.active:
        if compiled:
            raise MecatrailError(
                "backend 'compiled': has no resistance; use backend 'scipy'",
                field="backend", value=backend, allowed="'scipy' with a resistance",
            )  # fmt: skip
        rf = resistance_force(train, masses, model.coordinates, resistance)
    if compiled:
        tau = np.array([s.constant for s in signals], dtype=float)
        y, info = _integrate_compiled(model, y0, p, tau, t_end, times, rtol, atol)
    else:
        y, info = _integrate_scipy(
            model, y0, p, signals, t_end, times, method, rtol, atol, max_step, rf
        )
    info |= {"rtol": rtol, "atol": atol}
    return _trajectory(model, train, times, y, p, signals, info, rf)


def _integrate_compiled(
    model: DynamicModel,
    y0: np.ndarray,
    p: np.ndarray,
    tau: np.ndarray,
    t_end: float,
    times: np.ndarray,
    rtol: float,
    atol: float,
) -> tuple[np.ndarray, dict[str, object]]:
    kernel = model.kernel()
    q0 = np.ascontiguousarray(y0[None, :])
    out = outputs(1, times.size, y0.size)
    times = np.ascontiguousarray(times, dtype=np.float64)
    kernel.module.simulate_rows(
        kernel.layout, q0, p[None, :], tau[None, :], times,
        settings(t_end, rtol, atol, _GUARD, _MAX_STEPS), out, 0, 1,
    )  # fmt: skip
    q_out, _, info = out
    status = int(info[0, 0])
    if status != 0 or not np.all(np.isfinite(q_out)):
        reasons = {1: "too many steps", 2: "step size too small", 3: "state not finite"}
        raise MecatrailError(
            f"simulate_dynamics: the compiled integrator failed ({reasons.get(status, status)}); "
            "the mass matrix may have become singular or the state left the domain of G"
        )
    return q_out[0], {"method": "DOP853 (compiled)", "steps": int(info[0, 1])}


def _integrate_scipy(
    model: DynamicModel,
    y0: np.ndarray,
    p: np.ndarray,
    signals: list[Signal],
    t_end: float,
    times: np.ndarray,
    method: str,
    rtol: float,
    atol: float,
    max_step: float,
    rf: ResistanceForce | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    n = len(model.coordinates)
    numeric = model.numeric

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        tau = np.array([s.value(t) for s in signals], dtype=float)
        if rf is None:
            qdot, udot = numeric.accelerations(y[:n], y[n:], p, tau)
        else:
            M, f, qdot = numeric.terms(y[:n], y[n:], p, tau)
            udot = np.linalg.solve(M, f + _resisting(model, rf, y[:n], qdot, p))
        return np.concatenate([qdot, udot])

    try:
        result = solve_ivp(
            rhs, (0.0, t_end), y0, method=method, t_eval=times, rtol=rtol, atol=atol,
            max_step=max_step,
        )  # fmt: skip
    except (ZeroDivisionError, ValueError, OverflowError, np.linalg.LinAlgError) as exc:
        raise MecatrailError(f"simulate_dynamics: the right-hand side failed ({exc})") from None
    if result.status != 0 or result.y.shape[1] != times.size:
        raise MecatrailError(
            f"simulate_dynamics: the integrator ({method}) stopped: {result.message}"
        )
    return result.y.T, {"method": method, "nfev": int(result.nfev)}


def _trajectory(
    model: DynamicModel,
    train: Train,
    times: np.ndarray,
    y: np.ndarray,
    p: np.ndarray,
    signals: list[Signal],
    info: dict[str, object],
    rf: ResistanceForce | None = None,
) -> DynamicTrajectory:
    n = len(model.coordinates)
    numeric = model.numeric
    qdots, energy, power, taus, udots, loss = [], [], [], [], [], []
    for t, row in zip(times, y, strict=True):
        q, u = row[:n], row[n:]
        tau = np.array([s.value(float(t)) for s in signals], dtype=float)
        M, f, qdot = numeric.terms(q, u, p, tau)
        qdots.append(qdot)
        energy.append(0.5 * u @ M @ u)
        power.append(tau @ (numeric.B(q, p).T @ u))
        taus.append(tau)
        if rf is None:
            udots.append(np.linalg.solve(M, f))
        else:
            udots.append(np.linalg.solve(M, f + _resisting(model, rf, q, qdot, p)))
            loss.append(float(rf.force(q, qdot) @ qdot))
    extras: dict[str, np.ndarray] = {"T": np.array(energy), "P": np.array(power)}
    if rf is not None:
        extras["D"] = np.array(loss)
    extras.update({name: np.array(taus)[:, j] for j, name in enumerate(model.torques)})
    accel = np.array(udots)
    extras.update(
        {name[: -len(DOT)] + "_ddot": accel[:, j] for j, name in enumerate(model.independent)}
    )
    if not all(np.all(np.isfinite(v)) for v in extras.values()):
        raise MecatrailError("simulate_dynamics: the trajectory is not finite")
    info = dict(info) | {"torques": ", ".join(s.text for s in signals)}
    return DynamicTrajectory(
        train, times, y[:, :n], np.array(qdots), model.independent, info, extras
    )


def _resisting(
    model: DynamicModel, rf: ResistanceForce, q: np.ndarray, qdot: np.ndarray, p: np.ndarray
) -> np.ndarray:
    """:math:`G^T Q`: the resistance projected onto the independent velocities."""
    G = model.kinematics.G(q, p[: len(model.kinematics.parameters)])
    return np.asarray(G.T @ rf.force(q, qdot))
