"""The generated C of ``mecatrail export --c`` against the Python it stands for.

Every preset and example train is written, compiled with ``cc -std=c99 -Wall -Wextra
-Werror -O2`` into one shared library with a small batch harness, and called through
ctypes. On 10,000 random samples (100 parameter sets of 100 states, twists or rates each;
every sample of ``qdot`` its own parameter set) the C agrees with ``mt.wheel_rates``,
``mt.twist`` (via ``body_map`` at the sample's parameters) and ``simulate``'s right-hand
side ``G(q) u`` to 1e-12 (relative where values exceed 1); a replay of a log by a loop of
``NAME_odometry_step`` gives ``mecatrail odometry``'s poses to 1e-12. A wrong wheel order
in the harness fails the same comparison.
"""

from __future__ import annotations

import ctypes
import glob
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mecatrail as mt
from c_harness import (
    admissible,
    call,
    library,
    parameter_sets,
    ptr,
    random_log,
    random_states,
    replay_in_c,
    world_scenario,
    worst_error,
)
from mecatrail.analysis.body import body_map
from mecatrail.analysis.kinematics import solve
from mecatrail.analysis.rank import numeric_rank
from mecatrail.core.errors import MecatrailError
from mecatrail.estimation.compiled import odometry_code
from mecatrail.estimation.odometry import odometry
from mecatrail.export.c import c_code, write_c
from mecatrail.model.catalogue import PRESET_NAMES
from mecatrail.model.source import as_scenario
from mecatrail.numeric.evaluate import compiled
from mecatrail.simulation.compiled.rows import NUMPY_NAMES

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted(str(Path(p).relative_to(ROOT)) for p in glob.glob(str(ROOT / "examples/*.toml")))
# the presets, and the example files that are not a preset written out (those equal their
# preset, tests/test_trainfile.py, and would export the same C again)
TRAINS = [*PRESET_NAMES, *(e for e in EXAMPLES if Path(e).stem not in PRESET_NAMES)]
TOL = 1e-12
N_SETS, PER_SET = 100, 100
# return codes (the order of mecatrail.export.cheader.ERRORS)
OK, ERR_INPUT, ERR_PARAMS, ERR_TWIST, ERR_RANK, ERR_SINGULAR, ERR_DT = range(7)


@pytest.mark.slow
@pytest.mark.parametrize("source", TRAINS)
def test_wheel_rates_and_twist_agree_with_python(source: str) -> None:
    lib, _ = library(source)
    rng = np.random.default_rng(25)
    sets = parameter_sets(source, rng, N_SETS)
    train = as_scenario(source).train
    names = [p.name for p in train.parameters]
    n = N_SETS * PER_SET
    params = np.ascontiguousarray(np.repeat(sets, PER_SET, axis=0))
    twists, rates_py, fit_py, residual_py, rank = [], [], [], [], []
    rates_in = rng.uniform(-20.0, 20.0, (n, len(train.bodies[0].wheels)))
    for k, values in enumerate(sets):
        bmap = body_map(train, 0, dict(zip(names, values, strict=True)))
        nu = admissible(bmap.A, bmap.c, rng.uniform(-1.0, 1.0, (PER_SET, 3)))
        twists.append(nu)
        rates_py.append(mt.wheel_rates(train, nu) if k == 0 else bmap.wheel_rates(nu))
        block = rates_in[k * PER_SET : (k + 1) * PER_SET]
        rank.append(numeric_rank(bmap.A))
        if rank[-1] == 3:
            fit = mt.twist(train, block) if k == 0 else bmap.twist(block)
            fit_py.append(fit.twist)
            residual_py.append(fit.residual)
        else:
            with pytest.raises(MecatrailError, match="rank"):
                bmap.twist(block)
    nu_all = np.ascontiguousarray(np.concatenate(twists))
    rates_c = np.zeros_like(rates_in)
    codes = np.zeros(n, dtype=np.intc)
    call(lib, "batch_wheel_rates", n, params, nu_all, rates_c, codes)
    assert (codes == OK).all()
    assert worst_error(rates_c, np.concatenate(rates_py)) < TOL
    twist_c, codes = np.zeros((n, 3)), np.zeros(n, dtype=np.intc)
    residual_c = np.zeros((n, len(residual_py[0][0]) if residual_py else 8))
    call(lib, "batch_twist", n, params, rates_in, twist_c, residual_c, codes)
    if set(rank) == {3}:
        assert (codes == OK).all()
        assert worst_error(twist_c, np.concatenate(fit_py)) < TOL
        assert worst_error(residual_c, np.concatenate(residual_py)) < TOL
    else:  # two Mecanum wheels: the wheels do not determine the twist, in C as in Python
        assert set(rank) == {2} and (codes == ERR_RANK).all()


