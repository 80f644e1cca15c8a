"""The per-link equations of motion of a long train (issue 23, item 4; dynamics/perlink.py,
numeric/chaindynamics.py, docs/dynamics.md "The per-link form").

Two derivations that must agree: the per-link M, h, B (and M_q, the bias, G_dot u, A) against
the whole-train Maggi projection of dynamics/equations.py at random states, rates and
parameters, behind four_mecanum and behind a differential drive, with hitches off and on the
axle. Then a 10-cart forward run keeps the energy balance and the constraints, and the
torques the inverse dynamics finds for a 10-cart plan reproduce its rates forward."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.interpolate import CubicSpline

from long_trains import tug, varied
from mecatrail.analysis.chain import chain_of
from mecatrail.dynamics.perlink import derive_chain_dynamics
from mecatrail.model.geometry import Train
from mecatrail.numeric.chaindynamics import compile_chain_dynamics
from mecatrail.simulation.dynamic.forward import simulate_dynamics
from mecatrail.simulation.dynamic.inverse import inverse_dynamics
from mecatrail.simulation.dynamic.model import load_model
from mecatrail.simulation.simulator import simulate


def train_of(n: int, lead: str, on_axle: bool) -> Train:
    """``n`` carts behind a four-Mecanum robot, a two-Mecanum robot (``psi_dot`` an input:
    three inputs and a lateral velocity, like four Mecanum wheels, with half the wheels) or a
    differential drive, every hitch off the axles or every one on the axle of the body in
    front."""
    return varied(n, lead, on_axle, f"dyn-{lead}-{n}-{'on' if on_axle else 'off'}")


def masses(train: Train, c_w: float = 0.0) -> dict[str, float]:
    """Masses and inertias of every body, different per body."""
    values = {"m_C": 8.0, "J_C": 0.2, "J_wC": 4e-4, "c_w": c_w}
    for k, body in enumerate(train.bodies[1:], start=1):
        values |= {
            f"m_{body.name}": 2.0 + 0.1 * k,
            f"J_{body.name}": 0.05 + 0.01 * k,
            f"J_w{body.name}": 2e-5 * k,
        }
    return values


def worst_difference(train: Train) -> float:
    """The largest relative difference of every per-link term and the whole-train one over
    random states, rates, torques and parameter values."""
    chain = chain_of(train)
    assert chain is not None
    per_link = compile_chain_dynamics(derive_chain_dynamics(chain))
    whole = load_model(train, per_link.independent)
    assert not whole.per_link  # the symbolic whole-train derivation
    assert whole.parameters == per_link.parameters and whole.torques == per_link.torques
    rows = len(whole.constraint_forces)
    rng = np.random.default_rng(23)
    worst = 0.0
    for _ in range(12):
        q = rng.uniform(-1.2, 1.2, len(whole.coordinates))
        u = rng.uniform(-2.0, 2.0, len(whole.independent))
        p = rng.uniform(0.05, 0.5, len(whole.parameters))
        tau = rng.uniform(-1.0, 1.0, len(whole.torques))
        qdot = rng.uniform(-1.0, 1.0, len(whole.coordinates))
        # any rates, but u's own as u: the generated whole-train code reads u for them
        qdot[[whole.rates.index(w) for w in whole.independent]] = u
        pairs = [
            *zip(per_link.terms(q, u, p, tau), whole.numeric.terms(q, u, p, tau), strict=True),
            (per_link.B(q, p), whole.numeric.B(q, p)),
            *zip(
                per_link.constraint_terms(q, qdot, u, p, rows),
                whole.numeric.constraint_terms(q, qdot, u, p, rows),
                strict=True,
            ),
        ]
        for a, b in pairs:
            scale = max(1.0, float(np.max(np.abs(b))))
            worst = max(worst, float(np.max(np.abs(a - b))) / scale)
        closed_a, closed_b = q.copy(), q.copy()
        per_link.close(closed_a, p)
        whole.numeric.close(closed_b, p)
        worst = max(worst, float(np.max(np.abs(closed_a - closed_b))))
    return worst


@pytest.mark.parametrize(
    ("lead", "on_axle"), [("four", False), ("diff", False), ("diff", True), ("four", True)]
)
def test_one_cart_per_link_equals_whole_train(lead: str, on_axle: bool) -> None:
    assert worst_difference(train_of(1, lead, on_axle)) < 1e-10


@pytest.mark.slow
@pytest.mark.parametrize(("lead", "on_axle"), [("two", False), ("diff", False), ("diff", True)])
def test_two_carts_per_link_equals_whole_train(lead: str, on_axle: bool) -> None:
    """The second link: the cart behind a cart (the same for every lead: the first cart's
    axle has no lateral velocity), fed through the first by a lead with a lateral velocity
    and three inputs ("two": the whole-train derivation of two carts behind four Mecanum
    wheels takes 84 s, behind two 21 s, and the lead's own block is the one-cart tests')
    and by a differential drive, off and on the axle."""
    assert worst_difference(train_of(2, lead, on_axle)) < 1e-10


def test_symbolic_work_per_cart_is_bounded() -> None:
    """Each cart's block, its derivative and its body are of the same size (no growth)."""
    chain = chain_of(tug(10))
    assert chain is not None
    counts = derive_chain_dynamics(chain).operations()
    assert len(counts) == 11
    assert len(set(counts[2:])) == 1 and counts[2] < 500


