"""``mecatrail validate``: the ideal model against contact physics (MuJoCo, rollers and all).

::

    mecatrail validate PRESET_OR_FILE [--motion NAME] [--rollers N] [--friction MU]
        [--roller-shape barrel|ellipsoid] [--changeover overlap|single] [--t-end T]
        [--speed V] [--timestep DT] [--output REPORT.json] [--plot DIR]
    mecatrail validate PRESET_OR_FILE --export-mjcf FILE.xml
    mecatrail validate PRESET_OR_FILE --dynamics PLAN [--torque TAU0] [--t-end T] [--output ...]

Prints, per motion, a table (quantity, max deviation, at time, final) and writes the report
as JSON. Without ``--motion`` it runs the standard set: the train's example and every stress
motion its lead body can make. ``--export-mjcf`` only writes the generated model.
``--dynamics`` instead drives both the ideal dynamics and the contact model (with the
scenario's masses) by the wheel torques of a plan (``equal``, ``constant``, ``varying``,
``follow``, ``reverse-follow``; :mod:`mecatrail.validation.dynamics`) from rest and compares
pose, wheel rates and twist, twice: the ideal model as it is, and with the contact model's
roller resistance (:func:`~mecatrail.validation.dynamics.contact_resistance`), both against
the same contact run.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from mecatrail.cli.common import add_source, load_source
from mecatrail.core.errors import MecatrailError

_MOTIONS = ("paper", "forward", "sideways", "diagonal", "rotation", "follow", "reverse-follow",
            "reverse-track")  # fmt: skip


def register(subparsers: Any) -> None:
    """Add the ``validate`` subcommand."""
    parser = subparsers.add_parser(
        "validate",
        help="compare the ideal kinematics with a MuJoCo contact model (needs [physics])",
        description=__doc__.split("\n\n")[0],
    )
    add_source(parser)
    parser.add_argument(
        "--motion",
        choices=_MOTIONS,
        help="one motion (default: the standard set, all of them the train can make)",
    )
    parser.add_argument("--rollers", type=int, metavar="N", help="rollers per wheel (12)")
    parser.add_argument("--friction", type=float, metavar="MU", help="friction coefficient (1)")
    parser.add_argument(
        "--roller-shape", choices=("barrel", "ellipsoid"),
        help="roller geoms: meshed barrel (default) or ellipsoid (default of --dynamics)",
    )  # fmt: skip
    parser.add_argument(
        "--changeover", choices=("overlap", "single"),
        help="rollers that may touch the floor: all (default) or the lowest of each wheel "
        "(default of --dynamics)",
    )  # fmt: skip
    parser.add_argument("--timestep", type=float, metavar="DT", help="MuJoCo step [s] (0.001)")
    parser.add_argument(
        "--speed", type=float, default=0.2, metavar="V",
        help="largest wheel-centre speed of the lead body [m/s] (0.2)",
    )  # fmt: skip
    parser.add_argument("--t-end", type=float, metavar="T", help="duration of each motion [s]")
    parser.add_argument("--output", metavar="REPORT.json", help="write the report (JSON)")
    parser.add_argument("--plot", metavar="DIR", help="write overlay figures into DIR")
    parser.add_argument(
        "--dynamics", choices=("equal", "constant", "varying", "follow", "reverse-follow"),
        metavar="PLAN",
        help="compare the dynamics under the torques of PLAN (equal, constant, varying, "
        "follow, reverse-follow)",
    )  # fmt: skip
    parser.add_argument(
        "--torque", type=float, default=0.1, metavar="TAU0",
        help="torque level of --dynamics [N m] (0.1)",
    )  # fmt: skip
    parser.add_argument(
        "--export-mjcf", metavar="FILE.xml", help="write the generated MuJoCo model and stop"
    )
    parser.set_defaults(handler=handler)


def _finite(value: float | None, option: str) -> None:
    if value is not None and not math.isfinite(value):
        raise MecatrailError(f"{option}: {value!r} is not finite", field=option, value=value)


def handler(args: argparse.Namespace) -> int:
    """Run ``validate``."""
    from mecatrail.validation.compare import validate
    from mecatrail.validation.engine import compile_model
    from mecatrail.validation.options import PhysicsOptions
    from mecatrail.validation.report import Validation

    for option in ("friction", "timestep", "speed", "t_end", "torque"):
        _finite(getattr(args, option), f"--{option.replace('_', '-')}")
    scenario = load_source(args.source)
    changes = {
        k: v
        for k, v in (
            ("rollers", args.rollers),
            ("friction", args.friction),
            ("timestep", args.timestep),
            ("roller_shape", args.roller_shape),
            ("changeover", args.changeover),
        )
        if v is not None
    }
    if "timestep" in changes:
        # the contact time constant: the mode's own (the kinematic comparison's 0.01 s, the
        # torque runs' DYNAMIC_OPTIONS), and never under two steps, as MuJoCo asks
        floor = PhysicsOptions().solref[0]
        if args.dynamics:
            from mecatrail.validation.dynamics import DYNAMIC_OPTIONS

            floor = DYNAMIC_OPTIONS.solref[0]
        changes["solref"] = (max(floor, 2 * changes["timestep"]), 1.0)
    options = PhysicsOptions(**changes)
    if args.export_mjcf:
        if args.output or args.plot or args.motion:
            raise MecatrailError(
                "--export-mjcf writes the model and does nothing else; leave out --motion, "
                "--output and --plot", field="--export-mjcf", value=args.export_mjcf,
            )  # fmt: skip
        pm = compile_model(scenario.train, options)
        Path(args.export_mjcf).write_text(pm.xml)
        print(f"wrote {args.export_mjcf}")
        return 0
    if args.output and not args.output.endswith(".json"):
        raise MecatrailError(
            f"--output: {args.output!r} must end in .json", field="--output", value=args.output,
            allowed="a .json file",
        )  # fmt: skip
    if args.dynamics:
        from mecatrail.validation.dynamics import (
            DYNAMIC_OPTIONS,
            compare_dynamics,
            contact_resistance,
        )

        if args.motion or args.plot:
            raise MecatrailError(
                "--dynamics runs its own torque plan; leave out --motion and --plot",
                field="--dynamics", value=args.dynamics,
            )  # fmt: skip
        changes.setdefault("solref", DYNAMIC_OPTIONS.solref)
        changes.setdefault("mass_roller", DYNAMIC_OPTIONS.mass_roller)
        changes.setdefault("mesh_around", DYNAMIC_OPTIONS.mesh_around)
        changes.setdefault("mesh_stations", DYNAMIC_OPTIONS.mesh_stations)
        changes.setdefault("roller_shape", DYNAMIC_OPTIONS.roller_shape)
        changes.setdefault("changeover", DYNAMIC_OPTIONS.changeover)
        dynamic = PhysicsOptions(**changes)
        t_end = args.t_end if args.t_end is not None else 1.0
        plain = compare_dynamics(scenario, args.dynamics, dynamic, level=args.torque, t_end=t_end)
        resisted = compare_dynamics(
            scenario, args.dynamics, dynamic, level=args.torque, t_end=t_end,
            resistance=contact_resistance(scenario.train, dynamic), reuse=plain,
        )  # fmt: skip
        results = Validation((plain, resisted))
    else:  # one motion, or the standard set without --motion
        results = validate(scenario, args.motion, options, speed=args.speed, t_end=args.t_end)
    print(results.table())
    print()
    if args.output:
        results.to_json(args.output)
        print(f"wrote {args.output}")
    if args.plot:
        for name in results.plot(args.plot):
            print(f"wrote {Path(args.plot) / name}")
    return 0
