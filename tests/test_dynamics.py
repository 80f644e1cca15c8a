"""Equations of motion: two derivations agree, energy balances, constraints hold, symmetry,
and the pseudo-inverse approach of the literature (Zeidis & Zimmermann, ZAMM 2019)."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import simpson

from constraint_check import residuals
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.report import find_integrals
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.dynamics import derive_dynamics
from mecatrail.dynamics.kane import kane_model
from mecatrail.dynamics.voronets import voronets
from mecatrail.model import inertia, parts
from mecatrail.model.presets import PRESETS, Scenario, preset
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.model import _key, _load_chain, load_model

TWO_TRAILERS = Scenario(
    parts.train(
        parts.four_mecanum(),
        parts.trailers(2),
        {"R_C": 0.05, "rho": 0.15, "l_C": 0.15, "delta": math.pi / 4, "b_C": 0.25}
        | {"b_S1": 0.12, "l_S1": 0.1, "R_S1": 0.03, "b_T2": 0.1, "b_S2": 0.15}
        | {"l_S2": 0.12, "R_S2": 0.04},
        "four-mecanum-two-trailers",
    ),
    ("phi1_dot", "phi2_dot", "phi3_dot"),
    initial=(("psi", 0.3), ("alpha1", 0.4), ("alpha2", -0.5)),
    masses=tuple(
        (
            {"m_C": 8.0, "J_C": 0.2, "J_wC": 4e-4, "m_S1": 2.0, "J_S1": 0.02, "J_wS1": 2e-5}
            | {"m_S2": 1.5, "J_S2": 0.015, "J_wS2": 3e-5}
        ).items()
    ),
)
SCENARIOS = {**PRESETS, TWO_TRAILERS.train.name: TWO_TRAILERS}


def _masses(scenario: Scenario, **extra: float) -> dict[str, float]:
    return inertia.check_masses(scenario.train, dict(scenario.masses) | extra)


def _random_state(model, rng):  # type: ignore[no-untyped-def]
    q = rng.uniform(-math.pi, math.pi, len(model.coordinates))
    u = rng.uniform(-3, 3, len(model.independent))
    tau = rng.uniform(-0.5, 0.5, len(model.torques))
    return q, u, tau


@lru_cache(maxsize=16)
def _kane(name: str, offsets: bool = False):  # type: ignore[no-untyped-def]
    scenario = SCENARIOS[name]
    return kane_model(scenario.train, scenario.independent or None, offsets=offsets)


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_kane_agrees_with_maggi(name: str) -> None:
    """u_dot of sympy.physics.mechanics' KanesMethod equals mecatrail's to 1e-10 relative at
    random states, with torques and friction.

    Two trailers: against the per-link form (``dynamics/perlink.py``), which
    ``tests/test_chain_dynamics.py`` holds equal to the whole-train equations for one and two
    carts; the whole-train derivation and code of this train took 100 s of the suite."""
    scenario = SCENARIOS[name]
    chosen = scenario.independent or None
    if len(scenario.train.hitches) > 1:
        model = _load_chain(scenario.train, chosen, _key(scenario.train, chosen, True))
        assert model.per_link
    else:
        model = load_model(scenario.train, chosen)
    kane = _kane(name)
    masses = _masses(scenario, c_w=0.003)
    p = model.parameter_vector(scenario.train, masses)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, u, tau = _random_state(model, rng)
        qdot, udot = model.numeric.accelerations(q, u, p, tau)
        mv = np.array([masses[k] for k in kane.masses])
        assert _relative(kane.accelerations(q, qdot, mv, tau), udot) < 1e-10


@pytest.mark.parametrize("name", ["four-mecanum", "differential-trailer"])
def test_kane_agrees_with_offsets(name: str) -> None:
    """With centre-of-mass offsets both derivations still agree; ignoring the offsets in one
    of them (a wrong model) is caught."""
    scenario = SCENARIOS[name]
    dyn = derive_dynamics(scenario.train, scenario.independent or None, offsets=True)
    kane = _kane(name, offsets=True)
    train = scenario.train
    names = [n for b in range(len(train.bodies)) for n in inertia.offset_names(train, b)]
    offsets = {n: 0.02 * (-1) ** k for k, n in enumerate(names)}
    masses = _masses(scenario, c_w=0.002, **offsets)
    rng = np.random.default_rng(3)
    point = {symbol(k): v for k, v in (scenario.train.parameter_values | masses).items()}
    point |= {q: rng.uniform(-3, 3) for q in dyn.kinematics.coordinates}
    point |= {w: rng.uniform(-2, 2) for w in dyn.independent}
    tau = rng.uniform(-0.5, 0.5, len(dyn.torques))
    point |= dict(zip(dyn.torques, tau, strict=True))
    M = np.array(dyn.M.xreplace(point), dtype=float)
    f = np.array((dyn.B * sp.Matrix(dyn.torques) - dyn.h).xreplace(point), dtype=float).ravel()
    udot = np.linalg.solve(M, f)
    q = np.array([point[s] for s in dyn.kinematics.coordinates], dtype=float)
    qdot = np.array(
        (dyn.kinematics.G * sp.Matrix(dyn.independent)).xreplace(point), dtype=float
    ).ravel()
    mv = np.array([masses[k] for k in kane.masses])
    assert _relative(kane.accelerations(q, qdot, mv, tau), udot) < 1e-10
    no_offsets = np.array(
        [0.0 if k.startswith(("xi_m", "eta_m")) else masses[k] for k in kane.masses]
    )
    assert _relative(kane.accelerations(q, qdot, no_offsets, tau), udot) > 1e-3


def test_wrong_model_is_caught() -> None:
    """Dropping the G_dot u term of h (a plausible slip) is far from Kane's result."""
    scenario = preset("four-mecanum-trailer")
    dyn = derive_dynamics(scenario.train, scenario.independent)
    kane = _kane("four-mecanum-trailer")
    masses = _masses(scenario)
    rng = np.random.default_rng(5)
    point = {symbol(k): v for k, v in (scenario.train.parameter_values | masses).items()}
    point |= {q: rng.uniform(-3, 3) for q in dyn.kinematics.coordinates}
    point |= {w: rng.uniform(-2, 2) for w in dyn.independent}
    M = np.array(dyn.M.xreplace(point), dtype=float)
    udot_wrong = np.linalg.solve(M, np.zeros(M.shape[0]))  # h without G_dot u is 0 here
    q = np.array([point[s] for s in dyn.kinematics.coordinates], dtype=float)
    qdot = np.array(
        (dyn.kinematics.G * sp.Matrix(dyn.independent)).xreplace(point), dtype=float
    ).ravel()
    right = kane.accelerations(
        q, qdot, np.array([masses[k] for k in kane.masses]), np.zeros(len(dyn.torques))
    )
    assert np.max(np.abs(right)) > 1e-2
    assert _relative(udot_wrong, right) > 0.5