def test_ten_carts_mass_matrix_and_gdot_u_against_closed_forms() -> None:
    """Every body of a 10-cart train, not only the first two (the comparison above): the
    per-link kinetic energy 1/2 q_dot^T M_q q_dot equals the closed form sum_B 1/2 m_B
    (x_B_dot^2 + y_B_dot^2) + 1/2 J_B Omega_B^2 + 1/2 J_wB sum phi_dot^2, Omega_B = psi_dot
    + alpha_1_dot + ... + alpha_B_dot summed here from the hitches (an energy-conserving
    error such as a wrong heading row of a deep body escapes the energy balance, not this);
    the bias without friction is 0 (M_q is constant without offsets); G_dot u equals the
    central difference of G along q_dot = G u (to 1e-6); and M, h are G^T M_q G,
    G^T (M_q G_dot u + c_w W G u)."""
    from mecatrail.model import inertia

    train = tug(10)
    model = load_model(train)
    values = masses(train, c_w=0.0)
    p = model.parameter_vector(train, values)
    names = list(model.coordinates)
    rng = np.random.default_rng(10)
    for _ in range(3):
        q = rng.uniform(-0.6, 0.6, len(names))
        u = rng.uniform(-1.0, 1.0, len(model.independent))
        qdot = rng.uniform(-1.0, 1.0, len(names))
        Mq, bias, gdu, _ = model.numeric.constraint_terms(
            q, qdot, u, p, len(model.constraint_forces)
        )
        rate = dict(zip(names, qdot, strict=True))
        omega, energy = rate[train.bodies[0].heading], 0.0
        for k, body in enumerate(train.bodies):
            if k:
                omega += rate[train.hitches[k - 1].angle]
            m, j, jw = (values[n] for n in inertia.body_names(train, k))
            x, y = body.position
            energy += m * (rate[x] ** 2 + rate[y] ** 2) / 2 + j * omega**2 / 2
            energy += jw * sum(rate[w.name] ** 2 for w in body.wheels) / 2
        assert abs(qdot @ Mq @ qdot / 2 - energy) < 1e-12 * energy
        assert float(np.max(np.abs(bias))) < 1e-12
        kp = p[: len(model.kinematics.parameters)]
        G = model.kinematics.G(q, kp)
        step = 1e-5 * (G @ u)
        central = (model.kinematics.G(q + step, kp) - model.kinematics.G(q - step, kp)) @ u / 2e-5
        assert float(np.max(np.abs(gdu - central))) < 1e-6 * max(1.0, float(np.max(np.abs(gdu))))
        M, f, _ = model.numeric.terms(q, u, p, np.zeros(len(model.torques)))
        assert np.allclose(M, G.T @ Mq @ G, rtol=1e-12, atol=1e-12)
        assert np.allclose(-f, G.T @ (Mq @ gdu), rtol=1e-10, atol=1e-12)


def constraint_residuals(train: Train, traj: object, p: np.ndarray) -> tuple[float, float]:
    """``max |A(q) q_dot|`` and the largest change of a hitched position under the closure."""
    model = load_model(train)
    rows = len(model.constraint_forces)
    worst_rate, worst_closure = 0.0, 0.0
    zero = np.zeros(len(model.independent))
    for q, qdot in zip(traj.q, traj.qdot, strict=True):  # type: ignore[attr-defined]
        *_, A = model.numeric.constraint_terms(q, qdot, zero, p, rows)
        worst_rate = max(worst_rate, float(np.max(np.abs(A @ qdot))))
        closed = q.copy()
        model.numeric.close(closed, p)
        worst_closure = max(worst_closure, float(np.max(np.abs(closed - q))))
    return worst_rate, worst_closure


