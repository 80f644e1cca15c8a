"""Options of the contact-physics model: rollers, contact, solver, masses.

Every default is chosen for a faithful, not a fast, model; the reasons are in the attribute
docs and measured in ``docs/validation.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecatrail.core.errors import MecatrailError

CONES = ("elliptic", "pyramidal")
INTEGRATORS = ("implicitfast", "implicit", "Euler", "RK4")
ROLLER_SHAPES = ("barrel", "ellipsoid")
CHANGEOVERS = ("overlap", "single")


@dataclass(frozen=True)
class PhysicsOptions:
    """How the train is built in MuJoCo and how it is integrated.

    Attributes
    ----------
    rollers
        Passive rollers per Mecanum or omni wheel (default 12; at least 3). Each is a convex
        barrel mesh whose rolling radius is the wheel's radius along its whole length.
    roller_depth
        Roller radius at its centre as a fraction of the wheel radius (default 0.3): the
        roller axis lies ``(1 - roller_depth) R`` from the hub axis.
    overlap
        How far each roller's span exceeds its share ``2 pi / N`` of the turn (default 0.04),
        so the contact passes from one roller to the next without a gap.
    friction
        Sliding friction coefficient between every wheel and the floor (default 1.0, rubber
        on concrete is 0.6-1.0; the comparison assumes the wheels do not slip).
    timestep
        Integration step [s] (default 0.001; a roller of 0.02 kg turning at 15 rad/s is well
        resolved, and the contact time constant is ten steps).
    solref
        MuJoCo contact reference ``(timeconst [s], dampratio)`` (default ``(0.01, 1.0)``:
        critically damped, timeconst >= 2 timesteps as MuJoCo asks).
    solimp
        MuJoCo contact impedance ``(dmin, dmax, width [m])`` (default ``(0.95, 0.99, 0.001)``:
        stiffer than MuJoCo's default so the soft contact sinks well under 1 mm).
    cone
        Friction cone, ``"elliptic"`` (default, the physical Coulomb cone) or ``"pyramidal"``.
    impratio
        Ratio of frictional to normal impedance (default 10): with elliptic cones this
        removes most of MuJoCo's soft-contact creep, the slip the solver allows under load.
    integrator
        MuJoCo integrator (default ``"implicitfast"``, stable with stiff velocity servos).
    servo_gain
        Gain ``kv`` of the wheels' velocity actuators [N m s/rad] (default 5.0).
    torque_limit
        Largest wheel torque [N m] (default 10.0).
    mass_lead, mass_trailer
        Chassis masses without wheels [kg] (defaults 10.0 and 3.0).
    mass_wheel
        Mass of each hub or conventional wheel [kg] (default 0.3).
    mass_roller
        Mass of each roller [kg] (default 0.02).
    roller_shape
        ``"barrel"`` (default): the exact barrel, meshed
        (:func:`~mecatrail.validation.rollers.profile`); ``"ellipsoid"``: a smooth
        ellipsoid of revolution per roller, semi-axes ``roller_depth R`` across and the
        minimax fit :func:`~mecatrail.validation.rollers.ellipsoid_half_length` along (no
        facets, but the profile is only approximated; ``docs/validation.md`` measures both).
    mesh_around, mesh_stations
        Vertices around and stations along each roller's barrel mesh (defaults 40 and 33).
        The mesh is a polygon: a roller turning about its own axis rolls over facet edges,
        which resists small forces (``docs/validation.md``, part 3).
    changeover
        ``"overlap"`` (default): every roller may touch the floor, so near the changeover
        two neighbouring rollers touch at once (the ellipsoids always overlap; the barrels
        by ``overlap``); ``"single"``: before every step only the roller of each wheel whose
        centre is lowest may touch (its geom's ``contype`` is switched), one contact per
        wheel as in the ideal model. Two rollers on the floor at once, turning about
        different axes, lock the wheel's sideways freedom: ``docs/validation.md`` (Part 3)
        shows this is what made the torque runs lag.
    settle
        Time [s] the model rests on the floor with the wheels held before the motion starts
        (default 0.3), so the contacts reach equilibrium first.
    """

    rollers: int = 12
    roller_depth: float = 0.3
    overlap: float = 0.04
    friction: float = 1.0
    timestep: float = 0.001
    solref: tuple[float, float] = (0.01, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    cone: str = "elliptic"
    impratio: float = 10.0
    integrator: str = "implicitfast"
    servo_gain: float = 5.0
    torque_limit: float = 10.0
    mass_lead: float = 10.0
    mass_trailer: float = 3.0
    mass_wheel: float = 0.3
    mass_roller: float = 0.02
    settle: float = 0.3
    mesh_around: int = 40
    mesh_stations: int = 33
    roller_shape: str = "barrel"
    changeover: str = "overlap"

    def __post_init__(self) -> None:
        rollers = self.rollers
        if isinstance(rollers, bool) or not isinstance(rollers, int) or not 3 <= rollers <= 64:
            raise MecatrailError(
                f"rollers: {rollers!r} is not a whole number from 3 to 64",
                field="rollers",
                value=rollers,
                allowed="an integer from 3 to 64",
            )
        for name in ("mesh_around", "mesh_stations"):
            count = getattr(self, name)
            if isinstance(count, bool) or not isinstance(count, int) or not 8 <= count <= 512:
                raise MecatrailError(
                    f"{name}: {count!r} is not a whole number from 8 to 512",
                    field=name, value=count, allowed="an integer from 8 to 512",
                )  # fmt: skip
        _positive("roller_depth", self.roller_depth, upper=0.9)
        _positive("overlap", self.overlap, upper=0.5, zero=True)
        _positive("friction", self.friction, zero=True)
        _positive("timestep", self.timestep, upper=0.01)
        _positive("impratio", self.impratio)
        _positive("servo_gain", self.servo_gain)
        _positive("torque_limit", self.torque_limit)
        for name in ("mass_lead", "mass_trailer", "mass_wheel", "mass_roller"):
            _positive(name, getattr(self, name))
        _positive("settle", self.settle, zero=True)
        if len(self.solref) != 2 or not all(math.isfinite(v) for v in self.solref):
            raise MecatrailError(
                f"solref: {self.solref!r} is not (timeconst, dampratio)",
                field="solref",
                value=self.solref,
                allowed="two finite numbers",
            )
        if self.solref[0] > 0 and self.solref[0] < 2 * self.timestep:
            raise MecatrailError(
                f"solref: timeconst {self.solref[0]:g} s is below 2 timesteps "
                f"({2 * self.timestep:g} s); MuJoCo would silently stiffen nothing",
                field="solref",
                value=self.solref,
                allowed=f"timeconst >= {2 * self.timestep:g} s",
            )
        if len(self.solimp) != 3 or not all(v > 0 for v in self.solimp):
            raise MecatrailError(
                f"solimp: {self.solimp!r} is not (dmin, dmax, width)",
                field="solimp",
                value=self.solimp,
                allowed="three positive numbers, dmin and dmax below 1",
            )
        if self.cone not in CONES:
            raise MecatrailError(
                f"cone: {self.cone!r} is not one of {', '.join(CONES)}",
                field="cone",
                value=self.cone,
                allowed=", ".join(CONES),
            )
        if self.roller_shape not in ROLLER_SHAPES:
            raise MecatrailError(
                f"roller_shape: {self.roller_shape!r} is not one of {', '.join(ROLLER_SHAPES)}",
                field="roller_shape", value=self.roller_shape, allowed=", ".join(ROLLER_SHAPES),
            )  # fmt: skip
        if self.changeover not in CHANGEOVERS:
            raise MecatrailError(
                f"changeover: {self.changeover!r} is not one of {', '.join(CHANGEOVERS)}",
                field="changeover", value=self.changeover, allowed=", ".join(CHANGEOVERS),
            )  # fmt: skip
        if self.integrator not in INTEGRATORS:
            raise MecatrailError(
                f"integrator: {self.integrator!r} is not one of {', '.join(INTEGRATORS)}",
                field="integrator",
                value=self.integrator,
                allowed=", ".join(INTEGRATORS),
            )


def _positive(name: str, value: object, upper: float = math.inf, zero: bool = False) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    number = float(value) if ok else math.nan  # type: ignore[arg-type]
    low_ok = number >= 0 if zero else number > 0
    if not (ok and math.isfinite(number) and low_ok and number <= upper):
        bound = f" and at most {upper:g}" if math.isfinite(upper) else ""
        allowed = f"a {'non-negative' if zero else 'positive'} number{bound}"
        raise MecatrailError(
            f"{name}: {value!r} is not {allowed}", field=name, value=value, allowed=allowed
        )