@pytest.mark.parametrize("name", ["four-mecanum", "two-mecanum", "differential"])
def test_chaplygin_form_agrees(name: str) -> None:
    """The single bodies are Chaplygin systems once the integrals are eliminated; Chaplygin's
    equations give the same u_dot as Maggi's (and Voronets' without the elimination)."""
    scenario = preset(name)
    dyn = derive_dynamics(scenario.train, scenario.independent)
    forms = [voronets(dyn.kinematics, chaplygin=True), voronets(dyn.kinematics)]
    assert forms[0].chaplygin
    masses = _masses(scenario, c_w=0.004)
    rng = np.random.default_rng(11)
    point = {symbol(k): v for k, v in (scenario.train.parameter_values | masses).items()}
    point |= {q: rng.uniform(-3, 3) for q in dyn.kinematics.coordinates}
    point |= {w: rng.uniform(-2, 2) for w in dyn.independent}
    point |= {t: rng.uniform(-1, 1) for t in dyn.torques}
    for c, expr in forms[0].eliminated.items():
        constant = symbol(f"{c}_0")
        point[constant] = point[c] - float((expr - constant).xreplace(point))

    def udot(M: sp.Matrix, h: sp.Matrix, B: sp.Matrix) -> np.ndarray:
        m = np.array(M.xreplace(point), dtype=float)
        f = np.array((B * sp.Matrix(dyn.torques) - h).xreplace(point), dtype=float).ravel()
        return np.linalg.solve(m, f)

    reference = udot(dyn.M, dyn.h, dyn.B)
    for form in forms:
        assert _relative(udot(form.M, form.h, form.B), reference) < 1e-12