def test_ten_carts_forward_keeps_the_energy_balance_and_the_constraints() -> None:
    """dT/dt = tau . phi_dot - c_w |phi_dot|^2, integrated over 2 s to 1e-6 of the work;
    |A q_dot| and the hitch closures to 1e-8."""
    train = tug(10)
    values = masses(train, c_w=0.002)
    traj = simulate_dynamics(
        train, {"tau1": "0.05*sin(3*t)", "tau2": 0.03, "tau4": -0.02},
        initial={"phi1_dot": 2.0, "phi2_dot": 1.0, "alpha3": 0.2}, t_end=2.0, dt=2e-3,
        parameters=values,
    )  # fmt: skip
    wheels = [w.name + "_dot" for b in train.bodies for w in b.wheels]
    loss = values["c_w"] * sum(traj[w] ** 2 for w in wheels)
    work = simpson(traj["P"] - loss, x=traj.t)
    change = traj["T"][-1] - traj["T"][0]
    assert abs(change) > 1e-3
    assert abs(change - work) <= 1e-6 * max(abs(work), float(np.max(np.abs(traj["P"]))))
    p = load_model(train).parameter_vector(train, values)
    rate, closure = constraint_residuals(train, traj, p)
    assert rate <= 1e-8 and closure <= 1e-8


def test_ten_carts_inverse_then_forward_reproduces_the_plan() -> None:
    """The least-norm torques of a 10-cart kinematic plan, interpolated and driven forward from
    its start, reproduce its rates (to 1e-6 of their size; the splines of the rates and the
    torques are the only approximations), and inverting the forward run gives the torques
    back (to 1e-5 of their size)."""
    train = tug(10)
    values = masses(train, c_w=0.001)
    rates = {"phi1_dot": "1 + 0.5*sin(t)", "phi2_dot": "0.8", "phi3_dot": "1 - 0.3*cos(2*t)"}
    plan = simulate(train, rates, initial={"alpha2": 0.1}, t_end=2.0, dt=0.01)
    inverse = inverse_dynamics(train, plan, parameters=values)
    assert float(np.max(inverse["constraint_residual"])) < 1e-8
    names = load_model(train).torques
    splines = {n: CubicSpline(plan.t, inverse[n]) for n in names}
    torques = {n: (lambda t, s=s: float(s(t))) for n, s in splines.items()}
    start = {name: float(plan[name][0]) for name in (*train.coordinates, "phi1_dot")}
    start |= {"phi2_dot": float(plan["phi2_dot"][0]), "phi3_dot": float(plan["phi3_dot"][0])}
    forward = simulate_dynamics(
        train, torques, initial=start, t_end=2.0, t_eval=plan.t, parameters=values
    )
    for name in ("phi1_dot", "phi2_dot", "phi3_dot", "alpha5_dot", "phi4_dot"):
        scale = max(1.0, float(np.max(np.abs(plan[name]))))
        assert float(np.max(np.abs(forward[name] - plan[name]))) < 1e-6 * scale, name
    again = inverse_dynamics(train, forward, parameters=values)
    scale = max(float(np.max(np.abs(inverse[n]))) for n in names)
    for n in names:
        assert float(np.max(np.abs(again[n] - inverse[n]))) < 1e-5 * scale, n


def test_a_long_train_has_no_compiled_dynamics_kernel() -> None:
    from mecatrail.core.errors import MecatrailError

    with pytest.raises(MecatrailError, match="at most 3 carts; use backend 'scipy'"):
        simulate_dynamics(tug(4), {"tau1": 0.01}, t_end=0.1, backend="compiled",
                          parameters=masses(tug(4)))  # fmt: skip


def test_a_centre_of_mass_offset_is_refused_not_ignored() -> None:
    """Neither form of the numeric equations has the offsets xi_m<B>, eta_m<B>: a train with
    one is refused (whole-train and per-link), never simulated as if it had none."""
    from mecatrail.core.errors import MecatrailError

    for train in (tug(1), tug(4)):
        values = masses(train) | {f"eta_m{train.bodies[-1].name}": 0.02}
        with pytest.raises(MecatrailError, match="would ignore the offset") as caught:
            simulate_dynamics(train, {"tau1": 0.01}, t_end=0.1, parameters=values)
        assert caught.value.field == f"eta_m{train.bodies[-1].name}"
        rates = {"phi1_dot": 1.0, "phi2_dot": 1.0, "phi3_dot": 1.0}
        plan = simulate(train, rates, t_end=0.3, dt=0.1)
        with pytest.raises(MecatrailError, match="would ignore the offset"):
            inverse_dynamics(train, plan, parameters=values)


