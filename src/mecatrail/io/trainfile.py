"""Train files: any train the geometry layer supports, with an example motion, as TOML.

The format (documented in ``docs/trainfile.md``)::

    format = 1
    name = "four-mecanum-trailer"
    description = "four-wheel Mecanum robot and a two-wheel trailer"

    [parameters.R_C]                       # one table per parameter
    value = 0.05                           # SI units: m or rad
    unit = "m"                             # "m" (positive length), "rad" or ""
    description = "radius of the robot's wheels"

    [[bodies]]                             # the lead body first, then each trailer
    name = "C"                             # coordinates x_C, y_C
    heading = "psi"

    [[bodies.wheels]]
    name = "phi1"                          # the wheel's rotation angle, a coordinate
    kind = "mecanum"                       # mecanum, omni or conventional
    position = ["rho", "l_C"]              # (xi, eta) in the body frame: numbers or
    radius = "R_C"                         #   expressions in the parameter names
    roller_angle = "-delta"                # mecanum only, in (-90 deg, 90 deg)
    heading = 0                            # wheel plane from the body's xi axis

    [[bodies]]
    name = "S"
    heading = "chi"
    hitch = { b_front = "b_C", b_rear = "b_S", angle = "alpha" }   # trailers only

    [motion]                               # optional
    independent = ["phi1_dot", "phi2_dot", "phi3_dot"]
    inputs = { phi1_dot = 5.0, phi2_dot = 10.0, phi3_dot = 15.0 }
    initial = { x_C = 0.0, y_C = 0.0, psi = 0.7853981633974483, alpha = 1.5707963267948966 }
    t_end = 10.0

    [masses]                               # optional; for the dynamics (kg, kg m^2, N m s)
    m_C = 8.0
    J_C = 0.2133
    J_wC = 0.000375

:func:`read` and :func:`loads` give a :class:`~mecatrail.model.scenario.Scenario`; they
live in :mod:`mecatrail.model.tomlreader`, below every verb, so that each verb takes a train
file as its source. :func:`write` and :func:`dumps` write a scenario (or any source: a train,
a preset name, a train file), and reading it back gives an equal scenario. Every problem is
a :class:`~mecatrail.core.errors.MecatrailError` naming the file, the line, the field, the
value and what is allowed; unknown keys get a "did you mean".

>>> from mecatrail.model.presets import preset
>>> loads(dumps(preset("two-mecanum"))) == preset("two-mecanum")
True
"""

from __future__ import annotations

from mecatrail.io.writer import document, dumps, write
from mecatrail.model.tomlreader import FORMAT, loads, read

__all__ = ["FORMAT", "document", "dumps", "loads", "read", "write"]
