"""``mecatrail equations``: the derived kinematic equations, as text or LaTeX."""

from __future__ import annotations

import argparse

import sympy as sp

from mecatrail.cli.common import add_source, load_source
from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "equations",
        help="print the kinematic equations q_dot = G(q) u derived from the geometry",
        description=(
            "Print one equation per dependent velocity, solved for the independent "
            "velocities (the paper's choice unless --independent is given)."
        ),
    )
    add_source(parser)
    parser.add_argument("--latex", action="store_true", help="print a LaTeX align environment")
    parser.add_argument(
        "--dynamics",
        action="store_true",
        help="print the equations of motion M(q) u_dot + h(q, u) = B(q) tau instead",
    )
    parser.add_argument(
        "--subs",
        action="append",
        default=[],
        metavar="NAME=EXPR",
        help="substitute a parameter symbolically, e.g. --subs delta=pi/4 (repeatable)",
    )
    parser.add_argument(
        "--independent",
        metavar="NAMES",
        help="comma-separated independent velocities, e.g. x_C_dot,y_C_dot,psi_dot",
    )
    parser.set_defaults(handler=handler)


def handler(args: argparse.Namespace) -> int:
    from mecatrail.analysis.kinematics import solve  # lazy: keeps the CLI's start-up light
    from mecatrail.present.printing import printed_for, printed_text

    scenario = load_source(args.source)
    parameters = [p.name for p in scenario.train.parameters]
    values = {}
    for item in args.subs:
        name, sep, text = item.partition("=")
        if not sep:
            raise MecatrailError(f"--subs: {item!r} is not NAME=EXPR")
        if name not in parameters:
            from mecatrail.core.errors import unknown_name

            raise unknown_name("--subs", name, parameters)
        values[name] = parse_expression(text, parameters, f"--subs {name}")
    # the substituted values must make a valid train (positive lengths, roller angles in
    # (-90, 90) degrees), checked at the train's values of the other parameters
    numbers = scenario.train.parameter_values
    check = {}
    for name, expr in values.items():
        value = expr.subs({sp.Symbol(k, real=True): v for k, v in numbers.items()})
        if not value.is_number or value.is_real is False:
            raise MecatrailError(f"--subs {name}: {expr} is not a real value")
        check[name] = float(value)
    if check:
        scenario.train.with_parameters(check)
    independent = (
        tuple(s.strip() for s in args.independent.split(",") if s.strip())
        if args.independent
        else scenario.drives or None
    )
    if args.dynamics:
        from mecatrail.dynamics.equations import check_length, derive_dynamics
        from mecatrail.present.dynamics import dynamics_latex, dynamics_text

        check_length(scenario.train, "equations --dynamics")  # before the kinematics
        dyn = derive_dynamics(solve(scenario.train, independent))
        print(dynamics_latex(dyn, values) if args.latex else dynamics_text(dyn, values))
        return 0
    # the printed forms come from the cache when it holds them (the solve is skipped too)
    print(printed_text(printed_for(scenario.train, independent, values), args.latex))
    return 0
