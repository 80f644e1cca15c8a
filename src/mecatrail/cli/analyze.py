"""``mecatrail analyze``: counts, holonomic integrals and the Chaplygin test of a train."""

from __future__ import annotations

import argparse
import json
import warnings
from typing import TYPE_CHECKING

from mecatrail.cli.common import add_source, load_source
from mecatrail.core.errors import MecatrailWarning

if TYPE_CHECKING:
    from mecatrail.analysis.report import Analysis


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "analyze",
        help="count coordinates, equations and degrees of freedom; classify the constraints",
        description=(
            "Derive the constraints of a preset or train file from its geometry and report "
            "the number of coordinates, independent constraint equations and degrees of "
            "freedom, how many constraints are holonomic (from the rank of the Lie-bracket "
            "closure) with each integral found in closed form, and whether the system is a "
            "Chaplygin system."
        ),
    )
    add_source(parser)
    parser.add_argument("--json", action="store_true", help="print a JSON object instead")
    parser.add_argument(
        "--independent",
        metavar="NAMES",
        help="comma-separated independent velocities, e.g. x_C_dot,y_C_dot,psi_dot (the "
        "counts do not depend on the choice, the Chaplygin test does)",
    )
    parser.set_defaults(handler=handler)


def report(analysis: Analysis) -> str:
    """The analysis as readable text."""
    lines = [
        f"train:           {analysis.train.name}",
        f"coordinates:     {len(analysis.coordinates)} ({' '.join(analysis.coordinates)})",
        f"equations:       {analysis.equations}",
        f"dof:             {analysis.dof} (independent: {' '.join(analysis.independent)})",
        f"closure rank:    {analysis.closure_rank}"
        + ("" if analysis.rank_certain else f" ({_why_uncertain(analysis)})"),
        f"holonomic:       {analysis.holonomic}",
        f"non-holonomic:   {analysis.nonholonomic}",
        f"chaplygin:       {analysis.chaplygin_text} ({_reason(analysis)})",
        f"integrals ({len(analysis.integrals)} of {analysis.holonomic} in closed form):",
    ]
    lines += [f"  {integral}" for integral in analysis.integrals]
    lines.append(f"singularities:   {'none' if not analysis.singularities else ''}".rstrip())
    lines += [f"  {message}" for message in analysis.singularities]
    return "\n".join(lines)


def _why_uncertain(analysis: Analysis) -> str:
    """``a lower bound: ...``, ``an upper bound: ...`` or ``uncertain: ...``."""
    from mecatrail.analysis.liealgebra import BOUND_TEXT

    reason = analysis.rank_reason or "the jets ran out of order"
    return f"{BOUND_TEXT.get(analysis.rank_bound or 'lower', 'uncertain')}: {reason}"


def _reason(analysis: Analysis) -> str:
    prefix = "undetermined: "
    reason = analysis.chaplygin_reason
    return reason[len(prefix) :] if reason.startswith(prefix) else reason


def handler(args: argparse.Namespace) -> int:
    from mecatrail.analysis.report import analyze  # lazy: keeps the CLI's start-up light

    scenario = load_source(args.source)
    independent = (
        tuple(s.strip() for s in args.independent.split(",") if s.strip())
        if args.independent
        else scenario.drives or None
    )
    with warnings.catch_warnings():  # the text and JSON say it: rank_certain, rank_bound
        warnings.simplefilter("ignore", MecatrailWarning)
        analysis = analyze(scenario.train, independent)
    if args.json:
        print(json.dumps(analysis.to_dict(), indent=2))
    else:
        print(report(analysis))
    return 0