def test_trailer_is_not_chaplygin() -> None:
    kin = solve(preset("two-mecanum-trailer").train, preset("two-mecanum-trailer").independent)
    with pytest.raises(MecatrailError, match="not a Chaplygin system"):
        voronets(kin, chaplygin=True)


def test_kinetic_energy_is_the_issues_formula() -> None:
    """T of the four-wheel robot with trailer, written out as in the issue."""
    dyn = derive_dynamics(preset("four-mecanum-trailer").train)
    s = symbol
    chi_dot = s("psi_dot") + s("alpha_dot")
    expected = (
        s("m_C") * (s("x_C_dot") ** 2 + s("y_C_dot") ** 2) / 2
        + s("J_C") * s("psi_dot") ** 2 / 2
        + s("m_S") * (s("x_S_dot") ** 2 + s("y_S_dot") ** 2) / 2
        + s("J_S") * chi_dot**2 / 2
        + s("J_wC") * sum(s(f"phi{i}_dot") ** 2 for i in range(1, 5)) / 2
        + s("J_wS") * (s("theta1_dot") ** 2 + s("theta2_dot") ** 2) / 2
    )
    assert sp.expand(dyn.energy - expected) == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", list(PRESETS))
def test_energy_is_conserved_without_torques(name: str) -> None:
    """Ideal rolling constraints do no work: T constant to 1e-9 relative over 100 s."""
    scenario = preset(name)
    rates = {u: 1.5 * (-1) ** k for k, u in enumerate(scenario.independent)}
    traj = simulate_dynamics(scenario, initial=rates, t_end=100.0, dt=0.5, rtol=1e-12, atol=1e-14)
    T = traj["T"]
    assert T[0] > 0
    assert np.max(np.abs(T - T[0])) / T[0] < 1e-9
    rate_residual, closure = residuals(traj)
    assert rate_residual < 1e-9
    assert closure < 1e-9


@pytest.mark.parametrize("name", ["four-mecanum-trailer", "two-mecanum-trailer"])
def test_work_of_the_torques(name: str) -> None:
    """T(t) - T(0) = integral of sum tau_i phi_i_dot, to 1e-8 relative; with friction the
    dissipated energy is accounted for too."""
    scenario = preset(name)
    torques = {"tau1": "0.02*sin(2*t)", "tau2": 0.01}
    for c_w in (0.0, 0.001):
        traj = simulate_dynamics(
            scenario, torques, initial={"phi1_dot": 1.0}, t_end=4.0, dt=1e-3,
            parameters={"c_w": c_w},
        )  # fmt: skip
        wheels = [w.name + "_dot" for b in scenario.train.bodies for w in b.wheels]
        loss = c_w * sum(traj[w] ** 2 for w in wheels)
        work = simpson(traj["P"] - loss, x=traj.t)
        change = traj["T"][-1] - traj["T"][0]
        assert abs(change - work) <= 1e-8 * max(abs(work), traj["T"][0])
        assert abs(change) > 1e-4


def test_friction_dissipates_monotonically() -> None:
    scenario = preset("four-mecanum-trailer")
    traj = simulate_dynamics(
        scenario, initial={"phi1_dot": 4.0, "phi2_dot": -2.0}, t_end=20.0, dt=0.05,
        parameters={"c_w": 0.002},
    )  # fmt: skip
    T = traj["T"]
    assert np.all(np.diff(T) <= 1e-15 * T[0])
    assert T[-1] < 0.5 * T[0]