@pytest.mark.slow
@pytest.mark.parametrize("source", TRAINS)
def test_qdot_agrees_with_simulates_right_hand_side(source: str) -> None:
    lib, _ = library(source)
    rng = np.random.default_rng(7)
    n = N_SETS * PER_SET
    kinematics = solve(as_scenario(source))
    numeric = compiled(kinematics)
    q = random_states(source, rng, n)
    u = rng.uniform(-10.0, 10.0, (n, len(numeric.independent)))
    params = parameter_sets(source, rng, n)  # one set per sample
    # simulate's rhs, the generated Python, over all samples at once (NumPy's functions)
    namespace = dict(NUMPY_NAMES)
    exec(compile(numeric.source, "<rhs>", "exec"), namespace)
    expected = np.zeros((len(numeric.coordinates), n))
    namespace["rhs"](q.T, u.T, params.T, expected)
    expected = np.broadcast_to(expected, (len(numeric.coordinates), n)).T
    for k in range(3):  # the vectorized run is the scalar function of the library
        np.testing.assert_allclose(numeric.qdot(q[k], u[k], params[k]), expected[k], rtol=0)
    qdot_c, codes = np.zeros_like(q), np.zeros(n, dtype=np.intc)
    call(lib, "batch_qdot", n, np.ascontiguousarray(params), q, u, qdot_c, codes)
    assert (codes == OK).all()
    assert worst_error(qdot_c, expected) < TOL


@pytest.mark.slow
@pytest.mark.parametrize("source", TRAINS)
def test_odometry_replay_in_c_equals_mecatrail_odometry(source: str) -> None:
    lib, _ = library(source)
    train = as_scenario(source).train
    wheels = [w.name for w in train.bodies[0].wheels]
    needs_gyro = numeric_rank(body_map(train, 0).A) < 3
    for gyro in (True,) if needs_gyro else (False, True):
        log = random_log(source, gyro, np.random.default_rng(3))
        est = odometry(source, log)
        heading = train.bodies[0].heading if gyro else None
        code, out = replay_in_c(lib, est, log, heading, wheels)
        assert code == OK
        assert worst_error(out, np.asarray(est.q)) < TOL, (source, gyro)
    if needs_gyro:  # without a gyro neither can replay
        log = random_log(source, False, np.random.default_rng(3))
        with pytest.raises(MecatrailError):
            odometry(source, log)
        code, _ = replay_in_c(lib, est, log, None, wheels)
        assert code == ERR_RANK


@pytest.mark.parametrize("source", ["four-mecanum-trailer", "examples/three-trailer.toml"])
def test_close_gives_the_trailer_positions_of_the_hitch_closure(source: str) -> None:
    lib, _ = library(source)
    train = as_scenario(source).train
    code = odometry_code(train)
    rng = np.random.default_rng(5)
    for _ in range(20):
        values = dict(zip(train.coordinates, random_states(source, rng, 1)[0], strict=True))
        free = {n: v for n, v in values.items() if n not in code.hitched}
        expected = code.initial_state(free)
        q = np.ascontiguousarray([values[n] for n in train.coordinates])
        lib.close_one(ptr(np.array(code.p)), ptr(q))
        assert worst_error(q, expected) < TOL


def test_world_velocities_as_inputs() -> None:
    """A scenario driven by x_C_dot, y_C_dot, psi_dot: qdot takes them, and the odometry
    integrates the hitch with the lead's world velocity at the interval's middle heading."""
    source = "four-mecanum-trailer"
    lib, _ = library(source, world=True)
    scenario = world_scenario(source)
    numeric = compiled(solve(scenario))
    assert numeric.independent == ("x_C_dot", "y_C_dot", "psi_dot")
    rng = np.random.default_rng(11)
    q, u = random_states(source, rng, 200), rng.uniform(-1.0, 1.0, (200, 3))
    params = np.ascontiguousarray(parameter_sets(source, rng, 200))
    expected = np.array([numeric.qdot(a, b, c) for a, b, c in zip(q, u, params, strict=True)])
    qdot_c, codes = np.zeros_like(q), np.zeros(200, dtype=np.intc)
    call(lib, "batch_qdot", 200, params, q, u, qdot_c, codes)
    assert (codes == OK).all() and worst_error(qdot_c, expected) < TOL
    log = random_log(source, False, np.random.default_rng(3))
    est = odometry(scenario, log)
    code, out = replay_in_c(lib, est, log, None, ["phi1", "phi2", "phi3", "phi4"])
    assert code == OK and worst_error(out, np.asarray(est.q)) < TOL


