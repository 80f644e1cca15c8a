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

:func:`read` and :func:`loads` give a :class:`~mecatrail.presets.Scenario`; :func:`write`
and :func:`dumps` write one, and reading it back gives an equal scenario. Every problem is
a :class:`~mecatrail.errors.MecatrailError` naming the file, the line, the field, the value
and what is allowed; unknown keys get a "did you mean".
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import sympy as sp
import tomli_w
from sympy.printing.str import StrPrinter

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.expressions import parse_expression
from mecatrail.model.geometry import Body, Hitch, Parameter, Train, Wheel, WheelKind
from mecatrail.model.presets import Scenario

FORMAT = 1
"""The format version this module reads and writes."""

_TOP = ("format", "name", "description", "parameters", "bodies", "motion")
_PARAMETER = ("value", "unit", "description")
_BODY = ("name", "heading", "hitch", "wheels")
_HITCH = ("b_front", "b_rear", "angle")
_WHEEL = ("name", "kind", "position", "radius", "roller_angle", "heading")
_MOTION = ("independent", "inputs", "initial", "t_end")
_MAX_TEXT = 1_000_000

Path_ = tuple[str | int, ...]
T = TypeVar("T")


# -- reading ---------------------------------------------------------------------------


def read(path: str | Path) -> Scenario:
    """Read the train file at ``path``.

    Raises
    ------
    MecatrailError
        If the file cannot be read, is not valid TOML (the message gives the line and
        column), or describes no valid train (the message gives the line and the field).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MecatrailError(f"train file: {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MecatrailError(f"train file {str(path)!r}: cannot read it: {exc}") from None
    return loads(text, source=str(path))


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
    reader = _Reader(source, _key_lines(text))
    return reader.scenario(document)


@dataclass(frozen=True)
class _Reader:
    """Turns a parsed TOML document into a scenario, with located error messages."""

    source: str
    lines: dict[Path_, int] = field(repr=False)

    # -- messages ----------------------------------------------------------------------
    def error(
        self,
        path: Path_,
        message: str,
        at: Path_ | None = None,
        cause: MecatrailError | None = None,
    ) -> MecatrailError:
        """An error for the field at ``path``, with the line of ``at`` (default ``path``)
        or of its nearest enclosing key; ``cause``'s value and allowed values carry over."""
        where = self.source
        line = None
        line_path = path if at is None else at
        for cut in range(len(line_path), -1, -1):
            if line_path[:cut] in self.lines:
                line = self.lines[line_path[:cut]]
                where += f", line {line}"
                break
        label = _label(path)
        return MecatrailError(
            f"{where}: {label}: {message}" if label else f"{where}: {message}",
            field=label or None,
            value=None if cause is None else cause.value,
            allowed=None if cause is None else cause.allowed,
            source=self.source,
            line=line,
        )

    def build(self, path: Path_, make: Callable[[], T]) -> T:
        """Call ``make``, locating any :class:`MecatrailError` it raises at ``path``."""
        try:
            return make()
        except MecatrailError as exc:
            raise self.error(path, str(exc), cause=exc) from None

    # -- typed access ------------------------------------------------------------------
    def table(self, value: object, path: Path_, known: tuple[str, ...]) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.error(path, f"expected a table, got {_show(value)}")
        for key in value:
            if key not in known:
                raise self.error(path, str(unknown_name("key", key, known)), at=(*path, key))
        return value

    def required(self, table: Mapping[str, Any], key: str, path: Path_) -> Any:
        if key not in table:
            raise self.error(path, f"missing required key {key!r}")
        return table[key]

    def string(self, value: object, path: Path_) -> str:
        if not isinstance(value, str):
            raise self.error(path, f"expected a string, got {_show(value)}")
        return value

    def number(self, value: object, path: Path_) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(path, f"expected a number, got {_show(value)}")
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise self.error(path, f"value {value!r} is not finite")
        return number

    def expression(self, value: object, path: Path_) -> sp.Expr:
        if isinstance(value, bool) or not isinstance(value, str | int | float):
            raise self.error(path, f"expected a number or an expression string, got {_show(value)}")
        if isinstance(value, int | float):
            self.number(value, path)
        return self.build(path, lambda: parse_expression(value, None, "expression"))

    def array(self, value: object, path: Path_) -> list[Any]:
        if not isinstance(value, list):
            raise self.error(path, f"expected an array, got {_show(value)}")
        return value

    # -- the document ------------------------------------------------------------------
    def scenario(self, document: dict[str, Any]) -> Scenario:
        top = self.table(document, (), _TOP)
        if "format" in top:
            version = top["format"]
            if isinstance(version, bool) or version != FORMAT:
                raise self.error(("format",), f"unsupported format {_show(version)}; expected 1")
        name = self.string(top.get("name", ""), ("name",))
        description = self.string(top.get("description", ""), ("description",))
        parameters = self.parameters(top.get("parameters", {}))
        raw_bodies = self.array(self.required(top, "bodies", ()), ("bodies",))
        if not raw_bodies:
            raise self.error(("bodies",), "is empty; a train needs at least a lead body")
        bodies: list[Body] = []
        hitches: list[Hitch] = []
        for k, raw in enumerate(raw_bodies):
            body, hitch = self.body(raw, ("bodies", k), lead=k == 0)
            bodies.append(body)
            if hitch is not None:
                hitches.append(hitch)
        try:
            train = Train(tuple(bodies), tuple(hitches), tuple(parameters), name)
        except MecatrailError as exc:
            raise self.error(_file_path(exc.field), str(exc), cause=exc) from None
        return self.motion(top.get("motion", {}), train, description)

    def parameters(self, raw: object) -> list[Parameter]:
        path: Path_ = ("parameters",)
        if not isinstance(raw, dict):
            raise self.error(path, f"expected a table of parameters, got {_show(raw)}")
        result = []
        for pname, spec in raw.items():
            where = (*path, pname)
            if not isinstance(spec, dict):
                raise self.error(
                    where,
                    f"expected a table {{ value = ..., unit = ... }}, got {_show(spec)}",
                )
            spec = self.table(spec, where, _PARAMETER)
            value = self.number(self.required(spec, "value", where), (*where, "value"))
            unit = self.string(self.required(spec, "unit", where), (*where, "unit"))
            text = self.string(spec.get("description", ""), (*where, "description"))
            try:
                result.append(Parameter(pname, value, unit, text))
            except MecatrailError as exc:
                key = "unit" if "unit" in str(exc) else "value"
                raise self.error(where, str(exc), at=(*where, key)) from None
        return result

    def body(self, raw: object, path: Path_, lead: bool) -> tuple[Body, Hitch | None]:
        spec = self.table(raw, path, _BODY)
        name = self.string(self.required(spec, "name", path), (*path, "name"))
        heading = self.string(self.required(spec, "heading", path), (*path, "heading"))
        hitch: Hitch | None = None
        if lead and "hitch" in spec:
            raise self.error((*path, "hitch"), "the lead body (the first) has no hitch")
        if not lead:
            hpath = (*path, "hitch")
            hspec = self.table(self.required(spec, "hitch", path), hpath, _HITCH)
            b_front = self.expression(self.required(hspec, "b_front", hpath), (*hpath, "b_front"))
            b_rear = self.expression(self.required(hspec, "b_rear", hpath), (*hpath, "b_rear"))
            angle = self.string(self.required(hspec, "angle", hpath), (*hpath, "angle"))
            hitch = self.build(hpath, lambda: Hitch(b_front, b_rear, angle))
        raw_wheels = self.array(self.required(spec, "wheels", path), (*path, "wheels"))
        wheels = tuple(self.wheel(w, (*path, "wheels", j)) for j, w in enumerate(raw_wheels))
        return self.build(path, lambda: Body(name, heading, wheels)), hitch

    def wheel(self, raw: object, path: Path_) -> Wheel:
        spec = self.table(raw, path, _WHEEL)
        name = self.string(self.required(spec, "name", path), (*path, "name"))
        kind_text = self.string(self.required(spec, "kind", path), (*path, "kind"))
        kinds = [k.value for k in WheelKind]
        if kind_text not in kinds:
            raise self.error((*path, "kind"), str(unknown_name("wheel kind", kind_text, kinds)))
        kind = WheelKind(kind_text)
        position = self.array(self.required(spec, "position", path), (*path, "position"))
        if len(position) != 2:
            raise self.error(
                (*path, "position"), f"expected [xi, eta], got {len(position)} entries"
            )
        xi = self.expression(position[0], (*path, "position"))
        eta = self.expression(position[1], (*path, "position"))
        radius = self.expression(self.required(spec, "radius", path), (*path, "radius"))
        if kind is WheelKind.MECANUM:
            roller_raw = self.required(spec, "roller_angle", path)
        else:
            roller_raw = spec.get("roller_angle", 0)
        roller = self.expression(roller_raw, (*path, "roller_angle"))
        heading = self.expression(spec.get("heading", 0), (*path, "heading"))
        return self.build(path, lambda: Wheel(name, kind, (xi, eta), radius, roller, heading))

    def motion(self, raw: object, train: Train, description: str) -> Scenario:
        path: Path_ = ("motion",)
        spec = self.table(raw, path, _MOTION)
        independent = tuple(
            self.string(v, (*path, "independent"))
            for v in self.array(spec.get("independent", []), (*path, "independent"))
        )
        inputs = self.values(spec.get("inputs", {}), (*path, "inputs"))
        initial = self.values(spec.get("initial", {}), (*path, "initial"))
        t_end = self.number(spec.get("t_end", 10.0), (*path, "t_end"))
        try:
            return Scenario(train, independent, inputs, initial, t_end, description)
        except MecatrailError as exc:
            raise self.error(("motion", *_file_path(exc.field)), str(exc), cause=exc) from None

    def values(self, raw: object, path: Path_) -> tuple[tuple[str, float], ...]:
        if not isinstance(raw, dict):
            raise self.error(path, f"expected a table of NAME = number, got {_show(raw)}")
        return tuple((key, self.number(value, (*path, key))) for key, value in raw.items())


