"""Roller shapes (meshed barrel, ellipsoid) and the heading drift: the runs behind the tables
of docs/validation.md ("Smooth rollers", "The heading drift").

Run: ``.venv/bin/python scripts/validation_rollers.py WHAT`` with WHAT one of ``ripple``,
``torques``, ``probes``, ``kinematics``, ``drift``; each prints one line per case.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time

import numpy as np

from mecatrail.analysis.body import twist, wheel_rates
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate
from mecatrail.validation import rollers
from mecatrail.validation.compare import compare
from mecatrail.validation.dynamics import DYNAMIC_OPTIONS, compare_dynamics
from mecatrail.validation.engine import compile_model
from mecatrail.validation.inspect import check_wheels
from mecatrail.validation.motions import Plan, plan
from mecatrail.validation.options import PhysicsOptions


def ripple() -> None:
    for shape in ("barrel", "ellipsoid"):
        for n in (6, 8, 12, 16, 24):
            options = PhysicsOptions(rollers=n, roller_shape=shape)
            checks = check_wheels(compile_model(preset("four-mecanum").train, options))
            r = checks[0].rolling
            print(f"{shape} {n}: R {1e3 * r.min():.4f}-{1e3 * r.max():.4f} mm, ripple "
                  f"{100 * max(c.ripple for c in checks):.3f} %")  # fmt: skip


def torques() -> None:
    for shape in ("barrel", "ellipsoid"):
        options = dataclasses.replace(DYNAMIC_OPTIONS, roller_shape=shape)
        for train, plans in (("four-mecanum", ("equal", "constant", "varying")),
                             ("four-mecanum-trailer", ("equal", "constant"))):  # fmt: skip
            for name in plans:
                start = time.time()
                c = compare_dynamics(preset(train), name, options, level=0.1, t_end=1.0)
                print(f"## {shape} {train} {name}, wall {time.time() - start:.1f} s")
                print(c.table(), flush=True)


def probes() -> None:
    base = dataclasses.replace(DYNAMIC_OPTIONS, roller_shape="ellipsoid")
    cases = {"none": {}, "impratio=100": {"impratio": 100.0},
             "solref=0.001, timestep=0.0005": {"solref": (0.001, 1.0), "timestep": 0.0005},
             "mass_roller=0.0002": {"mass_roller": 0.0002}, "rollers=24": {"rollers": 24},
             "friction=3": {"friction": 3.0}}  # fmt: skip
    for name, change in cases.items():
        for which in ("constant", "varying"):
            options = dataclasses.replace(base, **change)  # type: ignore[arg-type]
            c = compare_dynamics(preset("four-mecanum"), which, options, level=0.1, t_end=1.0)
            d = {x.quantity: x for x in c.deviations}
            print(f"{name} {which}: C {d['C'].percent:.1f} %, psi {d['psi'].max:.3f} rad, "
                  f"v {d['v'].percent:.1f} %, omega {d['omega'].percent} %",
                  flush=True)  # fmt: skip


def kinematics() -> None:
    for shape in ("barrel", "ellipsoid"):
        for motion, t_end in (("forward", 4.0), ("sideways", 4.0), ("rotation", 4.0),
                              ("paper", 10.0)):  # fmt: skip
            options = PhysicsOptions(roller_shape=shape)
            c = compare(preset("four-mecanum"), motion, options, t_end=t_end)
            print(f"{shape} {motion} {t_end:g} s: C {c.deviation('C').percent:.2f} %, psi max "
                  f"{c.deviation('psi').max:.4f} rad", flush=True)  # fmt: skip


def _shifted(sigma: np.ndarray, r: np.ndarray, around: int) -> np.ndarray:
    """The barrel's mesh turned by half a facet about the roller axis."""
    omega = np.linspace(0.0, 2.0 * math.pi, around, endpoint=False) + math.pi / around
    ring = np.stack([np.cos(omega), np.sin(omega)], axis=1)
    pairs = zip(sigma, r, strict=True)
    rows = [np.column_stack([ri * ring, np.full(around, si)]) for si, ri in pairs]
    return np.concatenate(rows)


def mirrored() -> Plan:
    """The paper's example of four-mecanum mirrored about the body's xi axis: body twist
    (V_xi, V_eta, Omega) -> (V_xi, -V_eta, -Omega), the same path on the other side."""
    scenario = preset("four-mecanum")
    chosen = plan(scenario, "paper")
    probe = simulate(scenario, chosen.functions(), t_end=1.0, dt=0.5)
    rates = [float(probe[f"phi{k}_dot"][-1]) for k in range(1, 5)]
    fit = twist(scenario.train, rates)
    v_xi, v_eta, omega = (float(v) for v in np.ravel(fit.twist))
    mirror = wheel_rates(scenario.train, [v_xi, -v_eta, -omega])
    inputs = tuple((f"phi{k}_dot", float(mirror[k - 1])) for k in (1, 2, 3))
    return Plan("paper-mirrored", inputs, chosen.t_end, chosen.scale, "paper, mirrored")


def drift() -> None:
    original = rollers.mesh_vertices
    cases = [
        ("barrel 40x33", PhysicsOptions(), False),
        ("barrel 40x33 turned by half a facet", PhysicsOptions(), True),
        ("barrel 160x65", PhysicsOptions(mesh_around=160, mesh_stations=65), False),
        ("ellipsoid", PhysicsOptions(roller_shape="ellipsoid"), False),
        ("barrel 40x33, 13 rollers", PhysicsOptions(rollers=13), False),
    ]
    for name, options, shift in cases:
        rollers.mesh_vertices = _shifted if shift else original  # type: ignore[assignment]
        c = compare(preset("four-mecanum"), "paper", options)
        err = c.contact["psi"] - c.contact["psi"][0] - (c.ideal["psi"] - c.ideal["psi"][0])
        late = c.contact.t > 2.0
        slope = np.polyfit(c.contact.t[late], err[late], 1)[0]
        print(f"{name}: psi error at the end {err[-1]:+.4f} rad, slope after 2 s "
              f"{slope:+.5f} rad/s, C {c.deviation('C').percent:.2f} %", flush=True)  # fmt: skip
    rollers.mesh_vertices = original  # type: ignore[assignment]
    c = compare(preset("four-mecanum"), mirrored(), PhysicsOptions())
    err = c.contact["psi"] - c.contact["psi"][0] - (c.ideal["psi"] - c.ideal["psi"][0])
    late = c.contact.t > 2.0
    slope = np.polyfit(c.contact.t[late], err[late], 1)[0]
    turned = float(c.ideal["psi"][-1] - c.ideal["psi"][0])
    print(f"barrel 40x33, mirrored (turns {turned:+.3f} rad): psi error at the end "
          f"{err[-1]:+.4f} rad, slope after 2 s {slope:+.5f} rad/s", flush=True)  # fmt: skip


if __name__ == "__main__":
    {"ripple": ripple, "torques": torques, "probes": probes, "kinematics": kinematics,
     "drift": drift}[sys.argv[1] if len(sys.argv) > 1 else "ripple"]()  # fmt: skip