def test_holonomic_integrals_stay_constant() -> None:
    """Along a driven run the wheel integrals (psi and phi4 of the four-wheel robot) and the
    hitch closures stay constant to 1e-9."""
    scenario = preset("four-mecanum-trailer")
    traj = simulate_dynamics(scenario, {"tau1": 0.05, "tau3": -0.03}, t_end=10.0, dt=0.1)
    kin = solve(scenario.train, scenario.independent)
    values = {symbol(k): v for k, v in scenario.train.parameter_values.items()}
    integrals = [i for i in find_integrals(kin) if i.origin == "wheels"]
    assert integrals
    for integral in integrals:
        f = sp.lambdify([kin.coordinates], integral.expr.xreplace(values))
        samples = np.array([f(q) for q in traj.q])
        assert np.max(np.abs(samples - samples[0])) < 1e-9
    rate_residual, closure = residuals(traj)
    assert rate_residual < 1e-9
    assert closure < 1e-9


@pytest.mark.slow
def test_compiled_and_scipy_paths_agree() -> None:
    scenario = preset("four-mecanum-trailer")
    kwargs = {"initial": {"phi2_dot": 3.0}, "t_end": 3.0, "dt": 0.5}
    fast = simulate_dynamics(scenario, {"tau1": 0.03, "tau4": -0.02}, backend="compiled", **kwargs)  # type: ignore[arg-type]
    slow = simulate_dynamics(scenario, {"tau1": 0.03, "tau4": -0.02}, **kwargs)  # type: ignore[arg-type]
    assert fast.info["method"] != slow.info["method"]
    assert np.max(np.abs(fast.q - slow.q)) < 1e-8


def test_backend_is_checked() -> None:
    """``backend`` is ``"scipy"`` or ``"compiled"``; the compiled one refuses torques that vary
    in time and methods other than DOP853, naming the backend."""
    with pytest.raises(MecatrailError) as error:
        simulate_dynamics("four-mecanum", {"tau1": 0.01}, t_end=0.1, backend="numba")
    assert error.value.field == "backend" and error.value.value == "numba"
    for torques, method in (({"tau1": "0.01*sin(t)"}, "DOP853"), ({"tau1": 0.01}, "RK45")):
        with pytest.raises(MecatrailError) as error:
            simulate_dynamics(
                "four-mecanum", torques, t_end=0.1, method=method, backend="compiled"
            )
        assert error.value.field == "backend" and "constant torques" in str(error.value)


def _body_rates(traj):  # type: ignore[no-untyped-def]
    psi = traj["psi"]
    xd, yd = traj["x_C_dot"], traj["y_C_dot"]
    return xd * np.cos(psi) + yd * np.sin(psi), -xd * np.sin(psi) + yd * np.cos(psi)


def test_symmetry_translation_and_rotation() -> None:
    """Equal torques on the symmetric four-wheel robot: pure translation (no turning, along
    its axis); the mirrored pattern (left wheels back, right forward): pure rotation about C."""
    scenario = preset("four-mecanum")
    straight = simulate_dynamics(
        scenario, dict.fromkeys(("tau1", "tau2", "tau3", "tau4"), 0.05), t_end=5.0, dt=0.1
    )
    assert np.max(np.abs(straight["psi"] - straight["psi"][0])) < 1e-12
    v_xi, v_eta = _body_rates(straight)
    assert v_xi[-1] > 0.1
    assert np.max(np.abs(v_eta)) < 1e-12
    turn = {"tau1": -0.05, "tau2": 0.05, "tau3": -0.05, "tau4": 0.05}
    spin = simulate_dynamics(scenario, turn, t_end=5.0, dt=0.1)
    # rounding only (the rates of x_C and y_C vanish identically; psi turns ~5 rad)
    assert np.max(np.abs(spin["x_C"] - spin["x_C"][0])) < 1e-9
    assert np.max(np.abs(spin["y_C"] - spin["y_C"][0])) < 1e-9
    assert spin["psi_dot"][-1] > 0.1


def _wheel_jacobian(scenario: Scenario) -> np.ndarray:
    """phi_dot = J (V_xi, V_eta, Omega), from the derived rolling rows of the lead body."""
    con = solve(scenario.train).constraints
    values = {symbol(k): v for k, v in scenario.train.parameter_values.items()}
    omega = symbol("psi_dot")
    rows = []
    for row, wheel in zip(con.rows, scenario.train.bodies[0].wheels, strict=True):
        expr = sp.expand(row.expr.xreplace(values))
        rate = expr.coeff(symbol(wheel.name + "_dot"))
        rows.append([float(-expr.coeff(v) / rate) for v in (*con.quasi[:2], omega)])
    return np.array(rows)


