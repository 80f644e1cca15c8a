"""Reading train files: TOML text to a :class:`Scenario`, every problem a
:class:`~mecatrail.core.errors.MecatrailError` located at its line.

The format is documented in ``docs/trainfile.md`` and :mod:`mecatrail.io.trainfile` (which
also writes it). The reader lives in the model layer, below every verb, so that every verb
takes a train file as its source (:func:`mecatrail.model.source.as_scenario`).

Lines come from :func:`key_lines`, a map from each key's path (array indices included) to its
line; the place of an error the geometry or scenario checks raise comes from the error's
``field`` (:func:`file_path`), never from its message.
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

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.expressions import parse_expression
from mecatrail.core.textfile import read_text
from mecatrail.model.geometry import Body, Hitch, Parameter, Train, Wheel, WheelKind
from mecatrail.model.keylines import Path_, key_lines
from mecatrail.model.outline import Outline, polygon, rectangle
from mecatrail.model.scenario import Scenario

FORMAT = 1
"""The format version this package reads and writes."""

_TOP = ("format", "name", "description", "parameters", "bodies", "motion", "masses")
_PARAMETER = ("value", "unit", "description")
_BODY = ("name", "heading", "hitch", "wheels", "outline")
_OUTLINE = ("length", "width", "center", "polygon")
_HITCH = ("b_front", "b_rear", "angle")
_WHEEL = ("name", "kind", "position", "radius", "roller_angle", "heading")
_MOTION = ("independent", "inputs", "initial", "t_end")

T = TypeVar("T")

_MAX_TEXT = 1_000_000


def read(path: str | Path) -> Scenario:
    """Read the train file at ``path`` (TOML, ``docs/trainfile.md``).

    Parameters
    ----------
    path
        The train file.

    Returns
    -------
    Scenario
        The train and what the file says of its motion (inputs, initial state, end time).

    Raises
    ------
    MecatrailError
        If the file cannot be read, is not valid TOML (the message gives the line and
        column), or describes no valid train (the message gives the line and the field).
    """
    return loads(read_text(path), source=str(path))


def loads(text: str, *, source: str = "train file") -> Scenario:
    """The scenario described by the TOML ``text``; ``source`` names it in messages."""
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
    return Reader(source, key_lines(text)).scenario(document)


@dataclass(frozen=True)
class Reader:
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
            raise self.error(file_path(exc.field), str(exc), cause=exc) from None
        masses = self.values(top.get("masses", {}), ("masses",))
        return self.motion(top.get("motion", {}), train, description, masses)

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
                raise self.error(where, str(exc), at=(*where, key), cause=exc) from None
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
        outline = None if "outline" not in spec else self.outline(spec["outline"], path)
        return self.build(path, lambda: Body(name, heading, wheels, outline)), hitch

    def outline(self, raw: object, body: Path_) -> Outline:
        """``[bodies.outline]``: ``length``, ``width`` (and ``center``) of a rectangle, or
        ``polygon = [[xi, eta], ...]``; the error's field is the key at fault."""
        path = (*body, "outline")
        spec = self.table(raw, path, _OUTLINE)
        label = _label(path)
        if "polygon" in spec:
            extra = [key for key in ("length", "width", "center") if key in spec]
            if extra:
                raise self.error(
                    (*path, extra[0]), "give either polygon or length and width, not both"
                )
            key: Path_ = (*path, "polygon")
            make = lambda: polygon(spec["polygon"], field=f"{label}.polygon")  # noqa: E731
        else:
            for needed in ("length", "width"):
                self.required(spec, needed, path)
            key = (*path, "length")
            center = spec.get("center", [0.0, 0.0])
            if not isinstance(center, list):
                raise self.error((*path, "center"), f"expected [xi, eta], got {_show(center)}")
            make = lambda: rectangle(spec["length"], spec["width"], center, field=label)  # noqa: E731
        try:
            return make()
        except MecatrailError as exc:
            at = file_path(exc.field)
            where = at if at[: len(path)] == path else key
            message = str(exc).removeprefix(f"{exc.field}: ") if exc.field else str(exc)
            raise self.error(where, message, cause=exc) from None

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

    def motion(
        self,
        raw: object,
        train: Train,
        description: str,
        masses: tuple[tuple[str, float], ...] = (),
    ) -> Scenario:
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
            return Scenario(train, independent, inputs, initial, t_end, description, masses)
        except MecatrailError as exc:
            top = () if (exc.field or "").startswith("masses") else ("motion",)
            raise self.error((*top, *file_path(exc.field)), str(exc), cause=exc) from None

    def values(self, raw: object, path: Path_) -> tuple[tuple[str, float], ...]:
        if not isinstance(raw, dict):
            raise self.error(path, f"expected a table of NAME = number, got {_show(raw)}")
        return tuple((key, self.number(value, (*path, key))) for key, value in raw.items())


def file_path(field: str | None) -> Path_:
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
