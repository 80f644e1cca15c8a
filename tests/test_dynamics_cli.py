"""``mecatrail dynamics``, ``mecatrail torques``, ``equations --dynamics``: round trips and
mistakes (exit status 2, one line)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.io.readback import read_trajectory
from mecatrail.model.presets import preset
from mecatrail.simulation.dynamic.inverse import inverse_dynamics
from mecatrail.simulation.dynamic.model import load_model
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory


def _run(argv: list[str]) -> int:
    return main(argv)


def test_forward_then_inverse_reproduces_the_torques(tmp_path: Path) -> None:
    """Torques from ``mecatrail torques`` on a ``mecatrail dynamics`` run reproduce the input
    torques to 1e-8, the over-actuation null space of B projected out."""
    forward = tmp_path / "forward.csv"
    inverse = tmp_path / "torques.csv"
    assert (
        _run(
            [
                "dynamics",
                "four-mecanum-trailer",
                "--torque",
                "tau1=0.02*sin(t)",
                "--torque",
                "tau2=0.01",
                "--torque",
                "tau4=-0.015*cos(2*t)",
                "--initial",
                "phi1_dot=1.5",
                "--t-end",
                "3",
                "--dt",
                "0.01",
                "--output",
                str(forward),
            ]
        )
        == 0
    )
    assert (
        _run(["torques", "four-mecanum-trailer", "--trajectory", str(forward), "-o", str(inverse)])
        == 0
    )
    scenario = preset("four-mecanum-trailer")
    given = read_trajectory(forward, scenario.train)
    found = read_trajectory(inverse, scenario.train)
    assert given.columns[: 1 + 2 * 12] == found.columns[: 1 + 2 * 12]
    assert {"T", "P", "tau1", "residual"} <= set(found.columns)
    names = [f"tau{i}" for i in range(1, 5)]
    tau_in = np.column_stack([given[n] for n in names])
    tau_out = np.column_stack([found[n] for n in names])
    model = load_model(scenario.train, scenario.independent)
    p = model.parameter_vector(scenario.train, dict(scenario.masses))
    worst = 0.0
    for q, a, b in zip(given.q, tau_in, tau_out, strict=True):
        B = model.numeric.B(q, p)
        projector = np.linalg.pinv(B) @ B  # onto the row space of B (null space removed)
        worst = max(worst, float(np.max(np.abs(projector @ (a - b)))))
        assert np.allclose(projector @ b, b, atol=1e-12)  # least norm: no null-space part
    assert worst < 1e-8
    assert np.max(np.abs(tau_in - tau_out)) > 1e-4  # the null-space part was really there
    assert np.max(found["residual"]) < 1e-10


def test_inverse_from_a_kinematic_trajectory() -> None:
    """The spline path (no acceleration columns): torques of the paper's Figs. 8-10 motion
    agree with those computed from exact accelerations (constant wheel rates: u_dot = 0)."""
    kinematic = simulate("four-mecanum-trailer", t_end=2.0, dt=0.002)
    with_ddot = inverse_dynamics("four-mecanum-trailer", kinematic)
    plain = Trajectory(kinematic.train, kinematic.t, kinematic.q, kinematic.qdot)
    spline = inverse_dynamics("four-mecanum-trailer", plain)
    for name in ("tau1", "tau2", "tau3", "tau4"):
        assert np.max(np.abs(with_ddot[name] - spline[name])) < 1e-6
    assert np.max(np.abs(spline["tau1"])) > 1e-4  # the trailer takes torque to swing


def test_underactuated_residual() -> None:
    """The two-wheel Mecanum robot has three velocities but two torques: a motion that turns
    it by psi_dot alone cannot be driven, and the residual says so."""
    traj = simulate(
        "two-mecanum",
        {"phi1_dot": 0.0, "phi2_dot": 0.0, "psi_dot": "0.5*t"},
        t_end=1.0,
        dt=0.01,
    )
    result = inverse_dynamics("two-mecanum", traj)
    assert np.max(result["residual"]) > 1e-4


def test_trajectory_csv_round_trip(tmp_path: Path) -> None:
    traj = simulate("two-mecanum-trailer", t_end=1.0, dt=0.1)
    path = tmp_path / "t.csv"
    traj.to_csv(path)
    back = read_trajectory(path, traj.train)
    assert np.array_equal(back.q, traj.q) and np.array_equal(back.qdot, traj.qdot)


def test_equations_dynamics(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["equations", "four-mecanum", "--dynamics", "--subs", "delta=pi/4"]) == 0
    out = capsys.readouterr().out
    assert "M[0,0] = 2*J_wC + R_C**2*m_C/2" in out
    assert "B[2,3] = -1" in out
    assert _run(["equations", "differential", "--dynamics", "--latex"]) == 0
    assert "\\begin{align}" in capsys.readouterr().out


def _bad_csv(tmp_path: Path, mutate: str) -> str:
    traj = simulate("four-mecanum", t_end=0.5, dt=0.1)
    text = traj.to_csv()
    lines = text.splitlines()
    if mutate == "nan":
        cells = lines[2].split(",")
        cells[3] = "nan"
        lines[2] = ",".join(cells)
    elif mutate == "column":
        lines = [",".join(line.split(",")[:-1]) for line in lines]
    elif mutate == "inadmissible":
        header = lines[0].split(",")
        j = header.index("phi4_dot")
        for k in range(1, len(lines)):
            cells = lines[k].split(",")
            cells[j] = "99.0"
            lines[k] = ",".join(cells)
    path = tmp_path / f"{mutate}.csv"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


CASES = [
    (["dynamics", "four-mecanum", "--param", "m_C=0"], "must be positive"),
    (["dynamics", "four-mecanum", "--param", "J_wC=-1e-4"], "must be positive"),
    (["dynamics", "four-mecanum", "--param", "c_w=-1"], "must not be negative"),
    # a centre-of-mass offset the numeric equations would ignore (a silent wrong answer)
    (["dynamics", "four-mecanum-trailer", "--param", "xi_mS=0.05"], "would ignore the offset"),
    (["dynamics", "four-mecanum", "--torque", "tau5=1"], "unknown name 'tau5'"),
    (["dynamics", "four-mecanum-trailer", "--torque", "theta1=1"], "trailer wheel"),
    (["dynamics", "four-mecanum-trailer", "--torque", "tau_theta2=1"], "trailer wheel"),
    (["dynamics", "four-mecanum", "--initial", "phi1_dot=1", "--initial", "phi2_dot=0",
      "--initial", "phi3_dot=0", "--initial", "phi4_dot=3"], "violate the velocity"),
    (["dynamics", "four-mecanum-trailer", "--initial", "x_S_dot=1", "--initial",
      "phi1_dot=0", "--initial", "phi2_dot=0", "--initial", "phi3_dot=0"], "violate"),
    (["dynamics", "four-mecanum", "--initial", "phi9_dot=1"], "unknown name"),
    (["dynamics", "four-mecanum", "--output", "x.txt"], "must end in .csv"),
    (["torques", "four-mecanum", "--trajectory", "/nonexist.csv"], "does not exist"),
]  # fmt: skip


@pytest.mark.parametrize(("argv", "message"), CASES, ids=[" ".join(c[0][2:4]) for c in CASES])
def test_one_line_and_status_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _run([*argv, "--t-end", "0.1"] if argv[0] == "dynamics" else argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], captured.err
    assert "Traceback" not in captured.err


@pytest.mark.parametrize(
    ("mutate", "message"),
    [("nan", "not a finite number"), ("column", "no column"), ("inadmissible", "violate")],
)
def test_hostile_trajectory_files(
    tmp_path: Path, mutate: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _bad_csv(tmp_path, mutate)
    assert _run(["torques", "four-mecanum", "--trajectory", path]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]


def test_constraint_forces_of_a_circle() -> None:
    """A differential-drive robot on a circle at constant wheel rates needs no torque; its
    wheels' lateral forces together are the centripetal force m v Omega (closed form), split
    equally between the two coaxial wheels (least norm)."""
    traj = simulate("differential", {"phi1_dot": 10.0, "phi2_dot": 5.0}, t_end=2.0, dt=0.05)
    result = inverse_dynamics("differential", traj)
    m = dict(preset("differential").masses)["m_C"]
    speed = np.hypot(traj["x_C_dot"], traj["y_C_dot"])
    centripetal = m * speed * traj["psi_dot"]
    lateral = result["lambda_phi1_lat"] + result["lambda_phi2_lat"]
    assert np.max(np.abs(np.abs(lateral) - np.abs(centripetal))) < 1e-12
    assert np.allclose(result["lambda_phi1_lat"], result["lambda_phi2_lat"], atol=1e-12)
    assert np.max(np.abs(result["tau1"])) < 1e-12
    assert np.max(result["constraint_residual"]) < 1e-12


def test_constraint_residual_flags_an_infeasible_motion() -> None:
    traj = simulate(
        "two-mecanum", {"phi1_dot": 0.0, "phi2_dot": 0.0, "psi_dot": "0.5*t"}, t_end=1.0, dt=0.01
    )
    result = inverse_dynamics("two-mecanum", traj)
    assert np.max(result["constraint_residual"]) > 1e-4
    feasible = inverse_dynamics("two-mecanum", simulate("two-mecanum", t_end=1.0, dt=0.01))
    assert np.max(feasible["constraint_residual"]) < 1e-10