def test_a_damaged_or_altered_cache_entry_is_rebuilt_never_used() -> None:
    """The per-link form's file on disk with a key missing from its header, or a header value
    changed (the driven wheels swapped: valid JSON, every key there), is made again: the
    model loaded from it equals the first one, and the file is the rebuilt one."""
    import json

    from mecatrail.core import store
    from mecatrail.simulation.dynamic import model as dynamic_model

    train = tug(4)
    first = load_model(train)
    assert first.per_link
    text = first.path.read_text(encoding="utf-8")
    head, _, rest = text.partition("\n")
    body = rest.partition("\n")[2]
    meta = json.loads(head.split(" ", 3)[3])
    p = first.parameter_vector(train, masses(train, 0.001))
    rng = np.random.default_rng(4)
    q, u = rng.uniform(-1, 1, len(first.coordinates)), rng.uniform(-1, 1, len(first.independent))
    tau = rng.uniform(-1, 1, len(first.torques))
    reference = first.numeric.terms(q, u, p, tau)
    missing = {k: v for k, v in meta.items() if k != "guarded"}
    swapped = meta | {"driven": [meta["driven"][1], meta["driven"][0], *meta["driven"][2:]]}
    for changed in (missing, swapped):
        first.path.write_text(store.render("chain_dynamics", changed, body), encoding="utf-8")
        dynamic_model._LOADED.pop(first.key)
        again = load_model(train)
        for a, b in zip(again.numeric.terms(q, u, p, tau), reference, strict=True):
            assert np.array_equal(a, b)
        assert again.guarded == first.guarded
        assert first.path.read_text(encoding="utf-8") == text


@pytest.mark.parametrize("carts", [1, 4])
def test_the_resistance_acts_forward_and_inverse_whole_train_and_per_link(carts: int) -> None:
    """With the mass parameters' rolling, roller and tread resistance, the forward run closes
    T(t) - T(0) = int (P + D) dt (D = Q . q_dot, the resistance's power) and the inverse
    dynamics of that run gives back the torques' generalized force B tau (to 1e-7 of it): the
    resistance is neither dropped on a long train nor ignored by the inverse dynamics."""
    train = tug(carts)
    values = masses(train) | {"c_rr": 0.01, "c_r": 2e-4, "J_r": 1e-5, "c_ts": 0.2}
    applied = {"tau1": 0.05, "tau2": 0.02, "tau3": -0.01, "tau4": 0.03}
    traj = simulate_dynamics(
        train, applied, initial={"phi1_dot": 2.0, "phi2_dot": 1.0}, t_end=1.0, dt=0.01,
        parameters=values,
    )  # fmt: skip
    work = simpson(traj["P"] + traj["D"], x=traj.t)
    assert float(np.min(traj["D"])) < -1e-3  # the resistance acts
    change = traj["T"][-1] - traj["T"][0]
    assert abs(change - work) <= 1e-6 * max(abs(work), float(np.max(np.abs(traj["P"]))))
    back = inverse_dynamics(train, traj, parameters=values)
    model = load_model(train)
    p = model.parameter_vector(train, values)
    tau = np.array([applied[n] for n in model.torques])
    for k in range(0, traj.t.size, 10):
        B = model.numeric.B(traj.q[k], p)
        found = np.array([back[n][k] for n in model.torques])
        assert float(np.max(np.abs(B @ (found - tau)))) < 1e-7 * float(np.max(np.abs(B @ tau)))
    assert float(np.max(back["constraint_residual"])) < 1e-9


def test_the_cli_runs_and_inverts_a_long_train(tmp_path: Path) -> None:
    """``mecatrail dynamics`` then ``mecatrail torques`` of four carts: exit 0, the torques
    explain the forward run (residuals 0 to 1e-9)."""
    from mecatrail.cli import main
    from mecatrail.io.writer import write

    train = tug(4)
    write(train, tmp_path / "tug.toml")
    params = [a for k, v in masses(train, 0.001).items() for a in ("--param", f"{k}={v}")]
    forward = tmp_path / "forward.csv"
    status = main(["dynamics", str(tmp_path / "tug.toml"), "--torque", "tau1=0.05",
                   "--torque", "tau2=0.02*sin(t)", "--initial", "phi1_dot=2", "--t-end", "1",
                   "--dt", "0.05", *params, "--output", str(forward)])  # fmt: skip
    assert status == 0
    back = tmp_path / "back.csv"
    assert main(["torques", "--trajectory", str(forward), "--output", str(back)]) == 0
    table = np.genfromtxt(back, delimiter=",", names=True)
    assert float(np.max(table["residual"])) < 1e-9
    assert float(np.max(table["constraint_residual"])) < 1e-9
    assert float(np.max(np.abs(table["tau1"]))) > 1e-3
