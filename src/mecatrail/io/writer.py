"""Writing train files: a :class:`Scenario` to TOML that :mod:`.reader` reads back as an
equal scenario (floats printed exactly, expressions in the parser's syntax)."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

import sympy as sp
import tomli_w
from sympy.printing.str import StrPrinter

from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression
from mecatrail.model.geometry import Wheel, WheelKind
from mecatrail.model.outline import Outline, rectangle
from mecatrail.model.scenario import Scenario
from mecatrail.model.source import Source, as_scenario
from mecatrail.model.tomlreader import FORMAT


class _Printer(StrPrinter):
    """Prints expressions in the syntax :func:`~mecatrail.core.expressions.parse_expression` reads,
    floats exactly."""

    def _print_Float(self, expr: sp.Float) -> str:
        return repr(float(expr))

    def _print_Exp1(self, expr: sp.Expr) -> str:
        return "e"

    def _print_Abs(self, expr: sp.Expr) -> str:
        return f"abs({self._print(expr.args[0])})"


def _expression_value(expr: sp.Expr, where: str) -> int | float | str:
    """A TOML value for ``expr`` that reads back as the same expression."""
    value: int | float | str
    if expr.is_Integer:
        value = int(expr)
    elif expr.is_Float:
        value = float(expr)
    else:
        value = _Printer().doprint(expr)
    try:
        same = parse_expression(value, None, where) == expr
    except MecatrailError:
        same = False
    if not same:
        raise MecatrailError(f"{where}: {expr} cannot be written in a train file")
    return value


def document(scenario: Scenario) -> dict[str, Any]:
    """The scenario as the nested dictionaries and lists of a train file."""
    train = scenario.train
    bodies = []
    for k, body in enumerate(train.bodies):
        entry: dict[str, Any] = {"name": body.name, "heading": body.heading}
        if k > 0:
            hitch = train.hitches[k - 1]
            where = f"hitch {hitch.angle}"
            entry["hitch"] = {
                "b_front": _expression_value(hitch.b_front, f"{where}: b_front"),
                "b_rear": _expression_value(hitch.b_rear, f"{where}: b_rear"),
                "angle": hitch.angle,
            }
        entry["wheels"] = [_wheel_entry(w) for w in body.wheels]
        if body.outline is not None:
            entry["outline"] = _outline_entry(body.outline)
        bodies.append(entry)
    result: dict[str, Any] = {
        "format": FORMAT,
        "name": train.name,
        "description": scenario.description,
        "parameters": {
            p.name: {"value": p.value, "unit": p.unit, "description": p.description}
            for p in train.parameters
        },
        "bodies": bodies,
    }
    motion: dict[str, Any] = {}
    if scenario.independent:
        motion["independent"] = list(scenario.independent)
    if scenario.inputs:
        motion["inputs"] = dict(scenario.inputs)
    if scenario.initial:
        motion["initial"] = dict(scenario.initial)
    motion["t_end"] = scenario.t_end
    result["motion"] = motion
    if scenario.masses:
        result["masses"] = dict(scenario.masses)
    return result


def _outline_entry(outline: Outline) -> dict[str, Any]:
    """A rectangle (length, width, center) where that reads back to the same corners, else
    the polygon."""
    xs = [p[0] for p in outline.points]
    ys = [p[1] for p in outline.points]
    if len(xs) == 4:
        length, width = max(xs) - min(xs), max(ys) - min(ys)
        center = [(max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2]
        try:
            same = rectangle(length, width, center) == outline
        except MecatrailError:
            same = False
        if same:
            entry: dict[str, Any] = {"length": length, "width": width}
            return entry | ({"center": center} if center != [0.0, 0.0] else {})
    return {"polygon": [list(p) for p in outline.points]}


def _wheel_entry(wheel: Wheel) -> dict[str, Any]:
    where = f"wheel {wheel.name}"
    entry: dict[str, Any] = {
        "name": wheel.name,
        "kind": wheel.kind.value,
        "position": [
            _expression_value(wheel.position[0], f"{where}: position xi"),
            _expression_value(wheel.position[1], f"{where}: position eta"),
        ],
        "radius": _expression_value(wheel.radius, f"{where}: radius"),
    }
    if wheel.kind is WheelKind.MECANUM:
        entry["roller_angle"] = _expression_value(wheel.roller_angle, f"{where}: roller_angle")
    entry["heading"] = _expression_value(wheel.heading, f"{where}: heading")
    return entry


def dumps(source: Source) -> str:
    """The train file of ``source`` (a scenario, a train, a preset name or a train file), as
    TOML text."""
    scenario = as_scenario(source, "dumps")
    header = (
        "# mecatrail train file (format 1), see docs/trainfile.md\n"
        "# lengths in m, angles in rad; geometry may use the parameter names\n\n"
    )
    data = document(scenario)
    text = tomli_w.dumps(data)
    compact = _POINTS.sub(_one_line, _ARRAY.sub(_one_line, text))
    return header + (compact if tomllib.loads(compact) == data else text)


_ARRAY = re.compile(r"\[\n((?:[ ]+[^\[\]\n]+,\n)+)[ ]*\]")
_POINTS = re.compile(r"\[\n((?:[ ]+\[[^\[\]\n]*\],\n)+)\]")  # an array of one-line arrays


def _one_line(match: re.Match[str]) -> str:
    """A multi-line array of scalars as one line, ``[a, b]``."""
    items = [line.strip().removesuffix(",") for line in match.group(1).splitlines()]
    return "[" + ", ".join(items) + "]"


def write(source: Source, path: str | Path) -> None:
    """Write the train file of ``source`` to ``path`` (TOML; :func:`mecatrail.read` reads
    it back to the same scenario).

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    path
        Where to write it (an existing file is replaced).
    """
    text = dumps(as_scenario(source, "write"))
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise MecatrailError(f"train file {str(path)!r}: cannot write it: {exc}") from None