def _file_path(field: str | None) -> Path_:
    """The file's path of the field an error names (:attr:`MecatrailError.field`, such as
    ``bodies[1].wheels[0].radius``); a train's ``hitches[k]`` is the hitch table of body
    ``k + 1`` in the file."""
    if not field:
        return ()
    path: list[str | int] = []
    for name, index in re.findall(r"([^.\[\]]+)|\[(\d+)\]", field):
        path.append(int(index) if index else name)
    if path[:1] == ["hitches"] and len(path) > 1 and isinstance(path[1], int):
        path = ["bodies", path[1] + 1, "hitch", *path[2:]]
    return tuple(path)


def _label(path: Path_) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def _show(value: object) -> str:
    kind = {
        bool: "a boolean",
        str: "a string",
        int: "an integer",
        float: "a number",
        list: "an array",
        dict: "a table",
    }.get(type(value), type(value).__name__)
    text = repr(value)
    return f"{kind} {text[:40] + '...' if len(text) > 40 else text}"


_HEADER = re.compile(r"^\[(\[?)\s*([^\[\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(
    r"^((?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*'))*)\s*="
)


def _split_key(text: str) -> list[str]:
    parts = re.findall(r"\"[^\"]*\"|'[^']*'|[A-Za-z0-9_\-]+", text)
    return [p[1:-1] if p[:1] in "\"'" else p for p in parts]


