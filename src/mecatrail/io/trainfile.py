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

:func:`read` and :func:`loads` give a :class:`~mecatrail.presets.Scenario`; :func:`write`
and :func:`dumps` write one, and reading it back gives an equal scenario. Every problem is
a :class:`~mecatrail.errors.MecatrailError` naming the file, the line, the field, the value
and what is allowed; unknown keys get a "did you mean".
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from mecatrail.core.errors import MecatrailError
from mecatrail.io.lines import key_lines
from mecatrail.io.reader import FORMAT, Reader
from mecatrail.io.textfile import read_text
from mecatrail.io.writer import document, dumps, write
from mecatrail.model.scenario import Scenario

__all__ = ["FORMAT", "document", "dumps", "loads", "read", "write"]

_MAX_TEXT = 1_000_000


def read(path: str | Path) -> Scenario:
    """Read the train file at ``path``.

    Raises
    ------
    MecatrailError
        If the file cannot be read, is not valid TOML (the message gives the line and
        column), or describes no valid train (the message gives the line and the field).
    """
    return loads(read_text(path), source=str(path))


def loads(text: str, *, source: str = "train file") -> Scenario:
    """The scenario described by the TOML ``text``; ``source`` names it in messages.

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> loads(dumps(preset("two-mecanum"))) == preset("two-mecanum")
    True
    """
    if not isinstance(text, str):
        raise MecatrailError(f"{source}: expected TOML text, got {type(text).__name__}")
    if len(text) > _MAX_TEXT:
        raise MecatrailError(f"{source}: longer than {_MAX_TEXT} characters")
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MecatrailError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise MecatrailError(f"{source}: not valid TOML: nested too deeply") from None
    reader = Reader(source, key_lines(text))
    return reader.scenario(document)