def test_example_log_replay_with_hitch_angles() -> None:
    """examples/odometry-log.csv logs the hitch angle: NAME_odometry_step_hitched."""
    source = "four-mecanum-trailer"
    lib, _ = library(source)
    path = ROOT / "examples/odometry-log.csv"
    est = odometry(source, path)
    table = np.genfromtxt(path, delimiter=",", names=True)
    log = {name: table[name] for name in table.dtype.names}
    wheels = ["phi1", "phi2", "phi3", "phi4"]
    code, out = replay_in_c(lib, est, log, None, wheels, ["alpha"])
    assert code == OK
    assert worst_error(out, np.asarray(est.q)) < TOL


@pytest.mark.slow
def test_odometry_replay_with_an_asymmetric_lead(tmp_path: Path) -> None:
    """A lead whose rows' Gram matrix is not diagonal (one wheel moved off the symmetric
    place and turned): the normal equations' off-diagonal terms of the C odometry step."""
    text = (ROOT / "examples/four-mecanum.toml").read_text()  # the lead alone: its rows matter
    text = text.replace('position = ["rho", "l_C"]', "position = [0.19, 0.13]", 1)
    text = text.replace('roller_angle = "-delta"', "roller_angle = -0.6", 1)
    source = str(tmp_path / "asymmetric.toml")
    Path(source).write_text(text.replace('name = "four-mecanum"', 'name = "asym"'))
    A = body_map(as_scenario(source).train, 0).A
    gram = A.T @ A
    assert np.abs(gram - np.diag(np.diag(gram))).max() > 1e-3  # not diagonal
    lib, _ = library(source)
    for gyro in (False, True):
        log = random_log(source, gyro, np.random.default_rng(4))
        est = odometry(source, log)
        heading = "psi" if gyro else None
        code, out = replay_in_c(lib, est, log, heading, ["phi1", "phi2", "phi3", "phi4"])
        assert code == OK
        assert worst_error(out, np.asarray(est.q)) < TOL, gyro


def test_a_wrong_wheel_order_fails_the_comparison() -> None:
    source = "four-mecanum-trailer"
    lib, _ = library(source)
    train = as_scenario(source).train
    rng = np.random.default_rng(1)
    rates = rng.uniform(-20.0, 20.0, (1000, 4))
    params = np.ascontiguousarray(np.tile([p.value for p in train.parameters], (1000, 1)))
    expected = mt.twist(source, rates).twist
    for order, agrees in (([0, 1, 2, 3], True), ([1, 0, 2, 3], False), ([0, 1, 3, 2], False)):
        got, codes = np.zeros((1000, 3)), np.zeros(1000, dtype=np.intc)
        residual = np.zeros((1000, 4))
        call(lib, "batch_twist", 1000, params, np.ascontiguousarray(rates[:, order]), got,
              residual, codes)  # fmt: skip
        assert (worst_error(got, expected) < TOL) is agrees
        if not agrees:
            assert worst_error(got, expected) > 1e-3
    log = random_log(source, False, np.random.default_rng(3))
    est = odometry(source, log)
    _, swapped = replay_in_c(lib, est, log, None, ["phi2", "phi1", "phi3", "phi4"])
    assert worst_error(swapped, np.asarray(est.q)) > 1e-3


def test_error_codes() -> None:
    lib, _ = library("differential")
    params = np.ascontiguousarray([[0.05, 0.2]])  # R_C, l_C
    rates, codes = np.zeros((1, 2)), np.zeros(1, dtype=np.intc)
    call(lib, "batch_wheel_rates", 1, params, np.array([[0.1, 0.2, 0.0]]), rates, codes)
    assert codes[0] == ERR_TWIST  # sideways on a conventional axle, as in Python:
    with pytest.raises(MecatrailError, match="violates"):
        mt.wheel_rates("differential", [0.1, 0.2, 0.0])
    call(lib, "batch_wheel_rates", 1, params, np.array([[np.nan, 0.0, 0.0]]), rates, codes)
    assert codes[0] == ERR_INPUT
    call(lib, "batch_wheel_rates", 1, np.array([[np.inf, 0.2]]), np.zeros((1, 3)), rates, codes)
    assert codes[0] == ERR_PARAMS
    call(lib, "batch_wheel_rates", 1, np.array([[0.0, 0.2]]), np.zeros((1, 3)), rates, codes)
    assert codes[0] == ERR_PARAMS  # R_C = 0: no wheel rolls
    for bad in ([[-0.05, 0.2]], [[0.05, -0.2]]):  # a negative length, refused as in Python
        call(lib, "batch_wheel_rates", 1, np.array(bad), np.array([[0.1, 0.0, 0.0]]), rates, codes)
        assert codes[0] == ERR_PARAMS
    with pytest.raises(MecatrailError, match="must be positive"):
        as_scenario("differential").train.with_parameters({"R_C": -0.05})
    q, out = np.zeros(5), np.zeros((2, 5))
    code = lib.replay(ctypes.c_int(1), ptr(q), ptr(np.zeros(2)), ptr(np.zeros(1)),
                      ptr(np.full(1, np.nan)), None, ptr(out))  # fmt: skip
    assert code == ERR_DT
    lib, _ = library("four-mecanum-trailer")  # delta = 0: G has 1/sin(delta)
    train = as_scenario("four-mecanum-trailer").train
    values = {p.name: p.value for p in train.parameters} | {"delta": 0.0}
    params = np.ascontiguousarray([[values[p.name] for p in train.parameters]])
    qdot, codes = np.zeros((1, 12)), np.zeros(1, dtype=np.intc)
    call(lib, "batch_qdot", 1, params, np.zeros((1, 12)), np.ones((1, 3)), qdot, codes)
    assert codes[0] == ERR_SINGULAR


