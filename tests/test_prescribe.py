"""Prescribed coordinates: set DOF-many coordinates as functions of time, find the rest."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate

R_C, b_S, OMEGA = 0.05, 0.12, 10.0


def test_paper_eq39_gives_eq40_and_eq41() -> None:
    """psi = pi/4, x_C_dot = const, y_C = 0 (eq. 39) -> phi1_dot = omega, phi2_dot = 0
    (eq. 40) and alpha(t) from eq. (41)."""
    speed = R_C * OMEGA / math.sqrt(2)
    traj = simulate(
        "two-mecanum-trailer",
        prescribe={"x_C": f"{speed!r}*t", "y_C": 0, "psi": "pi/4"},
        t_end=10.0,
        dt=0.01,
    )
    assert traj.independent == ("x_C_dot", "y_C_dot", "psi_dot")
    assert np.abs(traj["phi1_dot"] - OMEGA).max() < 1e-12
    assert np.abs(traj["phi2_dot"]).max() < 1e-12
    c = math.tan(3 * math.pi / 8)
    alpha = 2 * np.arctan(c * np.exp(-R_C * OMEGA / (b_S * math.sqrt(2)) * traj.t)) - math.pi / 4
    assert np.abs(traj["alpha"] - alpha).max() < 1e-8
    assert np.abs(traj["x_C"] - speed * traj.t).max() < 1e-14  # held, not integrated


def test_own_path_reproduces_wheel_rates() -> None:
    """Prescribing a trajectory's own x_C, y_C, psi gives back its wheel rates and trailer.

    With constant wheel rates the robot's body-frame velocity (V_xi, V_eta) and psi_dot = w
    are constant, so its path is the arc x_C = (V_xi (sin psi - sin psi0) + V_eta (cos psi -
    cos psi0)) / w, y_C = (-V_xi (cos psi - cos psi0) + V_eta (sin psi - sin psi0)) / w,
    with the constants read off the driven trajectory.
    """
    driven = simulate("four-mecanum-trailer", t_end=5.0, dt=0.05)
    psi0, w = driven["psi"][0], driven["psi_dot"][0]
    xd, yd = driven["x_C_dot"][0], driven["y_C_dot"][0]
    v_xi = xd * math.cos(psi0) + yd * math.sin(psi0)
    v_eta = -xd * math.sin(psi0) + yd * math.cos(psi0)
    t = sp.Symbol("t", real=True)
    psi = psi0 + w * t
    path = {
        "x_C": (v_xi * (sp.sin(psi) - math.sin(psi0)) + v_eta * (sp.cos(psi) - math.cos(psi0))) / w,
        "y_C": (-v_xi * (sp.cos(psi) - math.cos(psi0)) + v_eta * (sp.sin(psi) - math.sin(psi0)))
        / w,
        "psi": psi,
    }
    found = simulate("four-mecanum-trailer", prescribe=path, t_end=5.0, dt=0.05)
    for wheel, rate in zip(
        ("phi1_dot", "phi2_dot", "phi3_dot", "phi4_dot"), (5, 10, 15, 0), strict=True
    ):
        assert np.abs(found[wheel] - rate).max() < 1e-9
    assert np.abs(found.q - driven.q).max() < 1e-8
    assert np.abs(found.qdot - driven.qdot).max() < 1e-8


def test_prescribed_path_keeps_constraints_and_finds_wheel_angles() -> None:
    traj = simulate(
        "four-mecanum-trailer",
        prescribe={"x_C": "0.2*t", "y_C": "0.1*sin(t)", "psi": "0.3*sin(t)"},
        t_end=6.0,
        dt=0.05,
    )
    rates, closures = residuals(traj, preset("four-mecanum-trailer").train)
    assert rates < 1e-8 and closures < 1e-8
    # wheel angles are integrals of the wheel rates found (trapezoid rule, coarse)
    integral = np.concatenate(
        [[0.0], np.cumsum(np.diff(traj.t) * (traj["phi1_dot"][1:] + traj["phi1_dot"][:-1]) / 2)]
    )
    assert np.abs(integral - traj["phi1"]).max() < 1e-2 * np.abs(traj["phi1"]).max()
    assert np.abs(traj["psi"] - 0.3 * np.sin(traj.t)).max() == 0


def test_mixed_prescription_equals_inputs() -> None:
    """Prescribing psi(t) with wheel-rate inputs equals driving with psi_dot = psi'(t)."""
    a = simulate(
        "two-mecanum-trailer",
        {"phi1_dot": 10, "phi2_dot": 2},
        prescribe={"psi": "0.3*sin(t)"},
        t_end=4,
        dt=0.1,
    )
    b = simulate(
        "two-mecanum-trailer",
        {"phi1_dot": 10, "phi2_dot": 2, "psi_dot": "0.3*cos(t)"},
        initial={"psi": 0.0},
        t_end=4,
        dt=0.1,
    )
    assert np.abs(a.q - b.q).max() < 1e-8
    assert np.abs(a.qdot - b.qdot).max() < 1e-8


def test_callables_are_accepted() -> None:
    exact = simulate(
        "two-mecanum-trailer",
        prescribe={"x_C": "0.2*t", "y_C": "0.1*t", "psi": "0.5*t"},
        t_end=2,
        dt=0.5,
    )
    pair = simulate(
        "two-mecanum-trailer",
        prescribe={
            "x_C": (lambda t: 0.2 * t, lambda t: 0.2),
            "y_C": (lambda t: 0.1 * t, lambda t: 0.1),
            "psi": (lambda t: 0.5 * t, lambda t: 0.5),
        },
        t_end=2,
        dt=0.5,
    )
    bare = simulate(
        "two-mecanum-trailer",
        prescribe={"x_C": lambda t: 0.2 * t, "y_C": lambda t: 0.1 * t, "psi": lambda t: 0.5 * t},
        t_end=2,
        dt=0.5,
    )
    assert np.abs(pair.q - exact.q).max() < 1e-12
    assert np.abs(bare.q - exact.q).max() < 1e-9  # finite-difference rates


def test_choice_that_does_not_determine_the_motion_is_refused() -> None:
    """The trailer cannot slip sideways: x_S, y_S and psi do not determine the rest."""
    with pytest.raises(MecatrailError, match=r"prescribe x_S, y_S, psi: .*do not determine"):
        simulate("two-mecanum-trailer", prescribe={"x_S": "t", "y_S": 0, "psi": 0})
    with pytest.raises(MecatrailError, match="degrees of freedom"):
        simulate("two-mecanum-trailer", prescribe={"x_C": "t", "y_C": 0})
    with pytest.raises(MecatrailError, match="did you mean 'psi'"):
        simulate("two-mecanum-trailer", prescribe={"x_C": "t", "y_C": 0, "psy": 0})
    with pytest.raises(MecatrailError, match="disagrees with the prescribed"):
        simulate(
            "two-mecanum-trailer", prescribe={"x_C": "t", "y_C": 0, "psi": 0}, initial={"x_C": 1.0}
        )
    with pytest.raises(MecatrailError, match=r"unknown name 'x'"):
        simulate("two-mecanum-trailer", prescribe={"x_C": "x", "y_C": 0, "psi": 0})
