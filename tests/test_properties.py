"""Properties over random geometries, parameters, inputs and initial states (Hypothesis).

* ``A(q) G(q) = 0`` for random parameter values and configurations, and for random wheel
  layouts;
* rotating and translating the initial pose rotates and translates the whole path;
* mirroring the train (``eta -> -eta``, roller angles and wheel headings negated) mirrors the
  path (``y, psi, alpha -> -y, -psi, -alpha``);
* reversing the inputs retraces the path back to the start;
* a written train file reads back as the same train.

Paths are integrated with :func:`scipy.integrate.solve_ivp` on the compiled ``G(q) u``
(the symbolic ``G`` holds the parameters as symbols, so random parameter values need no new
derivation).
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from typing import Any

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.io import trainfile
from mecatrail.model import parts
from mecatrail.model.geometry import Body, Parameter, Train, Wheel, WheelKind
from mecatrail.model.presets import Scenario, preset
from mecatrail.numeric.evaluate import NumericKinematics, compile_kinematics

PROPS = settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
TRAINS = ["four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer"]


@cache
def _kinematics(name: str, mirrored: bool = False) -> Kinematics:
    scenario = preset(name)
    train = _mirror(scenario.train) if mirrored else scenario.train
    return solve(train, scenario.independent)


@cache
def _compiled(name: str, mirrored: bool = False) -> NumericKinematics:
    return compile_kinematics(_kinematics(name, mirrored))


@cache
def _hitch(name: str) -> Any:
    """``q_trailer(q, p)`` from the hitch closure, to make consistent initial states."""
    c = _kinematics(name).constraints
    targets = list(c.hitched_positions)
    f = sp.lambdify(
        [list(c.coordinates), list(c.parameter_symbols)], list(c.hitched_positions.values())
    )
    index = [c.coordinates.index(t) for t in targets]
    return index, f


@cache
def _products(name: str) -> Any:
    kin = _kinematics(name)
    c = kin.constraints
    args = [list(c.coordinates), list(c.parameter_symbols)]
    return sp.lambdify(args, c.pfaffian, "numpy"), sp.lambdify(args, kin.G, "numpy")


def _parameters(draw: Any, name: str) -> np.ndarray:
    values = []
    for p in preset(name).train.parameters:
        if p.unit == "rad":
            values.append(draw(st.floats(0.2, 1.3)))
        else:
            values.append(p.value * draw(st.floats(0.5, 2.0)))
    return np.array(values)


@st.composite
def cases(draw: Any) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """A preset, parameter values, inputs and a consistent initial state."""
    name = draw(st.sampled_from(TRAINS))
    nk = _compiled(name)
    p = _parameters(draw, name)
    rates = st.floats(0.1, 3.0) | st.floats(-3.0, -0.1)
    u = np.array([draw(rates) for _ in nk.independent])
    q0 = np.array([draw(st.floats(-2.0, 2.0)) for _ in nk.coordinates])
    q0[nk.coordinates.index("alpha")] = draw(st.floats(-1.2, 1.2))
    return name, p, u, _close(name, q0, p)


def _close(name: str, q: np.ndarray, p: np.ndarray) -> np.ndarray:
    index, f = _hitch(name)
    q = np.array(q, dtype=float)
    q[index] = f(q, p)
    return q


def _path(
    nk: NumericKinematics,
    q0: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    t_end: float = 3.0,
    rtol: float = 1e-11,
) -> np.ndarray:
    result = solve_ivp(
        lambda t, q: nk.qdot(q, u, p),
        (0.0, t_end),
        q0,
        method="DOP853",
        rtol=rtol,
        atol=rtol / 10,
        t_eval=np.linspace(0.0, t_end, 31),
    )
    assert result.success
    return result.y


def _series(nk: NumericKinematics, y: np.ndarray, name: str) -> np.ndarray:
    return y[nk.coordinates.index(name)]


# -- A G = 0 -----------------------------------------------------------------------------


@PROPS
@given(st.sampled_from(TRAINS), st.data())
def test_pfaffian_annihilates_G_for_random_parameters(name: str, data: st.DataObject) -> None:
    a, g = _products(name)
    p = _parameters(data.draw, name)
    q = np.array([data.draw(st.floats(-math.pi, math.pi)) for _ in _kinematics(name).coordinates])
    product = np.asarray(a(q, p), dtype=float) @ np.asarray(g(q, p), dtype=float)
    assert np.abs(product).max() < 1e-10


def _milli(draw: Any, bound: float) -> float:
    """A value in [-bound, bound] on the grid of 1e-3."""
    return draw(st.integers(-int(bound * 1000), int(bound * 1000))) / 1000


@st.composite
def layouts(draw: Any) -> Train:
    """A body on three wheels of random kinds at random places: positions to the millimetre,
    angles to the milliradian.

    A train file's lengths are 0 or at least 1e-15 m (``docs/trainfile.md``); free floats
    drew subnormal numbers (2e-309 m), whose exact rationals sent SymPy's factoring into
    primality tests of 300-digit integers (77 s for one layout), outside what a train may be.
    """
    n = 3
    wheels = []
    for k in range(n):
        kind = draw(st.sampled_from([WheelKind.MECANUM, WheelKind.OMNI]))
        position = (_milli(draw, 0.5), _milli(draw, 0.5))
        roller = _milli(draw, 1.2) if kind is WheelKind.MECANUM else 0.0
        heading = _milli(draw, math.pi)
        wheels.append(Wheel(f"w{k + 1}", kind, position, "R", roller, heading))
    return Train((Body("C", "psi", tuple(wheels)),), (), (Parameter("R", 0.05),))


@pytest.mark.slow
@settings(PROPS, max_examples=3)
@given(layouts(), st.integers(0, 10**6))
def test_pfaffian_annihilates_G_for_random_wheel_layouts(train: Train, seed: int) -> None:
    from mecatrail.core.errors import MecatrailError

    try:
        kin = solve(train, ["x_C_dot", "y_C_dot", "psi_dot"])
    except MecatrailError:  # a degenerate layout; test_singular covers those
        assume(False)
        return
    c = kin.constraints
    args = [list(c.coordinates), list(c.parameter_symbols)]
    q = np.random.default_rng(seed).uniform(-math.pi, math.pi, len(c.coordinates))
    a = np.asarray(sp.lambdify(args, c.pfaffian)(q, [0.05]), dtype=float)
    g = np.asarray(sp.lambdify(args, kin.G)(q, [0.05]), dtype=float)
    assert np.abs(a @ g).max() < 1e-10


# -- symmetries ---------------------------------------------------------------------------


@PROPS
@given(cases(), st.floats(-math.pi, math.pi), st.floats(-5, 5), st.floats(-5, 5))
def test_rotating_and_translating_the_start_moves_the_path(
    case: tuple[str, np.ndarray, np.ndarray, np.ndarray], angle: float, dx: float, dy: float
) -> None:
    name, p, u, q0 = case
    nk = _compiled(name)
    moved = np.array(q0)
    c, s = math.cos(angle), math.sin(angle)
    pairs = [("x_C", "y_C"), ("x_S", "y_S")]
    for xn, yn in pairs:
        i, j = nk.coordinates.index(xn), nk.coordinates.index(yn)
        moved[i], moved[j] = c * q0[i] - s * q0[j] + dx, s * q0[i] + c * q0[j] + dy
    moved[nk.coordinates.index("psi")] += angle
    original, shifted = _path(nk, q0, u, p), _path(nk, moved, u, p)
    for xn, yn in pairs:
        x, y = _series(nk, original, xn), _series(nk, original, yn)
        assert np.allclose(_series(nk, shifted, xn), c * x - s * y + dx, atol=1e-8)
        assert np.allclose(_series(nk, shifted, yn), s * x + c * y + dy, atol=1e-8)
    psi = nk.coordinates.index("psi")
    assert np.allclose(shifted[psi], original[psi] + angle, atol=1e-8)
    rest = [k for k, n in enumerate(nk.coordinates) if n not in {"psi", *sum(pairs, ())}]
    assert np.allclose(shifted[rest], original[rest], atol=1e-8)


def _mirror(train: Train) -> Train:
    """The train reflected in its longitudinal axis, wheel names kept."""

    def wheel(w: Wheel) -> Wheel:
        return dataclasses.replace(
            w,
            position=(w.position[0], -w.position[1]),
            roller_angle=-w.roller_angle,
            heading=-w.heading,
        )

    bodies = tuple(dataclasses.replace(b, wheels=tuple(map(wheel, b.wheels))) for b in train.bodies)
    return Train(bodies, train.hitches, train.parameters, train.name + "-mirrored")


def _mirror_sign(name: str) -> float:
    return -1.0 if name.startswith("y_") or name in {"psi", "alpha", "psi_dot"} else 1.0


@PROPS
@given(cases())
def test_mirroring_the_train_mirrors_the_path(
    case: tuple[str, np.ndarray, np.ndarray, np.ndarray],
) -> None:
    name, p, u, q0 = case
    nk, mirrored = _compiled(name), _compiled(name, mirrored=True)
    assert mirrored.coordinates == nk.coordinates and mirrored.independent == nk.independent
    sign_q = np.array([_mirror_sign(n) for n in nk.coordinates])
    sign_u = np.array([_mirror_sign(n) for n in nk.independent])
    original = _path(nk, q0, u, p)
    reflected = _path(mirrored, sign_q * q0, sign_u * u, p)
    assert np.allclose(reflected, sign_q[:, None] * original, atol=1e-8)


@PROPS
@given(cases())
def test_reversing_the_inputs_retraces_the_path(
    case: tuple[str, np.ndarray, np.ndarray, np.ndarray],
) -> None:
    name, p, u, q0 = case
    nk = _compiled(name)
    # backing up, the trailer's angle is unstable (it folds), so integration errors grow
    # like exp(lambda t): a short run at a tight tolerance keeps that growth small
    forward = _path(nk, q0, u, p, t_end=1.0, rtol=1e-13)
    back = _path(nk, forward[:, -1], -u, p, t_end=1.0, rtol=1e-13)
    scale = max(1.0, float(np.abs(forward).max()))  # wheel angles grow to tens of rad
    assert np.abs(back[:, ::-1] - forward).max() < 1e-7 * scale


# -- train files --------------------------------------------------------------------------

lengths = st.sampled_from(["a", "b", "2*a", "a + b", "a/2"]) | st.floats(0.01, 2.0)
offsets = lengths | lengths.map(lambda v: f"-({v})" if isinstance(v, str) else -v) | st.just(0)


@st.composite
def wheels(draw: Any, prefix: str, count: int) -> tuple[Wheel, ...]:
    result = []
    for k in range(count):
        kind = draw(st.sampled_from(list(WheelKind)))
        roller: Any = 0
        if kind is WheelKind.MECANUM:
            roller = draw(st.sampled_from(["d", "-d", "d/2"]) | st.floats(-1.5, 1.5))
        heading = draw(st.sampled_from([0, "pi/2", "-d", 0.25]))
        position = (draw(offsets), draw(offsets))
        result.append(Wheel(f"{prefix}{k + 1}", kind, position, draw(lengths), roller, heading))
    return tuple(result)


@st.composite
def scenarios(draw: Any) -> Scenario:
    trailers = draw(st.integers(0, 2))
    bodies = [Body("C", "psi", draw(wheels("phi", draw(st.integers(1, 4)))))]
    hitches = []
    for k in range(1, trailers + 1):
        bodies.append(Body(f"S{k}", f"chi{k}", draw(wheels(f"theta{k}_", 2))))
        hitches.append(parts.Hitch(draw(lengths | st.just(0)), draw(lengths), f"alpha{k}"))
    parameters = (
        Parameter("a", draw(st.floats(0.05, 1.0)), "m", draw(st.text(max_size=10))),
        Parameter("b", draw(st.floats(0.05, 1.0)), "m", ""),
        Parameter("d", draw(st.floats(0.1, 0.7)), "rad", "roller angle"),
    )
    train = Train(tuple(bodies), tuple(hitches), parameters, draw(st.text(max_size=10)))
    independent = tuple(draw(st.permutations(train.rates))[: draw(st.integers(0, 3))])
    inputs = tuple((n, draw(st.floats(-10, 10))) for n in independent)
    initial = tuple(
        (n, draw(st.floats(-3, 3))) for n in draw(st.permutations(train.coordinates))[:3]
    )
    return Scenario(train, independent, inputs, initial, draw(st.floats(0.1, 1e4)), "random")


@settings(PROPS, max_examples=60)
@given(scenarios())
def test_train_file_round_trip(scenario: Scenario) -> None:
    back = trainfile.loads(trainfile.dumps(scenario))
    assert back == scenario
    assert back.train == scenario.train


def test_round_trip_of_an_unusual_expression() -> None:
    base = preset("differential").train
    wheel = dataclasses.replace(base.bodies[0].wheels[0], position=("1e-3*sqrt(l_C) + e/10", "l_C"))
    train = Train((Body("C", "psi", (wheel, base.bodies[0].wheels[1])),), (), base.parameters)
    scenario = Scenario(train)
    assert trainfile.loads(trainfile.dumps(scenario)) == scenario


@pytest.mark.parametrize("name", TRAINS)
def test_mirror_of_a_paper_train_is_a_valid_train(name: str) -> None:
    assert _mirror(_mirror(preset(name).train)).bodies == preset(name).train.bodies
