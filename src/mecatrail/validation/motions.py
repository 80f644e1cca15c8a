r"""The motions the ideal and the contact model are compared along.

* ``paper`` -- the preset's (or train file's) own example, the paper's Figs. 4-7 or 8-10:
  its constant independent velocities scaled so the fastest wheel centre of the lead body
  moves at ``speed``; the same path therefore takes ``1 / scale`` times as long.
* ``forward``, ``sideways``, ``diagonal`` -- the lead body translating at ``speed`` along its
  :math:`\xi` axis, its :math:`\eta` axis, and at 45 degrees between them;
* ``rotation`` -- turning on the spot about C, its farthest wheel centre at ``speed``;
* ``follow``, ``reverse-follow``, ``reverse-track`` -- the last trailer along a path,
  forwards or backed, by a ``follow`` plan's time-varying wheel rates (open loop; the last
  with the tracker closed around the contact model): :mod:`~mecatrail.validation.following`.

The stress motions are found, not typed in: the lead body's pose is prescribed as a function
of time and :func:`mecatrail.simulation.simulator.simulate` finds the independent velocities
from the derived constraints, which are constant for these motions. Every motion starts from
rest with the same smooth ramp in both models,
:math:`u(t) = u_0\,s(t/T)`, :math:`s(x) = 3x^2 - 2x^3` for :math:`x < 1`, else 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.presets import Scenario
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

MOTIONS = ("paper", "forward", "sideways", "diagonal", "rotation", "follow", "reverse-follow",
           "reverse-track")  # fmt: skip
STRESS = {"forward": (1.0, 0.0, 0.0), "sideways": (0.0, 1.0, 0.0), "diagonal": (1.0, 1.0, 0.0),
          "rotation": (0.0, 0.0, 1.0)}  # fmt: skip
STANDARD = ("paper", "forward", "sideways", "diagonal", "rotation")
"""The standard set of ``mecatrail validate`` (those the train can make)."""
RAMP = 0.5
"""Ramp time :math:`T` [s]."""


def ramp(t: float) -> float:
    """The smooth start :math:`s(t/T)` (module docstring)."""
    x = min(max(t / RAMP, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


@dataclass(frozen=True)
class MotionPlan:
    """A motion ready to run.

    Attributes
    ----------
    name
        The motion's name.
    inputs
        Constant independent velocities :math:`u_0` by name [rad/s, m/s].
    t_end
        Duration [s].
    scale
        Factor applied to the example's inputs (``paper``; below 1 slows it down); of a
        ``follow`` motion the trailer's speed over ``speed``; else 1.
    description
        One line.
    reference
        A ``follow`` plan (:class:`Trajectory`, before the ramp) whose time-varying rates
        drive both models instead of ``inputs``; ``None`` for the constant-input motions.
    feedback
        Whether the tracker is closed around the contact model (``reverse-track``).
    """

    name: str
    inputs: tuple[tuple[str, float], ...]
    t_end: float
    scale: float
    description: str
    reference: Any = field(default=None, repr=False, compare=False)
    feedback: bool = False

    def summary(self) -> dict[str, Any]:
        """The plan as plain data (without the reference trajectory)."""
        return {"name": self.name, "inputs": [list(i) for i in self.inputs],
                "t_end": self.t_end, "scale": self.scale, "description": self.description,
                "feedback": self.feedback}  # fmt: skip

    def functions(self) -> dict[str, Callable[[float], float]]:
        """The ramped inputs as functions of time (of a ``follow`` plan: its independent
        rates retimed from rest, linear between samples 10 ms apart)."""
        if self.reference is not None:
            from mecatrail.simulation.times import sample_times
            from mecatrail.validation.following import along  # it builds on this module

            motion = along(self.reference, sample_times(self.t_end, 0.01))

            def table(name: str) -> Callable[[float], float]:
                values = motion[name]
                return lambda t: float(np.interp(t, motion.t, values))

            return {name: table(name) for name in motion.independent}

        def scaled(value: float) -> Callable[[float], float]:
            return lambda t: value * ramp(t)

        return {name: scaled(value) for name, value in self.inputs}


def wheel_speed(traj: Trajectory) -> np.ndarray:
    r"""Largest speed of the lead body's wheel centres at each sample,
    :math:`\max_i |\mathbf v_C + \dot\psi\,\mathbf e_z \times R(\psi)\,\mathbf r_i|` [m/s]."""
    train = traj.train
    lead = train.bodies[0]
    values = {symbol(p.name): p.value for p in train.parameters}
    vx, vy = traj[lead.position[0] + DOT], traj[lead.position[1] + DOT]
    w, psi = traj[lead.heading + DOT], traj[lead.heading]
    speeds = []
    for wheel in lead.wheels:
        xi, eta = (float(c.subs(values)) for c in wheel.position)
        rx = xi * np.cos(psi) - eta * np.sin(psi)
        ry = xi * np.sin(psi) + eta * np.cos(psi)
        speeds.append(np.hypot(vx - w * ry, vy + w * rx))
    result: np.ndarray = np.max(speeds, axis=0)
    return result


def _reach(scenario: Scenario) -> float:
    train = scenario.train
    values = {symbol(p.name): p.value for p in train.parameters}
    return max(
        math.hypot(*(float(c.subs(values)) for c in w.position)) for w in train.bodies[0].wheels
    )


def plan(
    scenario: Scenario, motion: str = "paper", *, speed: float = 0.2, t_end: float | None = None
) -> MotionPlan:
    """The plan of ``motion`` for ``scenario`` at the lead body's wheel-centre speed ``speed``.

    Parameters
    ----------
    scenario
        The train and its example (for ``paper``) and initial state.
    motion
        One of :data:`MOTIONS`.
    speed
        Largest wheel-centre speed of the lead body [m/s] (default 0.2).
    t_end
        Duration [s]; default the example's path (``paper``: its ``t_end / scale``), 5 s for
        the stress motions, the whole path for the ``follow`` ones.
    """
    if motion not in MOTIONS:
        raise unknown_name("motion", motion, MOTIONS)
    if not (isinstance(speed, int | float) and math.isfinite(speed) and 0 < speed <= 5):
        raise MecatrailError(
            f"speed: {speed!r} m/s is not in (0, 5]", field="speed", value=speed,
            allowed="a speed in (0, 5] m/s",
        )  # fmt: skip
    if t_end is not None and not (math.isfinite(t_end) and 0 < t_end <= 600):
        raise MecatrailError(
            f"t_end: {t_end!r} s is not in (0, 600]", field="t_end", value=t_end,
            allowed="a duration in (0, 600] s",
        )  # fmt: skip
    lead = scenario.train.bodies[0]
    if motion in ("follow", "reverse-follow", "reverse-track"):
        from mecatrail.validation.following import follow_plan  # it builds on this module

        return follow_plan(scenario, motion, speed=speed, t_end=t_end)
    if motion == "paper":
        if not scenario.inputs:
            raise MecatrailError(
                f"motion paper: {scenario.train.name or 'this train'} has no example inputs",
                field="motion", value=motion, allowed="a train with inputs, or a stress motion",
            )  # fmt: skip
        probe = simulate(scenario, t_end=1.0, dt=0.25)
        fastest = float(np.max(wheel_speed(probe)))
        scale = speed / fastest if fastest > 0 else 1.0
        inputs = tuple((n, v * scale) for n, v in scenario.inputs)
        duration = t_end if t_end is not None else scenario.t_end / scale
        return MotionPlan(motion, inputs, duration, scale, f"{scenario.description}, x{scale:.3g}")
    v_xi, v_eta, turn = STRESS[motion]
    norm = math.hypot(v_xi, v_eta)
    if norm:
        v_xi, v_eta = speed * v_xi / norm, speed * v_eta / norm
    omega = turn * speed / _reach(scenario)
    psi0 = dict(scenario.initial).get(lead.heading, 0.0)
    x0 = dict(scenario.initial).get(lead.position[0], 0.0)
    y0 = dict(scenario.initial).get(lead.position[1], 0.0)
    vx = v_xi * math.cos(psi0) - v_eta * math.sin(psi0)
    vy = v_xi * math.sin(psi0) + v_eta * math.cos(psi0)
    prescribe = {
        lead.position[0]: f"{x0!r} + {vx!r}*t",
        lead.position[1]: f"{y0!r} + {vy!r}*t",
        lead.heading: f"{psi0!r} + {omega!r}*t",
    }
    try:
        probe = simulate(scenario, prescribe=prescribe, t_end=0.1, dt=0.1)
    except MecatrailError as exc:
        raise MecatrailError(
            f"motion {motion}: the lead body of {scenario.train.name or 'this train'} cannot "
            f"make it ({exc})", field="motion", value=motion, allowed="paper",
        ) from None  # fmt: skip
    names = scenario.drives or probe.independent
    inputs = tuple((n, float(probe[n][0])) for n in names)
    what = {"forward": "along xi", "sideways": "along eta", "diagonal": "at 45 deg",
            "rotation": "on the spot"}[motion]  # fmt: skip
    return MotionPlan(motion, inputs, 5.0 if t_end is None else t_end, 1.0,
                f"lead body {what} at {speed:g} m/s")  # fmt: skip
