"""Odometry of a long train from its chain (issue 23, item 4).

A 6-cart train behind a four-Mecanum robot (the issue's names and values: b_T<k> = 0.12,
l_S<k> = 0.1, R_S<k> = 0.04, b_S<k> = 0.25) is simulated for 1 s; its lead's wheel angles,
sampled at 100 Hz, are replayed by ``odometry`` without hitch angles, so every trailer is
integrated from the lead's motion. Round trip: every coordinate of every body agrees with the
simulation to 1e-8 (RK4 at the log's interval under constant wheel rates; the simulation's own
tolerance is below that). A first replay runs the right-hand side on the tape interpreter
(nothing compiled for the train), with the compiled replay's poses bit for bit. The replay's
right-hand side is printed from the chain, one link
per cart: its statement count grows by the same amount for each cart (measured here on 5
and 6 carts) -- the whole-train G, expanded, grows far faster.
"""

from __future__ import annotations

import numpy as np
import pytest

from long_trains import tug
from mecatrail.core.errors import MecatrailError
from mecatrail.estimation import odometry, taped
from mecatrail.estimation.compiled import odometry_code
from mecatrail.model.geometry import Train
from mecatrail.simulation.simulator import simulate

INPUTS = {"phi1_dot": 2.0, "phi2_dot": 1.5, "phi3_dot": 2.0}


def _rhs_lines(train: Train) -> int:
    text = odometry_code(train).path.read_text()
    body = text.split("\ndef rhs(", 1)[1].split("\n\n", 1)[0]
    return len(body.splitlines())


@pytest.mark.slow
def test_six_carts_replay_the_simulated_poses() -> None:
    train = tug(6)
    initial = {f"alpha{k}": 0.1 * (-1) ** k for k in range(1, 7)}
    traj = simulate(train, INPUTS, initial=initial, t_end=1.0, dt=0.01)
    wheels = [w.name for w in train.bodies[0].wheels]
    log = {"t": traj.t, **{w: np.array(traj[w]) for w in wheels}}
    est = odometry(train, log, initial=initial)
    assert est.info["trailers"].startswith("integrated")
    assert float(np.ptp(traj["alpha6"])) > 1e-3  # the last cart swung
    worst = max(float(np.abs(est[n] - traj[n]).max()) for n in train.coordinates)
    assert worst <= 1e-8


@pytest.mark.slow
def test_the_replay_adds_one_bounded_link_per_cart() -> None:
    lines = [_rhs_lines(tug(n)) for n in (4, 5, 6)]
    assert lines[2] - lines[1] == lines[1] - lines[0]
    assert lines[2] - lines[1] <= 40


@pytest.mark.parametrize("carts", [1, 4])
def test_a_first_replay_runs_taped_with_the_compiled_poses(carts: int) -> None:
    # a short replay of a train not compiled yet runs its rhs (the whole train's G for one
    # cart, the chain's links for four) on the shared loop: nothing compiled for the train
    # (no marker), the compiled loop's poses bit for bit; once compiled, "auto" takes it
    code = odometry_code(tug(carts))
    marker = taped.marker(code.path)
    marker.unlink(missing_ok=True)
    angles = [h.angle for h in code.train.hitches]
    q0 = code.initial_state({a: 0.1 * (-1) ** k for k, a in enumerate(angles, start=1)})
    rng = np.random.default_rng(4)
    u = rng.uniform(-2.0, 2.0, (50, len(code.independent)))
    dt = rng.uniform(0.005, 0.02, 50)
    first = code.integrate(q0, u, dt, substeps=2)
    assert not marker.exists()
    compiled = code.integrate(q0, u, dt, substeps=2, path="compiled")
    assert marker.exists()
    np.testing.assert_array_equal(first, compiled)
    assert float(np.ptp(first[:, code.coordinates.index(angles[-1])])) > 1e-3  # it swung
    assert taped.choose(code.path, 10) == "compiled"
    marker.unlink()
    assert taped.choose(code.path, taped.COMPILED_STEPS - 1) == "taped"
    assert taped.choose(code.path, taped.COMPILED_STEPS) == "compiled"
    with pytest.raises(MecatrailError, match="path: 'jit' is not one of auto, taped, compiled"):
        code.integrate(q0, u, dt, path="jit")