def test_generated_text_holds_the_interface() -> None:
    prefix, h, c = c_code("four-mecanum-trailer")
    assert prefix == "four_mecanum_trailer"
    for name in ("R_C", "R_S", "rho", "l_C", "l_S", "b_C", "b_S", "delta"):
        assert f"double {name};" in h
    for text in ("N_WHEELS = 4", "N_COORDS = 12", "N_INPUTS = 3", "_default_params(",
                 "_wheel_rates(", "_twist(", "_qdot(", "_odometry_step("):  # fmt: skip
        assert text in h
    assert "malloc" not in c and "static double" not in c  # no allocation, no mutable globals
    assert c_code("four-mecanum", prefix="robot")[0] == "robot"
    scenario = as_scenario("four-mecanum-trailer")  # every kind of source, the same code
    assert c_code(scenario) == c_code(scenario.train) == (prefix, h, c)
    assert c_code(ROOT / "examples/four-mecanum-trailer.toml")[1:] == (h, c)


@pytest.mark.parametrize("bad", ["1abc", "int", "a-b", "__x", "_X", "", "static", "x y"])
def test_a_bad_prefix_is_refused(bad: str, tmp_path: Path) -> None:
    with pytest.raises(MecatrailError) as info:
        write_c("four-mecanum", tmp_path, prefix=bad)
    assert info.value.field == "prefix" and info.value.value == bad
    assert "C identifier" in str(info.value)
    assert not list(tmp_path.iterdir())


def test_an_unwritable_directory_is_refused(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(MecatrailError) as info:
        write_c("four-mecanum", blocker / "sub")
    assert info.value.field == "--c" and "cannot write" in str(info.value)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "mecatrail.cli", *args], capture_output=True,
                          text=True)  # fmt: skip


def test_cli_writes_both_files_and_they_compile(tmp_path: Path) -> None:
    done = _cli("export", "four-mecanum-trailer", "--c", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    files = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert files == ["four_mecanum_trailer.c", "four_mecanum_trailer.h"]
    assert done.stdout.count("wrote") == 2
    if shutil.which("c++"):  # the header is valid C++ too (extern "C")
        probe = tmp_path / "probe.cpp"
        probe.write_text('#include "four_mecanum_trailer.h"\nint main() { return 0; }\n')
        subprocess.run(["c++", "-fsyntax-only", "-I", str(tmp_path / "out"), str(probe)],
                       check=True)  # fmt: skip


def test_cli_bad_prefix_and_directory_exit_2(tmp_path: Path) -> None:
    done = _cli("export", "four-mecanum", "--c", str(tmp_path), "--prefix", "int")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "keyword" in done.stderr
    (tmp_path / "file").write_text("")
    done = _cli("export", "four-mecanum", "--c", str(tmp_path / "file" / "sub"))
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "cannot write" in done.stderr


def test_the_microcontroller_example_of_the_docs_compiles(tmp_path: Path) -> None:
    text = (ROOT / "docs/export.md").read_text()
    section = text.split("### A microcontroller loop", 1)[1]
    example = section.split("```c\n", 1)[1].split("```", 1)[0]
    write_c("four-mecanum-trailer", tmp_path)
    (tmp_path / "main.c").write_text(example)
    subprocess.run(
        ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-c", "-I", str(tmp_path),
         "-o", str(tmp_path / "main.o"), str(tmp_path / "main.c")],
        check=True,
    )  # fmt: skip


def test_a_parameter_named_as_a_c_keyword_is_refused(tmp_path: Path) -> None:
    text = (ROOT / "examples/kiwi-mecanum.toml").read_text().replace("r_C", "static")
    (tmp_path / "kiwi.toml").write_text(text)
    with pytest.raises(MecatrailError) as info:
        write_c(str(tmp_path / "kiwi.toml"), tmp_path / "out")
    assert info.value.field == "parameters" and info.value.value == "static"
    assert "C keyword" in str(info.value)