def test_pseudo_inverse_approach_zeidis_zimmermann_2019() -> None:
    """The approach of the literature -- wheel torques to a body wrench F = J^T tau through
    the wheel Jacobian phi_dot = J nu (nu = J^+ phi_dot), then Newton-Euler of the body in
    its frame, (M_b + J_w J^T J) nu_dot = F -- agrees with the constrained equations for pure
    translation and for rotation about the centre of mass, and not for a combined motion
    (the transport term m Omega x V it misses)."""
    scenario = preset("four-mecanum")
    masses = _masses(scenario)
    J = _wheel_jacobian(scenario)
    J_plus = np.linalg.pinv(J)
    M_b = np.diag([masses["m_C"], masses["m_C"], masses["J_C"]])
    A = M_b + masses["J_wC"] * J.T @ J
    model = load_model(scenario.train, scenario.independent)
    p = model.parameter_vector(scenario.train, masses)
    tau = np.array([0.03, -0.01, 0.02, 0.04])
    differences = {}
    for label, nu in {
        "translation": np.array([0.4, -0.3, 0.0]),
        "rotation": np.array([0.0, 0.0, 1.2]),
        "combined": np.array([0.4, -0.3, 1.2]),
    }.items():
        phi_dot = J @ nu
        q = np.array([0.1, -0.2, 0.7, 0.0, 0.0, 0.0, 0.0])
        _, udot = model.numeric.accelerations(q, phi_dot[:3], p, tau)
        phi_ddot = np.append(udot, udot[0] + udot[1] - udot[2])  # the integral phi4
        nu_dot_constrained = J_plus @ phi_ddot
        nu_dot_pseudo = np.linalg.solve(A, J.T @ tau)
        differences[label] = _relative(nu_dot_pseudo, nu_dot_constrained)
    assert differences["translation"] < 1e-12
    assert differences["rotation"] < 1e-12
    assert differences["combined"] > 1e-2


def _plate(mass: float, side: float, n: int = 400) -> float:
    """Yaw inertia of a uniform square plate about its centre, integrated numerically:
    the midpoint sum of (x^2 + y^2) dm over an n x n grid (not the closed form)."""
    x = (np.arange(n) + 0.5) / n * side - side / 2
    xx, yy = np.meshgrid(x, x)
    return float(mass * np.mean(xx**2 + yy**2))


def _disc(mass: float, radius: float, n: int = 4000) -> float:
    """Spin inertia of a uniform disc, the midpoint sum of r^2 dm over n rings."""
    r = (np.arange(n) + 0.5) / n * radius
    return float(np.sum(r**2 * mass * 2 * r / radius**2 * (radius / n)))


def test_preset_masses_are_those_of_the_bodies_they_describe() -> None:
    """The presets' masses against their stated source (``model/presets.py``): the robot a
    uniform 0.4 m x 0.4 m plate of 8 kg, the trailer a 0.25 m x 0.25 m plate of 2 kg centred
    on its axle, each wheel a uniform disc (0.3 kg of the robot's radius R_C, 0.05 kg of the
    trailer's R_S), every inertia integrated here from mass and size; and each plate covers
    its body's wheels (|xi|, |eta| of every wheel centre within it)."""
    for scenario in PRESETS.values():
        masses = dict(scenario.masses)
        train = scenario.train
        values = train.parameter_values
        assert set(inertia.required(train)) <= set(masses)
        plates = {"C": (8.0, 0.4, 0.3, values["R_C"])}
        if len(train.bodies) > 1:
            plates["S"] = (2.0, 0.25, 0.05, values["R_S"])
        for k, body in enumerate(train.bodies):
            mass, side, wheel, radius = plates[body.name]
            m, j, j_w = inertia.body_names(train, k)
            assert masses[m] == mass
            assert masses[j] == pytest.approx(_plate(mass, side), rel=1e-5)
            assert masses[j_w] == pytest.approx(_disc(wheel, radius), rel=1e-6)
            for w in body.wheels:
                xi, eta = (float(c.subs(train.parameter_symbols)) for c in w.position)
                assert max(abs(xi), abs(eta)) <= side / 2