def _key_lines(text: str) -> dict[Path_, int]:
    """Best-effort map from each key's path (array indices included) to its line number.

    Understands table headers, arrays of tables and ``key = value`` lines; keys inside
    inline tables and multi-line values map to the line of the enclosing key.
    """
    lines: dict[Path_, int] = {}
    counts: dict[Path_, int] = {}
    table: Path_ = ()
    in_multiline = False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if line.count('"""') % 2 or line.count("'''") % 2:
            in_multiline = not in_multiline
        if in_multiline or not line or line.startswith("#"):
            continue
        header = _HEADER.match(line)
        if header:
            keys = _split_key(header.group(2))
            resolved: Path_ = ()
            for i, key in enumerate(keys):
                resolved += (key,)
                if i < len(keys) - 1 and resolved in counts:
                    resolved += (counts[resolved] - 1,)
            if header.group(1):
                counts[resolved] = counts.get(resolved, 0) + 1
                lines.setdefault(resolved, number)
                resolved += (counts[resolved] - 1,)
            table = resolved
            lines.setdefault(table, number)
            continue
        assignment = _KEY.match(line)
        if assignment:
            lines.setdefault((*table, *_split_key(assignment.group(1))), number)
    return lines


# -- writing ---------------------------------------------------------------------------


class _Printer(StrPrinter):
    """Prints expressions in the syntax :func:`~mecatrail.expressions.parse_expression` reads,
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
    return result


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


def dumps(scenario: Scenario) -> str:
    """The train file of ``scenario``, as TOML text."""
    header = (
        "# mecatrail train file (format 1), see docs/trainfile.md\n"
        "# lengths in m, angles in rad; geometry may use the parameter names\n\n"
    )
    data = document(scenario)
    text = tomli_w.dumps(data)
    compact = _ARRAY.sub(_one_line, text)
    return header + (compact if tomllib.loads(compact) == data else text)


_ARRAY = re.compile(r"\[\n((?:[ ]+[^\[\]\n]+,\n)+)\]")


def _one_line(match: re.Match[str]) -> str:
    """A multi-line array of scalars as one line, ``[a, b]``."""
    items = [line.strip().removesuffix(",") for line in match.group(1).splitlines()]
    return "[" + ", ".join(items) + "]"


def write(scenario: Scenario, path: str | Path) -> None:
    """Write the train file of ``scenario`` to ``path``."""
    text = dumps(scenario)
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise MecatrailError(f"train file {str(path)!r}: cannot write it: {exc}") from None
